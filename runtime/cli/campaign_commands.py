"""The ``campaign`` and ``rate-sweep`` commands: Monte Carlo campaigns of a spec, their tables and reports."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from typing import Any

from runtime import strict_json, validation
from runtime.cli.common import add_figure_options
from runtime.errors import InputError


def spec_and_engine(args: argparse.Namespace) -> Any:
    """The spec (checked against its base scenario, ``--runs`` applied) and the engine options checked."""
    from runtime.campaign import runner
    from runtime.campaign import spec as cs

    spec = cs.with_runs(runner.load(args.spec), args.runs)
    check_engine_options(args)
    return spec


def check_engine_options(args: argparse.Namespace) -> None:
    """``--workers`` and ``--scheduler`` checked (see :func:`add_engine_options`)."""
    from runtime.campaign.engine import check_engine

    check_engine(args.workers, args.scheduler, "--")


def add_engine_options(p: argparse.ArgumentParser) -> None:
    """The options of every command that flies campaign runs: where they run, and ``--json``."""
    p.add_argument("--workers", type=int, default=None, help="local worker processes (default: every core)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS", help="a Dask scheduler, tcp://HOST:PORT")
    p.add_argument("--json", action="store_true", help="print the result as JSON, no progress bar")


def add_base_options(p: argparse.ArgumentParser, scenario: bool = True) -> None:
    """``--scenario`` (another base scenario) and ``--set KEY=VALUE`` (a change to it, repeatable:
    the syntax of ``run --set``), for every command that flies a spec's runs."""
    if scenario:
        p.add_argument("--scenario", default=None, metavar="NAME_OR_PATH",
                       help="another base scenario (e.g. cleared, or a file of your vehicle's)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a change to the base scenario, in its file's units (repeatable), e.g. "
                        "plant.control_scale_y=0.7 or actuator.tau_s=0.02; every run flies it")


def add_requirement_options(p: argparse.ArgumentParser, requirement: bool = True, until_bound: bool = False) -> None:
    """``--requirement P`` (the success rate judged; ``requirement``: the command judges one) and
    ``--confidence C`` (the confidence of the Clopper-Pearson bounds), for every command that states
    such bounds (``until_bound``: the command has ``--until-bound``, whose P is the default)."""
    from runtime.campaign.statistics import CONFIDENCE, REQUIREMENT

    if requirement:
        p.add_argument("--requirement", type=float, default=None, metavar="P",
                       help=f"the success rate required, 0 < P < 1 (default {REQUIREMENT:g}"
                            + (", or --until-bound's P)" if until_bound else ")"))
    p.add_argument("--confidence", type=float, default=CONFIDENCE, metavar="C",
                   help=f"the confidence of the Clopper-Pearson bounds, 0 < C < 1 (default {CONFIDENCE:g})")


def levels(args: argparse.Namespace) -> tuple[float, float]:
    """(requirement, confidence) from ``--requirement`` (default: ``--until-bound``'s P where the
    command has it, else :data:`runtime.campaign.statistics.REQUIREMENT`) and ``--confidence``,
    each refused by its flag unless 0 < value < 1."""
    from runtime.campaign.statistics import REQUIREMENT, check_level

    req = args.requirement if args.requirement is not None else getattr(args, "until_bound", None)
    return (check_level("--requirement", REQUIREMENT if req is None else req),
            check_level("--confidence", args.confidence))


def with_base(spec: Any, scenario: str | None, seed: int | None, sets: list[str] | None = None) -> Any:
    """``spec`` on another base scenario (``--scenario``), with changes to it (``--set``) or another
    root seed (``--seed``: held-out samples), checked again; the campaign's identity changes with each."""
    from runtime.campaign import runner
    from runtime.campaign import spec as cs
    from runtime.cli.closed_loop_commands import set_options

    if scenario is not None:
        from runtime.sim import scenario as scn

        scn.load(scenario)  # refused by name when it cannot be loaded
        spec = dataclasses.replace(spec, scenario=scenario)
    spec = cs.with_seed(spec, seed)
    if sets:
        spec = cs.with_overrides(spec, set_options(sets), "--set")
    if scenario is not None or seed is not None or sets:
        runner.check_spec(spec)
    assert isinstance(spec, cs.CampaignSpec)
    return spec


def cmd_campaign(args: argparse.Namespace) -> int:
    """Fly the spec's runs not yet in ``--out`` (or until ``--until-bound`` decides), then write the
    table and the report; exit 0, or 1 when a run raised (:func:`errors_said`)."""
    from runtime.campaign import engine, report, statistics

    spec = with_base(spec_and_engine(args), args.scenario, args.seed, args.set)
    if args.until_bound is not None:
        statistics.check_level("--until-bound", args.until_bound)
    requirement, confidence = levels(args)
    out = validation.output_dir("--out", args.out)
    with engine.folder_lock(out, "campaign"):  # the whole command: no other writer between the runs and the report
        table, path, bound = _fly_and_report(args, spec, out, requirement, confidence)
    s = report.summary(spec, table, requirement, confidence, bound)
    if args.until_bound is not None:
        for r in s["controllers"].values():  # the summary counts a run that raised apart: no success, no failure
            verdict = statistics.sequential_verdict(r["passed"], r["runs"], args.until_bound, confidence) or \
                "undecided at the spec's runs"
            r["until_bound"] = {"p": args.until_bound, "confidence": confidence, "runs": r["runs"],
                                "errors": r["errors"], "verdict": verdict}
    if args.json:
        print(strict_json.dumps(s))
    else:
        c = f"{confidence * 100:g} %"
        for ctrl, r in s["controllers"].items():
            lo, hi = r["clopper_pearson"]
            verdict = ""
            if "until_bound" in r:
                verdict = (f"; requirement {args.until_bound * 100:g} % at {c}: {r['until_bound']['verdict']} "
                           f"(one-sided lower bound {r['lower_bound'] * 100:.2f} %)")
            rate = "no run flown to its end" if not r["runs"] else (
                f"{r['rate'] * 100:.1f} %, {c} interval [{lo * 100:.1f}, {hi * 100:.1f}] %")
            print(f"{ctrl}: {r['passed']}/{r['runs']} passed ({rate}){verdict}")
        print(f"table {out / engine.TABLE}, report {path}")
    return errors_said(s)


