"""The same open-loop runs in the model's plant (the generated C, RK4) and in JSBSim, and their
largest differences, each traced to its term.

Cases (:func:`cases`): from the level-glide trim at the paper's nominal condition (50 km,
5000 m/s) the trim elevator held for 30 s; a 1° step of each surface at 1 s and a ±1° doublet
(1-2 s, 2-3 s) over 10 s; and the nominal closed loop's applied deflections and disturbance
replayed open loop from Table 2's state for 30 s.

Terms (:func:`agreement`), each by switching it or matching it:

- JSBSim's integration: JSBSim again at half its step. Its error at an input's jump is of first
  order in its step (measured: the step-aileron difference 0.064°, 0.035°, 0.021°, 0.013°,
  0.0097° at 1/1200 ... 1/19200 s), so the change at half the step is about half its error.
- The model's integration: its RK4 at a quarter of its sub-steps (5 ms instead of 1.25 ms): how
  much the run itself moves when its own integration changes, the yardstick of an open loop
  that amplifies any difference (a tumbling replay).
- The atmosphere: the model's plant flown again with its density scaled to JSBSim's US 1976
  density at the case's starting altitude (``plant.density_scale``; the two differ by 1.2e-5 at
  50 km, their speeds of sound by 1.4e-6).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from model.layout import IDX, PLANT_PARAM, PLANT_PARAM_DEFAULT
from model.units import RAD2DEG
from model.vehicle import load_vehicle
from runtime.jsbsim.engine import FT, SLUG, JSBSimPlant
from runtime.sim.open_loop_run import Schedule, simulate

Array = npt.NDArray[np.float64]

#: The model plant's sample period [s] and RK4 sub-steps (h = 1.25 ms).
SAMPLE_S = 0.02
SUBSTEPS = 16
#: JSBSim's step [s] (4800 Hz; its default is 120 Hz) and integrators (Adams-Bashforth 5 throughout).
JSBSIM_DT = 1.0 / 4800.0
#: The quantities compared: name, state indices, unit, scale from SI (angles in degrees).
QUANTITIES = (("attitude (γV, β, α)", (IDX["gammaV"], IDX["beta"], IDX["alpha"]), "deg", RAD2DEG),
              ("body rates", (IDX["wx1"], IDX["wy1"], IDX["wz1"]), "deg/s", RAD2DEG),
              ("altitude", (IDX["H"],), "m", 1.0), ("speed", (IDX["V"],), "m/s", 1.0))
#: The aim of the agreement in attitude [deg] over 10 s and over 30 s for held deflections.
AIM_DEG = {10.0: 0.05, 30.0: 0.5}


@dataclass(frozen=True)
class Case:
    """An open-loop case: its start state, deflections [rad], disturbance [N·m] and length [s]."""

    name: str
    description: str
    x0: Array
    schedule: Schedule
    md: Array
    duration: float


#: The cases' names, in :func:`cases`' order (for checking a request before anything flies).
CASE_NAMES = ("held", *(f"{kind}-{s}" for s in ("aileron", "rudder", "elevator") for kind in ("step", "doublet")),
              "replay-nominal")


def cases(vehicle: str = "b1") -> list[Case]:
    """The agreement's cases for ``vehicle`` (module docstring)."""
    from runtime.run_files import fly_scenario
    from runtime.sim.trim import level_glide

    veh = load_vehicle(vehicle)
    trim = level_glide(veh, 50000.0, 5000.0)
    x_trim, d_trim = trim.state(), np.array([0.0, 0.0, trim.delta_z])
    one = math.radians(1.0)
    out = [Case("held", "trim elevator held from the level-glide trim (50 km, 5000 m/s)", x_trim,
                Schedule.build([], d_trim), np.zeros(3), 30.0)]
    for k, surface in enumerate(("aileron", "rudder", "elevator")):
        e = np.eye(3)[k] * one
        out.append(Case(f"step-{surface}", f"a 1° {surface} step at 1 s from trim", x_trim,
                        Schedule.build([(1.0, d_trim + e)], d_trim), np.zeros(3), 10.0))
        out.append(Case(f"doublet-{surface}", f"a ±1° {surface} doublet (1-2 s, 2-3 s) from trim", x_trim,
                        Schedule.build([(1.0, d_trim + e), (2.0, d_trim - e), (3.0, d_trim)], d_trim), np.zeros(3),
                        10.0))
    if vehicle == "b1":
        sc, res, _ = fly_scenario("nominal")
        md = res.md[0]
        delta = res.telemetry["delta"]
        segments = [(float(t), delta[k]) for k, t in enumerate(res.t)]
        out.append(Case("replay-nominal", "the nominal closed loop's applied deflections and Md replayed from "
                        "Table 2's state", np.asarray(sc.x0, dtype=float), Schedule.build(segments[1:], delta[0]),
                        np.asarray(md, dtype=float), float(res.t[-1])))
    return out


