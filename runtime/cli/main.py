"""``python -m runtime``: the parser and the dispatch to the command modules.

Commands: ``atmosphere``, ``trim``, ``plant`` (:mod:`runtime.cli.plant_commands`); ``run``,
``compare``, ``realisation`` (:mod:`runtime.cli.closed_loop_commands`); ``design-neso``, ``verify``
(:mod:`runtime.cli.theorem1_commands`).

Exit status: 0 success; 1 a run that stopped early or a check that failed (its files are still
written); 2 bad input (the message names the parameter and the violated condition).
"""

from __future__ import annotations

import argparse
import sys

from model.vehicle import VehicleError
from runtime.cli import closed_loop_commands, plant_commands, theorem1_commands
from runtime.cli.common import Parser
from runtime.errors import HGVError, InputError


def build_parser() -> argparse.ArgumentParser:
    """The whole command line."""
    ap = Parser(prog="python -m runtime",
                description="HGV attitude-control toolkit: plant, trim, atmosphere, closed-loop runs, the paper "
                            "comparison, NESO design and Theorem 1 verification.")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=Parser)
    plant_commands.add_parsers(sub)
    theorem1_commands.add_parsers(sub)
    closed_loop_commands.add_parsers(sub)
    return ap


def main(argv: list[str] | None = None) -> int:
    """Run one command; the exit status as documented above."""
    try:
        args = build_parser().parse_args(argv)
        return int(args.func(args))
    except (InputError, VehicleError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except HGVError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
