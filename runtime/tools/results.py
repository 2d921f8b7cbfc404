"""``make results``: the documentation's results page, written from real runs on this machine.

``python -m runtime.tools.results --out docs/results.md [--quick]`` flies the paper's three cases,
the actuator-lag sweep, each discrete realisation against the continuous-time reference, the
predictor realisation against the delay-free one on the single changes, the sweeps of h0 and
of the window N, the ``standard`` and
``realism`` campaigns (1,000 runs per controller; ``--quick``: 100) and why NESO fails on
``standard``, ``standard`` on a user's base scenario (a rudder 30 % weaker), the rate sweep of
``standard`` (100 runs per point; ``--quick``: 20), the margins at
the paper's two flight conditions and (not ``--quick``) over the 6 × 6 envelope's grid, the
envelope, the worst-case search (3 trials of 300; ``--quick``: 1 of 60) and the tuning, the
controller variants side by side on held-out samples, the wide box's trade-off between clearance
and nominal tracking, the rare-event estimates, where the cleared region ends
(:mod:`runtime.tools.region_page`; its searches resumable in ``results/clearance-region/``), Theorem 1's
bounds that hold (:mod:`runtime.tools.invariant_page`), Theorem 1 in flight against the certified noisy
sampled bound on a held-out ``realism`` campaign (:mod:`runtime.tools.theorem1_bound_page`),
processor in the loop (``make pil``,
where its packages are installed), then ``make bench``, and writes every number it prints with the
machine and the date. Nothing on the page is typed by hand.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import datetime
import io
import math
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from model.layout import ATTITUDE, ATTITUDE_NAMES, IDX
from runtime.tools.machine import machine

if TYPE_CHECKING:
    from runtime.tools.bench import Aim


def _f(v: Any, fmt: str = ".4g") -> str:
    """A number as the page shows it: −∞ is a departure's robustness, null an undefined value."""
    if isinstance(v, float) and v == -math.inf:
        return "−∞"
    return "null" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, fmt)


def lag_section() -> list[str]:
    """The nominal case with the same actuator lag on every channel against the lag-free run."""
    import runtime

    def fly(tau: float, rate: float) -> Any:
        over = {"actuator.tau_s": tau, "actuator.rate_limit_rad_s": rate}
        return runtime.fly("nominal", overrides=over)

    lines = ["## The actuator lag", "", "The nominal case with the same time constant τ on every channel, without and "
             "with a 2 rad/s rate limit, against the run with τ = 0 (the ideal actuator, or with the limit the pure "
             "rate limiter): the largest attitude difference over the run, and the largest period-to-period change "
             "of the deflection over the last 5 s (chatter would show there).", "",
             "| rate limit | τ [s] | status | attitude distance [deg] | last 5 s: largest δ change [deg] |",
             "|---|---|---|---|---|"]
    for rate in (0.0, 2.0):
        ref = fly(0.0, rate)
        for tau in (0.0, 1e-6, 1e-4, 5e-4, 2e-3, 3.5e-3, 0.03, 0.3):
            f = ref if tau == 0.0 else fly(tau, rate)
            n = min(len(f.result.t), len(ref.result.t))
            dist = float(np.degrees(np.abs(f.result.x[:n, ATTITUDE] - ref.result.x[:n, ATTITUDE]).max()))
            d = f.result.telemetry["delta_actual"]
            calm = float(np.degrees(np.abs(np.diff(d[-250:], axis=0)).max()))
            lines.append(f"| {rate:g} rad/s | {tau:g} | {f.result.status} | {dist:.3g} | {calm:.3g} |")
    return lines + [""]


def _campaign_rows(name: str, runs: int) -> tuple[list[str], float, Any]:
    import runtime
    from runtime.campaign import report

    t0 = time.perf_counter()
    c = runtime.run_campaign(name, runs=runs)
    wall = time.perf_counter() - t0
    out = []
    for ctrl, s in c.summary["controllers"].items():
        lo, hi = s["clopper_pearson"]
        fails = ", ".join(f"{k} {v}" for k, v in s["failures_by_criterion"].items() if v)
        drivers = ", ".join(f"`{d['quantity']}` ({d['strength']:.2f})" for d in s["drivers"][:3]) or "-"
        nf = s["runs"] - s["passed"]
        caveat = f" (from {nf} failures: too few to rank)" if 0 < nf < report.MIN_FAILURES_TO_RANK else ""
        out.append(f"| `{name}` | {ctrl} | {s['passed']}/{s['runs']} | [{lo * 100:.2f}, {hi * 100:.2f}] % | "
                   f"{s['lower_bound'] * 100:.2f} % | {fails or '-'} | {drivers}{caveat} |")
    return out, wall, c


def campaign_section(runs: int) -> list[str]:
    lines = ["## Campaigns", "", f"{runs} runs per controller on every core; the interval is the two-sided 90 % "
             "Clopper-Pearson interval, the lower bound the one-sided 90 % one; the drivers are the dispersions "
             "most correlated with failure (Spearman, signed or by distance from the box's middle).", "",
             "| spec | controller | passed | 90 % interval | lower bound | failures by criterion | drivers |",
             "|---|---|---|---|---|---|---|"]
    walls, flown = [], {}
    for name in ("standard", "realism"):
        rows, wall, flown[name] = _campaign_rows(name, runs)
        lines += rows
        walls.append(f"`{name}` {wall:.1f} s")
    lines += ["", "Wall time (both controllers, table and summary): " + ", ".join(walls) + ".", "",
              true_error_line(flown["realism"].table), ""]
    std = flown["standard"]
    return lines + failure_section(std.table, runs) + theorem1_lines(std.summary["controllers"]["neso"], std.table)


#: The user's vehicle of the composed-base campaign: B1 with a rudder (yaw control row) 30 % weaker.
WEAKER_RUDDER = "\n[plant]\ncontrol_scale_y = 0.7\n"