def _model_run(vehicle: str, case: Case, density_scale: float = 1.0, substeps: int = SUBSTEPS) -> Array:
    from runtime.backend.selection import make_plant

    p = np.array(PLANT_PARAM_DEFAULT, dtype=float)
    p[PLANT_PARAM.index("density_scale")] = density_scale
    res = simulate(make_plant(vehicle, "c"), case.x0, case.schedule, case.md, p, case.duration, SAMPLE_S, substeps)
    if not res.ok:
        raise RuntimeError(f"{case.name}: the model's plant stopped: {res.status}")
    return res.x


def _jsbsim_run(vehicle: str, case: Case, dt: float) -> tuple[Array, float]:
    """JSBSim's states at the model's samples, and its density ratio to the model's at the start."""
    js = JSBSimPlant.of(vehicle, None, dt)  # the vehicle file as it reads now, not a committed aircraft gone stale
    n = int(round(case.duration / SAMPLE_S))
    js.start(case.x0, case.schedule.at(0.0), case.md)
    rho_ratio = _density_ratio(js, float(case.x0[IDX["H"]]))
    xs = np.empty((n + 1, case.x0.size))
    xs[0] = js.state()
    for k in range(1, n + 1):
        js.set_inputs(case.schedule.at((k - 1) * SAMPLE_S), case.md)
        js.advance(SAMPLE_S)
        xs[k] = js.state()
    return xs, rho_ratio


def _density_ratio(js: JSBSimPlant, altitude: float) -> float:
    """JSBSim's density over the model's at ``altitude`` [m] (JSBSim at its initial condition)."""
    from runtime.analysis_files import atmosphere

    return float(js.fdm["atmosphere/rho-slugs_ft3"]) * SLUG / FT**3 / atmosphere(altitude).density_kg_m3


def differences(a: Array, b: Array, upto: int | None = None) -> dict[str, float]:
    """The largest |a − b| of each of :data:`QUANTITIES` over the samples up to ``upto`` (angles
    wrapped into ±180°), in the quantity's unit."""
    d = (b - a)[: upto]
    out = {}
    for name, idx, _, scale in QUANTITIES:
        q = d[:, list(idx)]
        if scale == RAD2DEG and idx[0] == IDX["gammaV"]:
            q = (q + math.pi) % (2.0 * math.pi) - math.pi
        out[name] = float(np.max(np.abs(q)) * scale)
    return out


