"""The JSBSim commands: ``jsbsim-agreement`` (the model's plant and JSBSim, the same open-loop runs) and
``jsbsim-airframe`` (JSBSim's X-15 flown by the controller, beside its vehicle file's plant)."""

from __future__ import annotations

import argparse
from typing import Any


def cmd_jsbsim_agreement(args: argparse.Namespace) -> int:
    """The open-loop agreement; exit 0 when every case is within the aim, 1 when one is over it."""
    from runtime.api.jsbsim_checks import ATTITUDE, _agreement

    res = _agreement(args.out, args.case, args.dt, {"out": "--out", "cases": "--case", "dt": "--dt"})
    for c in res.cases:
        print(f"{c['case']:17s} attitude {c['first_10_s']['difference'][ATTITUDE]:.3g} deg over 10 s, "
              f"{c['whole']['difference'][ATTITUDE]:.3g} deg over {c['duration_s']:g} s: {c['verdict']}")
    print(f"agreement in {args.out}/ (agreement.json, agreement.md)")
    return 0 if all(c["verdict"] == "within the aim" for c in res.cases) else 1


def cmd_jsbsim_airframe(args: argparse.Namespace) -> int:
    """JSBSim's X-15 flown by the controller; exit 0 (a failed tracking is a result, reported in its files)."""
    from runtime.api.jsbsim_airframe import _airframe

    res = _airframe(args.out, args.aircraft, args.case, {"out": "--out", "aircraft": "--aircraft", "cases": "--case"})
    for name, row in res._summary()[1]:
        print(f"{name}: {row}")
    print(f"airframe in {args.out}/ (airframe.json, airframe.md, <case>_attitude.png, <case>_deflections.png, "
          "<case>_uncertainty.png)")
    return 0


def add_parsers(sub: Any) -> None:
    """Register ``jsbsim-agreement`` and ``jsbsim-airframe``."""
    a = sub.add_parser("jsbsim-agreement", help="the model's plant and JSBSim flying the same open-loop runs "
                                                "(needs pip install '.[jsbsim]')")
    a.add_argument("--out", required=True, metavar="DIR")
    a.add_argument("--case", action="append", default=None, metavar="NAME",
                   help="a case to fly (repeated; default all: held, step-/doublet-aileron, -rudder, -elevator, "
                        "replay-nominal)")
    a.add_argument("--dt", type=float, default=None, metavar="S", help="JSBSim's step [s] (default 1/4800)")
    a.set_defaults(func=cmd_jsbsim_agreement)
    b = sub.add_parser("jsbsim-airframe", help="JSBSim's X-15 flown by the controller whose nominal model is built "
                                              "from "
                                              "its own aerodynamics, beside that model's plant (needs pip install "
                                              "'.[jsbsim]')")
    b.add_argument("--out", required=True, metavar="DIR")
    b.add_argument("--aircraft", default="X15", metavar="NAME", help="the JSBSim aircraft (default and only: X15)")
    b.add_argument("--case", action="append", default=None, metavar="NAME",
                   help="a case to fly (repeated; default all: manoeuvre, manoeuvre-backstepping, beyond-authority)")
    b.set_defaults(func=cmd_jsbsim_airframe)
