"""The model's interface: every named CasADi Function, the generated list, and the input ranges.

This is the one module that turns the model's expressions into ``ca.Function`` objects. Each
generated Function's name is its C symbol (prefixed ``hgv_``) and its inputs and outputs are named,
so that the names reach the generated metadata (``hgv_<fn>_name_in``) and the runtime can check
them at load time. :func:`generated_functions` is the list ``codegen`` emits, in order; the other
builders are evaluated by the runtime with CasADi's own VM (Theorem 1's checker, the observer's
error-bound simulation). Vectors follow :mod:`model.layout`; units are SI and radians.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import casadi as ca

from model import actuator_sensor as act
from model import atmosphere, invariant, lyapunov, plant, reference, run_summary
from model import controller as ctl
from model import controller_params as cp
from model.aerodynamics import aero_loads, control_effectiveness, flight_condition
from model.integrators import rk4, rk4_linear_inputs
from model.layout import (
    ATTITUDE,
    LOOP_STATE_SLICES,
    NCLOSED_LOOP_TELEMETRY,
    NCONTROLLER_STATE,
    NLOOP_PARAM,
    NLOOP_STATE,
    NNOISE,
    NP,
    NREFERENCE_STATE,
    NRUN_SUMMARY,
    NRUN_SUMMARY_SETTING,
    NX,
    PLANT_PARAM,
    RATES,
)
from model.neso import NESO_PARAM, error_dynamics, fal, neso_step
from model.vehicle import Vehicle

#: The top of the atmosphere model (US76, geometric) [m]: above it, and below 0, the plant is undefined.
Z_TOP = atmosphere.Z_TOP

#: Where the plant model holds (the plant step's ``ok``, the runtime's named diagnosis): (condition,
#: state index, lo, hi, closed). Beside these, every state must be finite. Outside them the
#: equations stop meaning anything: the atmosphere is undefined, the flight-path and sideslip
#: kinematics (docs/plant.md §2-§4) divide by cos θ, cos φ and cos β, and V ≤ 0 turns Mach and q̄ around.
STATE_LIMITS: tuple[tuple[str, int, float, float, bool], ...] = (
    (f"altitude H inside the atmosphere model (0 <= H <= {atmosphere.Z_TOP:.0f} m)", 0, 0.0, atmosphere.Z_TOP, True),
    ("speed V > 0 m/s", 1, 0.0, math.inf, False),
    ("|theta| < 90 deg (flight-path angle)", 2, -0.5 * math.pi, 0.5 * math.pi, False),
    ("|phi| < 90 deg (latitude)", 5, -0.5 * math.pi, 0.5 * math.pi, False),
    ("|beta| < 90 deg (sideslip)", 7, -0.5 * math.pi, 0.5 * math.pi, False),
)


def state_valid(x: ca.SX) -> ca.SX:
    """1 when the plant state ``x`` is finite and meets every :data:`STATE_LIMITS` condition, else 0."""
    ok = ca.SX(1.0)
    for i in range(NX):
        ok = ok * ((x[i] - x[i]) == 0)  # false for NaN and ±inf
    for _, i, lo, hi, closed in STATE_LIMITS:
        ok = ok * (ca.logic_and(x[i] >= lo, x[i] <= hi) if closed else ca.logic_and(x[i] > lo, x[i] < hi))
    return ok


#: The controller's discrete realisations (:data:`model.controller.FORMS`); the first is generated.
FORMS = ctl.FORMS
#: RK4 steps of the plant per controller period in the closed loop. One: against four, the plant's
#: integration moves the nominal run and its four single changes by at most 1.1e-4 deg in attitude and
#: 0.009 deg in deflection, below the controller realisation's own distance to the continuous-time
#: reference (6e-4 deg, 0.016 deg): ``python -m runtime.sim.substep_study``, docs/closed-loop.md.
PLANT_SUBSTEPS = 1
#: Periods of the closed loop per call of ``hgv_closed_loop_run`` (30 s at 0.02 s).
RUN_STEPS = 1500
#: Periods per block of the whole-run functions (a divisor of RUN_STEPS; :func:`_block`).
SUMMARY_BLOCK = 100
#: The whole-run functions' inputs given per period (a column each).
PER_PERIOD = ("command", "Md", "p", "noise")


# ---- the plant ----------------------------------------------------------------------------
def dynamics_function(veh: Vehicle) -> ca.Function:
    """``hgv_dynamics(x, delta, Md, p) -> xdot``: the plant's ẋ (docs/plant.md §2-§5)."""
    x, d, md, p = plant.symbols()
    return ca.Function("hgv_dynamics", [x, d, md, p], [plant.dynamics(veh, x, d, md, p)["xdot"]],
                       ["x", "delta", "Md", "p"], ["xdot"])


def _dyn_stage(veh: Vehicle) -> ca.Function:
    """``hgv_dyn_stage(x, delta, Md, p) -> (xdot, in_range)``: one RK4 stage of the plant, called by
    the plant step and the closed loop's period (a called Function keeps the generated code small)."""
    xs, ds, mds, ps = plant.symbols()
    dyn = plant.dynamics(veh, xs, ds, mds, ps)
    return ca.Function("hgv_dyn_stage", [xs, ds, mds, ps], [dyn["xdot"], dyn["in_range"]])


def plant_step_function(veh: Vehicle) -> ca.Function:
    """``hgv_plant_step(x, delta, Md, p, h) -> (x_next, ok)``: one RK4 step of h [s], δ and Md held.

    ``ok`` is 1 when every RK4 stage stayed inside the atmosphere model and x_next is finite and
    inside :data:`STATE_LIMITS`, 0 otherwise (then x_next must not be used).
    """
    x, d, md, p = plant.symbols()
    h = ca.SX.sym("h")
    f = _dyn_stage(veh)
    stage_ok: list[ca.SX] = []

    def rhs(z: ca.SX) -> ca.SX:
        xdot, ok_stage = f(z, d, md, p)
        stage_ok.append(ok_stage)
        return xdot

    x_next = rk4(rhs, x, h)
    ok = stage_ok[0] * stage_ok[1] * stage_ok[2] * stage_ok[3] * state_valid(x_next)
    return ca.Function("hgv_plant_step", [x, d, md, p, h], [x_next, ok],
                       ["x", "delta", "Md", "p", "h"], ["x_next", "ok"])


