"""The command line: ``python -m runtime {atmosphere, trim, plant} ...``.

Exit status: 0 success; 1 a run that stopped early (its files are still written); 2 bad input
(the message names the parameter and the violated condition).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from model.layout import IDX, NX, PLANT_PARAM, PLANT_PARAM_DEFAULT
from model.vehicle import VehicleError, load_vehicle
from runtime import binding, validate
from runtime.errors import HGVError, InputError
from runtime.openloop import Schedule, simulate
from runtime.plant import CasadiPlant, CPlant, Plant
from runtime.trim import level_glide

#: The paper's Table 2 initial state (angles in degrees where the key says so).
TABLE2 = {"H": 50_000.0, "V": 5000.0, "theta_deg": -0.573, "sigma_deg": -90.0, "lambda_deg": 0.0,
          "phi_deg": 0.0, "gammaV_deg": 60.0, "beta_deg": 0.0, "alpha_deg": 0.0,
          "wx1": 0.0, "wy1": 0.0, "wz1": 0.0}


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> Any:  # argparse exits 2 too; keep its usage line
        self.print_usage(sys.stderr)
        raise InputError(message)


def _print(data: dict[str, Any], as_json: bool) -> None:
    if as_json:
        print(json.dumps(data, indent=2))
    else:
        width = max(len(k) for k in data)
        for k, v in data.items():
            print(f"{k:<{width}}  {v:.10g}" if isinstance(v, float) else f"{k:<{width}}  {v}")


def _cmd_atmosphere(args: argparse.Namespace) -> int:
    z = validate.altitude("altitude", args.altitude)
    res = binding.load(auto_build=True)["hgv_atmosphere"](altitude=z)
    _print({
        "altitude_m": z,
        "density_kg_m3": float(res["density"][0]),
        "pressure_Pa": float(res["pressure"][0]),
        "temperature_K": float(res["temperature"][0]),
        "speed_of_sound_m_s": float(res["speed_of_sound"][0]),
    }, args.json)
    return 0


def _cmd_trim(args: argparse.Namespace) -> int:
    veh = load_vehicle(args.vehicle)
    trim = level_glide(veh, args.altitude, args.speed)
    _print({"vehicle": veh.name, **trim.as_dict()}, args.json)
    return 0


def _key_values(items: list[str], what: str) -> dict[str, float]:
    out: dict[str, float] = {}
    for item in items:
        for part in item.split(","):
            if "=" not in part:
                raise InputError(f"{what} '{part}' must be NAME=VALUE")
            k, v = part.split("=", 1)
            try:
                out[k.strip()] = float(v)
            except ValueError:
                raise InputError(f"{what} {k.strip()} must be a number, got '{v}'") from None
    return out


def _initial_state(start: str, altitude: float | None, speed: float | None, sets: dict[str, float],
                   veh_name: str) -> tuple[np.ndarray, np.ndarray]:
    """(x0, trim deflection) for ``--start`` table2|trim with ``--set`` overrides."""
    values = dict(TABLE2)
    if altitude is not None:
        values["H"] = altitude
    if speed is not None:
        values["V"] = speed
    trim_delta = np.zeros(3)
    if start == "trim":
        trim = level_glide(load_vehicle(veh_name), values["H"], values["V"])
        values.update({"theta_deg": 0.0, "sigma_deg": 0.0, "gammaV_deg": 0.0, "beta_deg": 0.0,
                       "alpha_deg": math.degrees(trim.alpha)})
        trim_delta[2] = trim.delta_z
    x0 = np.zeros(NX)
    for k, v in sets.items():
        if k in values:
            values[k] = v
        elif f"{k}_deg" in values:  # an angle given by its plain name: radians
            values[f"{k}_deg"] = math.degrees(v)
        else:
            raise InputError(f"--set: unknown state '{k}'; use one of {sorted(values)}")
    for k, v in values.items():
        name = k.removesuffix("_deg")
        x0[IDX[name]] = math.radians(v) if k.endswith("_deg") else v
    return x0, trim_delta


def _key_free_numbers(text: str, what: str, n: int) -> list[float]:
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"{what} '{text}' must be {n} comma-separated numbers") from None
    if len(vals) != n:
        raise InputError(f"{what} '{text}' must be {n} comma-separated numbers, got {len(vals)}")
    return vals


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


def make_plant(vehicle: str, backend: str) -> Plant:
    """The C plant when it was generated for this vehicle (or when asked), else CasADi's."""
    veh = load_vehicle(vehicle)
    if backend == "casadi":
        return CasadiPlant(veh)
    lib = binding.load(auto_build=True)
    if lib.manifest["vehicle"]["sha256"] == veh.digest:
        return CPlant(lib)
    if backend == "c":
        raise InputError(f"--backend c: the library was generated for vehicle {lib.manifest['vehicle']['name']}, "
                         f"not {veh.name}; regenerate with that vehicle or use --backend casadi")
    return CasadiPlant(veh)