def agreement(vehicle: str = "b1", dt: float = JSBSIM_DT, progress: Callable[[str], None] | None = None,
              only: tuple[str, ...] | None = None) -> dict[str, Any]:
    """Every case of :func:`cases` (or those named in ``only``) in both engines: per case the
    largest differences over the first 10 s and over the whole run, and the terms of the module
    docstring: JSBSim's change at half its step, the model's change at a quarter of its sub-steps,
    and the difference left with the model's density scaled to JSBSim's."""
    rows = []
    for case in cases(vehicle):
        if only is not None and case.name not in only:
            continue
        if progress:
            progress(case.name)
        ours = _model_run(vehicle, case)
        js, rho_ratio = _jsbsim_run(vehicle, case, dt)
        js_half, _ = _jsbsim_run(vehicle, case, dt / 2.0)
        ours_rho = _model_run(vehicle, case, rho_ratio)
        ours_coarse = _model_run(vehicle, case, substeps=SUBSTEPS // 4)
        ten = int(round(10.0 / SAMPLE_S)) + 1
        rows.append({
            "case": case.name, "description": case.description, "duration_s": case.duration,
            "density_ratio": rho_ratio, "final_alpha_deg": float(ours[-1, IDX["alpha"]] * RAD2DEG),
            **{span: {"difference": differences(ours, js, upto), "jsbsim_half_step": differences(js, js_half, upto),
                      "model_quarter_substeps": differences(ours, ours_coarse, upto),
                      "density_matched": differences(ours_rho, js, upto)}
               for span, upto in (("first_10_s", ten), ("whole", None))},
        })
    return {"vehicle": vehicle, "model": {"sample_s": SAMPLE_S, "rk4_substeps": SUBSTEPS, "backend": "c"},
            "jsbsim": {"dt_s": dt, "integrators": "Adams-Bashforth 5 for every state"},
            "quantities": {name: unit for name, _, unit, _ in QUANTITIES}, "aim_deg": AIM_DEG, "cases": rows}


def verdict(row: dict[str, Any]) -> str:
    """Whether a case meets the aim (:data:`AIM_DEG`: attitude within 0.05° over its first 10 s,
    and a held case within 0.5° over 30 s), and where it does not, what the terms say."""
    first = row["first_10_s"]
    att = "attitude (γV, β, α)"
    within = first["difference"][att] <= AIM_DEG[10.0] and (
        not row["case"].startswith("held") or row["whole"]["difference"][att] <= AIM_DEG[30.0])
    if within:
        return "within the aim"
    return (f"over the aim: JSBSim moves by {first['jsbsim_half_step'][att]:.3g}° at half its step (its error at the "
            f"deflections' {'jumps' if row['case'].startswith('replay') else 'jump'}, of first order in its step), "
            f"the model by {first['model_quarter_substeps'][att]:.3g}° at a quarter of its sub-steps; the open loop "
            "amplifies both")


def markdown(res: dict[str, Any]) -> str:
    """The agreement as a Markdown table: per case the largest differences and the terms."""
    att = "attitude (γV, β, α)"
    lines = [
        f"Vehicle {res['vehicle'].upper()}: the model's plant (the generated C, RK4 at "
        f"{res['model']['sample_s'] / res['model']['rk4_substeps'] * 1000:g} ms) against JSBSim "
        f"({res['jsbsim']['integrators']}, step {res['jsbsim']['dt_s'] * 1000:.4g} ms), the same initial state and "
        "deflections. Largest differences; the terms: JSBSim's own change at half its step, the model's at a quarter "
        "of its sub-steps, and the difference left with the model's density matched to JSBSim's.",
        "",
        "| case | length | attitude, 10 s [deg] | attitude, whole [deg] | body rates, whole [deg/s] | altitude, whole "
        "[m] | speed, whole [m/s] | JSBSim at half step, 10 s [deg] | model at ¼ sub-steps, 10 s [deg] | density "
        "matched, 10 s [deg] | verdict |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in res["cases"]:
        f, w = r["first_10_s"], r["whole"]
        lines.append(f"| {r['case']} | {r['duration_s']:g} s | {f['difference'][att]:.3g} | "
                     f"{w['difference'][att]:.3g} | "
                     f"{w['difference']['body rates']:.3g} | {w['difference']['altitude']:.3g} | "
                     f"{w['difference']['speed']:.3g} | {f['jsbsim_half_step'][att]:.3g} | "
                     f"{f['model_quarter_substeps'][att]:.3g} | {f['density_matched'][att]:.3g} | {verdict(r)} |")
    return "\n".join(lines) + "\n"
