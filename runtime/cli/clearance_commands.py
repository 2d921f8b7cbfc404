"""The clearance commands: ``worst-case`` (the worst point of a spec's dispersion box by optimisation),
``envelope`` (the maneuver from trim over an altitude × speed grid), ``margins`` (linear margins
at trim points), ``tune`` (the open controller parameters for a campaign's success), ``rare-event``
(the failure probability by subset simulation), ``sensitivity`` (Sobol indices), ``clearance-region``
(where the cleared region ends: the largest scale of the box that still meets the requirement)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from runtime import strict_json, validation
from runtime.cli.campaign_commands import (
    add_base_options,
    add_engine_options,
    add_requirement_options,
    check_engine_options,
    levels,
    spec_and_engine,
    with_base,
)
from runtime.cli.common import add_figure_options
from runtime.errors import InputError

#: The failure samples ``rare-event`` exports at most, for its help
#: (:data:`runtime.clearance.rare_event.MAX_EXPORTED`; the parser does not import the estimator).
RARE_EVENT_EXPORTED = 10


def cmd_worst_case(args: argparse.Namespace) -> int:
    """Search the spec's box for its worst run; write the evaluations, the scenario and its files; exit 0."""
    from runtime.clearance import worst_case

    spec = with_base(spec_and_engine(args), args.scenario, None, args.set)
    worst_case.check_budget(args.budget)
    out = validation.output_dir("--out", args.out)
    res = worst_case.search(spec, out, args.budget, args.trials, args.controller,
                            Path(args.campaign) if args.campaign else None, args.workers, args.scheduler)
    if args.json:
        print(strict_json.dumps(res))
    else:
        s = res["spread"]
        print(f"worst robustness {res['worst_robustness']:.6g} ({args.controller}, {args.trials} trial(s) of "
              f"{args.budget} evaluations; spread min {s['min']:.6g} median {s['median']:.6g} max {s['max']:.6g})")
        if res["campaign_worst_robustness"] is not None:
            print(f"the campaign's worst run: {res['campaign_worst_robustness']:.6g}")
        print(f"flown again from {res['scenario']}: {res['replayed_robustness']:.6g} "
              f"({'exact' if res['replay_exact'] else 'NOT exact'}); {res['worst_status']}")
        print(f"evaluations {out / 'evaluations.csv'}")
    return 0


def cmd_envelope(args: argparse.Namespace) -> int:
    """Fly the grid; write the table, the maps and the summary; exit 0."""
    from runtime.campaign import runner
    from runtime.clearance import envelope

    alt, spd = envelope.grid(args.altitude, args.speed)
    check_engine_options(args)
    confidence = levels(args)[1]
    spec = runner.load(args.spec) if args.spec else None
    if args.scenario is not None or args.set:
        spec = with_base(spec if spec is not None else envelope.default_spec(), args.scenario, None, args.set)
    out = validation.output_dir("--out", args.out)
    res = envelope.envelope(spec, alt, spd, out, args.runs, args.workers, args.scheduler, confidence=confidence)
    if args.json:
        print(strict_json.dumps({k: v for k, v in res.items() if k != "cells"}))
    else:
        print(f"{res['points']} points, {res['points_with_trim']} with trim; passed at: " +
              ", ".join(f"{c} {n}" for c, n in res["pass_region"].items()))
        print(f"table {out / 'envelope.csv'}, report {out / 'envelope.md'}")
    return 0


def cmd_margins(args: argparse.Namespace) -> int:
    """The margins at the paper's two flight conditions, or over a grid; exit 0."""
    from runtime.clearance import margins
    from runtime.sim.scenario import CONTROLLERS

    if args.controller not in CONTROLLERS:
        raise InputError(f"--controller must be one of {list(CONTROLLERS)}, got {args.controller!r}")
    from runtime.cli.closed_loop_commands import set_options

    points = margins.points_of(args.altitude, args.speed)
    overrides = set_options(args.set)
    out = validation.output_dir("--out", args.out)
    res = margins.margins_table(points, out, args.scenario, args.controller,
                                nichols=args.altitude is None or args.nichols, overrides=overrides)
    if args.json:
        print(strict_json.dumps(res))
    else:
        print((out / "margins.md").read_text())
    return 0