def _cmd_plant(args: argparse.Namespace) -> int:
    from runtime.plots import open_loop_figure
    from runtime.tables import result_columns, state_columns, write_csv

    p = list(PLANT_PARAM_DEFAULT)
    for k, v in _key_values(args.param, "--param").items():
        if k not in PLANT_PARAM:
            raise InputError(f"--param: unknown plant parameter '{k}'; use one of {list(PLANT_PARAM)}")
        p[PLANT_PARAM.index(k)] = v
    validate.plant_params(p)
    x0, trim_delta = _initial_state(args.start, args.altitude, args.speed, _key_values(args.set, "--set"),
                                    args.vehicle)
    base = trim_delta if args.about_trim or not args.deflection else np.zeros(3)
    if args.about_trim and args.start != "trim":
        raise InputError("--about-trim needs --start trim")
    sched = _schedule(args.deflection, base)
    md = list(_key_free_numbers(args.disturbance, "--disturbance", 3)) if args.disturbance else [0.0, 0.0, 0.0]
    plant = make_plant(args.vehicle, args.backend)
    res = simulate(plant, x0, sched, md, p, args.duration, args.dt, args.substeps)
    out = Path(args.out)
    csv_path = write_csv(out / "timeseries.csv", result_columns(res))
    png = open_loop_figure(res, out / "open_loop.png")
    summary = {
        "status": res.status,
        "stopped_at_s": res.stopped_at,
        "vehicle": res.vehicle,
        "backend": res.backend,
        "samples": int(res.t.size),
        "final_time_s": float(res.t[-1]),
        "final_state": {k: float(v[-1]) for k, v in result_columns(res).items() if k in state_columns()},
        "files": [str(csv_path), str(png)],
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(f"open-loop run: {res.status}; {res.t.size} samples to t = {res.t[-1]:g} s "
              f"({res.backend} backend, vehicle {res.vehicle})")
        print(f"results in {out}/ (timeseries.csv, open_loop.png, summary.json)")
    if not res.ok:
        print(f"error: the run stopped early: {res.status}", file=sys.stderr)
        return 1
    return 0


def _cmd_design_neso(args: argparse.Namespace) -> int:
    from runtime import neso_design as nd

    if args.dv is not None and args.a is None:
        try:
            d = nd.design(args.beta1, args.beta2, args.dv, args.delta)
        except nd.Eq9Error as exc:
            out = {"beta1": args.beta1, "beta2": args.beta2, "dv": args.dv, "a_star": None, "delta": None,
                   "p1": None, "p2": None, "p3": None, "r0": None, "eq9": False, "eq9_detail": exc.detail,
                   "eq11": None}
            _print(out, args.json) if args.json else print(f"condition (9) fails: {exc.detail}; no optimal a*")
            return 1
    elif args.a is not None and args.delta is not None:
        d = nd.given(args.beta1, args.beta2, args.a, args.delta, args.dv) if args.dv is not None else \
            nd.inverse(args.beta1, args.beta2, args.a, args.delta)
    else:
        raise InputError("give --dv DV [--delta D] (design) or --a A --delta D (an existing design)")
    _print(d.as_dict(), args.json)
    return 0


def _cmd_verify(args: argparse.Namespace) -> int:
    from runtime import verify as vf

    if args.r0 is not None:
        validate.positive("--r0", args.r0)
    if args.paper:
        if args.beta1 is not None or args.beta2 is not None:
            raise InputError("--paper takes no --beta1/--beta2: it checks the paper's two groups")
        specs = vf.paper_specs(args.r0)
    else:
        if args.beta1 is None or args.beta2 is None:
            raise InputError("give --paper, or --beta1 and --beta2 with --dv or --a/--delta")
        for name in ("beta1", "beta2", "dv", "delta"):
            v = getattr(args, name)
            if v is not None:
                validate.positive(f"--{name}", v)
        if args.a is not None and not 0.0 < args.a < 1.0:
            raise InputError(f"--a must satisfy 0 < a < 1, got {args.a}")
        if args.dv is None and (args.a is None or args.delta is None):
            raise InputError("give --dv DV (design) or --a A --delta D (an existing design)")
        if args.a is not None and args.delta is None:
            raise InputError("--a needs --delta")
        specs = [vf.GroupSpec("custom", args.beta1, args.beta2, args.dv, args.a, args.delta, args.r0)]
    report = {"groups": [vf.check_group(s, simulate=not args.no_simulate) for s in specs]}
    if args.report:
        from runtime.verify_plots import design_figure, regions_figure

        out = Path(args.report)
        out.mkdir(parents=True, exist_ok=True)
        (out / "verify.json").write_text(json.dumps(report, indent=2) + "\n")
        (out / "verify.md").write_text(vf.to_markdown(report))
        checked = [g for g in report["groups"] if g["regions"]]
        if checked:
            regions_figure(checked[0], out / "regions.png")
            design_figure(checked, out / "design.png")
    if args.json:
        print(json.dumps(report, indent=2))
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


#: The paper's reported numbers for the nominal case (Section 4).
PAPER = {
    "alpha_rise_time_s": 1.4, "alpha_settling_time_s": 4.0, "alpha_overshoot_deg": 0.148,
    "bank_rise_time_s": 7.5, "bank_settling_time_s": 8.47, "bank_overshoot_deg": 2.6, "sideslip_peak_deg": 2.33,
    "max_body_rate_rad_s": [-0.31, 0.1, 0.29],
}


def run_scenario(scenario: str, out: Path, controller: str | None = None, backend: str = "run"
                 ) -> dict[str, Any]:
    """Fly a scenario, write timeseries.csv, metrics.json and the figures into ``out``."""
    from runtime import scenario as scn
    from runtime.closed_loop import simulate
    from runtime.closed_loop_plots import figures
    from runtime.metrics import compute
    from runtime.tables import closed_loop_columns, write_csv

    sc = scn.load(scenario)
    if controller is not None:
        sc = sc.with_controller(controller)
    lib = binding.load(auto_build=True) if backend != "casadi" else None
    res = simulate(sc, lib, backend)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "timeseries.csv", closed_loop_columns(res))
    metrics = compute(res)
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    figures(res, out)
    return {"metrics": metrics, "result": res}


