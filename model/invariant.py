"""A smooth Lyapunov candidate for one NESO channel and the sampled observer's one-period error map.

Theorem 1's piecewise V1..V4 (eq. 13) prove the region conditions, but their sublevel sets are not
invariant (the error leaves G0 under an admissible ḋ). This module gives the expressions of a
certificate that bounds the error itself, for the error dynamics of eq. (12) with a measurement
error n added to the measured x (|n| ≤ n̄: the sensor's noise and bias):

    dx̃1/dt = x̃2 − β1·(x̃1 − n),   dx̃2/dt = −ḋ − β2·fal(x̃1 − n, a, δ),

x̃1 = z1 − x the observer's error against the *true* x, x̃2 = z2 − d. With v = x̃2 − β1·x̃1
(= dx̃1/dt at n = 0) and Φ(e) = ∫₀^e fal(s) ds, the candidate is

    V = ½·v² + ε·x̃1·v + ½·k·x̃1² + λ·β2·Φ(x̃1)                       (shape q = [ε, k, λ])

(ε = k = 0, λ = 1 is the mechanical energy of ẍ̃1 + β1·ẋ̃1 + β2·fal(x̃1) = −ḋ, whose derivative
−β1·v² − ḋ·v only vanishes; the cross term ε tilts its level sets so that the vector field points
strictly inward where v = 0). V is positive definite and grows without bound when k > ε², λ > 0.

The sampled observer (:func:`model.neso.neso_step` as the controller flies it): over one period T
the measurement and the known part enter linearly between their samples (a first-order hold) and
N classical RK4 sub-steps of h = T/N are taken. RK4 commutes with a shift by a function affine in
time, so in the errors against the interpolated measurement Y and the disturbance the observer
reconstructs, D = dY/dt − K (K the interpolated known part), the generated step is *exactly* N RK4
sub-steps of the error dynamics above with ḋ = σ held over the period (D is affine within a
period), followed by the jump J of D at the sample (x̃2 ← x̃2 − J). The measurement error enters
as n(τ) = (1 − τ)·n0 + τ·n1 between the two samples' errors n0, n1.
"""

from __future__ import annotations

import casadi as ca

from model.integrators import rk4_linear_inputs
from model.neso import error_dynamics, fal_bounded_slope, fal_linear

#: The candidate's shape parameters q.
SHAPE = ("eps", "k", "lam")
#: The channel's parameters p, as in :data:`model.neso.NESO_PARAM`: [β1, β2, a, δ].
NP = 4


def fal_integral(e: ca.SX, a: ca.SX, delta: ca.SX) -> ca.SX:
    """Φ(e) = ∫₀^e fal(s, a, δ) ds (eq. 8 integrated), even in e, increasing in |e|:
    e²/(2δ^(1−a)) for |e| ≤ δ, δ^(1+a)/2 + (|e|^(1+a) − δ^(1+a))/(1+a) beyond."""
    ae = ca.fabs(e)
    inside = 0.5 * e * fal_linear(e, a, delta)
    d1a = delta * delta ** a
    # max(|e|, δ), = |e| where this branch is selected: keeps enclosures' slopes bounded (as fal_bounded_slope)
    far = 0.5 * (ae + delta + ca.fabs(ae - delta))
    outside = 0.5 * d1a + (far * ca.exp(a * ca.log(far)) - d1a) / (1 + a)
    return ca.if_else(ae > delta, outside, inside)


def candidate(e1: ca.SX, v: ca.SX, q: ca.SX, p: ca.SX) -> ca.SX:
    """V(x̃1, v) of the module docstring, v = x̃2 − β1·x̃1; q = [ε, k, λ], p = [β1, β2, a, δ]."""
    b2, a, dl = p[1], p[2], p[3]
    eps, k, lam = q[0], q[1], q[2]
    return 0.5 * v * v + eps * e1 * v + 0.5 * k * e1 * e1 + lam * b2 * fal_integral(e1, a, dl)


def to_v(e1: ca.SX, e2: ca.SX, p: ca.SX) -> ca.SX:
    """v = x̃2 − β1·x̃1 (dx̃1/dt of eq. 12 without measurement error)."""
    return e2 - p[0] * e1