def composed_base_section(runs: int) -> list[str]:
    """``standard`` on a user's base scenario that changes a dispersed key (the nominal case with
    ``control_scale_y = 0.7``), flown as ``campaign standard --scenario FILE`` flies it: the box
    composed with the base's value."""
    import runtime
    from runtime.campaign import runner
    from runtime.sim.scenario import SCENARIO_DIR

    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "weaker_rudder.toml"
        base.write_text((SCENARIO_DIR / "nominal.toml").read_text() + WEAKER_RUDDER)
        spec = dataclasses.replace(runner.load("standard"), scenario=str(base), controllers=("neso",), runs=runs)
        c = runtime.run_campaign(spec)
    r = c.summary["controllers"]["neso"]
    d = next(x for x in c.summary["dispersions"] if x["key"] == "plant.control_scale_y")
    lo, hi = r["clopper_pearson"]
    flown = c.table["plant.control_scale_y"]
    return ["### A user's base scenario composed with the dispersions", "",
            f"`standard` ({runs} runs, NESO) on the nominal case with a rudder 30 % weaker (`[plant] control_scale_y = "
            f"{d['base_value']:g}`), as `campaign standard --scenario FILE` flies it: the spec's U(0.7, 1.3) composes "
            f"with the base's {d['base_value']:g}, so the runs flew `control_scale_y` in [{d['box_flown'][0]:.3g}, "
            f"{d['box_flown'][1]:.3g}] (the table's values: {flown.min():.4f} to {flown.max():.4f}). "
            f"{r['passed']}/{r['runs']} passed (90 % interval [{lo * 100:.1f}, {hi * 100:.1f}] %), "
            f"{r['errors']} run(s) raised.", ""]


def theorem1_lines(neso: dict[str, Any], table: Any) -> list[str]:
    """Theorem 1 in flight on ``standard``: per NESO group (``neso``: the campaign summary's) the design
    dv, the share of runs inside it, the channels whose observed |x̃1| stayed within r0 and the largest
    ratio; and how the runs inside both design dv's and those outside fared (``table``)."""
    th = neso["theorem1_in_flight"]
    runs = table[table.controller == "neso"]
    both = runs.inside_design_d1.astype(bool) & runs.inside_design_d2.astype(bool)
    units = {"d1": "rad/s²", "d2": "rad/s³"}

    def share(v: float | None) -> str:
        return _f(None if v is None else v * 100, ".1f")

    groups = "; ".join(
        f"group {g[1]}: {share(t['fraction_inside_design_dv'])} % of the runs kept ḋ{g[1]} within the design's "
        f"dv ({t['design_dv']:.3g} {units[g]}), and {share(t['channels_within_radius'])} % of the channels kept "
        f"|x̃1| within r0 (largest ratio {_f(t['certificate_ratio_max'], '.3g')})" for g, t in th.items())
    return ["### Theorem 1 in flight (`standard`, NESO)", "",
            f"Over the campaign's {len(runs)} NESO runs, {groups}. Of the {int(both.sum())} runs inside both design "
            f"dv's, {int(runs[both].passed.sum())} passed; of the {int((~both).sum())} outside, "
            f"{int(runs[~both].passed.sum())} did.", ""]


def true_error_line(table: Any) -> str:
    """How many of ``realism``'s NESO runs in ``table`` would fail ``standard``'s criterion on the true
    attitude's steady-state error, which ``realism`` does not judge."""
    from runtime.campaign import runner

    limit = runner.load("standard").criteria["steady_state_error_deg"]
    neso = table[table.controller == "neso"]
    true = neso[[f"steady_state_error_deg_{q}" for q in ATTITUDE_NAMES]].max(axis=1)  # NaN: none
    return (f"`realism`, NESO: {int((true > limit).sum())} of the {int(true.notna().sum())} runs with a steady state "
            f"have a true attitude steady-state error beyond {limit:g} deg, `standard`'s limit, which `realism` "
            "does not judge (its two criteria are the measured attitude's error and the true error beyond the "
            "sensor's error bound).")


def first_times(r: Any, limits: Any, sideslip_deg: float) -> dict[str, float]:
    """When each event first happened in the recorded run ``r`` (a ClosedLoopResult) [s], NaN for
    never: each surface's command at its limit (|δ_cmd| ≥ ``limits`` [rad]: ``aileron``, ``rudder``,
    ``elevator``, the x, y, z channels: the condition the summary counts as saturated,
    :mod:`model.run_summary`) and ``sideslip``, |β| beyond ``sideslip_deg``."""
    at = np.abs(r.telemetry["delta_cmd"]) >= np.asarray(limits)
    events = {"aileron": at[:, 0], "rudder": at[:, 1], "elevator": at[:, 2],
              "sideslip": np.abs(r.x[:, IDX["beta"]]) > math.radians(sideslip_deg)}
    return {k: float(r.t[np.argmax(v)]) if v.any() else math.nan for k, v in events.items()}


def failure_section(table: Any, runs: int) -> list[str]:
    """Why NESO fails on ``standard``: its failed runs of ``table`` (the campaign above) flown again
    with their histories, the order of the events in each; the failed and the passed runs' rudder and
    yaw-axis estimate; the passed runs' rudder peaks; the same samples flown with ``cleared``."""
    import runtime
    from model.vehicle import load_vehicle
    from runtime.backend import binding
    from runtime.campaign import runner, sampling
    from runtime.campaign import spec as cs
    from runtime.sim import scenario as scn
    from runtime.sim.closed_loop_run import simulate

    spec = cs.with_runs(runner.load("standard"), runs)
    beta_max = float(spec.criteria["sideslip_peak_deg"])  # the sideslip the spec fails a run beyond
    neso = table[table.controller == "neso"]
    failed, passed = neso[~neso.passed], neso[neso.passed]
    values, base, lib = sampling.samples(spec), runner.base_document(spec), binding.load()
    times: dict[str, list[float]] = {}
    rudder_first = 0
    for i in failed.run.tolist():
        sc = scn.parse(runner.document_for(spec, base, values[i], i, "neso"), f"{spec.name} run {i}")
        ev = first_times(simulate(sc, lib), load_vehicle(sc.vehicle).deflection_max, beta_max)
        ev["aileron or elevator"] = min((v for v in (ev.pop("aileron"), ev.pop("elevator")) if math.isfinite(v)),
                                        default=math.nan)
        others = [v for k, v in ev.items() if k != "rudder" and math.isfinite(v)]
        rudder_first += math.isfinite(ev["rudder"]) and all(ev["rudder"] <= v for v in others)
        for k, v in ev.items():
            times.setdefault(k, []).append(v)
    med = {k: _f(float(np.nanmedian(v)) if np.isfinite(v).any() else math.nan, ".2f") for k, v in times.items()}
    limit = math.degrees(load_vehicle(scn.load(spec.scenario).vehicle).deflection_max[1])
    on_cleared = dataclasses.replace(spec, scenario="cleared", controllers=("neso",))
    runner.check_spec(on_cleared)
    cleared = runtime.run_campaign(on_cleared)
    c = cleared.summary["controllers"]["neso"]
    cp = cleared.table[cleared.table.passed]

    def peaks(t: Any) -> str:
        return f"median {t.max_deflection_deg_y.median():.1f} deg, 95th percentile " \
               f"{np.percentile(t.max_deflection_deg_y, 95):.1f} deg"

    return ["### Why NESO fails on `standard`", "",
            f"Its {len(failed)} failed runs above, each flown again with its histories. The rudder command reached "
            f"its limit first (before |β| passed {beta_max:g} deg and before the aileron's or the "
            f"elevator's) in {rudder_first} of them. Median times: the rudder command at its limit {med['rudder']} s, "
            f"|β| beyond {beta_max:g} deg {med['sideslip']} s, the aileron's or the elevator's command at "
            f"its limit {med['aileron or elevator']} s.", "",
            f"Medians over the failed and the passed runs: the rudder's saturated fraction "
            f"{failed.saturated_fraction_y.median():.2f} and {passed.saturated_fraction_y.median():.2f}; the peak "
            f"error of the y-axis (the rudder's) d2 estimate {failed.d2_estimate_error_peak_y.median():.3g} and "
            f"{passed.d2_estimate_error_peak_y.median():.3g} rad/s². The passed runs' rudder peak: {peaks(passed)} "
            f"(its limit {limit:g} deg).", "",
            f"The same {runs} samples with `cleared` (r_γV = 4°/s²): {c['passed']}/{c['runs']} passed, one-sided "
            f"90 % lower bound {c['lower_bound'] * 100:.2f} %; the rudder peak of its passed runs: {peaks(cp)}.",
            ""]


