"""The NESO-assisted backstepping variable-structure attitude controller (paper Section 3).

Model knowledge (Section 3.1): a1 = a2 = 0, B1 = N(Ω), B2 = B̄(Ω) = J̄⁻¹·C̄δ(Ω) at the measured
flight condition; everything else is the aggregated uncertainties d1, d2 that the observers
estimate. One discrete step at period T, with explicit state, in this order:

1. observation errors x̃1 = z1 − Ω, x̃2 = z3 − ω of the two NESO groups (eqs. 44-45);
2. the sliding-window test (eqs. 50-51): a channel is *trusted* when the peak of its last N
   absolute errors (the present one included) is below its threshold and ``use_neso`` = 1; then
   K = K_small and d̂ = the NESO estimate (eq. 52), else K = K_large and d̂ = 0. The peak of the
   last N values is below Th exactly when each of them is, i.e. when the run of consecutive
   samples below Th that ends now is at least N long: the state keeps that run length per
   channel (6 numbers) instead of the N values themselves, an exact equivalent with O(1) work;
3. reference x1r, ẋ1r from the command filter (Han's tracking differentiator);
4. e1 = Ω − x1r, ideal pseudo-control x2c = N⁻¹(−K1·e1 + ẋ1r − d̂1) (eq. 48);
5. x2r, ẋ2r from the pseudo-control filter (eqs. 36-37), corrected error ē1 = e1 − γ1 (eq. 38),
   e2 = ω − x2r;
6. control u = B̄⁻¹(−Nᵀ·ē1 + ẋ2r − K2·e2 − d̂2) (eq. 49), saturated at the vehicle's limits;
7. state updates over T: the filter with command x1c, the pseudo-control filter with x2c held,
   γ1 exactly (linear, inputs held), and the observers with the sampled measurements and the
   *applied* (saturated) deflection.

Discretisation (each stable at the default T = 0.02 s): the tracking differentiator is Han's
discrete one (step T, filter factor h0); the pseudo-control filter and the observers use
classical RK4 with sub-steps (:data:`PF_SUBSTEPS`, :data:`model.neso.NESO_SUBSTEPS`): the
stiffest observer mode (|λ| ≈ 70 rad/s) gives |hλ| ≈ 0.35 per sub-step; γ1 is integrated exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from model import controller_params as cp
from model.integrators import rk4
from model.layout import CONTROLLER_STATE_SLICES
from model.neso import neso_step
from model.plant import clip, kinematics_matrix, nominal_control_matrix, saturate
from model.vehicle import Vehicle

PF_SUBSTEPS = 2
#: Where the run-length counters saturate (far beyond any window length).
RUN_CAP = 1e9


def _param(p: ca.SX, name: str) -> ca.SX:
    return p[cp.slice_of(name)]


def fhan(x1: ca.SX, x2: ca.SX, r: ca.SX, h0: ca.SX) -> ca.SX:
    """Han's time-optimal synthesis function fhan(x1, x2, r, h0) (Han 2009, eq. 28), element-wise.

    |fhan| ≤ r: the acceleration of the tracking differentiator never exceeds r.
    """
    d = r * h0**2
    a0 = h0 * x2
    y = x1 + a0
    a1 = ca.sqrt(d * (d + 8.0 * ca.fabs(y)))
    a2 = a0 + ca.sign(y) * (a1 - d) / 2.0
    sy = (ca.sign(y + d) - ca.sign(y - d)) / 2.0
    a = (a0 + y - a2) * sy + a2
    sa = (ca.sign(a + d) - ca.sign(a - d)) / 2.0
    return -r * (a / d - ca.sign(a)) * sa - r * ca.sign(a)


def td_step(x: ca.SX, v: ca.SX, command: ca.SX, r: ca.SX, h0: ca.SX, h: ca.SX) -> tuple[ca.SX, ca.SX]:
    """One step of Han's discrete tracking differentiator: the command filter of Fig. 4."""
    return x + h * v, v + h * fhan(x - command, v, r, h0)


def pseudo_filter_rhs(q1: ca.SX, q2: ca.SX, x2c: ca.SX, zeta: ca.SX, omega: ca.SX, rate: ca.SX, amp: ca.SX
                      ) -> tuple[ca.SX, ca.SX]:
    """Eq. (36): q̇1 = q2, q̇2 = 2ζω·[SR(ω/(2ζ)·(SM(x2c) − q1)) − q2]."""
    desired_rate = clip(omega / (2.0 * zeta) * (clip(x2c, amp) - q1), rate)
    return q2, 2.0 * zeta * omega * (desired_rate - q2)


def pseudo_filter_step(q1: ca.SX, q2: ca.SX, x2c: ca.SX, zeta: ca.SX, omega: ca.SX, rate: ca.SX, amp: ca.SX,
                       h: ca.SX, substeps: int = PF_SUBSTEPS) -> tuple[ca.SX, ca.SX]:
    """Eq. (36) over h with x2c held: RK4 with ``substeps`` sub-steps."""
    q = ca.vertcat(q1, q2)

    def rhs(qq: ca.SX) -> ca.SX:
        return ca.vertcat(*pseudo_filter_rhs(qq[:3], qq[3:], x2c, zeta, omega, rate, amp))

    q = rk4(rhs, q, h, substeps)
    return q[:3], q[3:]


def gamma_step(gamma: ca.SX, k1: ca.SX, forcing: ca.SX, h: ca.SX) -> ca.SX:
    """Eq. (38), γ̇1 = −K1·γ1 + f with f = N·(x2r − x2c) held: exact, γ' = e^(−K1 h)γ + (1 − e^(−K1 h))/K1·f."""
    e = ca.exp(-k1 * h)
    return e * gamma + (1.0 - e) / k1 * forcing