def plant_outputs_function(veh: Vehicle) -> ca.Function:
    """``hgv_plant_outputs(x, delta, Md, p) -> (delta_applied, mach, qbar, euler, d1, d2, in_range)``.

    What a simulation logs at each sample: the saturated deflection [rad], Mach, dynamic pressure
    [Pa], body (pitch, yaw, roll) [rad], the true lumped uncertainties d1, d2 (eq. 32) and the
    atmosphere-range flag.
    """
    x, d, md, p = plant.symbols()
    dyn = plant.dynamics(veh, x, d, md, p)
    d1, d2 = plant.lumped_uncertainties(veh, x, d, md, p)
    euler = ca.vertcat(*plant.body_euler_angles(x))
    return ca.Function(
        "hgv_plant_outputs",
        [x, d, md, p],
        [dyn["delta_applied"], dyn["mach"], dyn["qbar"], euler, d1, d2, dyn["in_range"]],
        ["x", "delta", "Md", "p"],
        ["delta_applied", "mach", "qbar", "euler", "d1", "d2", "in_range"],
    )


def aero_function(veh: Vehicle) -> ca.Function:
    """``hgv_aero(x, delta, p) -> (forces, moment_free, C_delta)``.

    forces = [D, L, Z] [N] in the velocity frame; moment_free = M0 [N·m] (body moments at
    δ = 0) and C_delta = Cδ [N·m/rad] of the truth plant, so that M = M0 + Cδ·sat(δ) (§5).
    """
    x, d, _, p = plant.symbols()
    k = {name: p[i] for i, name in enumerate(PLANT_PARAM)}
    d_sat = plant.saturate(d, veh.deflection_max)
    fc = flight_condition(x[0], x[1], k["density_scale"])
    loads = aero_loads(veh, x[8], x[7], x[9:12], x[1], fc, d_sat[1], k)
    return ca.Function("hgv_aero", [x, d, p],
                       [ca.vertcat(loads.drag, loads.lift, loads.side), loads.m0, loads.c_delta],
                       ["x", "delta", "p"], ["forces", "moment_free", "C_delta"])


def kinematics_matrix_function() -> ca.Function:
    """``hgv_kinematics_matrix(attitude) -> N``: N(Ω), Ω = [γV, β, α] (docs/plant.md §3)."""
    att = ca.SX.sym("attitude", 3)
    return ca.Function("hgv_kinematics_matrix", [att], [plant.kinematics_matrix(att)], ["attitude"], ["N"])


def control_effectiveness_function(veh: Vehicle) -> ca.Function:
    """``hgv_control_effectiveness(attitude, altitude, speed) -> C_delta``: nominal Cδ(Ω) [N·m/rad]."""
    att, h, v = ca.SX.sym("attitude", 3), ca.SX.sym("altitude"), ca.SX.sym("speed")
    return ca.Function("hgv_control_effectiveness", [att, h, v], [control_effectiveness(veh, att[2], h, v)],
                       ["attitude", "altitude", "speed"], ["C_delta"])


def control_matrix_function(veh: Vehicle) -> ca.Function:
    """``hgv_control_matrix(attitude, altitude, speed) -> B``: B̄(Ω) = J̄⁻¹C̄δ(Ω) (Section 3.1)."""
    att, h, v = ca.SX.sym("attitude", 3), ca.SX.sym("altitude"), ca.SX.sym("speed")
    return ca.Function("hgv_control_matrix", [att, h, v], [plant.nominal_control_matrix(veh, att, h, v)],
                       ["attitude", "altitude", "speed"], ["B"])


def uncertainty_function(veh: Vehicle) -> ca.Function:
    """``hgv_uncertainty(x, delta, Md, p) -> (d1, d2)``: the true lumped uncertainties of eq. (32)."""
    x, d, md, p = plant.symbols()
    d1, d2 = plant.lumped_uncertainties(veh, x, d, md, p)
    return ca.Function("hgv_uncertainty", [x, d, md, p], [d1, d2], ["x", "delta", "Md", "p"], ["d1", "d2"])


def euler_angles_function() -> ca.Function:
    """``hgv_euler_angles(x) -> euler``: body [pitch ϑ, yaw ψ, roll γ] [rad] of the state."""
    x = ca.SX.sym("x", NX)
    return ca.Function("hgv_euler_angles", [x], [ca.vertcat(*plant.body_euler_angles(x))], ["x"], ["euler"])


def atmosphere_function() -> ca.Function:
    """``hgv_atmosphere(altitude) -> (temperature, pressure, density, speed_of_sound, in_range)``."""
    z = ca.SX.sym("altitude")
    t, p, rho, a, ok = atmosphere.us76(z)
    return ca.Function(
        "hgv_atmosphere",
        [z],
        [t, p, rho, a, ok],
        ["altitude"],
        ["temperature", "pressure", "density", "speed_of_sound", "in_range"],
    )


# ---- the observer ---------------------------------------------------------------------------
def neso_step_function(n: int = 3) -> ca.Function:
    """``hgv_neso_step(z, y, known, param, h) -> z_next``: one step of an n-channel NESO group.

    z = [z1; z2] (2n), y and known (n), param = [β1, β2, a, δ], h [s]. d̂ = z_next[n:] (eqs. 46-47).
    """
    z, y, known = ca.SX.sym("z", 2 * n), ca.SX.sym("y", n), ca.SX.sym("known", n)
    param, h = ca.SX.sym("param", len(NESO_PARAM)), ca.SX.sym("h")
    return ca.Function("hgv_neso_step", [z, y, known, param, h], [neso_step(z, y, known, param, h)],
                       ["z", "y", "known", "param", "h"], ["z_next"])