#: The rate sweep on the page: `standard` with these plant parameters ramped from t = RAMP_START_S
#: over each of RAMP_DURATIONS_S.
RAMP_TARGETS = {"moment_scale": 1.3, "control_scale": 0.7}
RAMP_DURATIONS_S = (20.0, 10.0, 5.0, 2.0, 1.0)
RAMP_START_S = 5.0


def rate_sweep_section(quick: bool) -> list[str]:
    """The rate sweep of ``standard`` (:data:`RAMP_TARGETS`), 100 runs per controller and duration
    (``quick``: 20), and what the slowest ramp's NESO failures inside Theorem 1's dv failed."""
    import pyarrow.parquet as pq

    from runtime.campaign import rate_sweep, runner

    runs = 20 if quick else 100
    spec = dataclasses.replace(runner.load("standard"), runs=runs)
    slowest = max(RAMP_DURATIONS_S)
    with tempfile.TemporaryDirectory() as tmp:
        rate_sweep.sweep(spec, RAMP_TARGETS, list(RAMP_DURATIONS_S), RAMP_START_S, Path(tmp))
        table = (Path(tmp) / "rate_sweep.md").read_text().splitlines()
        tables = {d: pq.read_table(Path(tmp) / f"ramp_{d:g}s" / "campaign.parquet").to_pydict()
                  for d in RAMP_DURATIONS_S}
    head = next(i for i, ln in enumerate(table) if ln.startswith("| ramp duration"))
    ramps = ", ".join(f"`{n}` to {to:g}" for n, to in RAMP_TARGETS.items())
    params = [f"--param {n}={to:g}" for n, to in RAMP_TARGETS.items()]
    command = " ".join(["python -m runtime rate-sweep standard", *params, f"--runs {runs}"])
    lines = ["## Rate sweep", "", f"`{command}`: {runs} runs per controller and duration. The plant's {ramps}, "
             f"ramped from t = {RAMP_START_S:g} s over each duration. Runs inside Theorem 1's dv: "
             "the share whose true ḋ stayed within the dv the flown NESO exponent a is optimal for (group 1 / "
             "group 2).", "", *table[head:], ""]
    per = "; ".join(f"{d:g} s {n_failed} of {n_inside}" for d, (n_failed, n_inside) in
                    ((d, inside_dv_counts(t)) for d, t in tables.items()))
    return lines + [f"NESO runs inside both design dv's that failed, per ramp duration: {per}. At the {slowest:g} s "
                    f"ramp, {inside_dv_failures(tables[slowest])}.", ""]


def _inside_both(rows: dict[str, list[Any]]) -> list[int]:
    """The NESO runs of a campaign table (by column) whose true ḋ stayed within both design dv's."""
    return [i for i, c in enumerate(rows["controller"])
            if c == "neso" and rows["inside_design_d1"][i] and rows["inside_design_d2"][i]]


def inside_dv_counts(rows: dict[str, list[Any]]) -> tuple[int, int]:
    """(failed, all) of a campaign table's NESO runs inside both design dv's."""
    inside = _inside_both(rows)
    return sum(not rows["passed"][i] for i in inside), len(inside)


def inside_dv_failures(rows: dict[str, list[Any]]) -> str:
    """What a campaign table's (by column, undefined values null) NESO failures that stayed inside
    Theorem 1's dv in both groups failed: how many of how many failures, the criteria with their
    counts, the range of their largest steady-state errors [deg] (where all are defined)."""
    failed = [i for i, c in enumerate(rows["controller"]) if c == "neso" and not rows["passed"][i]]
    inside = [i for i in _inside_both(rows) if not rows["passed"][i]]
    why = ", ".join(f"{c.removeprefix('pass_')} {n}" for c in rows if c.startswith("pass_")
                    if (n := sum(not rows[c][i] for i in inside))) or "-"
    errors = [[rows[f"steady_state_error_deg_{q}"][i] for q in ATTITUDE_NAMES] for i in inside]
    # the table's undefined values are null (None); max() would also drop a NaN
    finite = bool(errors) and all(e is not None and math.isfinite(e) for run in errors for e in run)
    ss = [max(run) for run in errors] if finite else []
    spread = f"; their largest steady-state errors {min(ss):.3f}-{max(ss):.3f} deg" if ss else ""
    return (f"{len(inside)} of NESO's {len(failed)} failures stayed inside dv in both groups; the criteria they "
            f"failed: {why}{spread}")


def _range(values: list[float], fmt: str) -> str:
    """``lo to hi`` of ``values`` in ``fmt`` (one value when they agree there), "-" for none."""
    if not values:
        return "-"
    lo, hi = format(min(values), fmt), format(max(values), fmt)
    return lo if lo == hi else f"{lo} to {hi}"