def _fly_and_report(args: argparse.Namespace, spec: Any, out: Any, requirement: float, confidence: float
                    ) -> tuple[Any, Any, Any]:
    """The campaign flown into ``out`` (a progress bar on a terminal), with ``--theorem1-bound`` its
    certified noisy sampled bound (:func:`runtime.campaign.theorem1_bound.certificate`, cached in
    ``out``), and its report written: the table, the report's path and the bound (None without it)."""
    from runtime.campaign import engine, report, theorem1_bound

    bar: Any = None
    if not args.json and sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(total=spec.runs * len(spec.controllers), unit="run", desc=spec.name)

    def progress(done: int, total: int, tally: str) -> None:
        if bar is not None:
            bar.n = done
            bar.set_postfix_str(tally, refresh=False)
            bar.refresh()

    try:
        table = engine.run_campaign(spec, out, args.workers, args.scheduler, progress, args.until_bound, confidence)
    finally:
        if bar is not None:
            bar.close()
    bound = None
    if args.theorem1_bound:
        def computing(group: str) -> None:
            if not args.json:
                print(f"certifying Theorem 1's noisy sampled bound: {group} (seconds to minutes)", file=sys.stderr)

        bound = theorem1_bound.certificate(spec, out, progress=computing)
    return table, report.write_report(spec, table, out, requirement, confidence, bound), bound


def errors_said(s: dict[str, Any]) -> int:
    """The exit status of a campaign whose summary is ``s``: 1, after one line on standard error per
    controller whose runs raised (counted in no rate: they were not flown to their end), else 0."""
    from runtime.campaign import report

    lines = report.raised_lines(s, "the report lists them")
    for line in lines:
        print(f"error: {line}", file=sys.stderr)
    return 1 if lines else 0


def cmd_rate_sweep(args: argparse.Namespace) -> int:
    """The spec's campaign with plant parameters ramped over each duration; exit 0."""
    from runtime.campaign import rate_sweep

    spec = with_base(spec_and_engine(args), None, None, args.set)
    try:
        durations = [float(v) for v in args.durations.split(",")]
    except ValueError:
        raise InputError(f"--durations must be comma-separated seconds, got {args.durations!r}") from None
    targets = rate_sweep.parse_targets(args.param)
    requirement, confidence = levels(args)
    rate_sweep.check_sweep(spec, durations, args.start)
    out = validation.output_dir("--out", args.out)
    res = rate_sweep.sweep(spec, targets, durations, args.start, out, args.workers, args.scheduler, None,
                           requirement, confidence)
    if args.json:
        print(strict_json.dumps(res))
    else:
        print((out / "rate_sweep.md").read_text())
    return 0


def add_parsers(sub: Any) -> None:
    """The ``campaign`` sub-command."""
    c = sub.add_parser("campaign", help="Monte Carlo campaign of a spec: Parquet table, report, worst runs")
    c.add_argument("spec", help="a shipped spec (standard, realism) or a spec file")
    c.add_argument("--out", required=True, metavar="DIR")
    c.add_argument("--runs", type=int, default=None, help="runs per controller (default: the spec's; with "
                   "--until-bound the most)")
    add_base_options(c)
    c.add_argument("--seed", type=int, default=None, help="another root seed: samples the spec was not chosen on")
    c.add_argument("--until-bound", type=float, default=None, metavar="P",
                   help="stop once every controller's one-sided Clopper-Pearson lower bound (at --confidence) "
                        "reaches P (met) or its upper bound falls below P (cannot be met), e.g. 0.9973")
    add_requirement_options(c, until_bound=True)
    c.add_argument("--theorem1-bound", action="store_true",
                   help="also certify, per controller and NESO group, the invariant set of the sampled observer "
                        "that flew (its period and sub-steps, the design dv, the sensors' 3σ + |bias|) and count "
                        "the runs inside it (seconds to minutes per group, once: cached in --out)")
    add_engine_options(c)
    add_figure_options(c)
    c.set_defaults(func=cmd_campaign)
    r = sub.add_parser("rate-sweep", help="a campaign with plant parameters ramped at increasing rates")
    r.add_argument("spec", help="a shipped spec (standard, realism) or a spec file")
    r.add_argument("--out", required=True, metavar="DIR")
    r.add_argument("--param", action="append", default=[], metavar="NAME=TO",
                   help="a plant parameter and its target (repeatable), e.g. moment_scale=0.7")
    r.add_argument("--durations", default="20,10,5,2,1", help="ramp durations [s] (default 20,10,5,2,1)")
    r.add_argument("--start", type=float, default=5.0, help="when the ramps start [s] (default 5)")
    r.add_argument("--runs", type=int, default=None, help="runs per controller and duration (default: the spec's)")
    add_base_options(r, scenario=False)
    add_requirement_options(r)
    add_engine_options(r)
    add_figure_options(r)
    r.set_defaults(func=cmd_rate_sweep)