# ---- the controller ---------------------------------------------------------------------------
def param_check_function() -> ca.Function:
    """``hgv_param_check(param) -> (code, met)``: code 0 when every condition holds, else the
    position + 1 of the first one violated; ``met`` has one 0/1 flag per condition."""
    p = ca.SX.sym("param", cp.NPARAM)
    met = ca.vertcat(*(ca.if_else(c.predicate(p), 1.0, 0.0) for c in cp.CONDITIONS))
    code = ca.SX(0.0)
    for k in reversed(range(len(cp.CONDITIONS))):
        code = ca.if_else(met[k] < 0.5, float(k + 1), code)
    return ca.Function("hgv_param_check", [p], [code, met], ["param"], ["code", "met"])


#: Valid ranges of the flight-software inputs (the wrapper's fault detection): (name, lo, hi).
INPUTS: tuple[tuple[str, float, float], ...] = (
    ("attitude.gammaV", -4 * math.pi, 4 * math.pi),
    ("attitude.beta", -0.5 * math.pi + 1e-6, 0.5 * math.pi - 1e-6),
    ("attitude.alpha", -0.5 * math.pi + 1e-6, 0.5 * math.pi - 1e-6),
    ("rates.wx1", -20.0, 20.0),
    ("rates.wy1", -20.0, 20.0),
    ("rates.wz1", -20.0, 20.0),
    ("flight.altitude", 0.0, 85_999.0),
    ("flight.speed", 1.0, 10_000.0),
    ("command.gammaV", -4 * math.pi, 4 * math.pi),
    ("command.beta", -0.5 * math.pi + 1e-6, 0.5 * math.pi - 1e-6),
    ("command.alpha", -0.5 * math.pi + 1e-6, 0.5 * math.pi - 1e-6),
)


def _range_mask(vals: ca.SX) -> ca.SX:
    """Bit i set when vals[i] is NaN, infinite or outside the range of input i of :data:`INPUTS`."""
    mask = ca.SX(0.0)
    for i in range(vals.numel()):
        _, lo, hi = INPUTS[i]
        mask = mask + ca.if_else(ca.logic_and(vals[i] >= lo, vals[i] <= hi), 0.0, float(2**i))
    return mask


def input_check_function() -> ca.Function:
    """``hgv_input_check(attitude, rates, flight, command) -> mask``: bit i set when input i of
    :data:`INPUTS` is NaN, infinite or outside its range (0: every input valid)."""
    a, w, f, c = ca.SX.sym("attitude", 3), ca.SX.sym("rates", 3), ca.SX.sym("flight", 2), ca.SX.sym("command", 3)
    return ca.Function("hgv_input_check", [a, w, f, c], [_range_mask(ca.vertcat(a, w, f, c))],
                       ["attitude", "rates", "flight", "command"], ["mask"])


def init_check_function() -> ca.Function:
    """``hgv_init_check(attitude, rates) -> mask``: the inputs of ``hgv_controller_init`` checked as
    strictly as a step's (the same ranges, bits 0-5 of :data:`INPUTS`; 0: both valid)."""
    a, w = ca.SX.sym("attitude", 3), ca.SX.sym("rates", 3)
    return ca.Function("hgv_init_check", [a, w], [_range_mask(ca.vertcat(a, w))], ["attitude", "rates"], ["mask"])


def controller_symbols() -> dict[str, ca.SX]:
    """Fresh symbols of the controller step's inputs, by name, in the order of its signature."""
    return {
        "attitude": ca.SX.sym("attitude", 3),
        "rates": ca.SX.sym("rates", 3),
        "flight": ca.SX.sym("flight", 2),
        "command": ca.SX.sym("command", 3),
        "state": ca.SX.sym("state", NCONTROLLER_STATE),
        "param": ca.SX.sym("param", cp.NPARAM),
    }


def controller_step_function(veh: Vehicle, form: str = "delay_free") -> ca.Function:
    """``hgv_controller_step(attitude, rates, flight, command, state, param) -> (delta, state_next, telemetry)``.

    attitude Ω = [γV, β, α] [rad], rates ω [rad/s], flight = [altitude m, speed m/s], command
    x1c [rad]; telemetry laid out as :data:`model.layout.CONTROLLER_TELEMETRY`; ``form`` one of
    :data:`model.controller.FORMS` (only the default is generated).
    """
    sy = controller_symbols()
    r = ctl.controller_step(veh, sy["attitude"], sy["rates"], sy["flight"], sy["command"], sy["state"], sy["param"],
                            form)
    return ca.Function("hgv_controller_step", list(sy.values()), [r.delta, r.state_next, r.telemetry],
                       list(sy), ["delta", "state_next", "telemetry"])


def controller_init_function() -> ca.Function:
    """``hgv_controller_init(attitude, rates) -> state``: the state to start a run from."""
    a, w = ca.SX.sym("attitude", 3), ca.SX.sym("rates", 3)
    return ca.Function("hgv_controller_init", [a, w], [ctl.initial_state(a, w)], ["attitude", "rates"], ["state"])