def kinematics_matrix_inverse(attitude: ca.SX) -> ca.SX:
    """N(Ω)⁻¹ in closed form: the columns are the rate axes of γV, β, α in body axes (docs/plant.md §3)."""
    alpha, beta = attitude[2], attitude[1]
    ca_, sa, cb, sb = ca.cos(alpha), ca.sin(alpha), ca.cos(beta), ca.sin(beta)
    return ca.vertcat(ca.horzcat(ca_ * cb, sa, 0), ca.horzcat(-sa * cb, ca_, 0), ca.horzcat(sb, 0, 1))


def inv3(m: ca.SX) -> ca.SX:
    """Inverse of a 3×3 matrix by its adjugate (B̄ is block-diagonal 2+1; the zeros fold away)."""
    c = [[m[(i + 1) % 3, (j + 1) % 3] * m[(i + 2) % 3, (j + 2) % 3]
          - m[(i + 1) % 3, (j + 2) % 3] * m[(i + 2) % 3, (j + 1) % 3] for j in range(3)] for i in range(3)]
    det = m[0, 0] * c[0][0] + m[0, 1] * c[0][1] + m[0, 2] * c[0][2]
    return ca.vertcat(*(ca.horzcat(*(c[j][i] / det for j in range(3))) for i in range(3)))


@dataclass
class StepResult:
    """One controller period: the saturated deflection [rad], the next state, the telemetry."""

    delta: ca.SX
    state_next: ca.SX
    telemetry: ca.SX


def controller_step(veh: Vehicle, attitude: ca.SX, rates: ca.SX, flight: ca.SX, command: ca.SX, s: ca.SX,
                    p: ca.SX) -> StepResult:
    """One controller period (see the module docstring for the order and the equations)."""
    h = _param(p, "period")[0]
    st = {n: s[sl] for n, sl in CONTROLLER_STATE_SLICES.items()}
    # 1-2. observation errors, sliding window, modes (eqs. 50-52)
    obs = ca.vertcat(st["z1"] - attitude, st["z3"] - rates)
    thresholds = ca.vertcat(_param(p, "th1"), _param(p, "th2"))
    # |x̃| < Th is false for a NaN error: a NaN resets the run, it never earns trust
    below = ca.if_else(ca.fabs(obs) < thresholds, ca.fmin(st["below"] + 1.0, RUN_CAP), 0.0)
    use = _param(p, "use_neso")[0]
    trusted = ca.if_else(use > 0.5, ca.if_else(below >= _param(p, "window")[0], 1.0, 0.0), 0.0)
    t1, t2 = trusted[:3], trusted[3:]
    k1 = ca.if_else(t1 > 0.5, _param(p, "k1_small"), _param(p, "k1_large"))
    k2 = ca.if_else(t2 > 0.5, _param(p, "k2_small"), _param(p, "k2_large"))
    d1_used = ca.if_else(t1 > 0.5, st["z2"], 0.0)
    d2_used = ca.if_else(t2 > 0.5, st["z4"], 0.0)
    # 3-4. reference and ideal pseudo-control (eq. 48)
    x1r, x1r_dot = st["td_x"], st["td_v"]
    e1 = attitude - x1r
    n_mat = kinematics_matrix(attitude)
    x2c = kinematics_matrix_inverse(attitude) @ (-k1 * e1 + x1r_dot - d1_used)
    # 5. pseudo-control filter output, corrected errors (eqs. 37-38)
    x2r, x2r_dot = st["pf_q1"], st["pf_q2"]
    e1_corr = e1 - st["gamma1"]
    e2 = rates - x2r
    # 6. control law (eq. 49), saturated
    b_nom = nominal_control_matrix(veh, attitude, flight[0], flight[1])
    u_cmd = inv3(b_nom) @ (-n_mat.T @ e1_corr + x2r_dot - k2 * e2 - d2_used)
    u = saturate(u_cmd, veh.deflection_max)
    # 7. updates over the period
    td_x, td_v = td_step(x1r, x1r_dot, command, _param(p, "cmd_accel"), _param(p, "cmd_h0")[0], h)
    q1, q2 = pseudo_filter_step(x2r, x2r_dot, x2c, _param(p, "pf_zeta"), _param(p, "pf_omega"),
                                _param(p, "pf_rate"), _param(p, "pf_amp"), h)
    gamma = gamma_step(st["gamma1"], k1, n_mat @ (x2r - x2c), h)
    z12 = neso_step(ca.vertcat(st["z1"], st["z2"]), attitude, n_mat @ rates, _param(p, "neso1"), h)
    z34 = neso_step(ca.vertcat(st["z3"], st["z4"]), rates, b_nom @ u, _param(p, "neso2"), h)
    s_next = ca.vertcat(td_x, td_v, q1, q2, gamma, z12, z34, below)
    tel = ca.vertcat(x1r, x1r_dot, x2c, x2r, x2r_dot, st["z2"], st["z4"], d1_used, d2_used, trusted,
                     e1, e1_corr, e2, st["gamma1"], obs, u_cmd, k1, k2)
    return StepResult(u, s_next, tel)


def initial_state(attitude: ca.SX, rates: ca.SX) -> ca.SX:
    """The state a run starts from: filters at the measured attitude/rates, estimates of d zero,
    no run of trusted samples yet, so the first N samples use the large gains."""
    z3 = ca.SX.zeros(3)
    return ca.vertcat(attitude, z3, rates, z3, z3, attitude, z3, rates, z3, ca.SX.zeros(6))
