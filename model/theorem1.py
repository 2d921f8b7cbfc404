"""Theorem 1's design quantities for the second-order NESO (paper eqs. 9-11, 21, 25-30).

With k = 2β2/β1² and q = dv/β2 (both < 1 under condition (9): β1²/2 > β2 > dv):

    p1(a) = q^(1/a)                                              (eq. 28; from (20a))
    p2(a) = 2dv/β1² + k^(1/(1−a)) · a^(a/(1−a)) · (1 − a)          (eqs. 10, 21; from (20c))
    p3(a) = 2dv/β1² + |k·δ^a − δ|                                  (eqs. 25, 29; linear zone)
    r0    = max{p1, p2, p3}                                        (eq. 26)

p1 rises and p2 falls with a on (0, 1) (the paper's text swaps the words, not the argument), so
min_a max{p1, p2} is their crossing a* (eq. 28), and r0 = p1(a*) when p3(a*) ≤ p2(a*) (eq. 29),
i.e. (11). Remark 1's linear-zone width δ = k^(1/(1−a*)) makes k·δ^a = δ, so p3 = 2dv/β1².
The formulas p1, p2, p3 are written with plain operators so that they evaluate on floats, arrays and
CasADi symbols alike; r0 and (9) on floats and arrays.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def p1(a: Any, beta1: Any, beta2: Any, dv: Any) -> Any:
    """(dv/β2)^(1/a): the radius below which the curve C of Fig. 2 is above zero at x̃1 = r."""
    return (dv / beta2) ** (1.0 / a)


def p2(a: Any, beta1: Any, beta2: Any, dv: Any) -> Any:
    """2dv/β1² + k^(1/(1−a))·a^(a/(1−a))·(1−a): curve C above line L at its closest point x̃1,min."""
    k = 2.0 * beta2 / beta1**2
    return 2.0 * dv / beta1**2 + k ** (1.0 / (1.0 - a)) * a ** (a / (1.0 - a)) * (1.0 - a)


def p3(a: Any, beta1: Any, beta2: Any, dv: Any, delta: Any) -> Any:
    """2dv/β1² + |2β2/β1²·δ^a − δ|: line M above line L in the linear zone (eq. 25)."""
    k = 2.0 * beta2 / beta1**2
    return 2.0 * dv / beta1**2 + abs(k * delta**a - delta)


def r0(a: Any, beta1: Any, beta2: Any, dv: Any, delta: Any) -> Any:
    """The guaranteed radius r0 = max{p1, p2, p3} (eq. 26), on floats or element-wise on arrays."""
    return np.maximum(np.maximum(p1(a, beta1, beta2, dv), p2(a, beta1, beta2, dv)), p3(a, beta1, beta2, dv, delta))


def eq9(beta1: Any, beta2: Any, dv: Any) -> Any:
    """Condition (9), β1²/2 > β2 > dv, as a truth value (element-wise on arrays)."""
    return (beta1**2 / 2.0 > beta2) & (beta2 > dv)


def remark1_delta(a: Any, beta1: Any, beta2: Any) -> Any:
    """Remark 1's linear-zone width δ = (2β2/β1²)^(1/(1−a))."""
    return (2.0 * beta2 / beta1**2) ** (1.0 / (1.0 - a))


def x1_min(a: Any, beta1: Any, beta2: Any) -> Any:
    """|x̃1,min| = (2aβ2/β1²)^(1/(1−a)), where C − L is smallest for x̃1 < 0 (after eq. 20)."""
    return (2.0 * a * beta2 / beta1**2) ** (1.0 / (1.0 - a))
