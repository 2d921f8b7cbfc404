"""The continuous-time reference closed loop: the paper's setting, the yardstick of any realisation.

The plant (docs/plant.md) and the controller's continuous parts, the two NESO groups (eqs. 44-45),
the pseudo-control filter (eq. 36) and γ1 (eq. 38), form one ODE in the joint state

    X = [x (12), z = [z1, z2, z3, z4] (12), q = [x2r, ẋ2r] (6), γ1 (3)],

in which the observers see the measurement Ω(t), ω(t) and the flight condition continuously.
What is discrete by nature stays discrete at the period T: Han's tracking differentiator (its
x1r linear between samples, x1r(t) = x1r(k) + (t − t(k))·ẋ1r(k), exactly what its step implies),
the sliding-window test and the modes, and the control law of eq. (49), sampled at t(k) from the
joint state, its saturated deflection held over the period. Between samples x2c(t) of eq. (48)
is evaluated continuously with the modes (K1, the trusted d̂1) of sample k.

:func:`sample` is the law at t(k); :func:`joint_rhs` is Ẋ between samples; the interface
integrates it with a fine fixed-step RK4 whose own convergence the runtime checks by halving.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TypeVar

import casadi as ca

from model import controller as ctl
from model import controller_params as cp
from model.layout import NX, REFERENCE_STATE_SLICES
from model.neso import neso_rhs
from model.plant import dynamics, kinematics_matrix, nominal_control_matrix
from model.vehicle import Vehicle

Sym = TypeVar("Sym", ca.SX, ca.MX)

#: The joint continuous state: (name, size), concatenated in this order.
JOINT: tuple[tuple[str, int], ...] = (("x", NX), ("z", 12), ("q", 6), ("gamma1", 3))
NJOINT = sum(size for _, size in JOINT)


@dataclass
class Held:
    """What the law of sample k holds over the period: the applied deflection [rad], the group-1
    modes (1 trusted: K1 small, d̂1 = z2), the reference x1r(k) [rad] and ẋ1r(k) [rad/s]."""

    delta: ca.SX
    trusted1: ca.SX
    x1r: ca.SX
    x1r_dot: ca.SX


@dataclass
class Sample:
    """The law at t(k): what it holds, the next discrete state, the telemetry of the step."""

    held: Held
    state_next: ca.SX  # the reference state (REFERENCE_STATE) with the discrete parts stepped
    telemetry: ca.SX  # CONTROLLER_TELEMETRY


def joint_state(x: Sym, s: Sym) -> Sym:
    """X from the plant state and the reference controller state (REFERENCE_STATE)."""
    sl = REFERENCE_STATE_SLICES
    return ca.vertcat(x, s[sl["z1"].start:sl["z4"].stop], s[sl["pf_q1"]], s[sl["pf_q2"]], s[sl["gamma1"]])


def split_joint(xj: Sym) -> tuple[Sym, Sym, Sym, Sym]:
    """(x, z, q, γ1) of a joint state X."""
    return xj[:NX], xj[NX:NX + 12], xj[NX + 12:NX + 18], xj[NX + 18:NX + 21]


def state_after(s: Sym, xj: Sym) -> Sym:
    """The reference state at t(k+1): the discrete parts of ``s`` (already stepped by
    :func:`sample`) with the continuous parts taken from the integrated joint state X(t(k+1))."""
    sl = REFERENCE_STATE_SLICES
    _, z, q, gamma = split_joint(xj)
    return ca.vertcat(s[sl["td_x"]], s[sl["td_v"]], q, gamma, z, s[sl["below"]])


def sample(veh: Vehicle, xj: ca.SX, s: ca.SX, command: ca.SX, p: ca.SX) -> Sample:
    """The discrete parts and the control law at t(k) on the joint state X (eqs. 44-52, 49)."""
    sl = REFERENCE_STATE_SLICES
    x, z, q, gamma = split_joint(xj)
    attitude, rates = x[6:9], x[9:12]
    x1r, x1r_dot = s[sl["td_x"]], s[sl["td_v"]]
    o = ctl.outer_loop(attitude, rates, z, s[sl["below"]], x1r, x1r_dot, p)
    n_mat = kinematics_matrix(attitude)
    b_nom = nominal_control_matrix(veh, attitude, x[0], x[1])
    e1_corr = o.e1 - gamma
    u_cmd, u, e2 = ctl.control_law(veh, n_mat, b_nom, rates, e1_corr, q[:3], q[3:], o.k2, o.d2_used)
    td_x, td_v = ctl.command_filter_step(veh, x1r, x1r_dot, command, u_cmd, p)
    s_next = ca.vertcat(td_x, td_v, s[sl["pf_q1"].start:sl["z4"].stop], o.below)
    tel = ctl.telemetry(o, x1r, x1r_dot, q[:3], q[3:], z, e1_corr, e2, gamma, u_cmd)
    return Sample(Held(u, o.trusted[:3], x1r, x1r_dot), s_next, tel)


def joint_rhs(veh: Vehicle, xj: ca.SX, elapsed: ca.SX, held: Held, md: ca.SX, p: ca.SX, pp: ca.SX) -> ca.SX:
    """Ẋ at ``elapsed`` seconds after t(k): the plant with δ and Md held, the observers on the
    continuous measurement, the pseudo-control filter on x2c(t), γ1 (eqs. 36, 38, 44-45, 48)."""
    x, z, q, gamma = split_joint(xj)
    attitude, rates = x[6:9], x[9:12]
    xdot = dynamics(veh, x, held.delta, md, pp)["xdot"]
    n_mat = kinematics_matrix(attitude)
    b_nom = nominal_control_matrix(veh, attitude, x[0], x[1])
    nb1, nb2 = p[cp.slice_of("neso1")], p[cp.slice_of("neso2")]
    dz1, dz2 = neso_rhs(z[0:3], z[3:6], attitude, n_mat @ rates, nb1[0], nb1[1], nb1[2], nb1[3])
    dz3, dz4 = neso_rhs(z[6:9], z[9:12], rates, b_nom @ held.delta, nb2[0], nb2[1], nb2[2], nb2[3])
    x1r = held.x1r + elapsed * held.x1r_dot
    k1, d1_used = ctl.mode_values(held.trusted1, z[3:6], p, "k1")
    x2c = ctl.pseudo_control(attitude, attitude - x1r, held.x1r_dot, k1, d1_used)
    pf = [p[cp.slice_of(k)] for k in ("pf_zeta", "pf_omega", "pf_rate", "pf_amp")]
    dq1, dq2 = ctl.pseudo_filter_rhs(q[:3], q[3:], x2c, *pf)
    dgamma = ctl.gamma_rhs(gamma, k1, q[:3], x2c, n_mat)
    return ca.vertcat(xdot, dz1, dz2, dz3, dz4, dq1, dq2, dgamma)
