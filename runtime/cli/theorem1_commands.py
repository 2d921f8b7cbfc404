"""The Theorem 1 commands: ``design-neso`` (Remark 1's design and its inverse) and ``verify``."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from runtime import strict_json, validation
from runtime.cli.common import add_figure_options, print_result


def cmd_design_neso(args: argparse.Namespace) -> int:
    """Theorem 1's design (Remark 1) or, for an existing design, its inverse."""
    from runtime.stability import design as nd

    try:
        d = nd.from_settings(args.beta1, args.beta2, args.dv, args.a, args.delta)
    except nd.Eq9Error as exc:
        if args.a is not None:
            raise
        out = {"beta1": args.beta1, "beta2": args.beta2, "dv": args.dv, "a_star": None, "delta": None,
               "p1": None, "p2": None, "p3": None, "r0": None, "eq9": False, "eq9_detail": exc.detail,
               "eq11": None}
        print_result(out, args.json) if args.json else print(f"condition (9) fails: {exc.detail}; no optimal a*")
        return 1
    print_result(d.as_dict(), args.json)
    return 0


def cmd_verify(args: argparse.Namespace) -> int:
    """Check Theorem 1's region conditions; exit 0 when every region holds and the engines agree."""
    from runtime.analysis_files import verify
    from runtime.stability import report as vf

    given = {"period": args.period is not None, "substeps": args.substeps is not None,
             "noise": args.noise is not None, "largest_period": args.no_largest_period}
    vf.check_invariant_options(args.invariant, given)
    specs = vf.group_specs(args.paper, args.beta1, args.beta2, args.dv, args.a, args.delta, args.r0,
                           substeps=args.substeps, noise=args.noise)
    if args.invariant:
        from runtime.campaign.spec import with_sensor_errors

        specs = with_sensor_errors(specs)
    period = None if args.period is None else validation.in_range("--period", args.period, 1e-4, 0.1, "s", "T")
    out = validation.output_dir("--report", args.report) if args.report is not None else None
    report = verify(specs, not args.no_simulate, out, args.invariant, period, not args.no_largest_period)
    if args.json:
        print(strict_json.dumps(report))
    else:
        for g in report["groups"]:
            print(g["statement"])
            for name, r in g["regions"].items():
                print(f"  {name}: {r['verdict']:7s} sup dV/dt = {r['sup']} ({r['sup_note']})")
            for line in vf.invariant_statement(g.get("invariant")):
                print(f"  {line}")
            for e in g["errors"]:
                print(f"  ERROR: {e}")
        if args.report:
            print(f"report in {args.report}/ (verify.json, verify.md, regions.{args.figure_format}, "
                  f"design.{args.figure_format})")
    for g in report["groups"]:
        for e in g["errors"]:
            print(f"error: engines disagree: {e}", file=sys.stderr)
    return vf.exit_status(report)


def add_parsers(sub: Any) -> None:
    """Register ``design-neso`` and ``verify``."""
    d = sub.add_parser("design-neso", help="Theorem 1's NESO parameter design (Remark 1) or its inverse")
    d.add_argument("--beta1", type=float, required=True, help="the NESO gain β1 of eq. (7) [1/s]")
    d.add_argument("--beta2", type=float, required=True, help="the NESO gain β2 of eq. (7)")
    d.add_argument("--dv", type=float, default=None, help="bound of |d_dot| (design mode)")
    d.add_argument("--a", type=float, default=None, help="fal exponent of an existing design")
    d.add_argument("--delta", type=float, default=None, help="linear-zone width (default: Remark 1's)")
    d.add_argument("--json", action="store_true")
    d.set_defaults(func=cmd_design_neso)

    v = sub.add_parser("verify", help="check Theorem 1's Lyapunov conditions in G1..G4")
    v.add_argument("--paper", action="store_true", help="the paper's two NESO groups")
    v.add_argument("--beta1", type=float, default=None, help="a group's NESO gain β1 (without --paper)")
    v.add_argument("--beta2", type=float, default=None, help="a group's NESO gain β2 (without --paper)")
    v.add_argument("--dv", type=float, default=None, help="the bound of |d_dot| it is designed or checked for")
    v.add_argument("--a", type=float, default=None, help="the fal exponent of an existing design (with --delta)")
    v.add_argument("--delta", type=float, default=None, help="the fal linear-zone width δ")
    v.add_argument("--r0", type=float, default=None, help="check the regions of a claimed radius instead")
    v.add_argument("--no-simulate", action="store_true", help="skip the dynamic cross-check of G0")
    v.add_argument("--invariant", action="store_true",
                   help="also prove the invariant-set bounds: continuous, sampled (and the largest certified "
                        "period), with the measurement error (minutes)")
    v.add_argument("--period", type=float, default=None, metavar="T",
                   help="the controller period of the sampled bound [s] (default the generated 0.02)")
    v.add_argument("--substeps", type=int, default=None, metavar="N",
                   help="the observer's RK4 sub-steps per period of a custom group (default 1; --paper: generated)")
    v.add_argument("--noise", type=float, default=None, metavar="NBAR",
                   help="a custom group's measurement error bound |n| <= NBAR (noise + bias) for the noisy bounds")
    v.add_argument("--no-largest-period", action="store_true",
                   help="skip the bisection for the largest certified period")
    v.add_argument("--report", default=None, metavar="DIR", help="write verify.json, verify.md and figures")
    add_figure_options(v)
    v.add_argument("--json", action="store_true")
    v.set_defaults(func=cmd_verify)
