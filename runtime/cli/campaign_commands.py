"""The ``campaign`` command: a Monte Carlo campaign of a spec, its table and its report."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from typing import Any

from runtime import strict_json, validation
from runtime.errors import InputError


def cmd_campaign(args: argparse.Namespace) -> int:
    """Fly the spec's runs not yet in ``--out``, then write the table and the report; exit 0."""
    from runtime.campaign import engine, report
    from runtime.campaign import spec as cs

    spec = cs.load(args.spec)
    if args.runs is not None:
        if not 1 <= args.runs <= cs.MAX_RUNS:
            raise InputError(f"--runs must satisfy 1 <= --runs <= {cs.MAX_RUNS}, got {args.runs}")
        spec = dataclasses.replace(spec, runs=args.runs)
    if args.workers is not None and not 1 <= args.workers <= 1024:
        raise InputError(f"--workers must satisfy 1 <= --workers <= 1024, got {args.workers}")
    if args.scheduler is not None and not args.scheduler.startswith(("tcp://", "tls://", "inproc://")):
        raise InputError(f"--scheduler must be a Dask scheduler address (tcp://HOST:PORT), got {args.scheduler!r}")
    out = validation.output_dir("--out", args.out)
    bar: Any = None
    if not args.json and sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(total=spec.runs * len(spec.controllers), unit="run", desc=spec.name)

    def progress(done: int, total: int) -> None:
        if bar is not None:
            bar.n = done
            bar.refresh()

    table = engine.run_campaign(spec, out, args.workers, args.scheduler, progress)
    if bar is not None:
        bar.close()
    path = report.write_report(spec, table, out)
    s = report.summary(spec, table)
    if args.json:
        print(strict_json.dumps(s))
    else:
        for ctrl, r in s["controllers"].items():
            lo, hi = r["clopper_pearson_90"]
            print(f"{ctrl}: {r['passed']}/{r['runs']} passed ({r['rate'] * 100:.1f} %, 90 % interval "
                  f"[{lo * 100:.1f}, {hi * 100:.1f}] %)")
        print(f"table {out / engine.TABLE}, report {path}")
    return 0


def add_parsers(sub: Any) -> None:
    """The ``campaign`` sub-command."""
    c = sub.add_parser("campaign", help="Monte Carlo campaign of a spec: Parquet table, report, worst runs")
    c.add_argument("spec", help="a shipped spec (standard, realism) or a spec file")
    c.add_argument("--out", required=True, metavar="DIR")
    c.add_argument("--runs", type=int, default=None, help="runs per controller (default: the spec's)")
    c.add_argument("--workers", type=int, default=None, help="local worker processes (default: every core)")
    c.add_argument("--scheduler", default=None, metavar="ADDRESS", help="a Dask scheduler, tcp://HOST:PORT")
    c.add_argument("--json", action="store_true", help="print the summary as JSON, no progress bar")
    c.set_defaults(func=cmd_campaign)