def cmd_tune(args: argparse.Namespace) -> int:
    """Tune the open parameters on the spec's campaign, check on held-out samples; exit 0."""
    from runtime.clearance import tune
    from runtime.clearance.tune import check_candidates

    spec = with_base(spec_and_engine(args), args.scenario, None, args.set)
    check_candidates(args.candidates)
    tunables = tune.tunable_set(args.parameters)
    requirement, confidence = levels(args)
    out = validation.output_dir("--out", args.out)
    res = tune.tune(spec, out, args.candidates, None, args.controller, args.workers, args.scheduler, tunables,
                    requirement=requirement, confidence=confidence)
    if args.json:
        print(strict_json.dumps(res))
    else:
        print((out / "tune.md").read_text())
    return 0


def cmd_variants(args: argparse.Namespace) -> int:
    """Fly the spec on each variant's scenario (the same samples), write the comparison; exit 0."""
    from runtime.clearance import variants

    spec = with_base(spec_and_engine(args), None, args.seed, args.set)
    variants.check_variants(args.scenario)
    requirement, confidence = levels(args)
    out = validation.output_dir("--out", args.out)
    res = variants.compare(spec, args.scenario, out, args.controller, args.workers, args.scheduler,
                           requirement=requirement, confidence=confidence)
    if args.json:
        print(strict_json.dumps(res))
    else:
        print((out / "variants.md").read_text())
    return 0


def cmd_rare_event(args: argparse.Namespace) -> int:
    """Estimate the spec's failure probability by subset simulation; exit 0, or 1 when an evaluation
    raised (the result's ``raised_evaluations``)."""
    from runtime.clearance import rare_event

    spec = with_base(spec_and_engine(args), args.scenario, None, args.set)
    rare_event.check(args.per_level, args.p0, args.repeats)
    out = validation.output_dir("--out", args.out)
    try:
        res = rare_event.rare_event(spec, out, args.controller, args.per_level, args.p0, args.repeats, args.workers,
                                    args.scheduler, fixed_noise=args.fixed_noise)
    except rare_event.RareEventWriteError as exc:  # the estimate printed all the same, then the error line
        print(strict_json.dumps(exc.result) if args.json else rare_event.markdown(exc.result))
        raise
    print(strict_json.dumps(res) if args.json else rare_event.markdown(res))
    if res.get("raised_warning"):
        print(f"error: {res['raised_warning']}", file=sys.stderr)
        return 1
    return 0


def cmd_sensitivity(args: argparse.Namespace) -> int:
    """The spec's Sobol indices; exit 0, or 1 when a run raised."""
    from runtime.api.sensitivities import _sensitivity
    from runtime.clearance import sensitivity as sn
    from runtime.cli.closed_loop_commands import set_options

    res = _sensitivity(args.spec, args.controller, args.base_runs, args.metric or None, args.out, args.workers,
                       args.scheduler, args.scenario, set_options(args.set) or None, None)
    print(strict_json.dumps(res.raw) if args.json else sn.markdown(res.raw))
    if res.raw["raised"]:
        print(f"error: {res.raw['raised']} runs raised (taken at the design's smallest robustness)", file=sys.stderr)
        return 1
    return 0


def cmd_clearance_region(args: argparse.Namespace) -> int:
    """The search on every line of the spec's box; exit 0, or 1 when a run raised (counted in no rate)."""
    from runtime.clearance import region as rg

    spec = with_base(spec_and_engine(args), args.scenario, None, args.set)
    requirement, confidence = levels(args)
    rg.check_settings(args.tolerance, args.k_max, {"tolerance": "--tolerance", "k_max": "--k-max"})
    if args.key:
        unknown = [k for k in args.key if k not in rg.lines(spec)]
        if unknown:
            raise InputError(f"--key must be among {rg.lines(spec)}, got {unknown}")
        if len(set(args.key)) < len(args.key):
            raise InputError(f"--key values must be distinct, got {args.key}")
    rg.held_out(spec, args.seed, args.runs, args.controller, requirement, confidence,
                {"controller": "--controller", "seed": "--seed", "runs": "--runs"})  # refused before it says a seed
    out = validation.output_dir("--out", args.out)
    seed_said = args.seed if args.seed is not None else rg.held_out_seed(spec.seed)
    if not args.json:
        print(f"held-out root seed {seed_said}" + (" (derived from the spec's)" if args.seed is None else ""),
              flush=True)
    res = rg.region(spec, out, args.controller, args.seed, args.runs, requirement, confidence, args.tolerance,
                    args.k_max, args.workers, args.scheduler, only=args.key or None,
                    progress=None if args.json else lambda line: print(line, file=sys.stderr, flush=True))
    print(strict_json.dumps(res) if args.json else (out / rg.MARKDOWN).read_text())
    raised = sum(q["raised"] for r in res["lines"] for q in r["points"])
    if raised:
        print(f"error: {raised} runs raised (counted in no rate; region.json gives each k's)", file=sys.stderr)
        return 1
    return 0


