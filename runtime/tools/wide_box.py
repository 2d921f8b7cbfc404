"""The wide box: the results page's section on clearing ``wide`` without giving up the nominal tracking.

``python -m runtime.tools.results --section wide`` writes it; :func:`section` flies it:

1. **the design** on the ``wide`` spec's own samples (its root seed): every variant tried
   (:data:`DESIGN`: the paper's bank acceleration bound r_γV and slower ones, the floor-brake
   governor on every deflection's demand with an onset above the nominal one, the relief, the floor
   brake on the rudder's demand alone, and the picks of ``tune wide`` over the parameter sets
   ``governor``, ``shaping`` and ``rudder``), each with its
   Clopper-Pearson lower bound and its nominal bank settling time and sideslip peak: the trade-off
   curve, as a table and a figure (``docs/images/wide_tradeoff.png``);
2. **held out** (root seed :data:`HELD_OUT_SEED`, used in no design step): the paper's, ``cleared``
   and ``rudder-governed`` on ``wide``, ``standard`` and ``realism``;
3. the tracking cost of each in the nominal case, the rudder's linear margins, and the
   instructions per controller step on the emulated Cortex-M7 (:func:`pil_cost`);
4. **why the rudder's demand, and what limits it**: in which runs the paper's departures happen
   (the rudder's effectiveness against the static yaw moment), when the shortfall shows in the
   rudder's demand (:func:`demand_before_and_after_the_peak_rate`), and the held-out departures
   that remain.
"""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from runtime import paths

#: The root seed of the held-out campaigns: no design step (the variants below, ``tune``) used it.
HELD_OUT_SEED = 20261345
#: The nominal bank settling time the aim allows: the paper's 8.74 s plus 3 % [s].
SETTLING_AIM_S = 9.0
#: The aim's lower bound (one-sided Clopper-Pearson at 90 %).
BOUND_AIM = 0.9973
#: The figure the section writes, beside the page.
FIGURE = paths.ROOT / "docs" / "images" / "wide_tradeoff.png"

_DEG = math.pi / 180.0
_OFF_BRAKE = {"cmd_governor_floor_rad_s": 1.0}  # a floor above every reference speed: no floor brake
_RUDDER_ONLY = {"cmd_governor_scale": [10.0, 1.0, 10.0]}  # the aileron's and elevator's demands not counted


def _r(deg_s2: float) -> dict[str, Any]:
    return {"cmd_accel_rad_s2": [deg_s2 * _DEG, 20.0 * _DEG, 20.0 * _DEG]}


@dataclass(frozen=True)
class Variant:
    """A design point: its name, its family (the figure's marker) and its ``[controller_params]``
    (on the nominal case; a shipped scenario's name instead when ``scenario`` is set)."""

    name: str
    family: str
    params: dict[str, Any]
    scenario: str | None = None


def _design() -> tuple[Variant, ...]:
    out = [Variant("paper", "shipped", {}, "nominal"), Variant("cleared", "shipped", {}, "cleared"),
           Variant("governed", "shipped", {}, "governed"), Variant("rudder-governed", "shipped", {}, "rudder-governed")]
    out += [Variant(f"r{r:g}", "fixed r_γV", _r(r)) for r in (3.0, 3.5, 4.5, 4.75)]
    for onset in (0.6, 0.8):
        for floor in (0.05, 0.15):
            out.append(Variant(f"brake-{onset:g}-{floor:g}", "floor brake, every deflection",
                               {"cmd_governor": [onset, 0.1], "cmd_governor_floor_rad_s": floor}))
    out.append(Variant("r4.5-brake-0.6", "floor brake, every deflection",
                       {**_r(4.5), "cmd_governor": [0.6, 0.2], "cmd_governor_floor_rad_s": 0.1}))
    for onset in (0.3, 0.45, 0.6):
        out.append(Variant(f"relief-{onset:g}", "relief",
                           {"cmd_governor": [onset, 0.1], **_OFF_BRAKE, "cmd_governor_relief": [0.9, 0.0, 0.0],
                            **_RUDDER_ONLY}))
    out.append(Variant("relief-0.45-all", "relief", {"cmd_governor": [0.45, 0.1], **_OFF_BRAKE,
                                                       "cmd_governor_relief": [0.9, 0.0, 0.0]}))
    out.append(Variant("r4.75-relief-0.45", "relief", {**_r(4.75), "cmd_governor": [0.45, 0.1], **_OFF_BRAKE,
                                                         "cmd_governor_relief": [0.9, 0.0, 0.0], **_RUDDER_ONLY}))
    for onset, span, floor in ((0.3, 0.1, 0.2), (0.2, 0.1, 0.2), (0.2, 0.1, 0.25), (0.15, 0.1, 0.25),
                               (0.1, 0.1, 0.25), (0.1, 0.1, 0.15), (0.1, 0.05, 0.3), (0.05, 0.05, 0.22)):
        out.append(Variant(f"rudder-{onset:g}-{span:g}-{floor:g}", "floor brake on the rudder's demand",
                           {"cmd_governor": [onset, span], "cmd_governor_floor_rad_s": floor, **_RUDDER_ONLY}))
    out.append(Variant("rudder-0.1-0.05-0.22-relief", "floor brake on the rudder's demand",
                       {"cmd_governor": [0.1, 0.05], "cmd_governor_floor_rad_s": 0.22, **_RUDDER_ONLY,
                        "cmd_governor_relief": [0.5, 0.0, 0.0]}))
    return tuple(out)