# ---- the closed loop ----------------------------------------------------------------------------
def loop_period_function(veh: Vehicle, substeps: int = PLANT_SUBSTEPS) -> ca.Function:
    """``hgv_loop_period(x, delta_actual, delta_cmd, Md, p, loop, T) -> (x_next, delta_actual_next, ok)``.

    The plant and its actuators over one period T [s], the command δc and Md held: ``substeps``
    classical RK4 steps of the plant, each with the deflection held at the actuators' exact mean
    over that step (:func:`model.actuator_sensor.lag_over`), the actuators' state carried by their
    exact solution. Holding the mean keeps the step's integral of the deflection exact, so the
    run converges to the ideal actuator's as τ → 0 and is stable for every τ. With every actuator
    ideal (τ = R = 0) the plant sees δc saturated throughout and the x part is, operation for
    operation, :func:`plant_step_function`'s RK4 with δ held. ``ok`` as that function's, over
    every stage of every sub-step.
    """
    x0, da0 = ca.SX.sym("x", NX), ca.SX.sym("delta_actual", 3)
    dc, md = ca.SX.sym("delta_cmd", 3), ca.SX.sym("Md", 3)
    pp, u, period = ca.SX.sym("p", NP), ca.SX.sym("loop", NLOOP_PARAM), ca.SX.sym("T")
    f = _dyn_stage(veh)
    dt = act.target(dc, u, veh.deflection_max)
    ok = ca.SX(1.0)
    x, da = x0, da0
    h = period / substeps
    for _ in range(substeps):
        mean, da_end = act.lag_over(da, dt, u, h)
        held = act.applied(mean, dt, u)

        def rhs(z: ca.SX, held: ca.SX = held) -> ca.SX:
            nonlocal ok
            xdot, ok_stage = f(z, held, md, pp)
            ok = ok * ok_stage
            return xdot

        x = rk4(rhs, x, h)
        ok = ok * state_valid(x)
        da = da_end
    da_next = act.applied(da, dt, u)  # an ideal channel ends the period at its target
    return ca.Function("hgv_loop_period", [x0, da0, dc, md, pp, u, period],
                       [x, da_next, ok],
                       ["x", "delta_actual", "delta_cmd", "Md", "p", "loop", "T"],
                       ["x_next", "delta_actual_next", "ok"])


def closed_loop_step_function(veh: Vehicle, form: str = "delay_free",
                              substeps: int = PLANT_SUBSTEPS) -> ca.Function:
    """``hgv_closed_loop_step(x, loop_state, state, command, Md, param, p, loop, noise)
    -> (x_next, loop_state_next, state_next, telemetry)``.

    One period of the closed loop: the sensors' measurement y = [Ω, ω] + bias + noise (or the
    previous period's, with the transport delay on), altitude and speed exact as the flight
    condition; the controller on it; then the plant and its actuators over the period
    (:func:`loop_period_function`). ``loop_state`` is laid out as :data:`model.layout.LOOP_STATE`,
    ``loop`` as :data:`model.layout.LOOP_PARAM`, ``noise`` [6] is this period's sensor noise. The
    telemetry (:data:`model.layout.CLOSED_LOOP_TELEMETRY`) adds the true lumped uncertainties d1, d2
    at the sample (eq. 32) beside the estimates. With the loop's defaults and zero noise this is
    the ideal loop of the paper. ``form``: the controller's realisation (:data:`model.controller.FORMS`;
    the default is generated); ``substeps``: the plant's RK4 steps per period (the generated loop's:
    :data:`PLANT_SUBSTEPS`).
    """
    x = ca.SX.sym("x", NX)
    ls = ca.SX.sym("loop_state", NLOOP_STATE)
    s = ca.SX.sym("state", NCONTROLLER_STATE)
    cmd = ca.SX.sym("command", 3)
    md = ca.SX.sym("Md", 3)
    prm = ca.SX.sym("param", cp.NPARAM)
    pp = ca.SX.sym("p", NP)
    u = ca.SX.sym("loop", NLOOP_PARAM)
    noise = ca.SX.sym("noise", NNOISE)
    da, y_delayed = ls[LOOP_STATE_SLICES["delta_actual"]], ls[LOOP_STATE_SLICES["y_delayed"]]
    y = act.measurement(ca.vertcat(x[ATTITUDE], x[RATES]), noise, u)
    y_seen = act.seen(y, y_delayed, u)
    r = ctl.controller_step(veh, y_seen[:3], y_seen[3:], ca.vertcat(x[0], x[1]), cmd, s, prm, form)
    d_applied = act.applied(da, act.target(r.delta, u, veh.deflection_max), u)  # at the sample
    d1, d2 = plant.lumped_uncertainties(veh, x, d_applied, md, pp)
    period = prm[cp.slice_of("period")][0]
    xn, da_next, ok = loop_period_function(veh, substeps)(x, da, r.delta, md, pp, u, period)
    tel = ca.vertcat(r.telemetry, r.delta, d1, d2, ok, plant.outside_tables(veh, x), d_applied, y_seen)
    return ca.Function("hgv_closed_loop_step", [x, ls, s, cmd, md, prm, pp, u, noise],
                       [xn, ca.vertcat(da_next, y), r.state_next, tel],
                       ["x", "loop_state", "state", "command", "Md", "param", "p", "loop", "noise"],
                       ["x_next", "loop_state_next", "state_next", "telemetry"])


@functools.cache
def loop_init_function() -> ca.Function:
    """``loop_init(x0, loop) -> loop_state``: the actuators at zero deflection and the delayed
    measurement at the initial state's (its bias included, no noise)."""
    x0, u = ca.SX.sym("x0", NX), ca.SX.sym("loop", NLOOP_PARAM)
    y0 = act.measurement(ca.vertcat(x0[ATTITUDE], x0[RATES]), ca.SX.zeros(NNOISE), u)
    return ca.Function("loop_init", [x0, u], [ca.vertcat(ca.SX.zeros(3), y0)], ["x0", "loop"], ["loop_state"])


def _unrolled(f: ca.Function, n: int, carried: list[ca.MX], ins: list[ca.MX], per: frozenset[int],
              keep: tuple[int, ...], width: int = 1) -> tuple[list[ca.MX], list[ca.MX]]:
    """``n`` calls of ``f`` chained, as MX: its first ``len(carried)`` inputs carried from each
    call's first outputs to the next; the other inputs ``ins`` given ``width`` columns per call
    (those whose index among ``f``'s inputs is in ``per``) or the same every call. Returns the
    carried values after the last call and, for each output index in ``keep``, every call's value
    side by side.

    The calls and their order are a CasADi ``mapaccum``'s, so are the values, bit for bit. Unlike
    a ``mapaccum``, the chain returns no carried value of an earlier call (a ``mapaccum`` returns
    every call's, and its generated code copies each one out) and copies no shared input (a
    ``mapaccum`` maps every input, so a shared one is first repeated ``n`` times)."""
    na = len(carried)
    cols = {j: ca.horzsplit(v, width) for j, v in enumerate(ins) if na + j in per}
    kept: list[list[ca.MX]] = [[] for _ in keep]
    for k in range(n):
        out = f(*carried, *(cols[j][k] if j in cols else v for j, v in enumerate(ins)))
        carried = list(out[:na])
        for i, o in enumerate(keep):
            kept[i].append(out[o])
    return carried, [ca.horzcat(*v) for v in kept]