def add_parsers(sub: Any) -> None:
    """The ``worst-case``, ``envelope``, ``margins``, ``tune``, ``variants``, ``rare-event``,
    ``sensitivity`` and ``clearance-region`` sub-commands."""
    w = sub.add_parser("worst-case", help="the worst point of a campaign spec's dispersion box, by optimisation")
    w.add_argument("spec", help="a shipped spec (standard, realism) or a spec file")
    w.add_argument("--out", required=True, metavar="DIR")
    w.add_argument("--budget", type=int, required=True, help="runs per trial")
    w.add_argument("--trials", type=int, default=1, help="trials with different seeds (default 1)")
    w.add_argument("--controller", default="neso", help="the controller searched (default neso)")
    w.add_argument("--campaign", default=None, metavar="DIR",
                   help="a campaign of this spec whose worst runs start the search")
    add_base_options(w)
    add_engine_options(w)
    add_figure_options(w)  # the worst run's figures (worst_case_run/)
    w.set_defaults(func=cmd_worst_case, runs=None)
    e = sub.add_parser("envelope", help="the maneuver from the level-glide trim over an altitude x speed grid")
    e.add_argument("spec", nargs="?", default=None,
                   help="a campaign spec (its base scenario, criteria, controllers; default: standard's, "
                        "no dispersions)")
    e.add_argument("--altitude", required=True, metavar="LO:HI:N", help="altitudes [m], e.g. 30000:55000:6")
    e.add_argument("--speed", required=True, metavar="LO:HI:N", help="speeds [m/s], e.g. 3000:7000:6")
    e.add_argument("--out", required=True, metavar="DIR")
    e.add_argument("--runs", type=int, default=0, help="a campaign of the spec's first N samples per point")
    add_base_options(e)
    add_requirement_options(e, requirement=False)
    add_engine_options(e)
    add_figure_options(e)
    e.set_defaults(func=cmd_envelope, requirement=None)
    m = sub.add_parser("margins", help="linear margins at trim points, the loop broken at each actuator")
    m.add_argument("--altitude", default=None, metavar="LO:HI:N", help="a grid's altitudes [m] (with --speed)")
    m.add_argument("--speed", default=None, metavar="LO:HI:N", help="a grid's speeds [m/s] (with --altitude)")
    m.add_argument("--scenario", default="nominal", help="the scenario whose loop, gains and disturbance are used")
    m.add_argument("--controller", default="neso", help="neso or backstepping (default neso)")
    m.add_argument("--nichols", action="store_true", help="Nichols plots for every grid point too")
    add_base_options(m, scenario=False)  # --scenario above: margins' own default (nominal)
    m.add_argument("--out", required=True, metavar="DIR")
    m.add_argument("--json", action="store_true", help="print the result as JSON")
    add_figure_options(m)  # the Nichols plots
    m.set_defaults(func=cmd_margins)
    t = sub.add_parser("tune", help="tune the controller parameters the paper leaves open for a campaign's success")
    t.add_argument("spec", help="a shipped spec (standard, realism) or a spec file")
    t.add_argument("--out", required=True, metavar="DIR")
    t.add_argument("--candidates", type=int, default=12, help="parameter sets tried, the one in use included")
    t.add_argument("--runs", type=int, default=None, help="runs per candidate (default: the spec's)")
    t.add_argument("--controller", default="neso", help="the controller tuned (default neso)")
    t.add_argument("--parameters", default="open", metavar="SET",
                   help="the parameters tuned: open (N, h0, r_beta; default), shaping (every command-shaping "
                        "parameter), governor (the authority-aware command filter's), governed (both) or rudder "
                        "(the governor's on the rudder's demand, on a base scenario such as rudder-governed)")
    add_base_options(t)
    add_requirement_options(t)
    add_engine_options(t)
    t.set_defaults(func=cmd_tune)
    v = sub.add_parser("variants", help="controller configurations side by side on the same campaign samples, "
                                        "with their tracking cost")
    v.add_argument("spec", help="a shipped spec (standard, realism) or a spec file")
    v.add_argument("--scenario", action="append", default=[], metavar="NAME_OR_PATH", required=True,
                   help="a variant: a shipped scenario (nominal, cleared, governed) or a file (repeat, at least twice)")
    v.add_argument("--out", required=True, metavar="DIR")
    v.add_argument("--runs", type=int, default=None, help="runs per variant (default: the spec's)")
    v.add_argument("--seed", type=int, default=None, help="another root seed: samples no variant was chosen on")
    v.add_argument("--controller", default="neso", help="the controller flown (default neso)")
    add_base_options(v, scenario=False)  # each --scenario is a variant; --set changes every one of them
    add_requirement_options(v)
    add_engine_options(v)
    v.set_defaults(func=cmd_variants)
    r = sub.add_parser("rare-event", help="a controller's failure probability under a spec by subset simulation "
                                          "(an estimate, not a bound)",
                       description="A controller's failure probability under a spec by subset simulation (an "
                                   "estimate, not a bound). Writes rare_event.json, rare_event.md and the distinct "
                                   "failure samples as scenario files in failures/ (at most "
                                   f"{RARE_EVENT_EXPORTED}, the first found; the output says how many of how many "
                                   "were exported).")
    r.add_argument("spec", help="a shipped spec (standard, realism) or a spec file")
    r.add_argument("--out", required=True, metavar="DIR", help="the folder of rare_event.json, rare_event.md and "
                   f"failures/ (at most {RARE_EVENT_EXPORTED} failure samples)")
    add_base_options(r)
    r.add_argument("--controller", default="neso", help="the controller (default neso)")
    r.add_argument("--per-level", type=int, default=1000, help="samples per level (default 1000)")
    r.add_argument("--p0", type=float, default=0.1, help="conditional probability of a level (default 0.1)")
    r.add_argument("--repeats", type=int, default=3, help="independent repeats, for the spread (default 3)")
    r.add_argument("--fixed-noise", action="store_true",
                   help="hold every run's random streams (sensor noise, a random disturbance) at run 0's: the "
                        "failure probability conditional on that one realisation. Default: on a spec whose runs "
                        "draw random streams they are a sampled input, and the estimate answers the question a "
                        "Monte Carlo campaign of the spec answers")
    add_engine_options(r)
    r.set_defaults(func=cmd_rare_event, runs=None)
    s = sub.add_parser("sensitivity", help="which uncertainty matters: Sobol indices of a spec's robustness margin "
                                          "and metrics")
    s.add_argument("spec", help="a shipped spec (standard, realism) or a spec file")
    s.add_argument("--out", required=True, metavar="DIR", help="the folder of sensitivity.json and sensitivity.md")
    s.add_argument("--controller", default="neso", help="the controller (default neso)")
    s.add_argument("--base-runs", type=int, default=256, metavar="N",
                   help="the design's base points: N x (inputs + 2) runs (default 256)")
    s.add_argument("--metric", action="append", default=None, metavar="COLUMN",
                   help="a campaign table column beside the robustness margin (repeated; default "
                        "bank_settling_time_s, sideslip_peak_deg)")
    add_base_options(s)
    add_engine_options(s)
    s.set_defaults(func=cmd_sensitivity)
    cr = sub.add_parser("clearance-region", help="where the cleared region ends: the largest scale of the spec's box "
                                                 "(whole, and each key alone) that still meets the requirement")
    cr.add_argument("spec", help="a shipped spec (standard, realism) or a spec file")
    cr.add_argument("--out", required=True, metavar="DIR",
                    help="the folder of region.json, region.md and region.png (a rerun resumes)")
    cr.add_argument("--controller", default="neso", help="the controller judged (default neso)")
    cr.add_argument("--seed", type=int, default=None,
                    help="the samples' root seed, not the spec's (default: derived from it, printed and stored)")
    cr.add_argument("--runs", type=int, default=None,
                    help="the run cap per k (default: twice the failure-free runs that meet the requirement)")
    cr.add_argument("--tolerance", type=float, default=0.02, help="the bisection's tolerance on k (default 0.02)")
    cr.add_argument("--k-max", type=float, default=4.0,
                    help="the search's upper limit on k (default 4; lowered to the largest valid k)")
    cr.add_argument("--key", action="append", default=[], metavar="LINE",
                    help="search only this line: box or a dispersion's key (repeatable; default every one)")
    add_base_options(cr)
    add_requirement_options(cr)
    add_engine_options(cr)
    add_figure_options(cr)  # region.png
    cr.set_defaults(func=cmd_clearance_region)