#: Every variant the design flies besides the tuner's picks.
DESIGN = _design()
#: The ``tune wide --parameters`` sets whose picks join the design, with their base scenarios.
TUNED = (("governor", "nominal"), ("shaping", "nominal"), ("rudder", "rudder-governed"))


def scenario_file(v: Variant, folder: Path) -> str:
    """The variant as a scenario: a shipped name, or the nominal case's file with its ``[controller_params]``."""
    if v.scenario is not None:
        return v.scenario
    text = (paths.SCENARIOS / "nominal.toml").read_text().replace('name = "nominal"', f'name = "{v.name}"', 1)
    lines = [f"{k} = {v_!r}" for k, v_ in v.params.items()]
    path = folder / f"{v.name}.toml"
    path.write_text(text.rstrip() + "\n\n[controller_params]\n" + "\n".join(lines) + "\n")
    return str(path)


def design(runs: int, candidates: int, tune_runs: int, workers: int | None, folder: Path) -> list[dict[str, Any]]:
    """Every variant of :data:`DESIGN` and the tuner's picks on ``wide``'s own samples (``runs`` each):
    rows of name, family, passed, runs, lower bound, nominal settling [s] and sideslip peak [deg]."""
    import runtime

    variants = list(DESIGN)
    for name, base in TUNED:
        tn = runtime.tune("wide", candidates=candidates, runs=tune_runs, parameters=name, scenario=base,
                          workers=workers, out=folder / f"tune-{name}").raw
        tuned = folder / f"tuned-{name}.toml"
        tuned.write_text(Path(tn["scenario"]).read_text())
        variants.append(Variant(f"tuned-{name}", "tune wide", {k.removeprefix("controller_params."): v
                                                                for k, v in tn["tuned"].items()}, str(tuned)))
    files = [scenario_file(v, folder) for v in variants]
    res = runtime.variants(files, spec="wide", runs=runs, workers=workers, out=folder / "design").raw
    rows = []
    for v, r in zip(variants, res["variants"]):
        n = r["nominal"]
        rows.append({"name": v.name, "family": v.family, "params": v.params, "passed": r["passed"], "runs": r["runs"],
                     "lower_bound": r["lower_bound"], "settling_s": n["bank_settling_time_s"],
                     "sideslip_deg": n["sideslip_peak_deg"]})
    return rows


def keeps_tracking(row: dict[str, Any], paper: dict[str, Any]) -> bool:
    """The aim's tracking condition: settling within :data:`SETTLING_AIM_S`, sideslip peak no larger
    than the paper's (a NaN fails both)."""
    return bool(row["settling_s"] <= SETTLING_AIM_S and row["sideslip_deg"] <= paper["sideslip_deg"])


