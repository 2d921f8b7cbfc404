"""The NESO-assisted backstepping variable-structure attitude controller (paper Section 3).

Model knowledge (Section 3.1): a1 = a2 = 0, B1 = N(Ω), B2 = B̄(Ω) = J̄⁻¹·C̄δ(Ω) at the measured
flight condition; everything else is the aggregated uncertainties d1, d2 that the observers
estimate. The paper designs the observers (eqs. 44-45), the pseudo-control filter (eq. 36) and γ1
(eq. 38) in continuous time; the command filter (Han's tracking differentiator) and the
sliding-window test (eqs. 50-51) are discrete by nature. One controller period T, explicit state.

The default realisation, ``"delay_free"``, at sample k with the measurement y(k) = [Ω(k), ω(k)]:

1. the two NESO groups are brought from t(k−1) to t(k): RK4 (sub-steps
   :data:`model.controller_params.SUBSTEPS`) with the measurement and the known parts N(Ω)·ω and
   B̄·δ linear between their values at k−1 (kept in the state) and at k, where δ is the deflection
   actually applied over that period (saturated), so the estimates z(k) have seen y(k);
2. observation errors x̃1 = z1 − Ω, x̃2 = z3 − ω at k (eqs. 44-45);
3. the sliding-window test (eqs. 50-51): a channel is *trusted* when the peak of its last N
   absolute errors (the present one included) is below its threshold and ``use_neso`` = 1; then
   K = K_small and d̂ = the NESO estimate (eq. 52), else K = K_large and d̂ = 0. The peak of the
   last N values is below Th exactly when each of them is, i.e. when the run of consecutive
   samples below Th that ends now is at least N long: the state keeps that run length per
   channel (6 numbers) instead of the N values themselves, an exact equivalent with O(1) work;
4. reference x1r, ẋ1r from the command filter (Han's discrete tracking differentiator);
5. e1 = Ω − x1r, ideal pseudo-control x2c(k) = N⁻¹(−K1·e1 + ẋ1r − d̂1) (eq. 48);
6. the pseudo-control filter (eq. 36) brought from t(k−1) to t(k) with x2c linear over the
   period (RK4), so x2r(k), ẋ2r(k) lag x2c only by the filter's own
   dynamics; then γ1 (eq. 38) over the same period, exactly (linear, its forcing N·(x2r − x2c)
   linear too). Over that period the modes, K1 and ẋ1r of sample k−1 held, so the end value of
   x2c is eq. (48) at t(k) with them (the left limit), and x2c(k) with the modes of k takes over
   from t(k) on: a mode switch is a jump at the sample, as in the continuous-time reference, not
   a ramp over the period before it. ē1 = e1 − γ1, e2 = ω − x2r;
7. control u = B̄⁻¹(−Nᵀ·ē1 + ẋ2r − K2·e2 − d̂2) (eq. 49), saturated at the vehicle's limits;
8. the command filter steps with x1c(k); the state keeps y(k), the known parts, the applied
   δ(k), x2c(k), γ1's forcing, ẋ1r(k) and the group-1 modes for the next period.

On the first step after :func:`initial_state` (``started`` = 0) nothing is brought forward:
there is no past period yet. The alternative ``"predictor"`` realisation (the project's first)
uses at k what was integrated over the previous period with y(k−1), x2c(k−1) and the forcing
held, so d̂, the observation errors and x2r are one period old when u(k) is computed; it is kept
for comparison (``python -m runtime realisation``), not generated. docs/controller.md gives the
order, the reasons and the measured difference of both against the continuous-time reference
(:mod:`model.reference`).

Stability: the parameter check (:data:`model.controller_params.CONDITIONS`) refuses any vector
whose stiffest mode would make an RK4 sub-step leave |hλ| ≤ 2; at T = 0.02 s the defaults give
0.42 (group 1, one sub-step), 0.68 (group 2, two) and 0.20 (the filter, one).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from model import controller_params as cp
from model.integrators import rk4_linear_inputs
from model.layout import CONTROLLER_STATE_SLICES
from model.neso import neso_step
from model.plant import clip, kinematics_matrix, nominal_control_matrix, saturate
from model.vehicle import Vehicle

N1, N2 = cp.SUBSTEPS["neso1"], cp.SUBSTEPS["neso2"]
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


def td_step(x: ca.SX, v: ca.SX, command: ca.SX, r: ca.SX, h0: ca.SX, h: ca.SX,
            governor: tuple[ca.SX, ca.SX] | None = None, relief: ca.SX | None = None) -> tuple[ca.SX, ca.SX]:
    """One step of Han's discrete tracking differentiator: the command filter of Fig. 4.

    ``governor`` (optional): (w in [0, 1], a floor speed v0 ≥ 0 [rad/s]). While |ẋ1r| > v0 the
    acceleration is a = (1 − w)·fhan − w·r·clip(e / (r·h), ±1), e = ẋ1r − clip(ẋ1r, v0) the speed
    above the floor: |a| ≤ r still, and w = 1 brakes the reference down to v0 within a step, not
    beyond. At or below v0, Han's fhan alone: the reference never stalls short of the command
    (:func:`governor_weight`).

    ``relief`` (optional, per channel, in [0, 0.95]): c = q·w. While Han's acceleration speeds the
    reference up (a·ẋ1r ≥ 0) it is scaled by (1 − c); braking stays Han's, planned with the full
    bound r, so the reference still stops at the command without overshoot: a reference the
    surfaces are short of reaches a lower peak rate and brakes from it. c = 0 gives a·1 = a, Han's
    filter bit for bit.
    """
    a = fhan(x - command, v, r, h0)
    if relief is not None:
        a = ca.if_else(a * v >= 0.0, a * (1.0 - relief), a)
    if governor is not None:
        w, floor_speed = governor
        excess = v - clip(v, floor_speed)
        a = ca.if_else(excess != 0.0, (1.0 - w) * a - w * r * clip(excess / (r * h), 1.0), a)
    return x + h * v, v + h * a


def governor_weight(veh: Vehicle, u_cmd: ca.SX, p: ca.SX) -> ca.SX:
    """How hard the authority-aware command filter slows its reference (not in the paper), in [0, 1].

    ρ = max_i |u_cmd_i| / δmax_i is the largest unsaturated deflection demand of eq. (49) at this
    sample, a fraction of the vehicle's limits; with ``cmd_governor`` = [onset, span] the weight is
    w = clip((ρ − onset) / span, 0, 1): 0 while ρ ≤ onset, 1 from onset + span on. Why: under
    dispersion the paper's configuration fails by departures in which the rudder's demand grows
    with the bank rate until it saturates (rolling about the velocity vector at α needs a body yaw
    rate ∝ sin α·γ̇V); slowing the reference while the demand nears the limit lowers the rate the
    loop is asked for, and costs nothing in manoeuvres whose demand stays below the onset. Only the
    speed above v0 (``cmd_governor_floor``) is braked, so a demand that stays high at the end (a large trim deflection)
    cannot hold the reference short of the command. The filter plans again from the slower
    reference (Han's synthesis is time-optimal from any state) once the demand falls. A NaN
    demand gives w = 0 (fmin/fmax drop it; the deflection itself is NaN and caught downstream).
    """
    onset, span = _param(p, "cmd_governor")[0], _param(p, "cmd_governor")[1]
    scale = _param(p, "cmd_governor_scale")
    demand = ca.mmax(ca.vertcat(*(ca.fabs(u_cmd[i]) / (scale[i] * veh.deflection_max[i]) for i in range(3))))
    return ca.fmin(ca.fmax((demand - onset) / span, 0.0), 1.0)


def command_filter_step(veh: Vehicle, x1r: ca.SX, x1r_dot: ca.SX, command: ca.SX, u_cmd: ca.SX, p: ca.SX
                        ) -> tuple[ca.SX, ca.SX]:
    """The command filter's step at sample k: Han's differentiator, authority-aware while
    ``cmd_governor``'s span > 0 (:func:`governor_weight`). Span = 0 sets w = 0, and then
    (1 − 0)·fhan − 0·(…) is fhan: the paper's filter, bit for bit (one fhan per channel either way)."""
    r, h0, h = _param(p, "cmd_accel"), _param(p, "cmd_h0")[0], _param(p, "period")[0]
    gov = _param(p, "cmd_governor")
    w = ca.if_else(gov[1] > 0.0, governor_weight(veh, u_cmd, p), 0.0)
    return td_step(x1r, x1r_dot, command, r, h0, h, (w, _param(p, "cmd_governor_floor")[0]),
                   relief=_param(p, "cmd_governor_relief") * w)


def pseudo_filter_rhs(q1: ca.SX, q2: ca.SX, x2c: ca.SX, zeta: ca.SX, omega: ca.SX, rate: ca.SX, amp: ca.SX
                      ) -> tuple[ca.SX, ca.SX]:
    """Eq. (36): q̇1 = q2, q̇2 = 2ζω·[SR(ω/(2ζ)·(SM(x2c) − q1)) − q2]."""
    desired_rate = clip(omega / (2.0 * zeta) * (clip(x2c, amp) - q1), rate)
    return q2, 2.0 * zeta * omega * (desired_rate - q2)


def pseudo_filter_step(q1: ca.SX, q2: ca.SX, x2c: ca.SX, zeta: ca.SX, omega: ca.SX, rate: ca.SX, amp: ca.SX,
                       h: ca.SX, substeps: int = cp.SUBSTEPS["pf"], x2c_end: ca.SX | None = None
                       ) -> tuple[ca.SX, ca.SX]:
    """Eq. (36) over h: RK4 with ``substeps`` sub-steps, x2c held, or linear from ``x2c`` to ``x2c_end``."""
    q = ca.vertcat(q1, q2)
    c1 = x2c if x2c_end is None else x2c_end

    def rhs(qq: ca.SX, tau: float) -> ca.SX:
        return ca.vertcat(*pseudo_filter_rhs(qq[:3], qq[3:], x2c + tau * (c1 - x2c), zeta, omega, rate, amp))

    q = rk4_linear_inputs(rhs, q, h, substeps)
    return q[:3], q[3:]


def gamma_rhs(gamma: ca.SX, k1: ca.SX, x2r: ca.SX, x2c: ca.SX, n_mat: ca.SX) -> ca.SX:
    """Eq. (38): γ̇1 = −K1·γ1 + N·(x2r − x2c)."""
    return -k1 * gamma + n_mat @ (x2r - x2c)


def gamma_step(gamma: ca.SX, k1: ca.SX, forcing: ca.SX, h: ca.SX, forcing_end: ca.SX | None = None) -> ca.SX:
    """Eq. (38), γ̇1 = −K1·γ1 + f over h, exactly: f held, or linear from ``forcing`` to ``forcing_end``.

    With f = f0 + (f1 − f0)·t/h: γ(h) = e·γ0 + (1 − e)/K1·f0 + (f1 − f0)·(K1·h − 1 + e)/(K1²·h),
    e = exp(−K1·h); h = 0 returns γ0 (the last term's 0/0 is never evaluated into the result).
    """
    e = ca.exp(-k1 * h)
    held = e * gamma + (1.0 - e) / k1 * forcing
    if forcing_end is None:
        return held
    ramp = (forcing_end - forcing) * (k1 * h - 1.0 + e) / (k1 * k1 * h)
    return ca.if_else(h > 0.0, held + ramp, gamma)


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


#: The discrete realisations :func:`controller_step` offers; the first is the default.
FORMS = ("delay_free", "predictor")


@dataclass
class Outer:
    """Steps 2-5 at sample k: observation errors, modes, the reference and x2c (eqs. 44-52)."""

    obs: ca.SX
    below: ca.SX
    trusted: ca.SX
    k1: ca.SX
    k2: ca.SX
    d1_used: ca.SX
    d2_used: ca.SX
    e1: ca.SX
    x2c: ca.SX


def outer_loop(attitude: ca.SX, rates: ca.SX, z: ca.SX, below_prev: ca.SX, x1r: ca.SX, x1r_dot: ca.SX,
               p: ca.SX) -> Outer:
    """The sliding window and the modes (eqs. 50-52) and x2c (eq. 48) from the estimates z = [z1..z4] at k."""
    z1, z2, z3, z4 = z[0:3], z[3:6], z[6:9], z[9:12]
    obs = ca.vertcat(z1 - attitude, z3 - rates)
    thresholds = ca.vertcat(_param(p, "th1"), _param(p, "th2"))
    # |x̃| < Th is false for a NaN error: a NaN resets the run, it never earns trust
    below = ca.if_else(ca.fabs(obs) < thresholds, ca.fmin(below_prev + 1.0, RUN_CAP), 0.0)
    use = _param(p, "use_neso")[0]
    trusted = ca.if_else(use > 0.5, ca.if_else(below >= _param(p, "window")[0], 1.0, 0.0), 0.0)
    k1, d1_used = mode_values(trusted[:3], z2, p, "k1")
    k2, d2_used = mode_values(trusted[3:], z4, p, "k2")
    e1 = attitude - x1r
    x2c = pseudo_control(attitude, e1, x1r_dot, k1, d1_used)
    return Outer(obs, below, trusted, k1, k2, d1_used, d2_used, e1, x2c)


def mode_values(trusted: ca.SX, estimate: ca.SX, p: ca.SX, gain: str) -> tuple[ca.SX, ca.SX]:
    """Eq. (52) per channel of one group: (K, d̂ used) = (K_small, the estimate) where trusted,
    (K_large, 0) elsewhere; ``gain`` is "k1" or "k2"."""
    on = trusted > 0.5
    return ca.if_else(on, _param(p, f"{gain}_small"), _param(p, f"{gain}_large")), ca.if_else(on, estimate, 0.0)


def pseudo_control(attitude: ca.SX, e1: ca.SX, x1r_dot: ca.SX, k1: ca.SX, d1_used: ca.SX) -> ca.SX:
    """Eq. (48): the ideal pseudo-control x2c = N⁻¹(−K1·e1 + ẋ1r − d̂1) [rad/s]."""
    return kinematics_matrix_inverse(attitude) @ (-k1 * e1 + x1r_dot - d1_used)


def control_law(veh: Vehicle, n_mat: ca.SX, b_nom: ca.SX, rates: ca.SX, e1_corr: ca.SX, x2r: ca.SX,
                x2r_dot: ca.SX, k2: ca.SX, d2_used: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
    """Eq. (49): (u_cmd, u saturated, e2) with u = B̄⁻¹(−Nᵀ·ē1 + ẋ2r − K2·e2 − d̂2), e2 = ω − x2r;
    N = N(Ω) and B̄ = B̄(Ω) at the sample."""
    e2 = rates - x2r
    u_cmd = inv3(b_nom) @ (-n_mat.T @ e1_corr + x2r_dot - k2 * e2 - d2_used)
    return u_cmd, saturate(u_cmd, veh.deflection_max), e2


def telemetry(o: Outer, x1r: ca.SX, x1r_dot: ca.SX, x2r: ca.SX, x2r_dot: ca.SX, z: ca.SX, e1_corr: ca.SX,
              e2: ca.SX, gamma: ca.SX, u_cmd: ca.SX) -> ca.SX:
    """The telemetry vector of one step (:data:`model.layout.CONTROLLER_TELEMETRY`)."""
    return ca.vertcat(x1r, x1r_dot, o.x2c, x2r, x2r_dot, z[3:6], z[9:12], o.d1_used, o.d2_used, o.trusted,
                      o.e1, e1_corr, e2, gamma, o.obs, u_cmd, o.k1, o.k2)


def controller_step(veh: Vehicle, attitude: ca.SX, rates: ca.SX, flight: ca.SX, command: ca.SX, s: ca.SX,
                    p: ca.SX, form: str = "delay_free") -> StepResult:
    """One controller period in realisation ``form`` (see the module docstring for the order)."""
    if form not in FORMS:
        raise ValueError(f"form must be one of {FORMS}, got {form!r}")
    h = _param(p, "period")[0]
    st = {n: s[sl] for n, sl in CONTROLLER_STATE_SLICES.items()}
    n_mat = kinematics_matrix(attitude)
    # CasADi's compact interpolant: the flight code stays within its footprint (LOOKUPS)
    b_nom = nominal_control_matrix(veh, attitude, flight[0], flight[1], lookup="interpolant")
    known1 = n_mat @ rates
    neso1, neso2 = _param(p, "neso1"), _param(p, "neso2")
    zeta, omega, rate, amp = (_param(p, k) for k in ("pf_zeta", "pf_omega", "pf_rate", "pf_amp"))
    z12, z34 = ca.vertcat(st["z1"], st["z2"]), ca.vertcat(st["z3"], st["z4"])
    delay_free = form == "delay_free"
    hp = h * st["started"][0]  # the period behind sample k: 0 on the first step
    if delay_free:  # 1. the observers brought to t(k), y(k) included
        y0, kn0 = st["y_prev"], st["known_prev"]
        z12 = neso_step(z12, y0[:3], kn0[:3], neso1, hp, N1, y_end=attitude, known_end=known1)
        z34 = neso_step(z34, y0[3:], kn0[3:], neso2, hp, N2, y_end=rates, known_end=b_nom @ st["delta_prev"])
    z = ca.vertcat(z12, z34)
    x1r, x1r_dot = st["td_x"], st["td_v"]
    o = outer_loop(attitude, rates, z, st["below"], x1r, x1r_dot, p)  # 2-5
    if delay_free:  # 6. the pseudo-control filter and γ1 brought to t(k) with the modes of k−1
        k1_prev, d1_prev = mode_values(st["trusted1_prev"], z[3:6], p, "k1")
        x2c_end = pseudo_control(attitude, o.e1, st["td_v_prev"], k1_prev, d1_prev)
        x2r, x2r_dot = pseudo_filter_step(st["pf_q1"], st["pf_q2"], st["x2c_prev"], zeta, omega, rate, amp, hp,
                                            x2c_end=x2c_end)
        gamma = gamma_step(st["gamma1"], k1_prev, st["forcing_prev"], hp, forcing_end=n_mat @ (x2r - x2c_end))
    else:
        x2r, x2r_dot, gamma = st["pf_q1"], st["pf_q2"], st["gamma1"]
    forcing = n_mat @ (x2r - o.x2c)
    e1_corr = o.e1 - gamma
    u_cmd, u, e2 = control_law(veh, n_mat, b_nom, rates, e1_corr, x2r, x2r_dot, o.k2, o.d2_used)  # 7
    # 8. what the next period needs
    td_x, td_v = command_filter_step(veh, x1r, x1r_dot, command, u_cmd, p)
    known2 = b_nom @ u
    if delay_free:
        q1, q2, gamma_next, z_next = x2r, x2r_dot, gamma, z
    else:  # predictor: everything integrated over the coming period with the samples of k held
        q1, q2 = pseudo_filter_step(x2r, x2r_dot, o.x2c, zeta, omega, rate, amp, h)
        gamma_next = gamma_step(gamma, o.k1, forcing, h)
        z_next = ca.vertcat(neso_step(z12, attitude, known1, neso1, h, N1), neso_step(z34, rates, known2, neso2, h, N2))
    s_next = ca.vertcat(td_x, td_v, q1, q2, gamma_next, z_next, o.below,
                        attitude, rates, known1, known2, u, o.x2c, forcing, x1r_dot, o.trusted[:3], ca.SX(1.0))
    tel = telemetry(o, x1r, x1r_dot, x2r, x2r_dot, z, e1_corr, e2, gamma, u_cmd)
    return StepResult(u, s_next, tel)


def initial_state(attitude: ca.SX, rates: ca.SX) -> ca.SX:
    """The state a run starts from: filters at the measured attitude/rates, estimates of d zero,
    no run of trusted samples yet (the first N samples use the large gains), nothing to bring
    forward on the first step (``started`` = 0)."""
    z3 = ca.SX.zeros(3)
    return ca.vertcat(attitude, z3, rates, z3, z3, attitude, z3, rates, z3, ca.SX.zeros(6),
                      attitude, rates, ca.SX.zeros(6 + 3 + 3 + 3 + 3 + 3 + 1))