def noisy_error_dynamics(e1: ca.SX, e2: ca.SX, d_dot: ca.SX, n: ca.SX, p: ca.SX) -> tuple[ca.SX, ca.SX]:
    """(dx̃1/dt, dx̃2/dt) of eq. (12) with the measurement error n: the observer's innovation is
    x̃1 − n (:func:`model.neso.error_dynamics` evaluated there, fal included)."""
    b1, b2, a, dl = p[0], p[1], p[2], p[3]
    return error_dynamics(e1 - n, e2, d_dot, b1, b2, fal_bounded_slope(e1 - n, a, dl))


def noisy_error_dynamics_v(e1: ca.SX, v: ca.SX, d_dot: ca.SX, n: ca.SX, p: ca.SX) -> tuple[ca.SX, ca.SX]:
    """The same in (x̃1, v): dx̃1/dt = v + β1·n, dv/dt = dx̃2/dt − β1·dx̃1/dt = −ḋ − β2·fal(x̃1 − n) −
    β1·(v + β1·n). Written out (the cancellation of β1·x̃1 done by hand, so that an interval enclosure
    does not count x̃1 twice); equal to :func:`noisy_error_dynamics` by the change of coordinates (tested)."""
    b1, b2, a, dl = p[0], p[1], p[2], p[3]
    de1 = v + b1 * n
    return de1, -d_dot - b2 * fal_bounded_slope(e1 - n, a, dl) - b1 * de1


def candidate_rate(e1: ca.SX, v: ca.SX, d_dot: ca.SX, n: ca.SX, q: ca.SX, p: ca.SX) -> ca.SX:
    """dV/dt = ∇V · (the noisy eq. 12 in (x̃1, v)): affine in ḋ, which enters once (−ḋ·∂V/∂v)."""
    val = candidate(e1, v, q, p)
    f1, f2 = noisy_error_dynamics_v(e1, v, d_dot, n, p)
    return ca.jacobian(val, e1) * f1 + ca.jacobian(val, v) * f2


def sampled_error_map(e1: ca.SX, v: ca.SX, sigma: ca.SX, jump: ca.SX, n0: ca.SX, n1: ca.SX, p: ca.SX,
                      period: ca.SX, substeps: int) -> ca.SX:
    """One controller period of the generated observer in its errors (module docstring), in (x̃1, v):
    ``substeps`` RK4 sub-steps over ``period`` [s] of the noisy eq. (12) with ḋ = σ held and the
    measurement error linear from n0 to n1, then the disturbance's jump J at the sample (v ← v − J).
    (x̃1, v) is a linear change of (x̃1, x̃2), and RK4 commutes with linear changes of coordinates, so
    this is the generated step's map exactly. Returns [x̃1, v] at the period's end."""

    def rhs(e: ca.SX, tau: float) -> ca.SX:
        n = (1 - tau) * n0 + tau * n1  # each stage's n is a convex combination: no widening of |n| ≤ n̄
        return ca.vertcat(*noisy_error_dynamics_v(e[0], e[1], sigma, n, p))

    out = rk4_linear_inputs(rhs, ca.vertcat(e1, v), period, substeps)
    return ca.vertcat(out[0], out[1] - jump)


def sampled_worst_jump_level(e1: ca.SX, v: ca.SX, sigma: ca.SX, n0: ca.SX, n1: ca.SX, q: ca.SX, p: ca.SX,
                             period: ca.SX, substeps: int, dv: ca.SX) -> ca.SX:
    """max over the jump |J| ≤ J̄ = (dv − |σ|)·T of V at the end of the period (the disturbance's change
    over the period, ramp and jump together, at most dv·T): V is exactly quadratic in v with ∂²V/∂v² = 1,
    so V(x̃1, v_F − J) = V(x̃1, v_F) − J·∂V/∂v + ½·J², largest at J = −J̄·sgn(∂V/∂v):
    V(x̃1, v_F) + J̄·|∂V/∂v| + ½·J̄². (x̃1, v_F): the map before the jump."""
    before = sampled_error_map(e1, v, sigma, ca.SX(0), n0, n1, p, period, substeps)
    x1f, vf = ca.SX.sym("x1f"), ca.SX.sym("vf")
    val = candidate(x1f, vf, q, p)
    slope = ca.substitute(ca.jacobian(val, vf), ca.vertcat(x1f, vf), before)
    jb = (dv - ca.fabs(sigma)) * period
    return candidate(before[0], before[1], q, p) + jb * ca.fabs(slope) + 0.5 * jb * jb