def figure(rows: list[dict[str, Any]], out: Path | None = None) -> Path:
    """The trade-off curve: nominal bank settling time against the lower bound on ``wide``, one
    marker per family, the aim's corner shaded; written to ``out`` (default :data:`FIGURE`)."""
    out = FIGURE if out is None else out
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    finite = [r for r in rows if math.isfinite(r["settling_s"])]
    families = list(dict.fromkeys(r["family"] for r in finite))
    markers = "os^vDP*Xhp"
    for i, fam in enumerate(families):
        pts = [r for r in finite if r["family"] == fam]
        ax.scatter([r["settling_s"] for r in pts], [100 * r["lower_bound"] for r in pts], marker=markers[i % 10],
                   label=fam, s=36)
        for r in pts:
            if fam in ("shipped", "fixed r_γV", "tune wide"):
                ax.annotate(r["name"], (r["settling_s"], 100 * r["lower_bound"]), fontsize=7,
                            xytext=(4, -3), textcoords="offset points")
    ax.axhline(100 * BOUND_AIM, color="k", lw=0.8, ls="--")
    ax.axvline(SETTLING_AIM_S, color="k", lw=0.8, ls="--")
    lo = min(100 * r["lower_bound"] for r in finite) - 1
    ax.fill_between([ax.get_xlim()[0], SETTLING_AIM_S], 100 * BOUND_AIM, 100.2, color="g", alpha=0.12,
                    label="the aim")
    ax.set_ylim(lo, 100.2)
    ax.set_xlabel("nominal bank settling time [s]")
    ax.set_ylabel("lower bound on wide (one-sided 90 %) [%]")
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out


def held_out(names: tuple[str, ...], runs: int, workers: int | None) -> tuple[dict[str, Any], dict[str, Any]]:
    """``names`` (shipped scenarios) on ``wide``, ``standard`` and ``realism`` at :data:`HELD_OUT_SEED`,
    the NESO: per spec, per name, the campaign's summary; and ``wide``'s tables, per name."""
    import runtime
    from runtime.campaign import runner

    out: dict[str, Any] = {}
    tables: dict[str, Any] = {}
    for spec in ("wide", "standard", "realism"):
        sp = dataclasses.replace(runner.load(spec), controllers=("neso",))
        out[spec] = {}
        for name in names:
            c = runtime.run_campaign(sp, runs=runs, scenario=name, seed=HELD_OUT_SEED, workers=workers)
            out[spec][name] = c.summary["controllers"]["neso"]
            if spec == "wide":
                tables[name] = c.table
    return out, tables


def pil_cost(names: tuple[str, ...], target: str = "m7") -> dict[str, Any] | None:
    """Machine instructions per ``hgv_controller_step`` and ``hgv_fsw_step`` on ``target`` (QEMU,
    exact counts) over each scenario's nominal run: its golden vectors written by
    :mod:`codegen.golden` and replayed on the target (:func:`runtime.embedded.pil.golden_replay`).
    None when the cross tools are missing."""
    from codegen import build as cb
    from runtime.embedded import gates, pil
    from runtime.sim.scenario import load

    if pil.missing_packages():
        return None
    out: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        plugin = cb.build_plugin(pil.HARNESS / "pil_insn_plugin.c", work / "libpilinsn.so")
        for name in names:
            case, golden = work / f"{name}_case.txt", work / f"golden_{name}.txt"
            case.write_text(gates.case_text(load(name)))
            proc = subprocess.run([sys.executable, "-m", "codegen.golden", "--case", str(case), "--out", str(golden)],
                                  capture_output=True, text=True, check=False, cwd=paths.ROOT)
            if proc.returncode != 0:
                raise RuntimeError(f"the golden vectors of {name} could not be written: {proc.stderr[-500:]}")
            tw = work / name
            tw.mkdir()
            g = pil.golden_replay(cb.TARGETS[target], tw, plugin, golden)
            out[name] = {"bit_exact": g["bit_exact"], "steps_differing": g["steps_differing"],
                         "max_deflection_difference_deg": g["max_deflection_difference_deg"],
                         "statuses_equal": g["statuses_equal"], **g["instructions"]}
    return out


def demand_before_and_after_the_peak_rate(runs_table: Any, scenario: str, limit: int = 40) -> dict[str, Any]:
    """When the rudder's shortfall shows in the demand the governor sees: the largest rudder demand
    |u_cmd,y| / δmax,y over the 0.8 s before the bank reference's peak rate (still speeding up) and
    over the 0.5 s after it (braking), for the nominal case and for the first ``limit`` runs of
    ``runs_table`` (a campaign table) that departed, each flown again with its sample."""
    import runtime

    def peaks(df: Any) -> tuple[float, float]:
        t = df["t_s"].to_numpy()
        rate = np.abs(df["x1r_dot_gammaV_rad_s"].to_numpy())
        tp = t[int(np.argmax(rate))]
        u = np.abs(df["delta_cmd_y_rad"].to_numpy()) / math.radians(20.0)
        return float(u[(t >= tp - 0.8) & (t < tp)].max()), float(u[(t >= tp) & (t < tp + 0.5)].max())

    nominal = peaks(runtime.fly(scenario).to_pandas())
    failed = runs_table[runs_table["status"].astype(str).str.startswith("diverged")].head(limit)
    keys = [c for c in runs_table.columns if c.startswith("plant.")]
    before, after = [], []
    for _, row in failed.iterrows():
        f = float(row["disturbance.moment_N_m (factor)"])
        ov: dict[str, Any] = {k: float(row[k]) for k in keys}
        ov["disturbance.moment_N_m"] = [50.0 * f, 10.0 * f, 100.0 * f]
        b, a = peaks(runtime.fly(scenario, overrides=ov).to_pandas())
        before.append(b)
        after.append(a)
    return {"nominal": nominal, "failed": len(before), "before": np.array(before), "after": np.array(after)}


