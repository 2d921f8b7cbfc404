"""``make results``: the documentation's results page, written from real runs on this machine.

``python -m runtime.tools.results --out docs/results.md [--quick]`` flies the paper's three cases,
the actuator-lag sweep, the ``standard`` and ``realism`` campaigns (1,000 runs per controller;
``--quick``: 100), the margins at the paper's two flight conditions, the 6 × 6 envelope, the
worst-case search (3 trials of 300; ``--quick``: 1 of 60) and the tuning, the controller variants
side by side on held-out samples, the rare-event estimates, processor in the loop (``make pil``,
where its packages are installed), then ``make bench``, and writes every number it prints with the
machine and the date. Nothing on the page is typed by hand.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import io
import math
import os
import platform
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from model.layout import ATTITUDE


def machine() -> str:
    """The processor, the cores and the Python that made the page."""
    cpu = platform.processor() or "unknown processor"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}, "
            f"Python {platform.python_version()}")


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


def _campaign_rows(name: str, runs: int) -> tuple[list[str], float]:
    import runtime
    from runtime.campaign import report

    t0 = time.perf_counter()
    c = runtime.run_campaign(name, runs=runs)
    wall = time.perf_counter() - t0
    out = []
    for ctrl, s in c.summary["controllers"].items():
        lo, hi = s["clopper_pearson_90"]
        fails = ", ".join(f"{k} {v}" for k, v in s["failures_by_criterion"].items() if v)
        drivers = ", ".join(f"`{d['quantity']}` ({d['strength']:.2f})" for d in s["drivers"][:3]) or "-"
        nf = s["runs"] - s["passed"]
        caveat = f" (from {nf} failures: too few to rank)" if 0 < nf < report.MIN_FAILURES_TO_RANK else ""
        out.append(f"| `{name}` | {ctrl} | {s['passed']}/{s['runs']} | [{lo * 100:.2f}, {hi * 100:.2f}] % | "
                   f"{s['lower_bound_90'] * 100:.2f} % | {fails or '-'} | {drivers}{caveat} |")
    return out, wall


def campaign_section(runs: int) -> list[str]:
    lines = ["## Campaigns", "", f"{runs} runs per controller on every core; the interval is the two-sided 90 % "
             "Clopper-Pearson interval, the lower bound the one-sided 90 % one; the drivers are the dispersions "
             "most correlated with failure (Spearman, signed or by distance from the box's middle).", "",
             "| spec | controller | passed | 90 % interval | lower bound | failures by criterion | drivers |",
             "|---|---|---|---|---|---|---|"]
    walls = []
    for name in ("standard", "realism"):
        rows, wall = _campaign_rows(name, runs)
        lines += rows
        walls.append(f"`{name}` {wall:.1f} s")
    return lines + ["", "Wall time (both controllers, table and summary): " + ", ".join(walls) + ".", ""]


def clearance_section(quick: bool) -> list[str]:
    import runtime

    lines = ["## Clearance", "", "### Margins at the paper's two flight conditions (NESO)", "",
             "| point | channel | GM up [dB] | GM down [dB] | PM [deg] | disk margin | settled |",
             "|---|---|---|---|---|---|---|"]
    for p in runtime.margins()["points"]:
        for ch in p.get("channels", []):
            lines.append(f"| {p['point']} | {ch['channel']} | {_f(ch['gain_margin_up_dB'], '+.2f')} | "
                         f"{_f(ch['gain_margin_down_dB'], '+.2f')} | {_f(ch['phase_margin_deg'], '.1f')} | "
                         f"{_f(ch['disk_margin'], '.3f')} | {p['settled']} |")
    env = runtime.envelope(altitude="30000:55000:6", speed="3000:7000:6")
    lines += ["", "### Envelope: the nominal maneuver from trim over 30-55 km × 3000-7000 m/s (6 × 6)", "",
              f"{env['points']} points, {env['points_with_trim']} with a level-glide trim; passed at: "
              + ", ".join(f"{c} {n}" for c, n in env["pass_region"].items()) + ".", ""]
    budget, trials = (60, 1) if quick else (300, 3)
    wc = runtime.worst_case("standard", budget=budget, trials=trials)
    s = wc["spread"]
    lines += [f"### Worst case of `standard` (NESO, {trials} trial(s) of {budget} evaluations)", "",
              f"Worst robustness {_f(wc['worst_robustness'])} (spread over the trials: min {_f(s['min'])}, median "
              f"{_f(s['median'])}, max {_f(s['max'])}); flown again: {_f(wc['replayed_robustness'])} "
              f"({'exact' if wc['replay_exact'] else 'not exact'}); {wc['worst_status']}.", ""]
    tn = runtime.tune("standard", candidates=4 if quick else 16, runs=100 if quick else 500)
    h = tn["held_out"]
    lines += [f"### Tuning of N, h0 and r_β on `standard` ({tn['candidates']} candidates, {tn['runs']} runs each)",
              "", f"Held-out lower bound (90 %): in use {h['in_use']['lower_bound_90'] * 100:.2f} %, tuned "
              f"{h['tuned']['lower_bound_90'] * 100:.2f} %; tuned values "
              + ", ".join(f"`{k}` = {v:.4g}" for k, v in tn["tuned"].items()) + ".", ""]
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
            tn = runtime.tune("standard", candidates=n_cand, runs=n_runs, parameters=name, out=Path(tmp) / name)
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
                               out=Path(tmp) / "variants")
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
        lo, hi = r["clopper_pearson_90"]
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
        wc = runtime.worst_case(spec, budget=budget, trials=trials)
        env = runtime.envelope(dataclasses.replace(spec, dispersions=[], runs=1), altitude="30000:55000:6",
                               speed="3000:7000:6")
        mg = runtime.margins(scenario=name)
        rud = next(ch for ch in mg["points"][0]["channels"] if ch["channel"].startswith("rudder"))
        lines.append(f"| {'paper' if name == 'nominal' else 'cleared'} | {_f(wc['worst_robustness'])} "
                     f"({wc['worst_status'].split(':')[0]}) | {env['pass_region']['neso']} of "
                     f"{env['points_with_trim']} | {_f(rud['gain_margin_down_dB'], '+.2f')} | "
                     f"{_f(rud['phase_margin_deg'], '.1f')} |")
    return lines + [""]


#: The bank acceleration bound [deg/s²] of the validation case whose failure probability on
#: ``standard`` is about 1e-3 (2.5e-4 at 4.5, 2e-3 at 4.6 in 4,000-run probes).
VALIDATION_R_GAMMAV = 4.55


def rare_event_section(quick: bool) -> list[str]:
    """Subset simulation against plain Monte Carlo where both are affordable, then the cleared
    configuration's failure probability on ``standard`` and ``realism``."""
    import dataclasses

    import runtime
    from runtime.campaign import runner
    from runtime.clearance.rare_event import monte_carlo_runs

    per_level, repeats, mc_runs = (200, 2, 2000) if quick else (1000, 5, 20000)
    std = runner.load("standard")
    lines = ["## Rare events (subset simulation, OpenTURNS SubsetSampling)", "",
             f"{per_level} samples per level, p0 = 0.1, {repeats} independent repeats; the spread is the standard "
             "deviation of the repeats over their mean (OpenTURNS' own coefficient of variation ignores the chains' "
             "correlation). An estimate, not a bound: the requirement's evidence is the Monte Carlo bound above.", "",
             "| case | subset simulation | its spread | runs flown | plain Monte Carlo | within twice the spread |",
             "|---|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as tmp:
        from runtime.sim.scenario import SCENARIO_DIR

        text = (SCENARIO_DIR / "nominal.toml").read_text()
        case = Path(tmp) / "validation.toml"
        case.write_text(text.replace('name = "nominal"', 'name = "validation"')
                        + f"\n[controller_params]\ncmd_accel = [{math.radians(VALIDATION_R_GAMMAV)!r}, "
                          f"{math.radians(20.0)!r}, {math.radians(20.0)!r}]\n")
        for label, scenario, n in (("paper, `standard`", "nominal", mc_runs // 10),
                                   (f"r_γV = {VALIDATION_R_GAMMAV}°/s², `standard`", str(case), mc_runs)):
            spec = dataclasses.replace(std, scenario=scenario, controllers=("neso",))
            r = runtime.rare_event(spec, per_level=per_level, repeats=repeats)
            mc = runtime.run_campaign(dataclasses.replace(spec, runs=n)).summary["controllers"]["neso"]
            p_mc = 1.0 - mc["rate"]
            ok = abs(r["probability"] - p_mc) <= 2.0 * r["cov_over_repeats"] * r["probability"]
            lines.append(f"| {label} | {r['probability']:.3g} | {_f(r['cov_over_repeats'], '.2f')} | "
                         f"{r['evaluations']} | {p_mc:.3g} ({mc['runs'] - mc['passed']} of {mc['runs']}) | "
                         f"{'yes' if ok else 'no'} |")
    lines += ["", "The cleared configuration:", "",
              "| spec | estimate | spread | runs flown | Monte Carlo runs for the same spread | failure samples |",
              "|---|---|---|---|---|---|"]
    for name in ("standard", "realism"):
        spec = dataclasses.replace(runner.load(name), scenario="cleared", controllers=("neso",))
        r = runtime.rare_event(spec, per_level=per_level, repeats=repeats)
        cov = r["cov_over_repeats"]
        if r["reached"]:
            lines.append(f"| `{name}` | {r['probability']:.3g} | {_f(cov, '.2f')} | {r['evaluations']} | "
                         f"{_f(monte_carlo_runs(r['probability'], cov), '.3g')} | {len(r['failure_scenarios'])} |")
        else:
            missed = sum(1 for x in r["runs"] if not x["reached"])
            lines.append(f"| `{name}` | not reached in {missed} of {r['repeats']} repeats: below about "
                         f"{r['probability']:.0e} | - | "
                         f"{r['evaluations']} | - | {len(r['failure_scenarios'])} |")
    return lines + ["", "Every subset-simulation run flies with run 0's random streams (sensor noise, a random "
                    "disturbance), so on `realism` its estimate is conditional on that noise; plain Monte Carlo "
                    "draws each run's own streams and averages over the noise too (the cleared configuration's "
                    "`realism` campaign above), which is why the two can differ there and not on `standard`, which "
                    "has no random streams.", ""]


def compare_section() -> list[str]:
    from runtime.paper.compare import compare

    with tempfile.TemporaryDirectory() as tmp:
        text = compare(Path(tmp)).read_text()
    body = [("#" + ln) if ln.startswith("#") else ln for ln in text.splitlines()]
    body = [ln for ln in body if not ln.startswith("Figures:") and "metrics.json" not in ln]
    return ["## The paper's Section 4 beside this reproduction", "", *body[1:], ""]


def substep_section() -> list[str]:
    """The plant's RK4 steps per period against the continuous-time reference (the nominal case and
    its four single changes)."""
    from runtime.sim import substep_study

    res = substep_study.study()
    return ["## Plant RK4 steps per period (`python -m runtime.sim.substep_study`)", "",
            f"The generated loop takes {res['generated']}. Largest attitude / deflection differences [deg] over "
            "the run, to the continuous-time reference and to the loop with the most plant steps (the plant's "
            "own integration error):", "", substep_study.table(res), ""]


def pil_section() -> list[str]:
    """Processor in the loop on every target (``make pil``), or the packages it lacks here."""
    import tempfile

    from runtime.tools import pil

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
    return ["## Benchmarks (`make bench`)", "", "```text", buf.getvalue().rstrip(), "```", ""]


def write(out: Path, quick: bool = False) -> Path:
    """Fly everything and write the page, and the README's figure beside it (``images/nominal.png``)."""
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    lines = ["# Results", "", f"Written by `make results` (`python -m runtime.tools.results`) on {stamp}, on "
             f"{machine()}{' (quick: smaller campaigns and searches)' if quick else ''}. Timings vary with the "
             "machine and its load; the other numbers are deterministic.", ""]
    import runtime

    fig = runtime.fly("nominal").plot()  # the README's figure, made here with the page
    (out.parent / "images").mkdir(parents=True, exist_ok=True)
    fig.savefig(out.parent / "images" / "nominal.png", dpi=90)
    for section in (compare_section, lag_section, substep_section, lambda: campaign_section(100 if quick else 1000),
                    lambda: clearance_section(quick), lambda: cleared_section(quick),
                    lambda: rare_event_section(quick), pil_section, bench_section):
        lines += section()
    out.write_text("\n".join(lines).rstrip() + "\n")
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m runtime.tools.results", description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/results.md", metavar="FILE")
    ap.add_argument("--quick", action="store_true", help="smaller campaigns and searches (a check, not the page)")
    args = ap.parse_args(argv)
    print(f"wrote {write(Path(args.out), args.quick)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
