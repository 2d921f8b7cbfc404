"""The controller flying JSBSim's vehicle: the generated C through the flight-software wrapper
(``runtime/embedded/c/hgv_fsw.c``, the code a flight computer runs) closes the loop on JSBSim's
state every period, beside the same scenario flown on the model's plant.

Per period the wrapper reads JSBSim's attitude, rates, altitude and speed and the scenario's
command, and its deflections are held on JSBSim for the period (the scenario's disturbance moment
with them). The scenario's plant dispersions are JSBSim's (:meth:`JSBSimPlant.of`: the aircraft's
properties, and its file for the mass and inertia). The scenario is flown as the model's closed
loop flies it when it has no sensor noise, no actuator model and no plant ramps (the ideal loop of
the paper's ``nominal`` and ``low-fast`` and of the ``standard`` campaign); other scenarios are
refused by name.

JSBSim's run is recorded as a model run is (:data:`model.layout.CLOSED_LOOP_TELEMETRY`) and its
metrics are folded by the same C (:func:`runtime.sim.closed_loop_run.recorded_result`), so that a
criterion means the same on both plants. JSBSim does not give the paper's lumped uncertainties d1,
d2 (eq. 32) of its own plant: their telemetry is NaN, and the metrics built on them (the NESO's
estimate errors, Theorem 1 in flight) are not defined for a JSBSim run.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from model.layout import ATTITUDE, CLOSED_LOOP_TELEMETRY_SLICES, LOOP_PARAM_DEFAULT, NCLOSED_LOOP_TELEMETRY, NX, RATES
from model.units import RAD2DEG
from model.vehicle import load_vehicle
from runtime.backend.binding import Library
from runtime.errors import HGVError, InputError
from runtime.jsbsim.engine import JSBSimPlant
from runtime.paths import HARNESS, build_dir
from runtime.sim.closed_loop_run import ClosedLoopResult, flight_inputs, recorded_result
from runtime.sim.scenario import Scenario

Array = npt.NDArray[np.float64]

#: JSBSim's step in the closed loop [s]: 24 steps per 20 ms period, AB5 (its attitude converges to
#: 1e-3 deg at this step in the agreement's convergence study; the results page's JSBSim section).
LOOP_DT = 1.0 / 1200.0


def wrapper_library(lib: Library | None = None) -> Path:
    """The flight-software wrapper and ``lib``'s generated C (default the committed B1's) as a shared
    library, compiled once per content in the build folder (:func:`codegen.build.library_entry`: two
    processes that ask at once compile it once)."""
    from codegen import build as cb
    from runtime.paths import GENERATED

    src = GENERATED if lib is None else lib.generated
    return cb.library_entry(src, extra_sources=[HARNESS / "hgv_fsw.c"], include=[HARNESS],
                            cache=build_dir() / "libraries")


def check_flyable(sc: Scenario, dt: float = LOOP_DT) -> None:
    """Refuse a scenario whose loop JSBSim's is not: sensors, actuators, or plant ramps of its own
    (what it has named), the Earth's rotation (the aircraft's planet does not rotate), or a period
    that is not a whole number of JSBSim's steps ``dt`` (the deflections are held for the period);
    and refuse it before anything is flown when JSBSim is not installed
    (:class:`runtime.jsbsim.engine.JSBSimMissing`)."""
    from model.layout import LOOP_PARAM_NAMES, PLANT_PARAM
    from runtime.jsbsim.engine import require_jsbsim

    has = (["sensor noise"] if np.any(sc.noise_sigma) else []) + (["plant ramps"] if sc.plant_ramps else []) + [
        name for name, v, d in zip(LOOP_PARAM_NAMES, sc.loop_params, LOOP_PARAM_DEFAULT) if v != d]
    if has:
        raise InputError(f"scenario {sc.name!r} has sensors, actuators or plant ramps of its own ({', '.join(has)}), "
                         "which the JSBSim loop does not model: give a scenario of the ideal loop (nominal, low-fast)")
    earth = float(sc.plant_params[PLANT_PARAM.index("earth_rate")])
    if earth != 0.0:
        raise InputError(f"scenario {sc.name!r}: plant.earth_rate = {earth!r}: JSBSim's aircraft flies a non-rotating "
                         "planet; give plant.earth_rate 0")
    steps = sc.period / dt
    if abs(steps - round(steps)) > 1e-6 * steps:
        raise InputError(f"scenario {sc.name!r}: controller_params.period_s = {sc.period!r} s is not a whole number "
                         f"of JSBSim's steps ({dt:.6g} s, 1/{1 / dt:.6g} s): give a period of whole steps (0.02, 0.01, "
                         "0.025 s, ...)")
    require_jsbsim()


def fly(sc: Scenario, lib: Library, dt: float = LOOP_DT, plant: JSBSimPlant | None = None,
        after_period: Callable[[int, JSBSimPlant], None] | None = None) -> ClosedLoopResult:
    """``sc`` flown by the wrapper's C on JSBSim (``lib``: the vehicle's generated library, whose C
    the wrapper is built with and whose fold makes the metrics): the result, backend ``"jsbsim"``.
    A JSBSim state that is not finite, or a JSBSim that stops, ends the run there as a plant that
    leaves its model ends a model run; so does a period whose step the wrapper refuses (an input
    outside its ranges: it would hold its last output, which is not the law's), with a warning
    ``wrapper_fault`` naming its code and input mask.

    ``plant``: the JSBSim aircraft to fly (default :meth:`JSBSimPlant.of` the scenario's vehicle and
    plant dispersions, stepped at ``dt``); ``after_period(k, plant)``: called after period k's
    JSBSim steps (to record what JSBSim computed in them)."""
    from runtime.backend import fsw_binding as fsw

    check_flyable(sc, dt if plant is None else plant.dt)
    js = JSBSimPlant.of(sc.vehicle, sc.plant_params, dt) if plant is None else plant
    ctrl = fsw.Controller(wrapper_library(lib))
    veh = load_vehicle(sc.vehicle)
    # the telemetry's ``ok`` and ``aero_outside`` by the model's definitions: the plant's outputs
    # (the atmosphere's range, Mach) at JSBSim's state, and the tables' grid (model.plant.outside_tables)
    outputs = lib["hgv_plant_outputs"]
    mach_grid, alpha_grid = (veh.table_mach[0], veh.table_mach[-1]), (veh.table_alpha[0], veh.table_alpha[-1])
    x0 = np.asarray(sc.x0, dtype=float)
    if ctrl.init(sc.params, x0[ATTITUDE], x0[RATES]) != fsw.OK:
        raise InputError(f"scenario {sc.name!r}: the wrapper refused its parameter table (code {ctrl.status.code})")
    seqs = flight_inputs(sc, lib).sequences
    cmds, mds = np.array(seqs["command"], dtype=float), np.array(seqs["Md"], dtype=float)
    n = sc.steps
    xs = np.full((n + 1, NX), np.nan)
    tel = np.full((n, NCLOSED_LOOP_TELEMETRY), np.nan)
    sl = CLOSED_LOOP_TELEMETRY_SLICES
    js.start(x0, np.zeros(3), mds[:, 0])
    xs[0] = js.state()
    fault: tuple[int, int, int] | None = None
    for k in range(n):
        x = xs[k]
        code = ctrl.step(x[ATTITUDE], x[RATES], x[0:2], cmds[:, k])
        if code != fsw.OK:  # the wrapper refused the period: its held output is not the law's
            fault = (k, code, int(ctrl.status.input_mask))
            break
        delta = np.clip(ctrl.delta, -np.asarray(js.limits), np.asarray(js.limits))
        row = tel[k]
        row[:ctrl.telemetry.size] = ctrl.telemetry
        row[sl["delta"]] = row[sl["delta_actual"]] = delta
        o = outputs(x=x, delta=delta, Md=mds[:, k], p=sc.plant_params)
        mach = float(np.asarray(o["mach"]).ravel()[0])
        row[sl["ok"]] = float(np.asarray(o["in_range"]).ravel()[0])
        row[sl["aero_outside"]] = (float(not mach_grid[0] <= mach <= mach_grid[1]),
                                   float(not alpha_grid[0] <= x[8] <= alpha_grid[1]))
        row[sl["measurement"]] = np.r_[x[ATTITUDE], x[RATES]]
        try:
            js.set_inputs(delta, mds[:, k])
            js.advance(sc.period)
        except HGVError:
            break  # JSBSim stopped: x(k+1) stays NaN, the run left its model in period k
        if after_period is not None:
            after_period(k, js)
        xs[k + 1] = js.state()
        if not np.isfinite(xs[k + 1]).all():
            break
    res = recorded_result(sc, xs, tel, cmds, mds, "jsbsim", lib)
    if fault is not None:
        k, code, mask = fault
        res.warnings.append({"name": "wrapper_fault", "code": code, "input_mask": mask, "first_t_s": k * sc.period,
                             "text": f"the wrapper's step returned code {code} (input mask {mask:#x}) at t = "
                                     f"{k * sc.period:.2f} s: the run ends there"})
    return res


def compare(name: str | Path | Scenario) -> dict[str, Any]:
    """The scenario ``name`` flown by the wrapper on JSBSim and on the model's plant: both results
    and metrics, and per channel the largest attitude difference between the two [deg]."""
    from runtime.run_files import fly_scenario
    from runtime.sim import scenario as scn
    from runtime.sim.metrics import compute

    check_flyable(name if isinstance(name, Scenario) else scn.load(name))  # before the model's flight
    sc, res, metrics = fly_scenario(name)
    assert res.library is not None
    js = fly(sc, res.library)
    n = min(len(res.t), len(js.t))
    diff = np.abs(js.x[:n, ATTITUDE] - res.x[:n, ATTITUDE]) * RAD2DEG
    return {"scenario": sc.name, "samples": n, "period_s": sc.period, "model": res, "jsbsim": js,
            "metrics_model": metrics, "metrics_jsbsim": compute(js),
            "attitude_difference_deg": diff.max(axis=0).tolist(),
            "final_error_jsbsim_deg": ((js.x[n - 1, ATTITUDE] - js.command[n - 1]) * RAD2DEG).tolist(),
            "final_error_model_deg": ((res.x[n - 1, ATTITUDE] - res.command[n - 1]) * RAD2DEG).tolist()}
