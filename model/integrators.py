"""The one explicit integrator of the model: classical RK4, with optional sub-steps.

:func:`rk4_linear_inputs` is the same scheme for a right-hand side whose inputs vary linearly
over the step (a first-order hold between two samples): stage i of sub-step j sees them at its
own time, the fraction (j + c_i)/substeps of the step with c = (0, ½, ½, 1).
"""

from __future__ import annotations

from collections.abc import Callable

import casadi as ca


def rk4(rhs: Callable[[ca.SX], ca.SX], x: ca.SX, h: ca.SX | float, substeps: int = 1) -> ca.SX:
    """``substeps`` classical RK4 steps of ẋ = rhs(x) over a total of h, every other input held."""
    return rk4_linear_inputs(lambda xx, _: rhs(xx), x, h, substeps)


def rk4_linear_inputs(rhs: Callable[[ca.SX, float], ca.SX], x: ca.SX, h: ca.SX | float, substeps: int = 1
                      ) -> ca.SX:
    """``substeps`` RK4 steps of ẋ = rhs(x, τ) over h, τ ∈ [0, 1] the fraction of h elapsed.

    The caller interpolates its inputs at τ (e.g. u0 + τ·(u1 − u0)); h = 0 returns x unchanged.
    """
    hs = h / substeps
    for j in range(substeps):
        t0, tm, t1 = j / substeps, (j + 0.5) / substeps, (j + 1.0) / substeps
        k1 = rhs(x, t0)
        k2 = rhs(x + 0.5 * hs * k1, tm)
        k3 = rhs(x + 0.5 * hs * k2, tm)
        k4 = rhs(x + hs * k3, t1)
        x = x + (hs / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return x