def grid_margins_lines(points: list[dict[str, Any]]) -> list[str]:
    """What the margins over a grid say (``points``: :func:`runtime.margins` over it): the trimmed
    points that settle and whether they are stable, the ranges of their margins, the weakest
    channels, the loci in the exclusion region, and the points that do not settle."""
    trimmed = [p for p in points if p.get("channels")]
    settled = [p for p in trimmed if p["settled"]]
    chans = [(p, ch) for p in settled for ch in p["channels"]]

    def vals(key: str) -> list[float]:
        return [ch[key] for _, ch in chans if ch[key] is not None and math.isfinite(ch[key])]

    lines = [f"Over the envelope's grid: {len(trimmed)} of {len(points)} points trimmed, {len(settled)} of them "
             f"settle within 10 s of holding the trim, {sum(p['stable'] for p in settled)} of those stable "
             f"(spectral radius {_range([p['spectral_radius'] for p in settled], '.3f')}). Over their channels: "
             f"gain margin up {_range(vals('gain_margin_up_dB'), '+.2f')} dB, phase margin "
             f"{_range(vals('phase_margin_deg'), '.1f')} deg, disk margin {_range(vals('disk_margin'), '.3f')}."]
    downs = [(ch["gain_margin_down_dB"], p, ch) for p, ch in chans if ch["gain_margin_down_dB"] is not None]
    if downs:
        db, p, ch = max(downs, key=lambda d: d[0])
        lines[-1] += f" The closest gain margin down: {db:+.2f} dB ({ch['channel']} at {p['point']})."
    if chans:
        p, ch = min(chans, key=lambda c: c[1]["disk_margin"])
        lines[-1] += (f" The smallest disk margin: {ch['disk_margin']:.3f} ({ch['disk_gain_margin_dB']:.1f} dB, "
                      f"{ch['disk_phase_margin_deg']:.1f} deg; {ch['channel']} at {p['point']}).")
    inside = [f"{ch['channel']} at {p['point']}" for p, ch in chans if ch["enters_exclusion_region"]]
    lines[-1] += f" Loci entering the exclusion region: {', '.join(inside) if inside else 'none'}."
    loose = [p for p in trimmed if not p["settled"]]
    if loose:
        lines[-1] += (f" The {len(loose)} trimmed points that do not settle ({'; '.join(p['point'] for p in loose)}) "
                      f"are flagged `settled: false`; {sum(not p['stable'] for p in loose)} of them have a spectral "
                      "radius ≥ 1.")
    return lines


def clearance_section(quick: bool) -> list[str]:
    import runtime

    lines = ["## Clearance", "", "### Margins at the paper's two flight conditions (NESO)", "",
             "| point | channel | GM up [dB] | GM down [dB] | PM [deg] | disk margin | locus in the exclusion region "
             "| settled | spectral radius |", "|---|---|---|---|---|---|---|---|---|"]
    for p in runtime.margins().raw["points"]:
        for ch in p.get("channels", []):
            lines.append(f"| {p['point']} | {ch['channel']} | {_f(ch['gain_margin_up_dB'], '+.2f')} | "
                         f"{_f(ch['gain_margin_down_dB'], '+.2f')} | {_f(ch['phase_margin_deg'], '.1f')} | "
                         f"{_f(ch['disk_margin'], '.3f')} | {ch['enters_exclusion_region']} | {p['settled']} | "
                         f"{p['spectral_radius']:.3f} |")
    env = runtime.envelope(altitude="30000:55000:6", speed="3000:7000:6").raw
    failed = [c for c in env["cells"] if c["controller"] == "neso" and c["trim"] and not c["passed"]]
    lines += ["", "### Envelope: the nominal maneuver from trim over 30-55 km × 3000-7000 m/s (6 × 6)", "",
              f"{env['points']} points, {env['points_with_trim']} with a level-glide trim; passed at: "
              + ", ".join(f"{c} {n}" for c, n in env["pass_region"].items()) + ". NESO's failures: "
              + ("; ".join(f"{c['altitude_m'] / 1000:g} km, {c['speed_m_s']:g} m/s ({c['status'].split(';')[0]}; "
                           f"saturated fraction {c['saturated_fraction']:.2f})" for c in failed) or "none") + ".", ""]
    if not quick:
        grid = runtime.margins(altitude="30000:55000:6", speed="3000:7000:6").raw["points"]
        lines += ["### Margins over the envelope's grid (NESO)", "", *grid_margins_lines(grid), ""]
    budget, trials = (60, 1) if quick else (300, 3)
    wc = runtime.worst_case("standard", budget=budget, trials=trials).raw
    s = wc["spread"]
    lines += [f"### Worst case of `standard` (NESO, {trials} trial(s) of {budget} evaluations)", "",
              f"Worst robustness {_f(wc['worst_robustness'])} (spread over the trials: min {_f(s['min'])}, median "
              f"{_f(s['median'])}, max {_f(s['max'])}); flown again: {_f(wc['replayed_robustness'])} "
              f"({'exact' if wc['replay_exact'] else 'not exact'}); {wc['worst_status']}. Evaluations per trial: "
              f"{', '.join(map(str, wc['evaluations_per_trial']))}; the first failure at evaluation "
              f"{', '.join(_f(v, 'd') if v is not None else 'none' for v in wc['evaluations_to_first_failure'])}.",
              ""]
    t0 = time.perf_counter()
    tn = runtime.tune("standard", candidates=4 if quick else 16, runs=100 if quick else 500).raw
    wall = time.perf_counter() - t0
    h, tr = tn["held_out"], tn["training"]
    lines += [f"### Tuning of N, h0 and r_β on `standard` ({tn['candidates']} candidates, {tn['runs']} runs each, "
              f"{wall:.0f} s)", "",
              "Values in use → tuned: "
              + ", ".join(f"`{k}` {tn['in_use'][k]:.4g} → {v:.4g}" for k, v in tn["tuned"].items())
              + f". Training lower bound (90 %): {tr['in_use']['lower_bound'] * 100:.2f} % → "
              f"{tr['tuned']['lower_bound'] * 100:.2f} %. Held-out (seed {h['seed']}): "
              f"{h['in_use']['passed']}/{h['in_use']['runs']} → {h['tuned']['passed']}/{h['tuned']['runs']}, lower "
              f"bound {h['in_use']['lower_bound'] * 100:.2f} % → {h['tuned']['lower_bound'] * 100:.2f} %.", ""]
    return lines


#: The held-out root seed of the cleared configuration's evidence (the tuning and the choice used the
#: spec's own seed and seed + 1).
HELD_OUT_SEED = 20261214 + 100