#: The inputs of one period of the whole-run functions, in the closed-loop step's order, with the
#: summary's carried reductions (``summary``) and the fold's settings (``setting``): (name, rows).
_BLOCK_INPUTS = (("x", NX), ("loop_state", NLOOP_STATE), ("state", NCONTROLLER_STATE), ("summary", NRUN_SUMMARY),
                 ("command", 3), ("Md", 3), ("param", cp.NPARAM), ("p", NP), ("loop", NLOOP_PARAM),
                 ("noise", NNOISE), ("setting", NRUN_SUMMARY_SETTING))
#: The last (step, fold block) of :func:`_fold_block`: the summary and the flight built from one step
#: get the same Function object, which the code generator then emits once.
_FOLD_BLOCK: list[tuple[ca.Function, ca.Function]] = []


def _block(step: ca.Function, fold: bool) -> ca.Function:
    """:data:`SUMMARY_BLOCK` periods of the closed-loop ``step``, chained (:func:`_unrolled`); with
    ``fold``, then the summary's update (:func:`model.run_summary.update_function`) over the block's
    samples, chained. ``hgv_closed_loop_run_block(x, loop_state, state, command, Md, param, p, loop,
    noise) -> (x_next, loop_state_next, state_next, telemetry_history, x_history)``; with ``fold``
    ``hgv_closed_loop_fold_block``, with ``summary`` after ``state``, ``setting`` last, and
    ``summary_next`` after ``state_next``, ``series_history`` last.

    The fold runs after the block's periods, not inside each: its code then stays in the
    instruction cache over 100 samples, while the step's (larger than that cache) streams through
    it once per period either way. The operations and their order are the same, so the values are
    the same, bit for bit."""
    inputs = [(nm, rows) for nm, rows in _BLOCK_INPUTS if fold or nm not in ("summary", "setting")]
    sym = {nm: ca.MX.sym(nm, rows, SUMMARY_BLOCK if nm in PER_PERIOD else 1) for nm, rows in inputs}
    per = frozenset(i for i in range(step.n_in()) if step.name_in(i) in PER_PERIOD)
    shared = [sym[nm] for nm in step.name_in()[3:]]
    x = sym["x"]
    ends, (tel, xs) = _unrolled(step, SUMMARY_BLOCK, [x, sym["loop_state"], sym["state"]], shared, per, (3, 0))
    names_out = ["x_next", "loop_state_next", "state_next", "telemetry_history", "x_history"]
    if not fold:
        return ca.Function("hgv_closed_loop_run_block", list(sym.values()), [*ends, tel, xs], list(sym), names_out)
    upd = run_summary.update_function()
    x_at = ca.horzcat(x, xs[:, :SUMMARY_BLOCK - 1])  # each sample's state at its start
    upd_per = frozenset(range(1, 5))  # x, x_next, telemetry, command: a column per sample
    (acc,), (series,) = _unrolled(upd, SUMMARY_BLOCK, [sym["summary"]], [x_at, xs, tel, sym["command"], sym["setting"]],
                                  upd_per, (1,))
    names_out.insert(3, "summary_next")
    return ca.Function("hgv_closed_loop_fold_block", list(sym.values()), [*ends, acc, tel, xs, series], list(sym),
                       [*names_out, "series_history"])


def _fold_block(step: ca.Function) -> ca.Function:
    """:func:`_block` with the fold, once per ``step``: the summary and the flight share it (one copy
    in the generated C), each leaving the other's histories unused."""
    if not (_FOLD_BLOCK and _FOLD_BLOCK[0][0] is step):
        _FOLD_BLOCK[:] = [(step, _block(step, True))]
    return _FOLD_BLOCK[0][1]


