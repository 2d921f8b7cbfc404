"""The JSBSim commands: ``jsbsim-agreement`` (the model's plant and JSBSim, the same open-loop runs),
``jsbsim-fly`` (a scenario flown by the wrapper's C on both plants), ``jsbsim-campaign`` (a
campaign's samples on both, the same criteria) and ``jsbsim-airframe`` (JSBSim's X-15 flown by the
controller, beside its vehicle file's plant)."""

from __future__ import annotations

import argparse
import sys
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


def cmd_jsbsim_fly(args: argparse.Namespace) -> int:
    """A scenario on both plants; exit 0 when JSBSim's flight meets the steady-state requirement of
    the campaigns (0.05 deg on each channel), 1 when not."""
    from runtime.api.jsbsim_checks import _flight, flight_markdown
    from runtime.cli.closed_loop_commands import set_options

    res = _flight(args.scenario, set_options(args.set) or None, args.out,
                  {"scenario": "--scenario", "overrides": "--set", "out": "--out"})
    print(flight_markdown([res]), end="")
    print(f"flight in {args.out}/ (flight.json, flight.md, timeseries_jsbsim.csv, jsbsim_flight.png)")
    ss = res.jsbsim.metrics["steady_state_error_deg"]
    return 0 if all(v is not None and v == v and v <= STEADY_DEG for v in ss) else 1


#: The steady-state requirement ``jsbsim-fly`` judges JSBSim's flight by [deg] (the campaigns').
STEADY_DEG = 0.05


def cmd_jsbsim_campaign(args: argparse.Namespace) -> int:
    """A campaign's samples on both plants; exit 0 unless a run raised on either."""
    from runtime.api.jsbsim_checks import _campaign
    from runtime.jsbsim.campaign import markdown

    bar: Any = None
    if sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(total=args.runs, unit="run", desc="jsbsim-campaign")

    def progress(done: int, total: int) -> None:
        if bar is not None:
            bar.n = done
            bar.refresh()

    try:
        from runtime.cli.closed_loop_commands import set_options

        res = _campaign(args.spec, args.runs, args.controller, args.seed, args.workers, args.out,
                        set_options(args.set) or None, progress,
                        {"spec": "SPEC", "runs": "--runs", "controller": "--controller", "seed": "--seed",
                         "workers": "--workers", "out": "--out", "overrides": "--set"}, warn_raised=False)
    finally:
        if bar is not None:
            bar.close()
    print(markdown({"spec": res.spec, "runs": res.runs, "controller": res.controller, "summary": res.summary,
                    "seed": res.seed, "scenario": res.scenario}), end="")
    print(f"runs in {args.out}/ (runs.csv, summary.json, summary.md, robustness.png)")
    raised = res.summary["model"]["raised"] + res.summary["jsbsim"]["raised"]
    if raised:
        print(f"error: {raised} runs raised (their status in runs.csv); counted in no rate", file=sys.stderr)
    return 1 if raised else 0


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
    """Register ``jsbsim-agreement``, ``jsbsim-fly``, ``jsbsim-campaign`` and ``jsbsim-airframe``."""
    a = sub.add_parser("jsbsim-agreement", help="the model's plant and JSBSim flying the same open-loop runs "
                                                "(needs pip install '.[jsbsim]')")
    a.add_argument("--out", required=True, metavar="DIR")
    a.add_argument("--case", action="append", default=None, metavar="NAME",
                   help="a case to fly (repeated; default all: held, step-/doublet-aileron, -rudder, -elevator, "
                        "replay-nominal)")
    a.add_argument("--dt", type=float, default=None, metavar="S",
                   help="JSBSim's step [s], a whole number of them in the 20 ms sample (default 1/4800)")
    a.set_defaults(func=cmd_jsbsim_agreement)
    f = sub.add_parser("jsbsim-fly", help="a scenario flown by the flight-software wrapper's C on JSBSim and on the "
                                          "model's plant (needs pip install '.[jsbsim]')")
    f.add_argument("--scenario", default="nominal", metavar="NAME|FILE",
                   help="a scenario of the ideal loop: no sensors, actuators or ramps (default nominal)")
    f.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a scenario key's value (repeated)")
    f.add_argument("--out", required=True, metavar="DIR")
    f.set_defaults(func=cmd_jsbsim_fly)
    c = sub.add_parser("jsbsim-campaign", help="a campaign's samples flown on JSBSim and on the model's plant, the "
                                               "same criteria (needs pip install '.[jsbsim]')")
    c.add_argument("spec", nargs="?", default="standard", metavar="SPEC", help="a campaign spec (default standard)")
    c.add_argument("--runs", type=int, default=200, metavar="N", help="runs on each plant (default 200)")
    c.add_argument("--controller", default="neso", metavar="NAME",
                   help="one of the spec's controllers (default neso)")
    c.add_argument("--seed", type=int, default=None, metavar="N", help="another root seed (default the spec's)")
    c.add_argument("--workers", type=int, default=None, metavar="N",
                   help="local worker processes (default: every core)")
    c.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a change to the spec's base scenario, every run flies it (repeated)")
    c.add_argument("--out", required=True, metavar="DIR")
    c.set_defaults(func=cmd_jsbsim_campaign)
    b = sub.add_parser("jsbsim-airframe", help="JSBSim's X-15 flown by the controller whose nominal model is built "
                                              "from "
                                              "its own aerodynamics, beside that model's plant (needs pip install "
                                              "'.[jsbsim]')")
    b.add_argument("--out", required=True, metavar="DIR")
    b.add_argument("--aircraft", default="X15", metavar="NAME", help="the JSBSim aircraft (default and only: X15)")
    b.add_argument("--case", action="append", default=None, metavar="NAME",
                   help="a case to fly (repeated; default all: manoeuvre, manoeuvre-backstepping, beyond-authority)")
    b.set_defaults(func=cmd_jsbsim_airframe)