def cleared_section(quick: bool) -> list[str]:
    """The variants side by side on held-out samples (the paper's, cleared, governed, and the tuner's
    picks over every command-shaping parameter, without and with the governor), then the cleared
    configuration beside the paper's: realism, tracking, the worst case, the envelope and the margins."""
    import dataclasses
    import tempfile

    import runtime
    from runtime.campaign import runner
    from runtime.clearance import variants

    runs = 300 if quick else 2000
    std = runner.load("standard")
    lines = ["## The cleared configuration (`cleared`: r_γV = 4°/s², the paper 5°/s²)", ""]
    with tempfile.TemporaryDirectory() as tmp:
        picks = []
        n_cand, n_runs = (4, 100) if quick else (16, 500)
        for name in ("shaping", "governed"):
            tn = runtime.tune("standard", candidates=n_cand, runs=n_runs, parameters=name, out=Path(tmp) / name).raw
            tuned = Path(tmp) / f"tuned-{name}.toml"
            tuned.write_text(Path(tn["scenario"]).read_text())
            picks.append((name, tn, tuned))
        lines += [f"### Variants on held-out samples (`standard`, root seed {HELD_OUT_SEED}, NESO, {runs} runs each)",
                  "", "`nominal` is the paper's configuration; `cleared` and `governed` are shipped scenarios; "
                  "`tuned-shaping` and `tuned-governed` are the picks of `tune --parameters shaping` and "
                  f"`--parameters governed` ({n_cand} candidates on {n_runs} runs of the spec's own samples):", ""]
        for name, tn, _ in picks:
            lines.append(f"- `tuned-{name}`: " + ", ".join(f"`{k.removeprefix('controller_params.')}` = {v:.4g}"
                                                           for k, v in tn["tuned"].items()))
        res = runtime.variants(["nominal", "cleared", "governed", *(str(t) for _, _, t in picks)],
                               spec=dataclasses.replace(std, controllers=("neso",)), runs=runs, seed=HELD_OUT_SEED,
                               out=Path(tmp) / "variants").raw
    lines += ["", variants.markdown(res)]
    meets = [v["variant"] for v in res["variants"] if v["meets_requirement"]]
    lines += [f"Variants that meet the requirement on these samples: {', '.join(f'`{m}`' for m in meets) or 'none'}. "
              + ("`cleared` is among them and changes one parameter of the paper's: it is the one recommended."
                 if "cleared" in meets else "`cleared` is not among them on these samples.")]
    lines += ["", f"### `realism` (well-posed criteria; NESO, {runs // 2} runs)", "",
              "| configuration | passed | 90 % interval | failures by criterion |", "|---|---|---|---|"]
    rea = runner.load("realism")
    for name in ("nominal", "cleared"):
        spec = dataclasses.replace(rea, scenario=name, runs=runs // 2, controllers=("neso",))
        r = runtime.run_campaign(spec).summary["controllers"]["neso"]
        lo, hi = r["clopper_pearson"]
        fails = ", ".join(f"{k} {v}" for k, v in r["failures_by_criterion"].items() if v) or "-"
        lines.append(f"| {'paper' if name == 'nominal' else 'cleared'} | {r['passed']}/{r['runs']} | "
                     f"[{lo * 100:.2f}, {hi * 100:.2f}] % | {fails} |")
    lines += ["", "### What it costs in tracking (the nominal case)", "",
              "| metric | paper | cleared |", "|---|---|---|"]
    a, b = runtime.fly("nominal").metrics, runtime.fly("cleared").metrics
    for k in ("bank_rise_time_s", "bank_settling_time_s", "bank_overshoot_deg", "alpha_rise_time_s",
              "alpha_settling_time_s", "sideslip_peak_deg"):
        lines.append(f"| `{k}` | {_f(a[k])} | {_f(b[k])} |")
    budget, trials = (60, 1) if quick else (300, 3)
    lines += ["", f"### Worst case, envelope and margins (NESO; worst case {trials} trial(s) of {budget})", "",
              "| configuration | worst robustness | envelope: points passed of those with trim | rudder GM down "
              "at 50 km [dB] | rudder PM at 50 km [deg] |", "|---|---|---|---|---|"]
    for name in ("nominal", "cleared"):
        spec = dataclasses.replace(std, scenario=name)
        wc = runtime.worst_case(spec, budget=budget, trials=trials).raw
        env = runtime.envelope(dataclasses.replace(spec, dispersions=[], runs=1), altitude="30000:55000:6",
                               speed="3000:7000:6").raw
        mg = runtime.margins(scenario=name).raw
        rud = next(ch for ch in mg["points"][0]["channels"] if ch["channel"].startswith("rudder"))
        lines.append(f"| {'paper' if name == 'nominal' else 'cleared'} | {_f(wc['worst_robustness'])} "
                     f"({wc['worst_status'].split(':')[0]}) | {env['pass_region']['neso']} of "
                     f"{env['points_with_trim']} | {_f(rud['gain_margin_down_dB'], '+.2f')} | "
                     f"{_f(rud['phase_margin_deg'], '.1f')} |")
    return lines + [""]


def wide_section(quick: bool) -> list[str]:
    """Clearing the wide box while keeping the nominal tracking: the design's trade-off curve, the
    held-out boxes, the tracking, margins and M7 cost, and what limits it (:mod:`runtime.tools.wide_box`)."""
    from runtime.tools.wide_box import section

    return section(quick)


def rare_event_section(quick: bool) -> list[str]:
    """Subset simulation against plain Monte Carlo on the limit states of ``standard``, the cleared
    configuration's failure probability on ``standard``, and on ``realism`` the estimate with the
    sensor noise sampled and held fixed beside Monte Carlo for the paper's and the cleared
    configuration (:mod:`runtime.tools.rare_event_validation`, which rewrites this section alone too)."""
    from runtime.tools.rare_event_validation import section

    return section(quick)


def compare_section() -> list[str]:
    from runtime.paper.compare import compare

    with tempfile.TemporaryDirectory() as tmp:
        text = compare(Path(tmp)).read_text()
    body = [("#" + ln) if ln.startswith("#") else ln for ln in text.splitlines()]
    body = [ln for ln in body if not ln.startswith("Figures:") and "metrics.json" not in ln]
    return ["## The paper's Section 4 beside this reproduction", "", *body[1:], ""]


#: The predictor form's own setting in its comparison (the delay-free one flies the defaults).
PREDICTOR_SETTING = {"controller_params.window_samples": 30, "controller_params.cmd_h0_s": 0.02}


def departure(status: str) -> str:
    """A diverged run's status as the page's cells say it: where it departed (or its first reason)."""
    return status.split(";")[0].replace("diverged: attitude more than 90 deg from its reference from", "departs at")


def realisation_section() -> list[str]:
    """Each discrete realisation of the controller against the continuous-time reference on the
    nominal case at T = 0.02, 0.01 and 0.005 s (``make realisation``), and the observed orders."""
    import runtime
    from model.interface import FORMS
    from runtime.sim import realisation_study

    res = realisation_study.study(runtime.load_scenario("nominal"))
    free, pred = FORMS[0], "predictor"

    def cell(d: dict[str, Any]) -> str:
        return departure(d["status"]) if d["status"] != "ok" else f"{d['attitude_deg']:.2g} / {d['deflection_deg']:.2g}"

    lines = ["## The discrete realisations against the continuous-time reference (`make realisation`)", "",
             "The nominal case. Largest attitude / deflection differences to the reference over the run [deg]; the "
             "reference's own error is its distance to itself with the RK4 step halved.", "",
             "| T [s] | delay-free (the default) | predictor | the reference's own error |", "|---|---|---|---|"]
    for row in res["rows"]:
        lines.append(f"| {row['period_s']:g} | {cell(row[free])} | {cell(row[pred])} | "
                     f"{cell({'status': 'ok', **row['reference_self']})} |")
    orders = "; ".join(f"T = {o['periods_s'][0]:g} to {o['periods_s'][1]:g}: attitude {o['attitude_deg']:.2f}, "
                       f"deflection {o['deflection_deg']:.2f}" for o in res["orders"][free])
    return lines + ["", f"The delay-free realisation's observed order of convergence, log2(diff(T) / diff(T/2)): "
                        f"{orders}.", ""]


def predictor_section() -> list[str]:
    """The controller's predictor realisation (N = 30, h0 = T) against the generated delay-free one
    (the defaults) on the nominal case and its four single changes, by CasADi's VM: the rudder and
    sideslip peaks, or where the run departed; and the predictor at the defaults."""
    import runtime
    from model.interface import FORMS
    from runtime.sim.closed_loop_run import simulate
    from runtime.sim.metrics import compute
    from runtime.sim.substep_study import CHANGES, single_change

    def fly(change: str, setting: dict[str, Any], form: str) -> dict[str, Any]:
        sc = single_change(change, runtime.load_scenario("nominal", overrides=setting))
        return compute(simulate(sc, None, "casadi", form=form))

    def cell(m: dict[str, Any]) -> str:
        if m["diverged"]:
            return departure(m["status"])
        return f"rudder {m['max_deflection_deg'][1]:.2f} deg, sideslip {m['sideslip_peak_deg']:.2f} deg"

    pred, free = "predictor", FORMS[0]
    lines = ["## The predictor realisation against the delay-free one (CasADi's VM)", "",
             "| nominal scenario, one change | predictor (N = 30, h0 = T) | delay-free (the defaults: N = 20, "
             "h0 = 2T) |", "|---|---|---|"]
    for change in CHANGES:
        lines.append(f"| {change} | {cell(fly(change, PREDICTOR_SETTING, pred))} | {cell(fly(change, {}, free))} |")
    return lines + ["", f"The predictor at the defaults, nominal: {cell(fly('none', {}, pred))}.", ""]


#: The bank reference counts as at its command within this [deg].
REACHED_DEG = 0.01
#: The differentiator's sign changes are counted over the run's last this many seconds.
LIMIT_CYCLE_WINDOW_S = 18.0


def window_h0_section() -> list[str]:
    """The command filter's h0 and the window length N, which the paper leaves open: per h0 the
    bank differentiator's acceleration sign changes late in the nominal run (a limit cycle), when
    its reference reaches the command, and how far the metrics move from h0 = T over the nominal
    case and its four single changes; over N = 1..30 the departures, the sideslip peak's spread,
    the mode switches per channel, the elevator's largest one-period jump, and N = 50 in a harder
    case."""
    import runtime
    from runtime.sim.substep_study import CHANGES, single_change

    def fly(change: str, setting: dict[str, Any]) -> Any:
        return runtime.fly(single_change(change, runtime.load_scenario("nominal", overrides=setting)))

    period = runtime.load_scenario("nominal").period
    angles = ("alpha_overshoot_deg", "bank_overshoot_deg", "sideslip_peak_deg")
    h0s = (1.0, 1.5, 2.0, 4.0)
    base = {c: fly(c, {"controller_params.cmd_h0_s": period}).metrics for c in CHANGES}
    lines = ["## The command filter's h0 and the window length N", "",
             f"The nominal case, the bank channel: the sign changes of the differentiator's acceleration over the "
             f"last {LIMIT_CYCLE_WINDOW_S:g} s (a limit cycle), when its reference comes within {REACHED_DEG:g} deg of "
             "the command; over the nominal case and its four single changes, the largest change from h0 = T of "
             "the overshoots and the sideslip peak, and of the steady-state errors [deg].", "",
             "| h0 | sign changes | reference at the command | overshoots, sideslip peak | steady-state errors |",
             "|---|---|---|---|---|"]
    for h in h0s:
        flown = {c: fly(c, {"controller_params.cmd_h0_s": h * period}) for c in CHANGES}
        moved = {c: f.metrics for c, f in flown.items()}
        r = flown["none"].result
        acc = np.diff(r.telemetry["x1r_dot"][:, 0])
        late = acc[r.t[1:] > r.t[-1] - LIMIT_CYCLE_WINDOW_S]
        changes = int((np.sign(late[1:]) != np.sign(late[:-1])).sum())
        near = np.flatnonzero(np.abs(r.telemetry["x1r"][:, 0] - r.command[-1, 0]) < math.radians(REACHED_DEG))
        d_ang = max(abs(moved[c][k] - base[c][k]) for c in CHANGES for k in angles)
        d_ss = max(abs(a - b) for c in CHANGES
                   for a, b in zip(moved[c]["steady_state_error_deg"], base[c]["steady_state_error_deg"]))
        at = _f(float(r.t[near[0]]) if near.size else math.nan, ".2f")
        lines.append(f"| {'' if h == 1.0 else format(h, 'g')}T | {changes} | {at} s | "
                     f"{d_ang:.3f} | {d_ss:.2g} |")
    sweep = [c for c in CHANGES if c != "window N = 10"]  # the sweep sets N itself
    peaks: dict[str, list[float]] = {c: [] for c in sweep}
    departed, nominal = 0, {}
    for n in range(1, 31):
        for c in sweep:
            f = fly(c, {"controller_params.window_samples": n})
            departed += bool(f.metrics["diverged"])
            peaks[c].append(f.metrics["sideslip_peak_deg"])
            if c == "none":
                nominal[n] = f.result
    spread = "; ".join(f"{name} {max(v) - min(v):.2f}" for name, v in peaks.items())

    def switches(n: int) -> list[int]:
        return [int(c) for c in (np.diff(nominal[n].telemetry["mode"], axis=0) != 0).sum(axis=0)]

    def jump(n: int) -> float:
        return math.degrees(float(np.abs(np.diff(nominal[n].telemetry["delta"][:, 2])).max()))

    harder = single_change("control effectiveness x0.8", runtime.load_scenario(
        "nominal", overrides={"controller_params.window_samples": 50}))
    status = runtime.fly(single_change("disturbance x2", harder)).metrics["status"].split(";")[0]
    return lines + ["", f"N from 1 to 30 on the nominal case and the three single changes that leave N: {departed} of "
                    f"{30 * len(sweep)} runs depart; the sideslip peak's spread over N [deg]: {spread}. Mode switches "
                    f"per channel (attitude γV, β, α, then rates ωx, ωy, ωz), nominal: N = 1 {switches(1)}, N = 20 "
                    f"{switches(20)}. The elevator's largest one-period deflection jump, nominal: "
                    + ", ".join(f"N = {n} {jump(n):.1f} deg" for n in (5, 10, 20, 30))
                    + f". N = 50 with control effectiveness x0.8 and disturbance x2: {status}.", ""]


def substep_section() -> list[str]:
    """The plant's RK4 steps per period against the continuous-time reference (the nominal case and
    its four single changes)."""
    from runtime.sim import substep_study

    res = substep_study.study()
    return ["## Plant RK4 steps per period (`python -m runtime.sim.substep_study`)", "",
            f"The generated loop takes {res['generated']}. Largest attitude / deflection differences [deg] over "
            "the run, to the continuous-time reference and to the loop with the most plant steps (the plant's "
            "own integration error):", "", substep_study.table(res), ""]


def sensitivity_section(quick: bool = False) -> list[str]:
    """The Sobol indices of ``standard`` and ``realism`` for both controllers, and the estimator on the
    Ishigami function."""
    import runtime
    from runtime.clearance import sensitivity as sn

    n = 16 if quick else 512
    ish = sn.ishigami(4096)["indices"]
    lines = ["## Which uncertainty matters: Sobol indices (`python -m runtime sensitivity`)", "",
             "The estimator on the Ishigami function (N = 4096, 20,480 evaluations): "
             + "; ".join(f"{k}: S {v['first']:.3f} (exact {v['exact_first']:.4f}), S_T {v['total']:.3f} "
                         f"(exact {v['exact_total']:.4f})" for k, v in ish.items()) + ".", "",
             f"Each spec's indices of the robustness margin and two metrics, N = {n} base points (N · (d + 2) "
             "runs), the six inputs of largest total index, with the Spearman rank correlation of each with "
             "failure over the design's independent draws (the campaign report's failure driver) beside them.", ""]
    for spec in ("standard", "realism"):
        for ctrl in ("neso", "backstepping"):
            lines.append(sn.markdown(runtime.sensitivity(spec, ctrl, base_runs=n).raw))
    return lines


def region_section(quick: bool = False) -> list[str]:
    """Where the cleared region ends, for the paper's configuration and ``cleared`` on ``standard`` and
    ``realism`` (:mod:`runtime.tools.region_page`)."""
    from runtime.tools import region_page

    return region_page.section(quick)


def invariant_section(quick: bool = False) -> list[str]:
    """Theorem 1's bounds that hold: ``verify --paper --invariant`` (:mod:`runtime.tools.invariant_page`)."""
    from runtime.tools import invariant_page

    return invariant_page.section(quick)


def theorem1_bound_section(quick: bool = False) -> list[str]:
    """Theorem 1 in flight against the certified noisy sampled bound on a held-out ``realism`` campaign
    (NESO), beside the share within r0 (:mod:`runtime.tools.theorem1_bound_page`)."""
    from runtime.tools import theorem1_bound_page

    return theorem1_bound_page.section(quick)


def pil_section() -> list[str]:
    """Processor in the loop on every target (``make pil``), or the packages it lacks here."""
    import tempfile

    from runtime.embedded import pil

    head = ["## Processor in the loop (`make pil`)", ""]
    missing = pil.missing_packages()
    if missing:
        return [*head, f"Not measured on this machine: it lacks the Debian packages {', '.join(missing)}.", ""]
    with tempfile.TemporaryDirectory() as tmp:
        res = pil.run(list(pil.cb.TARGETS), Path(tmp))
    return [*head, pil.markdown(res), ""]


def bench_section() -> list[str]:
    from runtime.tools import bench

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        bench.main([])
    text = ["```text", buf.getvalue().rstrip(), "```", ""]
    return ["## Benchmarks (`make bench`)", "", *aims_table(bench.JUDGED), *text]


def jsbsim_section(quick: bool = False) -> list[str]:
    """The model's plant against JSBSim (``jsbsim-agreement``): every case's table, and JSBSim's
    convergence with its step in the case of the largest difference inside the aim (``quick``: its two
    coarsest steps, and 10 campaign runs in JSBSim's loop)."""
    head = ["## The plant against JSBSim (`python -m runtime jsbsim-agreement`)", ""]
    try:
        from runtime.jsbsim import agreement as ag
        from runtime.jsbsim.engine import _jsbsim

        _jsbsim()
    except Exception as exc:  # JSBSim missing: the section says so
        return [*head, f"Not measured on this machine: {exc}.", ""]
    res = ag.agreement()
    for row in res["cases"]:
        row["verdict"] = ag.verdict(row)
    att = "attitude (γV, β, α)"
    replay = next(r for r in res["cases"] if r["case"] == "replay-nominal")["first_10_s"]
    case = next(c for c in ag.cases() if c.name == "step-aileron")
    ours = ag._model_run("b1", case)
    steps = [1200, 2400] if quick else [1200, 2400, 4800, 9600, 19200]
    conv = [ag.differences(ours, ag._jsbsim_run("b1", case, 1.0 / hz)[0])[att] for hz in steps]
    return [*head, ag.markdown(res),
            "JSBSim's step and the largest attitude difference of `step-aileron` over 10 s: "
            + ", ".join(f"1/{hz} s: {d:.3g}°" for hz, d in zip(steps, conv))
            + ". Each halving of the step divides it by " + ", ".join(f"{a / b:.2g}" for a, b in zip(conv, conv[1:]))
            + ": JSBSim's own integration error, shrinking as a first-order error would at the coarse steps (an "
            "Adams-Bashforth step after a deflection's jump still uses derivatives from before it) toward the part "
            "the two atmospheres leave (the density-matched column). The model's RK4 is converged (its change at a "
            "quarter of its sub-steps is in the table). The replay of the nominal closed loop's deflections flies an "
            "open loop that tumbles, where a difference grows with the motion: "
            "JSBSim's change at half its step is of the size of the difference itself, and the density matched "
            "leaves most of it, so JSBSim's integration at the 1,500 jumps of the replayed deflections is the term "
            f"that carries it; the model itself moves by {replay['model_quarter_substeps'][att]:.2g}° over 10 s "
            "when its integration changes.", "", *jsbsim_closed_loop_lines(10 if quick else 200)]


def jsbsim_closed_loop_lines(runs: int = 200) -> list[str]:
    """The paper's two conditions flown by the flight-software wrapper on JSBSim and on the model's
    plant, and ``standard``'s first ``runs`` samples on both."""
    import runtime
    from runtime.api.jsbsim_checks import flight_markdown
    from runtime.jsbsim.campaign import markdown

    flights = [runtime.jsbsim_flight(name) for name in ("nominal", "low-fast")]
    c = runtime.jsbsim_campaign("standard", runs=runs)
    from runtime.campaign.spec import load

    spec = load("standard")
    res = {"spec": c.spec, "runs": c.runs, "controller": c.controller, "summary": c.summary, "seed": spec.seed,
           "scenario": spec.scenario}
    return ["The controller in JSBSim's loop: the generated C through the flight-software wrapper (the code a "
            "flight computer runs) reads JSBSim's state every 20 ms and its deflections are held on JSBSim, beside "
            "the same scenario on the model's plant (30 s; channels γV / β / α and aileron / rudder / elevator; "
            "the steady-state requirement: 0.05°). Both runs' metrics come from the same fold of their records "
            "(`python -m runtime jsbsim-fly`).", "", flight_markdown(flights),
            "A campaign's samples on both plants (`python -m runtime jsbsim-campaign standard --runs "
            f"{runs}`): every dispersion of `standard` is one JSBSim expresses, the aerodynamic and density scales "
            "as its aircraft's properties, the inertia in the aircraft file each run loads.", "", markdown(res)]


def aims_table(aims: Sequence[Aim]) -> list[str]:
    """The bench's figures beside their aims, a row each, as Markdown (a verdict other than met in
    bold): the reader sees which are met before the bench's own lines say how each was measured."""
    rows = []
    for a in aims:
        verdict = a.verdict if a.verdict == "met" else f"**{a.verdict}**"
        rows.append(f"| {a.figure} | {a.shown} | {a.kind} {a.op} {a.limit_shown} | {verdict} |")
    return ["Each figure of this run beside its aim (or an older goal); the bench's lines below say how each "
            "was measured.", "", "| figure | measured | aim | verdict |", "|---|---|---|---|", *rows, ""]


def sections(quick: bool = False) -> dict[str, Callable[[], list[str]]]:
    """The page's sections in its order, by the name ``--section`` takes (each writes its own
    heading, ``## ...``, and its measured lines)."""
    return {"compare": compare_section, "lag": lag_section, "realisation": realisation_section,
            "predictor": predictor_section, "window-h0": window_h0_section, "substeps": substep_section,
            "campaign": lambda: campaign_section(100 if quick else 1000),
            "composed-base": lambda: composed_base_section(100 if quick else 1000),
            "rate-sweep": lambda: rate_sweep_section(quick), "clearance": lambda: clearance_section(quick),
            "cleared": lambda: cleared_section(quick), "wide": lambda: wide_section(quick),
            "rare-event": lambda: rare_event_section(quick),
            "sensitivity": lambda: sensitivity_section(quick), "clearance-region": lambda: region_section(quick),
            "theorem1-invariant": lambda: invariant_section(quick),
            "theorem1-bound": lambda: theorem1_bound_section(quick),
            "jsbsim": lambda: jsbsim_section(quick), "pil": pil_section,
            "bench": bench_section}


def _stamp() -> str:
    return datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")


def write(out: Path, quick: bool = False) -> Path:
    """Fly everything and write the page, and the README's figure beside it (``images/nominal.png``)."""
    lines = ["# Results", "", f"Written by `make results` (`python -m runtime.tools.results`) on {_stamp()}, on "
             f"{machine()}{' (quick: smaller campaigns and searches)' if quick else ''}. Timings vary with the "
             "machine and its load; the other numbers are deterministic.", ""]
    import runtime

    fig = runtime.fly("nominal").plot()  # the README's figure, made here with the page
    (out.parent / "images").mkdir(parents=True, exist_ok=True)
    fig.savefig(out.parent / "images" / "nominal.png", dpi=90)
    for section in sections(quick).values():
        lines += section()
    out.write_text("\n".join(lines).rstrip() + "\n")
    return out


def rewrite(out: Path, names: list[str]) -> Path:
    """Run only the sections ``names`` (:func:`sections`) and put each in the place of its heading's
    section in the page ``out`` (the rest as it was), each stamped with the machine and the date."""
    table = sections()
    unknown = [n for n in names if n not in table]
    if unknown:
        raise SystemExit(f"--section must be among {list(table)}, got {unknown}")
    text = out.read_text()
    for name in names:
        lines = table[name]()
        heading = lines[0]
        start = text.find(heading.split(" (")[0] if heading not in text else heading)
        if not heading.startswith("## "):
            raise SystemExit(f"--section {name}: no section {heading!r} to write")
        if start < 0:  # a section the page does not hold yet: at its end
            text, start = text.rstrip() + "\n\n", len(text.rstrip()) + 2
        end = text.find("\n## ", start + 3)
        body = [lines[0], "", f"Rewritten alone on {_stamp()}, on {machine()}.", *lines[1:]]
        text = text[:start] + "\n".join(body).rstrip() + "\n" + (text[end:] if end >= 0 else "")
    out.write_text(text)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m runtime.tools.results", description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/results.md", metavar="FILE")
    ap.add_argument("--quick", action="store_true", help="smaller campaigns and searches (a check, not the page)")
    ap.add_argument("--section", action="append", default=[], metavar="NAME",
                    help="rewrite only this section of the page in place (repeatable), e.g. bench")
    args = ap.parse_args(argv)
    if args.section:
        print(f"rewrote {', '.join(args.section)} in {rewrite(Path(args.out), args.section)}")
        return 0
    print(f"wrote {write(Path(args.out), args.quick)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
