"""The 12-state 6-DOF HGV plant (docs/plant.md §2-§5) and its RK4 step.

State x, deflections δ, disturbance Md and plant parameters p are laid out in
:mod:`model.layout`. The heading state ``sigma`` is the Chinese trajectory deflection angle ψV
(the paper's σ, Table 2): σ > 0 turns the velocity from north toward west, i.e. docs/plant.md's
clockwise heading is −σ. The equations below are docs/plant.md §2 rewritten in that sign.

Translational motion over a spherical Earth (R0, μ), optionally rotating at ωe = p.earth_rate:

    Ḣ = V sinθ
    V̇ = −D/m − g sinθ                                   + ωe² r cosφ (sinθ cosφ − cosθ sinφ cosσ)
    θ̇ = (L cosγV − Z sinγV)/(mV) − (g/V − V/r) cosθ      + [−2ωeV cosφ sinσ + ωe² r cosφ (cosθ cosφ + sinθ cosσ sinφ)]/V
    σ̇ = −(L sinγV + Z cosγV)/(mV cosθ) + (V/r) cosθ sinσ tanφ
                                       + [2ωeV (tanθ cosσ cosφ − sinφ) + ωe² r sinσ sinφ cosφ / cosθ]/V
    λ̇ = −V cosθ sinσ / (r cosφ)
    φ̇ = V cosθ cosσ / r

Rotational kinematics (§3), with ω_rel the body rate relative to the local-level frame A:

    Ω̇ = N(Ω)·ω_rel + f_Ω,   ω_rel = ω − L_BA·ω_A/I,   f_Ω = −N(Ω)·L_BT·ω_T/A
    ω_A/I = [(λ̇+ωe) cosφ, (λ̇+ωe) sinφ, −φ̇] (A = north, up, east)
    ω_T/A = Lz(θ)·[0, σ̇, 0] + [0, 0, θ̇]

Rotational dynamics (§4, principal axes): J ω̇ = M − ω × (Jω), M = M0 + Cδ·sat(δ) + Md.
"""

from __future__ import annotations

import casadi as ca

from model import frames
from model.aerodynamics import aero_loads, control_effectiveness, flight_condition
from model.layout import ATTITUDE, NP, NU, NX, PLANT_PARAM, RATES
from model.vehicle import Vehicle

R_EARTH = 6_371_000.0  # R0 [m]
MU_EARTH = 3.986004418e14  # μ [m³/s²]


def kinematics_matrix(attitude: ca.SX) -> ca.SX:
    """N(Ω) of Ω̇ = N(Ω)ω + f_Ω (docs/plant.md §3; the paper's B1(x1), eq. 32). Singular at β = ±90°."""
    alpha, beta = attitude[2], attitude[1]
    ca_, sa = ca.cos(alpha), ca.sin(alpha)
    # tan β as sin β/cos β: the sine and cosine of β are computed for the frames anyway, and the
    # quotient is cheaper than a call of tan (it may differ from tan in the last bit)
    cb = ca.cos(beta)
    tb = ca.sin(beta) / cb
    return ca.vertcat(
        ca.horzcat(ca_ / cb, -sa / cb, 0),
        ca.horzcat(sa, ca_, 0),
        ca.horzcat(-ca_ * tb, sa * tb, 1),
    )


def attitude_kinematics(attitude: ca.SX, w_rel: ca.SX, theta: ca.SX, theta_dot: ca.SX, sigma_dot: ca.SX) -> ca.SX:
    """Ω̇ = N(Ω)·ω_rel + f_Ω with f_Ω = −N(Ω)·L_BT·ω_T/A (docs/plant.md §3).

    ``w_rel`` is the body rate relative to the ground frame A [rad/s]; θ̇, σ̇ the trajectory
    angle rates, ω_T/A = Lz(θ)·[0, σ̇, 0] + [0, 0, θ̇] (σ = ψV rotates about the ground's up axis).
    """
    n_mat = kinematics_matrix(attitude)
    l_bt = frames.body_from_trajectory(attitude[0], attitude[1], attitude[2])
    w_ta = frames.rot_z(theta) @ ca.vertcat(0, sigma_dot, 0) + ca.vertcat(0, 0, theta_dot)
    return n_mat @ (w_rel - l_bt @ w_ta)


def clip(x: ca.SX, limit: ca.SX | float) -> ca.SX:
    """Element-wise clip of ``x`` to ±``limit``: the one saturation of the model.

    Built from comparisons, not fmin/fmax: C99 fmin/fmax drop a NaN (fmax(NaN, −l) = −l), which
    would turn a NaN command into a full deflection; here a NaN stays NaN and is caught.
    """
    return ca.if_else(x > limit, limit, ca.if_else(x < -limit, -limit, x))


def saturate(delta: ca.SX, limits: tuple[float, float, float]) -> ca.SX:
    """Each deflection clipped to ±its limit [rad] (:func:`clip`, channel by channel)."""
    return ca.vertcat(*(clip(delta[i], limits[i]) for i in range(NU)))


def _params(p: ca.SX) -> dict[str, ca.SX]:
    return {name: p[i] for i, name in enumerate(PLANT_PARAM)}


