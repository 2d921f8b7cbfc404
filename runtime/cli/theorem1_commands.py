"""The Theorem 1 commands: ``design-neso`` (Remark 1's design and its inverse) and ``verify``."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from runtime import atomic_files, strict_json, validation
from runtime.cli.common import print_result
from runtime.errors import InputError


def _check_group_args(args: argparse.Namespace) -> None:
    """--beta1, --beta2, --dv, --delta (when given): finite, > 0 and bounded; --a in (0, 1)."""
    for name in ("beta1", "beta2", "dv", "delta"):
        v = getattr(args, name)
        if v is not None:
            validation.neso_value(f"--{name}", v)
    if args.a is not None:
        validation.open_unit("--a", args.a)


def cmd_design_neso(args: argparse.Namespace) -> int:
    """Theorem 1's design (Remark 1) or, for an existing design, its inverse."""
    from runtime.stability import design as nd

    _check_group_args(args)

    if args.dv is not None and args.a is None:
        try:
            d = nd.design(args.beta1, args.beta2, args.dv, args.delta)
        except nd.Eq9Error as exc:
            out = {"beta1": args.beta1, "beta2": args.beta2, "dv": args.dv, "a_star": None, "delta": None,
                   "p1": None, "p2": None, "p3": None, "r0": None, "eq9": False, "eq9_detail": exc.detail,
                   "eq11": None}
            print_result(out, args.json) if args.json else print(f"condition (9) fails: {exc.detail}; no optimal a*")
            return 1
    elif args.a is not None and args.delta is not None:
        d = nd.given(args.beta1, args.beta2, args.a, args.delta, args.dv) if args.dv is not None else \
            nd.inverse(args.beta1, args.beta2, args.a, args.delta)
    else:
        raise InputError("give --dv DV [--delta D] (design) or --a A --delta D (an existing design)")
    print_result(d.as_dict(), args.json)
    return 0


def cmd_verify(args: argparse.Namespace) -> int:
    """Check Theorem 1's region conditions; exit 0 when every region holds and the engines agree."""
    from runtime.stability import report as vf

    if args.r0 is not None:
        validation.finite_positive("--r0", args.r0)
    if args.paper:
        if args.beta1 is not None or args.beta2 is not None:
            raise InputError("--paper takes no --beta1/--beta2: it checks the paper's two groups")
        specs = vf.paper_specs(args.r0)
    else:
        if args.beta1 is None or args.beta2 is None:
            raise InputError("give --paper, or --beta1 and --beta2 with --dv or --a/--delta")
        _check_group_args(args)
        if args.dv is None and (args.a is None or args.delta is None):
            raise InputError("give --dv DV (design) or --a A --delta D (an existing design)")
        if args.a is not None and args.delta is None:
            raise InputError("--a needs --delta")
        specs = [vf.GroupSpec("custom", args.beta1, args.beta2, args.dv, args.a, args.delta, args.r0)]
    out = validation.output_dir("--report", args.report) if args.report is not None else None
    report = {"groups": [vf.check_group(s, simulate=not args.no_simulate) for s in specs]}
    if out is not None:
        from runtime.plots.theorem1_figures import design_figure, regions_figure

        strict_json.write(out / "verify.json", report)
        atomic_files.write_text(out / "verify.md", vf.to_markdown(report))
        checked = [g for g in report["groups"] if g["regions"]]
        if checked:
            regions_figure(checked[0], out / "regions.png")
            design_figure(checked, out / "design.png")
    if args.json:
        print(strict_json.dumps(report))
    else:
        for g in report["groups"]:
            print(g["statement"])
            for name, r in g["regions"].items():
                print(f"  {name}: {r['verdict']:7s} sup dV/dt = {r['sup']} ({r['sup_note']})")
            for e in g["errors"]:
                print(f"  ERROR: {e}")
        if args.report:
            print(f"report in {args.report}/ (verify.json, verify.md, regions.png, design.png)")
    for g in report["groups"]:
        for e in g["errors"]:
            print(f"error: engines disagree: {e}", file=sys.stderr)
    return vf.exit_status(report)


def add_parsers(sub: Any) -> None:
    """Register ``design-neso`` and ``verify``."""
    d = sub.add_parser("design-neso", help="Theorem 1's NESO parameter design (Remark 1) or its inverse")
    d.add_argument("--beta1", type=float, required=True)
    d.add_argument("--beta2", type=float, required=True)
    d.add_argument("--dv", type=float, default=None, help="bound of |d_dot| (design mode)")
    d.add_argument("--a", type=float, default=None, help="fal exponent of an existing design")
    d.add_argument("--delta", type=float, default=None, help="linear-zone width (default: Remark 1's)")
    d.add_argument("--json", action="store_true")
    d.set_defaults(func=cmd_design_neso)

    v = sub.add_parser("verify", help="check Theorem 1's Lyapunov conditions in G1..G4")
    v.add_argument("--paper", action="store_true", help="the paper's two NESO groups")
    v.add_argument("--beta1", type=float, default=None)
    v.add_argument("--beta2", type=float, default=None)
    v.add_argument("--dv", type=float, default=None)
    v.add_argument("--a", type=float, default=None)
    v.add_argument("--delta", type=float, default=None)
    v.add_argument("--r0", type=float, default=None, help="check the regions of a claimed radius instead")
    v.add_argument("--no-simulate", action="store_true", help="skip the dynamic cross-check of G0")
    v.add_argument("--report", default=None, metavar="DIR", help="write verify.json, verify.md and figures")
    v.add_argument("--json", action="store_true")
    v.set_defaults(func=cmd_verify)