def _f(v: float, fmt: str = ".3g") -> str:
    return format(v, fmt) if math.isfinite(v) else "NaN"


def section(quick: bool = False, workers: int | None = 2) -> list[str]:
    """The results page's section (``quick``: smaller campaigns and tuning, a check, not the page)."""
    import runtime
    from runtime.campaign import runner

    runs, held, cand, tune_runs = (200, 300, 3, 100) if quick else (1000, 2000, 16, 500)
    shipped = ("nominal", "cleared", "rudder-governed")
    wide = runner.load("wide")
    lines = ["## The wide box (`wide`) and the rudder-governed configuration", "",
             f"`wide` is `standard` with its ranges widened: {wide.description}; the same criteria. The aim: a "
             f"configuration with a lower bound of at least {BOUND_AIM * 100:g} % (one-sided 90 %) on held-out "
             f"samples of `wide`, `standard` and `realism`, with the nominal bank settling within "
             f"{SETTLING_AIM_S:g} s (the paper's plus 3 %) and the sideslip peak no larger than the paper's.", ""]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        rows = design(runs, cand, tune_runs, workers, folder)
        paper = next(r for r in rows if r["name"] == "paper")
        lines += [f"### The design: every variant on `wide`'s own samples (root seed {wide.seed}, {runs} runs each)",
                  "", "The paper's configuration, the shipped ones, slower fixed bounds r_γV, the floor-brake "
                  "governor on every deflection's demand with an onset above the nominal one, the relief (its onset "
                  "on the rudder's demand unless marked `-all`), the floor brake on the rudder's demand alone, and "
                  "the picks of `tune wide --parameters governor`, `shaping` and `rudder` "
                  f"({cand} candidates on {tune_runs} runs of the spec's own samples; the rudder set from "
                  "`rudder-governed`). `tracking kept`: settling ≤ "
                  f"{SETTLING_AIM_S:g} s and sideslip peak ≤ the paper's {paper['sideslip_deg']:.3g}°.", "",
                  "| variant | family | passed | lower bound (90 %) | nominal bank settling [s] | sideslip peak [deg] "
                  "| tracking kept | parameters |", "|---|---|---|---|---|---|---|---|"]
        for r in rows:
            params = ", ".join(f"`{k}` = {v}" for k, v in r["params"].items()) or "-"
            lines.append(f"| `{r['name']}` | {r['family']} | {r['passed']}/{r['runs']} | {r['lower_bound'] * 100:.2f} %"
                         f" | {_f(r['settling_s'], '.4g')} | {_f(r['sideslip_deg'])} | "
                         f"{'yes' if keeps_tracking(r, paper) else 'no'} | {params} |")
        kept = [r for r in rows if keeps_tracking(r, paper)]
        best_kept = max(kept, key=lambda r: r["lower_bound"])
        clear = [r for r in rows if r["lower_bound"] >= BOUND_AIM]
        fig = figure(rows)
        lines += ["", f"![The trade-off: nominal bank settling against the lower bound on wide]"
                  f"(images/{fig.name})", "",
                  f"Best lower bound among the variants that keep the tracking: `{best_kept['name']}`, "
                  f"{best_kept['passed']}/{best_kept['runs']} ({best_kept['lower_bound'] * 100:.2f} %), settling "
                  f"{best_kept['settling_s']:.4g} s. "
                  + (f"Variants that reach {BOUND_AIM * 100:g} % on these samples: "
                     + ", ".join(f"`{r['name']}` (settling {_f(r['settling_s'], '.4g')} s)" for r in clear) + "."
                     + ("" if any(keeps_tracking(r, paper) for r in clear) else " None of them keeps the tracking.")
                     if clear else f"No variant reaches {BOUND_AIM * 100:g} % on these samples, the slowest fixed "
                     "r_γV included."), ""]
        ho, wide_tables = held_out(shipped, held, workers)
        lines += [f"### Held out (root seed {HELD_OUT_SEED}, {held} runs per configuration and box, NESO)", "",
                  "| configuration | `wide` passed | lower bound | `standard` passed | lower bound | `realism` passed "
                  "| lower bound |", "|---|---|---|---|---|---|---|"]
        for name in shipped:
            cells = []
            for spec in ("wide", "standard", "realism"):
                v = ho[spec][name]
                cells += [f"{v['passed']}/{v['runs']}", f"{v['lower_bound'] * 100:.2f} %"
                          + (" (meets)" if v["meets_requirement"] else "")]
            lines.append(f"| `{'paper' if name == 'nominal' else name}` | " + " | ".join(cells) + " |")
        new = shipped[-1]
        met = [spec for spec in ("wide", "standard", "realism") if ho[spec][new]["meets_requirement"]]
        missed = [spec for spec in ("wide", "standard", "realism") if spec not in met]
        lines += ["", f"`{new}` meets {BOUND_AIM * 100:g} % on " + (", ".join(f"`{m}`" for m in met) or "none")
                  + (f" and misses it on {', '.join(f'`{m}`' for m in missed)}: **the aim is not met**"
                     if missed else ": the aim is met on the three boxes") + "."]
        lines += ["", "Failures by criterion: " + "; ".join(
            f"`{spec}` `{'paper' if name == 'nominal' else name}` "
            + (", ".join(f"{k} {n}" for k, n in ho[spec][name]["failures_by_criterion"].items() if n) or "none")
            for spec in ("wide", "standard", "realism") for name in shipped) + ".", ""]
    lines += ["### What it costs: tracking, margins and the flight processor", "",
              "| metric | paper | cleared | rudder-governed |", "|---|---|---|---|"]
    flights = {n: runtime.fly(n).metrics for n in shipped}
    for k in ("bank_rise_time_s", "bank_settling_time_s", "bank_overshoot_deg", "alpha_settling_time_s",
              "sideslip_peak_deg"):
        lines.append(f"| `{k}` | " + " | ".join(_f(flights[n][k], ".4g") for n in shipped) + " |")
    mg = {n: next(ch for ch in runtime.margins(scenario=n).raw["points"][0]["channels"]
                  if ch["channel"].startswith("rudder")) for n in shipped}
    lines.append("| rudder gain margin down at 50 km [dB] | " + " | ".join(
        _f(mg[n]["gain_margin_down_dB"], "+.2f") for n in shipped) + " |")
    lines.append("| rudder phase margin at 50 km [deg] | " + " | ".join(
        _f(mg[n]["phase_margin_deg"], ".1f") for n in shipped) + " |")
    cost = pil_cost(shipped)
    if cost is None:
        lines.append("| M7 instructions per step | not measured: the cross tools are missing (`make pil`) |  |  |")
    else:
        for key, label in (("controller_step", "`hgv_controller_step`"), ("fsw_step", "`hgv_fsw_step`")):
            lines.append(f"| M7 instructions per {label}, mean / max | " + " | ".join(
                f"{cost[n][key]['mean']:,.0f} / {cost[n][key]['max']:,.0f}" for n in shipped) + " |")
        lines.append("| M7 golden replay against the host | " + " | ".join(
            ("bit-exact" if cost[n]["bit_exact"] else f"{cost[n]['steps_differing']} steps differ, largest "
             f"{cost[n]['max_deflection_difference_deg']:.2g}°") + ("" if cost[n]["statuses_equal"] else
                                                                    ", statuses differ")
            for n in shipped) + " |")
    lines += ["", "The margins are the linear loop's at the trim of the nominal case, where the governor's weight is "
              "0: every configuration here has the paper's. The M7 counts are QEMU's exact instruction counts over "
              "each configuration's own nominal run (its golden vectors replayed on the target, as `make pil` "
              "replays the paper's); the generated code evaluates both sides of every branch, so the counts differ "
              "only by the data.", ""]
    lines += limits_lines(wide_tables)
    return lines + [""]