def dynamics(veh: Vehicle, x: ca.SX, delta: ca.SX, md: ca.SX, p: ca.SX) -> dict[str, ca.SX]:
    """ẋ of the full plant and the intermediate quantities the other functions reuse.

    ``delta`` is the commanded deflection; it is saturated at the vehicle's limits here.
    Returns a dict with ``xdot`` (12), ``delta_applied`` (3), ``mach``, ``qbar``, ``in_range``,
    ``omega_dot`` (3), ``attitude_dot`` (3).
    """
    k = _params(p)
    h, v, theta, sigma, lam, phi = (x[i] for i in range(6))
    gamma_v, beta, alpha = x[6], x[7], x[8]
    w = x[RATES]
    del lam  # longitude does not enter the dynamics of a spherical Earth
    d_sat = saturate(delta, veh.deflection_max)
    fc = flight_condition(h, v, k["density_scale"])
    loads = aero_loads(veh, alpha, beta, w, v, fc, d_sat[1], k)
    mass = veh.mass * k["mass_scale"]
    we = k["earth_rate"]

    r = R_EARTH + h
    g = MU_EARTH / r**2
    cth, sth = ca.cos(theta), ca.sin(theta)
    cs, ss = ca.cos(sigma), ca.sin(sigma)
    cph, sph = ca.cos(phi), ca.sin(phi)
    cg, sg = ca.cos(gamma_v), ca.sin(gamma_v)
    lift, side, drag = loads.lift, loads.side, loads.drag

    h_dot = v * sth
    v_dot = -drag / mass - g * sth + we**2 * r * cph * (sth * cph - cth * sph * cs)
    theta_dot = (
        (lift * cg - side * sg) / (mass * v)
        - (g / v - v / r) * cth
        + (-2.0 * we * v * cph * ss + we**2 * r * cph * (cth * cph + sth * cs * sph)) / v
    )
    sigma_dot = (
        -(lift * sg + side * cg) / (mass * v * cth)
        + (v / r) * cth * ss * (sph / cph)
        + (2.0 * we * v * ((sth / cth) * cs * cph - sph) + we**2 * r * ss * sph * cph / cth) / v
    )
    lam_dot = -v * cth * ss / (r * cph)
    phi_dot = v * cth * cs / r

    l_ba = frames.body_from_ground(theta, sigma, gamma_v, beta, alpha)
    w_ai = ca.vertcat((lam_dot + we) * cph, (lam_dot + we) * sph, -phi_dot)
    attitude_dot = attitude_kinematics(x[ATTITUDE], w - l_ba @ w_ai, theta, theta_dot, sigma_dot)

    j = ca.vertcat(veh.inertia[0] * k["inertia_scale_x"], veh.inertia[1] * k["inertia_scale_y"],
                   veh.inertia[2] * k["inertia_scale_z"])
    moment = loads.m0 + loads.c_delta @ d_sat + md
    omega_dot = (moment - ca.cross(w, j * w)) / j

    xdot = ca.vertcat(h_dot, v_dot, theta_dot, sigma_dot, lam_dot, phi_dot, attitude_dot, omega_dot)
    return {
        "xdot": xdot,
        "delta_applied": d_sat,
        "mach": fc.mach,
        "qbar": fc.qbar,
        "in_range": fc.in_range,
        "attitude_dot": attitude_dot,
        "omega_dot": omega_dot,
    }


def nominal_control_matrix(veh: Vehicle, attitude: ca.SX, altitude: ca.SX, speed: ca.SX, lookup: str = "cells"
                           ) -> ca.SX:
    """B̄(Ω) = J̄⁻¹·C̄δ(Ω) [1/s² per rad] at a flight condition (paper Section 3.1, eq. 32); the tables
    read by ``lookup`` (:data:`model.aerodynamics.LOOKUPS`)."""
    c_delta = control_effectiveness(veh, attitude[2], altitude, speed, lookup)
    j_inv = ca.diag(ca.vertcat(*(1.0 / ji for ji in veh.inertia)))
    return j_inv @ c_delta


def outside_tables(veh: Vehicle, x: ca.SX) -> ca.SX:
    """[Mach outside, α outside] the aerodynamic tables' grid at state ``x`` (1 or 0 each;
    docs/plant.md §7.3: the tables are then read at the clamped edge). Mach from US76 at x's altitude."""
    mach = flight_condition(x[0], x[1]).mach
    alpha = x[8]
    return ca.vertcat(1 - ca.logic_and(mach >= veh.table_mach[0], mach <= veh.table_mach[-1]),
                      1 - ca.logic_and(alpha >= veh.table_alpha[0], alpha <= veh.table_alpha[-1]))


def lumped_uncertainties(veh: Vehicle, x: ca.SX, delta: ca.SX, md: ca.SX, p: ca.SX) -> tuple[ca.SX, ca.SX]:
    """The paper's aggregated uncertainties (eq. 32) of the truth plant at one state.

    d1 = Ω̇ − N(Ω)ω and d2 = ω̇ − B̄(Ω)δ, with δ the applied (saturated) deflection and B̄ the
    nominal control matrix at the state's altitude and speed: what the two NESO groups should
    estimate (eqs. 44-47).
    """
    dyn = dynamics(veh, x, delta, md, p)
    attitude, w = x[ATTITUDE], x[RATES]
    d1 = dyn["attitude_dot"] - kinematics_matrix(attitude) @ w
    d2 = dyn["omega_dot"] - nominal_control_matrix(veh, attitude, x[0], x[1]) @ dyn["delta_applied"]
    return d1, d2


def body_euler_angles(x: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
    """Body (pitch ϑ, yaw ψ, roll γ) [rad] from (θ, σ, γV, β, α) of the state (docs/plant.md §1)."""
    l_ba = frames.body_from_ground(x[2], x[3], x[6], x[7], x[8])
    return frames.euler_from_dcm(l_ba)


def symbols() -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
    """Fresh symbols (x, delta, Md, p) of the plant's inputs."""
    return ca.SX.sym("x", NX), ca.SX.sym("delta", NU), ca.SX.sym("Md", 3), ca.SX.sym("p", NP)
