"""The second-order nonlinear extended state observer (NESO), paper Section 2 (eqs. 7, 8, 12, 44-45).

For a first-order channel ẋ = f0(x) + b0·u + d with |ḋ| ≤ dv (eq. 6), the observer (eq. 7)

    x̃1 = z1 − x,   ż1 = f0(x) + b0·u + z2 − β1·x̃1,   ż2 = −β2·fal(x̃1, a, δ)

estimates x by z1 and the lumped uncertainty d by z2. Its error x̃2 = z2 − d obeys (eq. 12)

    dx̃1/dt = x̃2 − β1·x̃1,   dx̃2/dt = −ḋ − β2·fal(x̃1, a, δ).

The paper's two groups (eqs. 44-45) are three such channels each, with the same parameters:
group 1 on the attitude Ω (known part N(Ω)·ω), group 2 on the body rates ω (known part B̄·u).

Han's fal (eq. 8): fal(e, a, δ) = |e|^a·sgn(e) for |e| > δ, e/δ^(1−a) for |e| ≤ δ (0 < a < 1,
δ > 0); continuous at |e| = δ, linear through 0, so safe at e = 0.
"""

from __future__ import annotations

import math
from typing import Any

import casadi as ca

from model.integrators import rk4_linear_inputs

#: RK4 sub-steps of the stand-alone observer step (``hgv_neso_step``): the linear zone of group 2
#: with the Remark's δ has eigenvalues of modulus ≈ 70 rad/s, so RK4 over 0.02/4 s keeps |hλ| ≈
#: 0.35, far inside its stability region (|hλ| < 2.78). The controller sets its own counts
#: (:data:`model.controller_params.SUBSTEPS`).
NESO_SUBSTEPS = 4
#: Parameter vector of one NESO group: [β1, β2, a, δ].
NESO_PARAM = ("beta1", "beta2", "a", "delta")


class NESOParameterError(ValueError):
    """A NESO parameter outside its domain; the message names it and the condition."""


def check_fal_parameters(a: float, delta: float) -> None:
    """Reject a ∉ (0, 1) and δ ≤ 0 (eq. 8 needs both) with a message naming the parameter."""
    if not (isinstance(a, (int, float)) and math.isfinite(a) and 0.0 < a < 1.0):
        raise NESOParameterError(f"fal exponent a must satisfy 0 < a < 1, got {a!r}")
    if not (isinstance(delta, (int, float)) and math.isfinite(delta) and delta > 0.0):
        raise NESOParameterError(f"fal linear-zone width delta must satisfy delta > 0, got {delta!r}")


def _check_numeric(a: Any, delta: Any) -> None:
    if isinstance(a, (int, float)) and isinstance(delta, (int, float)):
        check_fal_parameters(float(a), float(delta))


def fal_nonlinear(e: ca.SX, a: ca.SX | float, magnitude: ca.SX | None = None) -> ca.SX:
    """The |e| > δ branch of eq. (8): |e|^a·sgn(e), computed as exp(a·ln|e|) (half the cost of libm's
    pow in the generated C; e = 0 gives exp(−∞) = 0, a NaN stays NaN). ``magnitude``: an expression
    equal to |e| where the branch is used, taken instead of |e| (:func:`fal_bounded_slope`)."""
    return ca.sign(e) * ca.exp(a * ca.log(ca.fabs(e) if magnitude is None else magnitude))


def fal_linear(e: ca.SX, a: ca.SX | float, delta: ca.SX | float) -> ca.SX:
    """The |e| ≤ δ branch of eq. (8): e/δ^(1−a)."""
    return e / delta ** (1 - a)


def fal(e: ca.SX, a: ca.SX | float, delta: ca.SX | float) -> ca.SX:
    """Han's fal, eq. (8). Numeric a and δ are validated (0 < a < 1, δ > 0).

    The selection is an ``if_else`` on |e| > δ: at e = 0 the linear branch is taken, and the
    unselected branch's value never reaches the result (a NaN e stays NaN).
    """
    _check_numeric(a, delta)
    return ca.if_else(ca.fabs(e) > delta, fal_nonlinear(e, a), fal_linear(e, a, delta))


def fal_bounded_slope(e: ca.SX, a: ca.SX | float, delta: ca.SX | float) -> ca.SX:
    """:func:`fal` (eq. 8) as the same function written for interval enclosures: the nonlinear branch is
    evaluated with max(|e|, δ) = (|e| + δ + ||e| − δ|)/2 for |e|, which is |e| itself wherever that
    branch is selected (|e| > δ), so the value is fal's for every real e (in floats within a few ulp).
    Over an interval straddling ±δ, fal's own form encloses the unselected branch's slope
    a·|e|^(a−1) down to |e| = 0 (unbounded); this one's stays within a·(δ/2)^(a−1). (max is written with
    fabs: CasADi's derivative of fmax divides by a sum of two comparisons, which an enclosure cannot
    keep away from 0.) For the certificates of :mod:`model.invariant`, not for the generated C."""
    _check_numeric(a, delta)
    ae = ca.fabs(e)
    return ca.if_else(ae > delta, fal_nonlinear(e, a, 0.5 * (ae + delta + ca.fabs(ae - delta))),
                      fal_linear(e, a, delta))


def neso_rhs(z1: ca.SX, z2: ca.SX, y: ca.SX, known: ca.SX, beta1: Any, beta2: Any, a: Any, delta: Any
             ) -> tuple[ca.SX, ca.SX]:
    """(ż1, ż2) of eq. (7) per channel (element-wise on vectors): ``known`` = f0(x) + b0·u."""
    e = z1 - y
    return known + z2 - beta1 * e, -beta2 * fal(e, a, delta)


def error_dynamics(x1t: ca.SX, x2t: ca.SX, d_dot: ca.SX, beta1: Any, beta2: Any, fal_value: ca.SX
                   ) -> tuple[ca.SX, ca.SX]:
    """Eq. (12): (dx̃1/dt, dx̃2/dt) with fal(x̃1) supplied (so a branch can be fixed by the caller)."""
    return x2t - beta1 * x1t, -d_dot - beta2 * fal_value


def neso_step(z: ca.SX, y: ca.SX, known: ca.SX, param: ca.SX, h: ca.SX, substeps: int = NESO_SUBSTEPS,
              y_end: ca.SX | None = None, known_end: ca.SX | None = None) -> ca.SX:
    """One discrete observer step of a group of n channels over h [s].

    z = [z1 (n), z2 (n)]; param = [β1, β2, a, δ]. The measurement and the known dynamics enter
    either held over the step (``y``, ``known``: a zero-order hold) or, when ``y_end`` and
    ``known_end`` are given, linear between their values at the start (``y``, ``known``) and at
    the end of the step (a first-order hold between two samples: the delay-free realisation of
    docs/controller.md). Integrated with ``substeps`` classical RK4 steps (:data:`NESO_SUBSTEPS`).
    """
    n = y.numel()
    b1, b2, a, dl = param[0], param[1], param[2], param[3]
    y1 = y if y_end is None else y_end
    k1 = known if known_end is None else known_end

    def rhs(zz: ca.SX, tau: float) -> ca.SX:
        dz1, dz2 = neso_rhs(zz[:n], zz[n:], y + tau * (y1 - y), known + tau * (k1 - known), b1, b2, a, dl)
        return ca.vertcat(dz1, dz2)

    return rk4_linear_inputs(rhs, z, h, substeps)
