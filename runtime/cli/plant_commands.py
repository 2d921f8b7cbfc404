"""The plant commands: ``atmosphere``, ``trim`` and ``plant`` (open-loop runs)."""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

import numpy as np

from model.layout import IDX, PLANT_PARAM, PLANT_PARAM_DEFAULT, STATE
from model.units import DEG2RAD
from model.vehicle import load_vehicle
from runtime import strict_json, validation
from runtime.backend import binding
from runtime.backend.selection import PLANT_BACKENDS, make_plant
from runtime.cli.common import key_values, numbers, print_result
from runtime.errors import InputError
from runtime.sim.open_loop_run import Schedule, simulate
from runtime.sim.trim import level_glide


def cmd_atmosphere(args: argparse.Namespace) -> int:
    """US76 at one altitude."""
    z = validation.altitude("altitude", args.altitude)
    res = binding.load(auto_build=True)["hgv_atmosphere"](altitude=z)
    print_result({
        "altitude_m": z,
        "density_kg_m3": float(res["density"][0]),
        "pressure_Pa": float(res["pressure"][0]),
        "temperature_K": float(res["temperature"][0]),
        "speed_of_sound_m_s": float(res["speed_of_sound"][0]),
    }, args.json)
    return 0


def cmd_trim(args: argparse.Namespace) -> int:
    """The level-glide trim of a vehicle at one flight condition."""
    veh = load_vehicle(args.vehicle)
    trim = level_glide(veh, args.altitude, args.speed)
    print_result({"vehicle": veh.name, **trim.as_dict()}, args.json)
    return 0


def initial_state(start: str, altitude: float | None, speed: float | None, sets: dict[str, float],
                  veh_name: str) -> tuple[np.ndarray, np.ndarray]:
    """(x0, trim deflection) for ``--start`` table2|trim with ``--set`` overrides (``name_deg`` in degrees).

    The flight condition defaults to Table 2's (50 km, 5000 m/s); ``trim`` starts wings level on the
    level-glide trim there.
    """
    from runtime.paper.reference import table2_state

    x0 = table2_state()
    if altitude is not None:
        x0[IDX["H"]] = altitude
    if speed is not None:
        x0[IDX["V"]] = speed
    trim_delta = np.zeros(3)
    if start == "trim":
        trim = level_glide(load_vehicle(veh_name), x0[IDX["H"]], x0[IDX["V"]])
        x0 = trim.state()
        trim_delta[2] = trim.delta_z
    for k, v in sets.items():
        name = k.removesuffix("_deg")
        if name not in IDX:
            raise InputError(f"--set: unknown state '{k}'; use one of {list(STATE)} (an angle as NAME_deg in degrees)")
        x0[IDX[name]] = v * DEG2RAD if k.endswith("_deg") else v
    return x0, trim_delta


def _schedule(items: list[str], base: np.ndarray) -> Schedule:
    segs = []
    for item in items:
        try:
            t_s, d_s = item.split(":", 1)
            t = float(t_s)
            d = [math.radians(float(v)) for v in d_s.split(",")]
        except ValueError:
            raise InputError(f"--deflection '{item}' must be T:DX,DY,DZ (seconds, degrees)") from None
        if len(d) != 3:
            raise InputError(f"--deflection '{item}' must give 3 deflections DX,DY,DZ, got {len(d)}")
        segs.append((t, list(base + np.asarray(d))))
    return Schedule.build(segs, initial=base)


