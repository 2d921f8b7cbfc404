"""Named CasADi Functions of the plant: what the code generator emits and the runtime calls.

Each builder returns a ``ca.Function`` whose name is its C symbol (prefixed ``hgv_``) and whose
inputs and outputs are named, so that the names reach the generated metadata
(``hgv_<fn>_name_in``) and the runtime can check them at load time. Vectors follow
:mod:`model.layout`; units are SI and radians.
"""

from __future__ import annotations

import casadi as ca

from model import atmosphere, plant
from model.aerodynamics import aero_loads, control_effectiveness, flight_condition
from model.integrators import rk4
from model.layout import NX, PLANT_PARAM
from model.vehicle import Vehicle


def dynamics_function(veh: Vehicle) -> ca.Function:
    """``hgv_dynamics(x, delta, Md, p) -> xdot``: the plant's ẋ (hgv_model.md §2-§5)."""
    x, d, md, p = plant.symbols()
    return ca.Function("hgv_dynamics", [x, d, md, p], [plant.dynamics(veh, x, d, md, p)["xdot"]],
                       ["x", "delta", "Md", "p"], ["xdot"])


def plant_step_function(veh: Vehicle) -> ca.Function:
    """``hgv_plant_step(x, delta, Md, p, h) -> (x_next, ok)``: one RK4 step of h [s], δ and Md held.

    ``ok`` is 1 when every RK4 stage stayed inside the atmosphere model and x_next has no NaN,
    0 otherwise (then x_next is NaN and must not be used).
    """
    x, d, md, p = plant.symbols()
    h = ca.SX.sym("h")
    xs, ds, mds, ps = plant.symbols()
    dyn = plant.dynamics(veh, xs, ds, mds, ps)
    f = ca.Function("hgv_dyn_stage", [xs, ds, mds, ps], [dyn["xdot"], dyn["in_range"]])
    stage_ok: list[ca.SX] = []

    def rhs(z: ca.SX) -> ca.SX:
        xdot, ok_stage = f(z, d, md, p)
        stage_ok.append(ok_stage)
        return xdot

    x_next = rk4(rhs, x, h)
    ok = stage_ok[0] * stage_ok[1] * stage_ok[2] * stage_ok[3]
    for i in range(NX):
        ok = ok * (x_next[i] == x_next[i])  # false only for NaN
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
    """``hgv_kinematics_matrix(attitude) -> N``: N(Ω), Ω = [γV, β, α] (hgv_model.md §3)."""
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
    return atmosphere.atmosphere_function()