def _whole_run(block: ca.Function, n: int, n_carried: int, keep: tuple[int, ...],
               outer_names: list[str]) -> tuple[list[ca.MX], list[ca.MX], list[ca.MX]]:
    """``n`` periods as ``n / SUMMARY_BLOCK`` chained calls of ``block`` (:func:`_block`: its first
    ``n_carried`` inputs carried, those named in :data:`PER_PERIOD` given a block of columns).
    Returns the run's input symbols (named ``outer_names``), the carried values after its last
    block and the ``keep`` outputs of every block side by side.

    In blocks, because the periods' outputs wait in the work memory until their function returns
    them: a block's 100 periods' telemetry is 65 kB, which stays in the cache; one chain of all
    1,500 periods would hold 1 MB. The run's functions return the largest history first: CasADi's
    generated code writes a function's outputs in their order, the first one block by block as each
    block returns, the others from the work memory after the last block. With the telemetry first,
    the run and the flight need 0.3 MB of work instead of 1.1 MB (``sz_w`` in MANIFEST.json)."""
    if n % SUMMARY_BLOCK:
        raise ValueError(f"n must be a multiple of {SUMMARY_BLOCK}, got {n}")
    per = frozenset(i for i in range(block.n_in()) if block.name_in(i) in PER_PERIOD)
    outer = [ca.MX.sym(nm, block.size1_in(i), n if i in per else 1) for i, nm in enumerate(outer_names)]
    last, run = _unrolled(block, n // SUMMARY_BLOCK, outer[:n_carried], outer[n_carried:], per, keep, SUMMARY_BLOCK)
    return outer, last, run


def closed_loop_run_function(step: ca.Function, n: int = RUN_STEPS) -> ca.Function:
    """``hgv_closed_loop_run(x0, loop_state0, state0, command[3×n], Md[3×n], param, p[·×n], loop,
    noise[6×n]) -> (telemetry[·×n], x[12×n], loop_state_final, state_final)``.

    ``n`` periods of ``step`` in one call (:func:`_whole_run`), with per-period commands,
    disturbance moments, plant parameters (so that a campaign can ramp or oscillate any of them)
    and sensor noise; column k of ``x`` is the plant state after period k (column k of telemetry
    is at its start). The telemetry comes first (see :func:`_whole_run`).
    """
    names = ["x0", "loop_state0", "state0", "command", "Md", "param", "p", "loop", "noise"]
    ins, (_, ls, ss), (tel, xs) = _whole_run(_block(step, False), n, 3, (3, 4), names)
    return ca.Function("hgv_closed_loop_run", ins, [tel, xs, ls, ss], names,
                       ["telemetry", "x", "loop_state_final", "state_final"])


def closed_loop_summary_function(step: ca.Function, n: int = RUN_STEPS, histories: bool = False) -> ca.Function:
    """``hgv_closed_loop_summary(x0, loop_state0, state0, summary0, command[3×n], Md[3×n], param,
    p[·×n], loop, noise[6×n], setting) -> (series[7×n], x_final, loop_state_final, state_final,
    summary)``.

    The whole run of :func:`closed_loop_run_function` with its reductions folded in, block by
    block (:func:`_block`, :func:`model.run_summary.update`): it returns the summary
    (:data:`model.layout.RUN_SUMMARY`) and the :data:`model.layout.RUN_SERIES` per sample instead
    of the state and telemetry histories, so that a campaign run reads a few kilobytes, not a
    megabyte. ``summary0`` is :data:`RUN_SUMMARY_INITIAL` for a run's first call, the previous
    call's ``summary`` after.

    ``histories``: ``hgv_closed_loop_flight`` instead, the same inputs and ``-> (telemetry[·×n],
    x[12×n], loop_state_final, state_final, summary)``: the recorded run of
    :func:`closed_loop_run_function` and its summary in one call (what a flight with its metrics
    needs: no second pass over the histories). Each returns its per-period history first (see
    :func:`_whole_run`).
    """
    name = "hgv_closed_loop_flight" if histories else "hgv_closed_loop_summary"
    names = ["x0", "loop_state0", "state0", "summary0", "command", "Md", "param", "p", "loop", "noise", "setting"]
    # the flight keeps every period's telemetry and state, the summary its series
    ins, (xl, ls, ss, acc), kept = _whole_run(_fold_block(step), n, 4, (4, 5) if histories else (6,), names)
    if histories:
        return ca.Function(name, ins, [kept[0], kept[1], ls, ss, acc], names,
                           ["telemetry", "x", "loop_state_final", "state_final", "summary"])
    return ca.Function(name, ins, [kept[0], xl, ls, ss, acc], names,
                       ["series", "x_final", "loop_state_final", "state_final", "summary"])


#: The summary before a run's first period (:func:`model.run_summary.initial`).
RUN_SUMMARY_INITIAL = tuple(run_summary.initial())


@functools.lru_cache(maxsize=8)
def recorded_summary_function(n: int, name: str = "recorded_summary") -> ca.Function:
    """``recorded_summary(summary0, x[12×n], x_next[12×n], telemetry[·×n], command[3×n], setting)
    -> (summary, series[7×n])``: the reductions of :func:`closed_loop_summary_function` folded over
    ``n`` recorded samples (a run of any backend). Generated as ``hgv_recorded_summary`` (n =
    :data:`RUN_STEPS`), so that a recorded run's metrics cost a C call; CasADi evaluates the same
    Function for the ``casadi`` backend. In blocks of :data:`SUMMARY_BLOCK` samples when ``n`` is a
    multiple of it, for the reason :func:`closed_loop_summary_function` gives (same values)."""
    upd = run_summary.update_function()
    names_in, names_out = ["summary0", "x", "x_next", "telemetry", "command", "setting"], ["summary", "series"]

    def folded(m: int, fn: ca.Function, fname: str) -> ca.Function:
        a0 = ca.MX.sym("summary0", NRUN_SUMMARY)
        k = m * (SUMMARY_BLOCK if fn is not upd else 1)
        x, xn = ca.MX.sym("x", NX, k), ca.MX.sym("x_next", NX, k)
        tel, cmd = ca.MX.sym("telemetry", NCLOSED_LOOP_TELEMETRY, k), ca.MX.sym("command", 3, k)
        st = ca.MX.sym("setting", NRUN_SUMMARY_SETTING)
        accs, series = fn.mapaccum(f"{fname}_acc", m, 1)(a0, x, xn, tel, cmd, ca.repmat(st, 1, m))
        return ca.Function(fname, [a0, x, xn, tel, cmd, st], [accs[:, m - 1], series], names_in, names_out)

    if n % SUMMARY_BLOCK or n == SUMMARY_BLOCK:
        return folded(n, upd, name)
    return folded(n // SUMMARY_BLOCK, folded(SUMMARY_BLOCK, upd, f"{name}_block"), name)

# ---- the continuous-time reference (evaluated by the runtime, not generated) ------------------------
def reference_period_function(veh: Vehicle, substeps: int) -> ca.Function:
    """``reference_period(x, state, command, Md, param, p) -> (x_next, state_next, delta, telemetry)``.

    One period T of the continuous-time reference (:mod:`model.reference`): the law sampled at
    t(k), then the joint ODE over T with ``substeps`` classical RK4 steps, δ held. ``state`` is laid
    out as :data:`model.layout.REFERENCE_STATE`, telemetry as :data:`model.layout.CONTROLLER_TELEMETRY`.
    """
    if not (isinstance(substeps, int) and substeps >= 1):
        raise ValueError(f"substeps must be an integer >= 1, got {substeps!r}")
    xs, ss = ca.SX.sym("x", NX), ca.SX.sym("state", NREFERENCE_STATE)
    cs, prs = ca.SX.sym("command", 3), ca.SX.sym("param", cp.NPARAM)
    smp = reference.sample(veh, reference.joint_state(xs, ss), ss, cs, prs)
    hd = smp.held
    law = ca.Function("reference_sample", [xs, ss, cs, prs],
                      [hd.delta, hd.trusted1, hd.x1r, hd.x1r_dot, smp.state_next, smp.telemetry])
    xj, t0, hs = ca.SX.sym("X", reference.NJOINT), ca.SX.sym("t0"), ca.SX.sym("hs")
    held = reference.Held(*(ca.SX.sym(n, 3) for n in ("delta", "trusted1", "x1r", "x1r_dot")))
    md, pp = ca.SX.sym("Md", 3), ca.SX.sym("p", NP)

    def f(z: ca.SX, tau: float) -> ca.SX:
        return reference.joint_rhs(veh, z, t0 + tau * hs, held, md, prs, pp)

    step = ca.Function("reference_rk4", [xj, t0, hs, held.delta, held.trusted1, held.x1r, held.x1r_dot, md, prs, pp],
                       [rk4_linear_inputs(f, xj, hs)])
    x, s = ca.MX.sym("x", NX), ca.MX.sym("state", NREFERENCE_STATE)
    cmd, mdm, prm, ppm = ca.MX.sym("command", 3), ca.MX.sym("Md", 3), ca.MX.sym("param", cp.NPARAM), ca.MX.sym("p", NP)
    delta, t1, x1r, x1r_dot, s_next, tel = law(x, s, cmd, prm)
    h = prm[cp.OFFSET["period"]] / substeps
    z = reference.joint_state(x, s)
    for j in range(substeps):
        z = step(z, j * h, h, delta, t1, x1r, x1r_dot, mdm, prm, ppm)
    return ca.Function("reference_period", [x, s, cmd, mdm, prm, ppm],
                       [z[:NX], reference.state_after(s_next, z), delta, tel],
                       ["x", "state", "command", "Md", "param", "p"], ["x_next", "state_next", "delta", "telemetry"])


def reference_init_function() -> ca.Function:
    """``reference_init(attitude, rates) -> state``: the reference's start, the realisation's first blocks."""
    a, w = ca.SX.sym("attitude", 3), ca.SX.sym("rates", 3)
    return ca.Function("reference_init", [a, w], [ctl.initial_state(a, w)[:NREFERENCE_STATE]],
                       ["attitude", "rates"], ["state"])


# ---- Theorem 1 (evaluated by the checker, not generated) -------------------------------------------
def dvdt_function(region: str, branch: str | None = None) -> ca.Function:
    """``dV(x1t, x2t, d_dot, p) -> dVdt`` of a region, with fal substituted (branch or full)."""
    r, sym = lyapunov.REGION[region], lyapunov.SYM
    expr = ca.substitute(r.dVdt, sym.phi, lyapunov.fal_value(branch))
    return ca.Function(f"dV_{region}", [sym.x1, sym.x2, sym.d_dot, sym.p], [expr], ["x1t", "x2t", "d_dot", "p"],
                       ["dVdt"])


def constraint_function(region: str) -> ca.Function:
    """``g(x1t, x2t, p) -> g`` of a region's constraints (membership: g > 0 / ≥ 0 as flagged)."""
    r, sym = lyapunov.REGION[region], lyapunov.SYM
    return ca.Function(f"g_{region}", [sym.x1, sym.x2, sym.p], [ca.vertcat(*(g for g, _ in r.constraints))])


@dataclass(frozen=True)
class RegionInfo:
    """What the checker needs to know of a region of eq. (13), as plain data."""

    description: str
    constraint_text: tuple[str, ...]
    strict: tuple[bool, ...]  # per constraint: g > 0 (True) or g >= 0 (False)


#: The regions of eq. (13) whose Lyapunov conditions Theorem 1 states.
REGIONS = lyapunov.REGIONS


def region_info(region: str) -> RegionInfo:
    """The description, constraint texts and strictness of ``region`` (G1..G4)."""
    r = lyapunov.REGION[region]
    return RegionInfo(r.description, r.constraint_text, tuple(s for _, s in r.constraints))


def dvdt_coefficient_function(region: str) -> ca.Function:
    """``coef(p) -> [c0, c_x1, c_x2, c_ddot, c_phi]`` of dVj/dt, verified affine (eq. 12 into Vj)."""
    return lyapunov.affine_coefficients(lyapunov.REGION[region].dVdt)[0]


def constraint_coefficient_functions(region: str) -> list[ca.Function]:
    """Per constraint of ``region``, ``coef(p) -> [e0, e_x1, e_x2, e_ddot, e_phi]`` (affine, verified)."""
    return [lyapunov.affine_coefficients(g)[0] for g, _ in lyapunov.REGION[region].constraints]


def error_bound_step_function(strategy: str) -> ca.Function:
    """``err_step(x, p, h) -> x_next``: one RK4 step of eq. (12) under an adversarial ḋ = ±dv.

    x = [x̃1, x̃2], p = [β1, β2, a, δ, dv]; ``strategy`` "static" pushes with ḋ = −dv·sgn(x̃1),
    "resonant" with ḋ = −dv·sgn(dx̃1/dt) (the sign of x̃2 − β1·x̃1).
    """
    if strategy not in ("static", "resonant"):
        raise ValueError(f"strategy must be 'static' or 'resonant', got {strategy!r}")
    x = ca.SX.sym("x", 2)
    p = ca.SX.sym("p", 5)  # beta1, beta2, a, delta, dv
    h = ca.SX.sym("h")
    b1, b2, a, dl, dv = (p[i] for i in range(5))

    def rhs(z: ca.SX) -> ca.SX:
        x1dot_free = z[1] - b1 * z[0]
        push = ca.sign(z[0]) if strategy == "static" else ca.sign(x1dot_free)
        d1, d2 = error_dynamics(z[0], z[1], -dv * push, b1, b2, fal(z[0], a, dl))
        return ca.vertcat(d1, d2)

    return ca.Function("err_step", [x, p, h], [rk4(rhs, x, h)])


def invariant_candidate_function() -> ca.Function:
    """``inv_V(e1, v, q, p) -> V``: the smooth Lyapunov candidate of :mod:`model.invariant` in
    (x̃1, v = x̃2 − β1·x̃1) (q = [ε, k, λ], p = [β1, β2, a, δ])."""
    e1, v, q, p = ca.SX.sym("e1"), ca.SX.sym("v"), ca.SX.sym("q", 3), ca.SX.sym("p", invariant.NP)
    return ca.Function("inv_V", [e1, v, q, p], [invariant.candidate(e1, v, q, p)], ["e1", "v", "q", "p"], ["V"])


def invariant_rate_function() -> ca.Function:
    """``inv_dV(e1, v, d_dot, n, q, p) -> dVdt``: the candidate's derivative along eq. (12) with the
    measurement error n (:func:`model.invariant.candidate_rate`), in (x̃1, v)."""
    e1, v, w, n = (ca.SX.sym(k) for k in ("e1", "v", "d_dot", "n"))
    q, p = ca.SX.sym("q", 3), ca.SX.sym("p", invariant.NP)
    return ca.Function("inv_dV", [e1, v, w, n, q, p], [invariant.candidate_rate(e1, v, w, n, q, p)],
                       ["e1", "v", "d_dot", "n", "q", "p"], ["dVdt"])


def sampled_error_map_function(substeps: int) -> ca.Function:
    """``err_map(e1, v, sigma, jump, n0, n1, p, period) -> [e1, v]``: one period of the generated
    observer in its errors (x̃1, v = x̃2 − β1·x̃1), ``substeps`` RK4 sub-steps
    (:func:`model.invariant.sampled_error_map`)."""
    e1, v, sg, jp, n0, n1, per = (ca.SX.sym(k) for k in ("e1", "v", "sigma", "jump", "n0", "n1", "period"))
    p = ca.SX.sym("p", invariant.NP)
    out = invariant.sampled_error_map(e1, v, sg, jp, n0, n1, p, per, substeps)
    return ca.Function(f"err_map_{substeps}", [e1, v, sg, jp, n0, n1, p, per], [out[0], out[1]],
                       ["e1", "v", "sigma", "jump", "n0", "n1", "p", "period"], ["e1_next", "v_next"])


def invariant_rate_with_gradient_function() -> ca.Function:
    """``inv_dV_grad(e1, v, d_dot, n, q, p) -> [dVdt, grad]``: dV/dt and its gradient in (e1, v, d_dot, n)
    (for a mean-value enclosure)."""
    e1, v, w, n = (ca.SX.sym(k) for k in ("e1", "v", "d_dot", "n"))
    q, p = ca.SX.sym("q", 3), ca.SX.sym("p", invariant.NP)
    val = invariant.candidate_rate(e1, v, w, n, q, p)
    return ca.Function("inv_dV_grad", [e1, v, w, n, q, p], [val, ca.jacobian(val, ca.vertcat(e1, v, w, n))],
                       ["e1", "v", "d_dot", "n", "q", "p"], ["dVdt", "grad"])


def sampled_level_function(substeps: int) -> ca.Function:
    """``inv_VF(e1, v, sigma, jump, n0, n1, q, p, period) -> [V, grad]``: the candidate V at the end of one
    period of the sampled observer (:func:`model.invariant.sampled_error_map`) and its gradient in
    (e1, v, sigma, jump, n0, n1)."""
    e1, v, sg, jp, n0, n1, per = (ca.SX.sym(k) for k in ("e1", "v", "sigma", "jump", "n0", "n1", "period"))
    q, p = ca.SX.sym("q", 3), ca.SX.sym("p", invariant.NP)
    nxt = invariant.sampled_error_map(e1, v, sg, jp, n0, n1, p, per, substeps)
    val = invariant.candidate(nxt[0], nxt[1], q, p)
    return ca.Function(f"inv_VF_{substeps}", [e1, v, sg, jp, n0, n1, q, p, per],
                       [val, ca.jacobian(val, ca.vertcat(e1, v, sg, jp, n0, n1))],
                       ["e1", "v", "sigma", "jump", "n0", "n1", "q", "p", "period"], ["V", "grad"])


def sampled_worst_jump_function(substeps: int) -> ca.Function:
    """``inv_VJ(e1, v, sigma, n0, n1, q, p, period, dv) -> [V, grad]``: the largest V at the end of one
    sampled period over the disturbance's jump (:func:`model.invariant.sampled_worst_jump_level`) and
    its gradient in (e1, v, sigma, n0, n1)."""
    e1, v, sg, n0, n1, per, dv = (ca.SX.sym(k) for k in ("e1", "v", "sigma", "n0", "n1", "period", "dv"))
    q, p = ca.SX.sym("q", 3), ca.SX.sym("p", invariant.NP)
    val = invariant.sampled_worst_jump_level(e1, v, sg, n0, n1, q, p, per, substeps, dv)
    return ca.Function(f"inv_VJ_{substeps}", [e1, v, sg, n0, n1, q, p, per, dv],
                       [val, ca.jacobian(val, ca.vertcat(e1, v, sg, n0, n1))],
                       ["e1", "v", "sigma", "n0", "n1", "q", "p", "period", "dv"], ["V", "grad"])


# ---- the generated list -------------------------------------------------------------------------
def generated_functions(veh: Vehicle) -> list[ca.Function]:
    """Every SX Function ``codegen`` emits into ``generated/hgv.c``, in the file's order.

    The registry appends the whole-run function, built by :func:`closed_loop_run_function` from
    the (CSE'd) closed-loop step.
    """
    return [
        atmosphere_function(),
        kinematics_matrix_function(),
        euler_angles_function(),
        aero_function(veh),
        control_effectiveness_function(veh),
        control_matrix_function(veh),
        dynamics_function(veh),
        uncertainty_function(veh),
        plant_outputs_function(veh),
        plant_step_function(veh),
        neso_step_function(3),
        param_check_function(),
        input_check_function(),
        init_check_function(),
        controller_init_function(),
        controller_step_function(veh),
        closed_loop_step_function(veh),
    ]
