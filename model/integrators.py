"""The one explicit integrator of the model: classical RK4, with optional sub-steps."""

from __future__ import annotations

from collections.abc import Callable

import casadi as ca


def rk4(rhs: Callable[[ca.SX], ca.SX], x: ca.SX, h: ca.SX | float, substeps: int = 1) -> ca.SX:
    """``substeps`` classical RK4 steps of ẋ = rhs(x) over a total of h, every other input held."""
    hs = h / substeps
    for _ in range(substeps):
        k1 = rhs(x)
        k2 = rhs(x + 0.5 * hs * k1)
        k3 = rhs(x + 0.5 * hs * k2)
        k4 = rhs(x + hs * k3)
        x = x + (hs / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return x
