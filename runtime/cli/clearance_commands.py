"""The clearance commands: ``worst-case`` (the worst point of a spec's dispersion box by optimisation)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from runtime import strict_json, validation
from runtime.cli.campaign_commands import spec_and_engine
from runtime.errors import InputError


def cmd_worst_case(args: argparse.Namespace) -> int:
    """Search the spec's box for its worst run; write the evaluations, the scenario and its files; exit 0."""
    from runtime.clearance import worst_case

    spec = spec_and_engine(args)
    if not worst_case.MIN_BUDGET <= args.budget <= 1_000_000:
        raise InputError(f"--budget must satisfy {worst_case.MIN_BUDGET} <= --budget <= 1000000, got {args.budget}")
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


def add_parsers(sub: Any) -> None:
    """The ``worst-case`` sub-command."""
    w = sub.add_parser("worst-case", help="the worst point of a campaign spec's dispersion box, by optimisation")
    w.add_argument("spec", help="a shipped spec (standard, realism) or a spec file")
    w.add_argument("--out", required=True, metavar="DIR")
    w.add_argument("--budget", type=int, required=True, help="runs per trial")
    w.add_argument("--trials", type=int, default=1, help="trials with different seeds (default 1)")
    w.add_argument("--controller", default="neso", help="the controller searched (default neso)")
    w.add_argument("--campaign", default=None, metavar="DIR",
                   help="a campaign of this spec whose worst runs start the search")
    w.add_argument("--workers", type=int, default=None, help="local worker processes (default: every core)")
    w.add_argument("--scheduler", default=None, metavar="ADDRESS", help="a Dask scheduler, tcp://HOST:PORT")
    w.add_argument("--json", action="store_true", help="print the result as JSON")
    w.set_defaults(func=cmd_worst_case, runs=None)