def cmd_plant(args: argparse.Namespace) -> int:
    """An open-loop run: CSV, figure and summary."""
    from runtime.plots.open_loop_figure import open_loop_figure
    from runtime.sim.timeseries_csv import result_columns, state_columns, write_csv

    p = list(PLANT_PARAM_DEFAULT)
    for k, v in key_values(args.param, "--param").items():
        if k not in PLANT_PARAM:
            raise InputError(f"--param: unknown plant parameter '{k}'; use one of {list(PLANT_PARAM)}")
        p[PLANT_PARAM.index(k)] = v
    validation.plant_params(p)
    x0, trim_delta = initial_state(args.start, args.altitude, args.speed, key_values(args.set, "--set"), args.vehicle)
    base = trim_delta if args.about_trim or not args.deflection else np.zeros(3)
    if args.about_trim and args.start != "trim":
        raise InputError("--about-trim needs --start trim")
    sched = _schedule(args.deflection, base)
    md = numbers(args.disturbance, "--disturbance", 3) if args.disturbance else [0.0, 0.0, 0.0]
    plant = make_plant(args.vehicle, args.backend)
    out = validation.output_dir("--out", args.out)
    res = simulate(plant, x0, sched, md, p, args.duration, args.dt, args.substeps)
    csv_path = write_csv(out / "timeseries.csv", result_columns(res))
    png = open_loop_figure(res, out / "open_loop.png")
    summary: dict[str, Any] = {
        "status": res.status,
        "stopped_at_s": res.stopped_at,
        "vehicle": res.vehicle,
        "backend": res.backend,
        "samples": int(res.t.size),
        "final_time_s": float(res.t[-1]),
        "final_state": {k: float(v[-1]) for k, v in result_columns(res).items() if k in state_columns()},
        "files": [str(csv_path), str(png)],
    }
    strict_json.write(out / "summary.json", summary)
    if args.json:
        print(strict_json.dumps(summary))
    else:
        print(f"open-loop run: {res.status}; {res.t.size} samples to t = {res.t[-1]:g} s "
              f"({res.backend} backend, vehicle {res.vehicle})")
        print(f"results in {out}/ (timeseries.csv, open_loop.png, summary.json)")
    if not res.ok:
        print(f"error: the run stopped early: {res.status}", file=sys.stderr)
        return 1
    return 0


def add_parsers(sub: Any) -> None:
    """Register ``atmosphere``, ``trim`` and ``plant``."""
    a = sub.add_parser("atmosphere", help="US76 at an altitude")
    a.add_argument("--altitude", type=float, required=True, metavar="METRES", help="geometric altitude [m]")
    a.add_argument("--json", action="store_true")
    a.set_defaults(func=cmd_atmosphere)

    t = sub.add_parser("trim", help="level-glide trim (theta_dot = 0 at theta = 0, zero pitch moment)")
    t.add_argument("--altitude", type=float, required=True, metavar="METRES")
    t.add_argument("--speed", type=float, required=True, metavar="M_PER_S")
    t.add_argument("--vehicle", default="b1", metavar="NAME_OR_FILE")
    t.add_argument("--json", action="store_true")
    t.set_defaults(func=cmd_trim)

    p = sub.add_parser("plant", help="open-loop plant run: CSV, figure, summary")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--vehicle", default="b1", metavar="NAME_OR_FILE")
    p.add_argument("--backend", choices=PLANT_BACKENDS, default="auto",
                   help="auto or c: the vehicle's generated C (generated and compiled once for a vehicle file other "
                        "than the committed one); casadi: CasADi's VM")
    p.add_argument("--start", choices=("trim", "table2"), default="trim",
                   help="level-glide trim at --altitude/--speed, or the paper's Table 2 state")
    p.add_argument("--altitude", type=float, default=None, metavar="METRES", help="initial H (default 50000)")
    p.add_argument("--speed", type=float, default=None, metavar="M_PER_S", help="initial V (default 5000)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="override initial states, e.g. gammaV_deg=10,wx1=0.1 (name_deg in degrees)")
    p.add_argument("--deflection", action="append", default=[], metavar="T:DX,DY,DZ",
                   help="deflections [deg] from time T [s] on (repeatable); default: the trim deflection")
    p.add_argument("--about-trim", action="store_true", help="--deflection values are added to the trim")
    p.add_argument("--disturbance", default=None, metavar="MDX,MDY,MDZ", help="constant Md [N m]")
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help=f"plant parameters {list(PLANT_PARAM)}")
    p.add_argument("--duration", type=float, default=20.0, metavar="SECONDS")
    p.add_argument("--dt", type=float, default=0.02, metavar="SECONDS", help="sample period")
    p.add_argument("--substeps", type=int, default=1, help="RK4 steps per sample")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_plant)
