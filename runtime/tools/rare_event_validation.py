"""Subset simulation against plain Monte Carlo: the rare-event estimator's validation, the results
page's section "Rare events".

``python -m runtime.tools.rare_event_validation [--quick] [--page docs/results.md]`` flies, for
each limit state of :data:`CASES` on the ``standard`` spec, a Monte Carlo reference (a campaign of
independent random draws, its failures' 90 % Clopper-Pearson interval) and :data:`SEEDS`
independent subset simulations (one :func:`runtime.clearance.rare_event.rare_event` call of that
many repeats, each repeat's OpenTURNS seed drawn from the spec's seed and its number), then the
cleared configuration's estimate on ``standard``, then, on ``realism`` (whose runs draw sensor
noise) for each configuration of :data:`NOISE_CASES`, the same Monte Carlo reference beside the
subset simulations with the noise a sampled input (the campaign's question) and with it held at
run 0's (the conditional estimate), and prints the section; with ``--page`` it rewrites that
section of the page in place (the rest of the page as it was), stamped with the machine and the
date. The whole page (``make results``) writes the same section.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import math
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

#: Independent subset simulations per limit state.
SEEDS = 10
#: The quick form's runs per level and seeds (a check of the code, not of the estimates: the fewest the
#: subset simulation takes, and two seeds for a spread).
QUICK = (100, 2)
#: The confidence of the Monte Carlo reference's Clopper-Pearson interval.
CONFIDENCE = 0.90
#: The page's section this module writes, from its heading to the next one.
HEADING = "## Rare events"


@dataclass(frozen=True)
class Case:
    """A limit state of the validation: a label, the bank acceleration bound r_γV [deg/s²] of the
    base scenario (None: the paper's nominal), the criteria (None: the spec's) and the Monte Carlo
    runs of its reference (``quick``: a tenth)."""

    label: str
    r_gamma_v_deg_s2: float | None
    criteria: dict[str, float | bool] | None
    mc_runs: int
    shape: str


#: The bank acceleration bound [deg/s²] of the validation case whose failure probability on
#: ``standard`` is about 1e-3 (2.5e-4 at 4.5, 2e-3 at 4.6 in 4,000-run probes).
VALIDATION_R_GAMMAV = 4.55

#: The limit states: about 3e-2, about 1e-3 and about 3e-4 (margins near 0.5, then a drop to a
#: departure: a cliff), and the paper's case with pass/fail criteria only (a plateau at 1, ties, then −∞).
CASES = (
    Case("paper, `standard`", None, None, 4000, "the spec's criteria; its failures are departures"),
    Case(f"r_γV = {VALIDATION_R_GAMMAV}°/s², `standard`", VALIDATION_R_GAMMAV, None, 20000,
         "the spec's criteria: margins near 0.5, then a cliff to departures"),
    Case("r_γV = 4.5°/s², `standard`", 4.5, None, 40000,
         "the spec's criteria: margins near 0.5, then a cliff to departures"),
    Case("paper, `standard`, pass/fail criteria only", None, {"no_departure": True, "finite_outputs": True}, 4000,
         "pass/fail criteria: a plateau at 1 (ties), then −∞"),
)


def _scenario(tmp: Path, r_gamma_v_deg_s2: float | None) -> str:
    """The base scenario of a case: ``nominal``, or a copy of it with r_γV changed (a file in ``tmp``)."""
    if r_gamma_v_deg_s2 is None:
        return "nominal"
    from runtime.sim.scenario import SCENARIO_DIR

    text = (SCENARIO_DIR / "nominal.toml").read_text()
    case = tmp / f"validation-{r_gamma_v_deg_s2:g}.toml"
    case.write_text(text.replace('name = "nominal"', 'name = "validation"')
                    + f"\n[controller_params]\ncmd_accel_rad_s2 = [{math.radians(r_gamma_v_deg_s2)!r}, "
                      f"{math.radians(20.0)!r}, {math.radians(20.0)!r}]\n")
    return str(case)


def case_spec(case: Case, tmp: Path) -> Any:
    """The ``standard`` spec of a case: its base scenario (:func:`_scenario`), ``neso`` alone, the
    case's criteria (if any); what the subset simulations estimate."""
    from runtime.campaign import runner

    spec = dataclasses.replace(runner.load("standard"), scenario=_scenario(tmp, case.r_gamma_v_deg_s2),
                               controllers=("neso",))
    return spec if case.criteria is None else dataclasses.replace(spec, criteria=dict(case.criteria))