def limits_lines(wide_tables: dict[str, Any], name: str = "rudder-governed") -> list[str]:
    """Why the governor on the rudder's demand works and where it stops: the paper's departures and
    the rudder's demand before and after the reference's peak rate, then ``name``'s held-out
    departures on ``wide``, each with its sample."""
    paper = wide_tables["nominal"]
    dep_p = paper[paper["status"].astype(str).str.startswith("diverged")]
    weak = dep_p[dep_p["plant.control_scale_y"] < 0.75]
    low = paper[paper["plant.control_scale_y"] < 0.75]
    kept = low[~low["status"].astype(str).str.startswith("diverged")]
    d = demand_before_and_after_the_peak_rate(paper, "nominal")
    nb, na = d["nominal"]
    lines = ["### Why the rudder's demand, and what limits it", "",
             f"The paper's configuration departs in {len(dep_p)} of the held-out `wide` runs; {len(weak)} of them "
             f"have a rudder effectiveness below 0.75. Among all {len(low)} runs below 0.75 the static yaw moment "
             f"decides: its scale is {weak['plant.static_scale_y'].mean():.3g} on average in those that depart and "
             f"{kept['plant.static_scale_y'].mean():.3g} in those that do not (rudder effectiveness "
             f"{weak['plant.control_scale_y'].mean():.3g} against {kept['plant.control_scale_y'].mean():.3g}): a "
             "weak rudder against a strong directional stability, which the sideslip of the reversal calls on.", "",
             "The rudder's largest unsaturated demand (a fraction of its limit), the paper's configuration, in the "
             "0.8 s before the bank reference's peak rate and in the 0.5 s after it, in the nominal case and in "
             f"the first {d['failed']} of those departures:", "",
             "| | before the peak rate | after it (braking) |", "|---|---|---|",
             f"| nominal case | {nb:.3f} | {na:.3f} |"]
    if d["failed"]:
        b, a = d["before"], d["after"]
        lines += [f"| departures: min / median / max | {b.min():.3f} / {np.median(b):.3f} / {b.max():.3f} | "
                  f"{a.min():.3f} / {np.median(a):.3f} / {a.max():.3f} |", "",
                  f"{int((b > nb).sum())} of the {d['failed']} departures ask more of the rudder than the nominal "
                  "case before the peak rate, while the reference still speeds up: an onset on the rudder's demand "
                  "alone sees them in time, and braking the bank reference's speed above the floor there caps the "
                  "peak rate the reversal asks for. The aileron's and the elevator's demands are left out because "
                  "the nominal manoeuvre's own (the α step, the disturbance's trim) sit far above such an onset. "
                  "Relieving the speed-up instead (the relief rows) lowers the acceleration, not the rate, and "
                  "clears fewer runs (the table above)."]
    t = wide_tables[name]
    diverged = t["status"].astype(str).str.startswith("diverged")
    dep = t[diverged]
    roll = (t["plant.control_scale_x"] < 0.68) & (t["disturbance.moment_N_m (factor)"] > 1.8)
    cl = wide_tables["cleared"]
    cl_dep = set(cl[cl["status"].astype(str).str.startswith("diverged")]["run"].astype(int))
    lines += ["", f"`{name}`'s held-out departures on `wide`: {len(dep)} of {len(t)}; "
              f"{int((diverged & roll).sum())} of them have an aileron effectiveness below 0.68 and a disturbance "
              f"moment above 1.8 times the nominal (of the {int(roll.sum())} such runs in the box), and "
              f"{len(set(dep['run'].astype(int)) & cl_dep)} of them "
              f"depart with `cleared` too ({len(cl_dep)} departures). Their shortfall is the aileron's: a weak "
              "aileron, at a low density, holding a large roll disturbance moment; the rudder's demand the governor "
              "watches is not what runs short there, and slowing every bank reversal (`cleared`, r_γV = 4°/s²) "
              f"saves {len(dep) - len(set(dep['run'].astype(int)) & cl_dep)} of them. Clearing them needs the "
              "aileron's authority: more of it, or a command "
              "that knows it before the reversal asks for it."]
    if len(dep):
        lines += ["", "| run | aileron eff. | rudder eff. | static yaw scale | density | disturbance factor | status |",
                  "|---|---|---|---|---|---|---|"]
        for _, r in dep.head(10).iterrows():
            lines.append(f"| {int(r['run'])} | {r['plant.control_scale_x']:.3f} | {r['plant.control_scale_y']:.3f} | "
                         f"{r['plant.static_scale_y']:.3f} | {r['plant.density_scale']:.3f} | "
                         f"{r['disturbance.moment_N_m (factor)']:.3f} | {str(r['status']).split(';')[0]} |")
    return lines