def _cmd_run(args: argparse.Namespace) -> int:
    out = Path(args.out)
    done = run_scenario(args.scenario, out, args.controller, args.backend)
    m = done["metrics"]
    if args.json:
        print(json.dumps(m, indent=2))
    else:
        print(f"closed-loop run '{m['scenario']}' ({m['controller']}, {m['backend']} backend): {m['status']}")
        sse = ", ".join(f"{v:.4g}" for v in m["steady_state_error_deg"])
        print(f"  steady-state error [gammaV, beta, alpha] = [{sse}] deg; "
              f"sideslip peak {m['sideslip_peak_deg']:.3g} deg")
        print(f"results in {out}/ (timeseries.csv, metrics.json, fig*.png)")
    return 1 if m["diverged"] and not args.allow_divergence else 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from runtime.compare import compare

    path = compare(Path(args.out))
    print(f"comparison report: {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="python -m runtime",
                 description="HGV attitude-control toolkit: plant, trim, atmosphere, NESO design and verification.")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Parser)

    a = sub.add_parser("atmosphere", help="US76 at an altitude")
    a.add_argument("--altitude", type=float, required=True, metavar="METRES", help="geometric altitude [m]")
    a.add_argument("--json", action="store_true")
    a.set_defaults(func=_cmd_atmosphere)

    t = sub.add_parser("trim", help="level-glide trim (theta_dot = 0 at theta = 0, zero pitch moment)")
    t.add_argument("--altitude", type=float, required=True, metavar="METRES")
    t.add_argument("--speed", type=float, required=True, metavar="M_PER_S")
    t.add_argument("--vehicle", default="b1", metavar="NAME_OR_FILE")
    t.add_argument("--json", action="store_true")
    t.set_defaults(func=_cmd_trim)

    p = sub.add_parser("plant", help="open-loop plant run: CSV, figure, summary")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--vehicle", default="b1", metavar="NAME_OR_FILE")
    p.add_argument("--backend", choices=("auto", "c", "casadi"), default="auto",
                   help="auto: the generated C library when it was generated for the vehicle")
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
    p.set_defaults(func=_cmd_plant)

    d = sub.add_parser("design-neso", help="Theorem 1's NESO parameter design (Remark 1) or its inverse")
    d.add_argument("--beta1", type=float, required=True)
    d.add_argument("--beta2", type=float, required=True)
    d.add_argument("--dv", type=float, default=None, help="bound of |d_dot| (design mode)")
    d.add_argument("--a", type=float, default=None, help="fal exponent of an existing design")
    d.add_argument("--delta", type=float, default=None, help="linear-zone width (default: Remark 1's)")
    d.add_argument("--json", action="store_true")
    d.set_defaults(func=_cmd_design_neso)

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
    v.set_defaults(func=_cmd_verify)

    r = sub.add_parser("run", help="closed-loop run of a scenario: timeseries.csv, metrics.json, figures")
    r.add_argument("--scenario", default="nominal", metavar="NAME_OR_PATH",
                   help="a shipped scenario (nominal, backstepping, low-fast) or a TOML file")
    r.add_argument("--out", required=True, metavar="DIR")
    r.add_argument("--controller", choices=("neso", "backstepping"), default=None,
                   help="override the scenario's controller")
    r.add_argument("--backend", choices=("run", "step", "casadi"), default="run",
                   help="run: the generated whole-run function; step: the generated step per period; "
                        "casadi: CasADi's own evaluation per period")
    r.add_argument("--allow-divergence", action="store_true", help="exit 0 even if the run diverged")
    r.add_argument("--json", action="store_true")
    r.set_defaults(func=_cmd_run)

    c = sub.add_parser("compare", help="all three scenarios and a markdown report beside the paper's numbers")
    c.add_argument("--out", required=True, metavar="DIR")
    c.set_defaults(func=_cmd_compare)
    return ap


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return int(args.func(args))
    except (InputError, VehicleError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except HGVError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