def reference_spec(spec: Any, case: Case, quick: bool = False) -> Any:
    """The Monte Carlo reference's campaign of the case's ``spec``: its ``mc_runs`` runs (``quick``: a
    tenth) drawn independently (the ``random`` sampler, not the shipped specs' Latin hypercube), as
    the Clopper-Pearson interval of its failures assumes (independent Bernoulli trials)."""
    return dataclasses.replace(spec, runs=case.mc_runs // 10 if quick else case.mc_runs, sampler="random")


def monte_carlo(spec: Any, workers: int | None = None) -> dict[str, Any]:
    """The Monte Carlo reference of a campaign ``spec`` (``neso``; its runs drawn independently):
    failures k of n, the estimate k/n and its :data:`CONFIDENCE` Clopper-Pearson interval."""
    import runtime
    from runtime.campaign import statistics

    mc = runtime.run_campaign(spec, workers=workers).summary["controllers"]["neso"]
    k, n = int(mc["runs"] - mc["passed"]), int(mc["runs"])
    lo, hi = statistics.clopper_pearson(k, n, CONFIDENCE)
    return {"mc_failures": k, "mc_runs": n, "mc_estimate": k / n, "mc_interval": [lo, hi]}


def subset_simulations(spec: Any, interval: list[float], per_level: int, seeds: int, workers: int | None = None,
                       fixed_noise: bool = False) -> dict[str, Any]:
    """``seeds`` subset simulations of ``spec`` (``neso``): their mean and empirical coefficient of
    variation over the reached ones, how many reached, were flagged at a cliff or refused as tied
    (``refused``: the message), the mean runs and levels per estimate, the first seed's thresholds,
    the noise setting and the question answered, and the verdict: is the mean within ``interval``
    (None when there is no mean)."""
    from runtime.clearance import rare_event as rv

    out: dict[str, Any] = {"seeds": seeds, "per_level": per_level, "refused": None}
    try:
        r = rv.rare_event(spec, None, "neso", per_level, 0.1, seeds, workers, fixed_noise=fixed_noise)
    except rv.Tied as exc:
        out.update({"reached": 0, "cliff": 0, "mean": None, "cov": None, "range": None, "runs_per_estimate": None,
                    "mc_runs_for_the_same_cov": None, "within": None, "refused": str(exc), "levels": None,
                    "thresholds": None, "noise": None, "question": None})
        return out
    probs = [float(x["probability"]) for x in r["runs"] if x["reached"]]
    mean = float(np.mean(probs)) if probs else None
    cov = rv.spread(probs)
    lo, hi = interval
    out.update({"reached": len(probs), "cliff": sum(1 for x in r["runs"] if x["cliff_from"] is not None),
                "estimates": [x["probability"] for x in r["runs"]], "mean": mean, "cov": cov,
                "range": [min(probs), max(probs)] if probs else None, "runs_per_estimate": r["evaluations"] / seeds,
                "mc_runs_for_the_same_cov": rv.monte_carlo_runs(mean, cov),
                "levels": float(np.mean([len(x["thresholds"]) for x in r["runs"]])),
                "thresholds": r["runs"][0]["thresholds"], "noise": r["noise"], "question": r["question"],
                "within": None if mean is None else bool(lo <= mean <= hi)})
    return out


def validate_case(case: Case, tmp: Path, per_level: int = 1000, seeds: int = SEEDS, quick: bool = False,
                  workers: int | None = None) -> dict[str, Any]:
    """One limit state: the Monte Carlo reference (:func:`reference_spec`, :func:`monte_carlo`) and
    ``seeds`` subset simulations (:func:`subset_simulations`) with the verdict."""
    spec = case_spec(case, tmp)
    out: dict[str, Any] = {"label": case.label, "shape": case.shape,
                           **monte_carlo(reference_spec(spec, case, quick), workers)}
    out.update(subset_simulations(spec, out["mc_interval"], per_level, seeds, workers))
    return out


@dataclass(frozen=True)
class NoiseCase:
    """A configuration of ``realism`` (whose runs draw sensor noise): a label, its base scenario and
    the Monte Carlo runs of its reference (``quick``: a tenth)."""

    label: str
    scenario: str
    mc_runs: int


#: The configurations of the noise-aware validation: the paper's (about 12 % failures on
#: ``realism``) and the cleared one (about 6 %).
NOISE_CASES = (NoiseCase("paper (`nominal`)", "nominal", 8000), NoiseCase("cleared (`cleared`)", "cleared", 8000))


def noise_spec(case: NoiseCase) -> Any:
    """The ``realism`` spec of a configuration: its base scenario, ``neso`` alone."""
    from runtime.campaign import runner

    return dataclasses.replace(runner.load("realism"), scenario=case.scenario, controllers=("neso",))


def validate_noise(case: NoiseCase, per_level: int = 1000, seeds: int = SEEDS, quick: bool = False,
                   workers: int | None = None) -> dict[str, Any]:
    """One configuration of ``realism``: the Monte Carlo reference (independent draws, each run its
    own noise) and the subset simulations with the noise sampled (``sampled``) and held at run 0's
    (``fixed``), each with its verdict against the reference's interval."""
    spec = noise_spec(case)
    ref = dataclasses.replace(spec, runs=case.mc_runs // 10 if quick else case.mc_runs, sampler="random")
    out: dict[str, Any] = {"label": case.label, **monte_carlo(ref, workers)}
    for key, fixed in (("sampled", False), ("fixed", True)):
        out[key] = subset_simulations(spec, out["mc_interval"], per_level, seeds, workers, fixed_noise=fixed)
    return out


def validate(quick: bool = False, workers: int | None = None) -> list[dict[str, Any]]:
    """Every case of :data:`CASES` (``quick``: :data:`QUICK`, a tenth of the Monte Carlo runs)."""
    with tempfile.TemporaryDirectory() as tmp:
        return [validate_case(c, Path(tmp), QUICK[0] if quick else 1000, QUICK[1] if quick else SEEDS, quick, workers)
                for c in CASES]


def validate_noises(quick: bool = False, workers: int | None = None) -> list[dict[str, Any]]:
    """Every configuration of :data:`NOISE_CASES` (``quick``: :data:`QUICK`, a tenth of the
    Monte Carlo runs)."""
    return [validate_noise(c, QUICK[0] if quick else 1000, QUICK[1] if quick else SEEDS, quick, workers)
            for c in NOISE_CASES]


#: The noise-aware table's words for each noise setting.
NOISE_SHOWN = {"sampled": "sampled (the campaign's question)", "fixed": "held at run 0's (conditional)"}


def noise_table(rows: list[dict[str, Any]]) -> list[str]:
    """The noise-aware validation as a Markdown table: a row per configuration and noise setting."""
    lines = [f"| configuration | Monte Carlo: failures, estimate, {CONFIDENCE:.0%} interval | random streams in the "
             "subset simulation | mean of the seeds | their range | empirical CoV over the seeds | reached | flagged "
             "at a cliff | levels per estimate | runs per estimate | thresholds per level (first seed) | mean within "
             "the Monte Carlo interval |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        mc = _mc_cell(r)
        for key in ("sampled", "fixed"):
            e = r[key]
            if e["refused"] is not None:
                lines.append(f"| {r['label']} | {mc} | {NOISE_SHOWN[key]} | refused: the level's quantile is tied | "
                             "- | - | - | - | - | - | - | refused (not estimated) |")
                continue
            verdict, span = _verdict_and_span(e)
            levels = ", ".join(_f(t) for t in e["thresholds"])
            lines.append(f"| {r['label']} | {mc} | {NOISE_SHOWN[key]} | {_f(e['mean'])} | {span} | "
                         f"{_f(e['cov'], '.2f')} | {e['reached']} of {e['seeds']} | {e['cliff']} of {e['seeds']} | "
                         f"{_f(e['levels'], '.1f')} | {_f(e['runs_per_estimate'], '.0f')} | {levels} | {verdict} |")
    return lines


def _mc_cell(r: dict[str, Any]) -> str:
    """The Monte Carlo cell of a row: failures of runs, the estimate and its interval."""
    return (f"{r['mc_failures']} of {r['mc_runs']}: {r['mc_estimate']:.3g} [{r['mc_interval'][0]:.3g}, "
            f"{r['mc_interval'][1]:.3g}]")


def _verdict_and_span(e: dict[str, Any]) -> tuple[str, str]:
    """An estimate's cells: whether its mean lies within the Monte Carlo interval, and its seeds' range."""
    verdict = "null" if e["within"] is None else ("yes" if e["within"] else "**no**")
    span = "null" if e["range"] is None else f"{e['range'][0]:.3g} to {e['range'][1]:.3g}"
    return verdict, span


def _f(v: float | None, fmt: str = ".3g") -> str:
    return "null" if v is None or not math.isfinite(v) else format(v, fmt)


def table(rows: list[dict[str, Any]]) -> list[str]:
    """The validation as a Markdown table, a row per limit state, and what each verdict means."""
    lines = [f"| limit state | its shape | Monte Carlo: failures, estimate, {CONFIDENCE:.0%} interval | subset "
             "simulation: mean of the seeds | their range | empirical CoV over the seeds | reached | flagged at a "
             "cliff | runs per estimate | plain Monte Carlo runs for the same CoV | mean within the Monte Carlo "
             "interval |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        mc = _mc_cell(r)
        if r["refused"] is not None:
            lines.append(f"| {r['label']} | {r['shape']} | {mc} | refused: the level's quantile is tied | - | - | - "
                         "| - | - | - | refused (not estimated) |")
            continue
        verdict, span = _verdict_and_span(r)
        lines.append(f"| {r['label']} | {r['shape']} | {mc} | {_f(r['mean'])} | {span} | {_f(r['cov'], '.2f')} | "
                     f"{r['reached']} of {r['seeds']} | {r['cliff']} of {r['seeds']} | "
                     f"{_f(r['runs_per_estimate'], '.0f')} | {_f(r['mc_runs_for_the_same_cov'], '.0f')} | {verdict} |")
    return lines


def section(quick: bool = False, workers: int | None = None) -> list[str]:
    """The results page's section: the validation, then the cleared configuration's estimates."""
    import runtime
    from runtime.campaign import runner
    from runtime.clearance.rare_event import CLIFF, monte_carlo_runs

    rows = validate(quick, workers)
    per_level, seeds = QUICK if quick else (1000, SEEDS)
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    from runtime.tools.machine import machine

    lines = [f"{HEADING} (subset simulation, OpenTURNS SubsetSampling)", "",
             f"Measured on {stamp} on {machine()} (`python -m runtime.tools.rare_event_validation --page "
             f"docs/results.md` rewrites this section alone; `make results` writes it with the page).", "",
             f"Subset simulation against plain Monte Carlo on {len(CASES)} limit states of `standard`. The Monte "
             "Carlo reference draws its runs independently (the `random` sampler, not the spec's Latin hypercube), "
             f"as its {CONFIDENCE:.0%} Clopper-Pearson interval assumes. Subset simulation: "
             f"{per_level} samples per level, p0 = 0.1, {seeds} independent seeds (repeat k's OpenTURNS seed "
             "drawn from the spec's seed and k). The mean and the empirical coefficient of variation are over the "
             "seeds that reached the failure domain; a seed is flagged at a cliff when its last level before "
             f"failure sat at a margin of {CLIFF:g} or more and its failures are all departures (the estimate says "
             "`graded: false`); a tied quantile is refused. Plain Monte Carlo runs for the same CoV: "
             "(1 − p)/(p·CoV²) at the seeds' mean and CoV; where it is below the runs per estimate, plain Monte "
             "Carlo is the cheaper estimate of the two. An estimate, not a bound: the requirement's evidence is "
             "the Monte Carlo bound above.", "",
             *table(rows), ""]
    lines += ["The cleared configuration on `standard`:", "",
              "| spec | estimate | spread | runs flown | Monte Carlo runs for the same spread | failure samples |",
              "|---|---|---|---|---|---|"]
    spec = dataclasses.replace(runner.load("standard"), scenario="cleared", controllers=("neso",))
    r = runtime.rare_event(spec, per_level=per_level, repeats=QUICK[1] if quick else 5, workers=workers).raw
    cov = r.get("cov_over_repeats")
    flag = "" if r["graded"] else " (flagged at a cliff: not trusted)"
    if r["not_reached"] == 0:
        lines.append(f"| `standard` | {r['probability']:.3g}{flag} | {_f(cov, '.2f')} | {r['evaluations']} | "
                     f"{_f(monte_carlo_runs(r['probability'], cov), '.3g')} | {len(r['failure_documents'])} |")
    elif r["reached"]:
        lines.append(f"| `standard` | reached in {r['reached']} of {r['repeats']} repeats (mean of those "
                     f"{r['probability_reached']:.3g}){flag}: no estimate | null | {r['evaluations']} | null | "
                     f"{len(r['failure_documents'])} |")
    else:
        lines.append(f"| `standard` | not reached in any of {r['repeats']} repeats: below about {r['below']:.0e} | "
                     f"null | {r['evaluations']} | null | {len(r['failure_documents'])} |")
    noisy = validate_noises(quick, workers)
    lines += ["", "### With the sensor noise as a sampled input (`realism`)", "",
              "A run of `realism` flies its own realisation of the sensor noise (its seed drawn from the spec's "
              "root seed and the run's number), so a Monte Carlo campaign estimates the failure probability over "
              "the dispersions and the noise. `rare-event` makes the noise a sampled input on such a spec: a "
              "uniform U selects the realisation an evaluation flies (one of 2^52, with equal probability), "
              "OpenTURNS' Markov chains move U as any input, and the estimate answers the campaign's question. "
              "`--fixed-noise` holds every evaluation at run 0's realisation instead: the failure probability "
              "conditional on it. Both beside plain Monte Carlo of the same configuration (NESO, independent "
              f"draws, each run its own noise), {per_level} samples per level, p0 = 0.1, {seeds} seeds each:", "",
              *noise_table(noisy), ""]
    lines += _noise_verdicts(noisy)
    return lines + [""]


def _noise_verdicts(rows: list[dict[str, Any]]) -> list[str]:
    """What the noise-aware table shows, in words from its numbers."""
    out = []
    for r in rows:
        s, f = r["sampled"], r["fixed"]
        if s["mean"] is None or f["mean"] is None:
            out.append(f"- {r['label']}: no mean to compare (a setting reached no failure or was refused).")
            continue
        said = ("within" if s["within"] else "**outside**")
        out.append(f"- {r['label']}: with the noise sampled the mean {s['mean']:.3g} lies {said} the Monte Carlo "
                   f"interval [{r['mc_interval'][0]:.3g}, {r['mc_interval'][1]:.3g}]; held at run 0's it is "
                   f"{f['mean']:.3g} ({f['mean'] / r['mc_estimate']:.2f} × the Monte Carlo estimate, "
                   f"{'within' if f['within'] else 'outside'} its interval): the estimate of another question, "
                   "that one realisation's.")
    cliffs = sum(r[k]["cliff"] for r in rows for k in ("sampled", "fixed"))
    tied = [r["label"] for r in rows for k in ("sampled", "fixed") if r[k]["refused"] is not None]
    grade = (f"- The limit state's grade: {cliffs} seed(s) flagged at a cliff, "
             + (f"tied quantiles refused on {', '.join(tied)}" if tied else "no tied quantile") + ". ")
    if not cliffs and not tied:
        grade += ("`realism`'s criteria are limits on metrics (the measured steady-state error, the true error "
                  "beyond the sensor's, the sideslip peak) beside its two pass/fail ones, so the robustness is "
                  "graded down to 0 and the thresholds above fall through graded margins. ")
    out.append(grade + "The noise adds no grade of its own (the limit state is a step function of U with "
               "independent heights): it spreads the robustness at a point, and the levels follow the "
               "dispersions' grade.")
    return out


def rewrite(page: Path, lines: list[str]) -> None:
    """Replace the page's :data:`HEADING` section (to the next ``## `` heading) with ``lines``."""
    text = page.read_text().splitlines()
    start = next((i for i, x in enumerate(text) if x.startswith(HEADING)), None)
    if start is None:
        from runtime.errors import InputError

        raise InputError(f"--page {page}: no section '{HEADING}' to rewrite")
    end = next((i for i in range(start + 1, len(text)) if text[i].startswith("## ")), len(text))
    page.write_text("\n".join(text[:start] + lines + text[end:]).rstrip() + "\n")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m runtime.tools.rare_event_validation",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="200 per level, 3 seeds, a tenth of the Monte Carlo runs")
    ap.add_argument("--page", default=None, metavar="FILE", help="rewrite this page's rare-event section in place")
    ap.add_argument("--workers", type=int, default=None, help="local processes (default: every core)")
    args = ap.parse_args(argv)
    lines = section(args.quick, args.workers)
    if args.page:
        rewrite(Path(args.page), lines)
        print(f"rewrote the section '{HEADING}' of {args.page}")
    else:
        print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
