"""Outward-rounded interval arithmetic on floats, and exact rationals → enclosing intervals.

Every operation rounds its lower end down and its upper end up by one ulp (``math.nextafter``)
after the float operation, so the true real result of the operation on any reals inside the
operands lies inside the result. IEEE-754 +, −, ×, ÷ are correctly rounded (error ≤ ½ ulp);
``math.pow`` here is glibc's, whose error is below 1 ulp, so a widening of 2 ulp is applied to
powers. Endpoints may be ±inf. This is what the Lyapunov checker's "holds" rests on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

INF = math.inf


def _down(x: float, n: int = 1) -> float:
    for _ in range(n):
        x = math.nextafter(x, -INF)
    return x


def _up(x: float, n: int = 1) -> float:
    for _ in range(n):
        x = math.nextafter(x, INF)
    return x


def frac_down(q: Fraction) -> float:
    """The largest float ≤ q."""
    f = float(q)
    return f if Fraction(f) <= q else _down(f)


def frac_up(q: Fraction) -> float:
    """The smallest float ≥ q."""
    f = float(q)
    return f if Fraction(f) >= q else _up(f)


def _add(a: float, b: float, direction: int) -> float:
    """a + b rounded down (direction −1) or up (+1); exact sums are not widened (TwoSum test)."""
    s = a + b
    if math.isinf(s) or math.isinf(a) or math.isinf(b):
        return s
    bb = s - a
    err = (a - (s - bb)) + (b - bb)  # Knuth's TwoSum: a + b = s + err exactly
    if err == 0.0:
        return s
    if direction < 0:
        return s if err > 0.0 else _down(s)
    return s if err < 0.0 else _up(s)


_SPLIT = 134217729.0  # 2^27 + 1, Veltkamp's splitter for doubles


def _split(a: float) -> tuple[float, float]:
    c = _SPLIT * a
    hi = c - (c - a)
    return hi, a - hi


def _mul(a: float, b: float, direction: int) -> float:
    """a·b rounded down or up; 0·inf counts as 0 (an endpoint 0 times an unbounded end).

    Exact products are not widened: Dekker's TwoProduct gives the rounding error of a·b exactly
    when no operand or partial product leaves the safe exponent range; outside it the result is
    simply widened by one ulp, which is always sound.
    """
    if a == 0.0 or b == 0.0:
        return 0.0
    p = a * b
    if math.isinf(p) or math.isinf(a) or math.isinf(b):
        return p
    if not (1e-250 < abs(a) < 1e250 and 1e-250 < abs(b) < 1e250 and 1e-250 < abs(p) < 1e250):
        return _down(p) if direction < 0 else _up(p)
    ah, al = _split(a)
    bh, bl = _split(b)
    err = ((ah * bh - p) + ah * bl + al * bh) + al * bl  # a·b = p + err exactly
    if err == 0.0:
        return p
    if direction < 0:
        return p if err > 0.0 else _down(p)
    return p if err < 0.0 else _up(p)


@dataclass(frozen=True)
class Interval:
    """A closed interval [lo, hi] of floats (ends may be infinite), outward-rounded under every operation."""
    lo: float
    hi: float

    def __post_init__(self) -> None:
        if math.isnan(self.lo) or math.isnan(self.hi) or self.lo > self.hi:
            raise ValueError(f"invalid interval [{self.lo}, {self.hi}]")

    @staticmethod
    def point(q: Fraction | float) -> Interval:
        """The thinnest interval enclosing ``q`` (exact rationals round outward)."""
        if isinstance(q, Fraction):
            return Interval(frac_down(q), frac_up(q))
        return Interval(float(q), float(q))

    def __add__(self, o: Interval) -> Interval:
        return Interval(_add(self.lo, o.lo, -1), _add(self.hi, o.hi, +1))

    def __neg__(self) -> Interval:
        return Interval(-self.hi, -self.lo)

    def __sub__(self, o: Interval) -> Interval:
        return self + (-o)

    def __mul__(self, o: Interval) -> Interval:
        lo, hi = INF, -INF
        for a in (self.lo, self.hi):
            for b in (o.lo, o.hi):
                lo = min(lo, _mul(a, b, -1))
                hi = max(hi, _mul(a, b, +1))
        return Interval(lo, hi)

    def pow_pos(self, p: Interval) -> Interval:
        """self^p for self ⊂ [0, inf) and p a (thin or thick) positive or negative exponent."""
        if self.lo < 0.0:
            raise ValueError(f"pow_pos of an interval reaching below 0: {self}")
        cands = []
        for x in (self.lo, self.hi):
            for e in (p.lo, p.hi):
                if x == 0.0:
                    cands.append(0.0 if e > 0 else INF)
                elif math.isinf(x):
                    cands.append(INF if e > 0 else 0.0)
                else:
                    cands.append(math.pow(x, e))
        # x^e is monotone in x for fixed e and in e for fixed x: extremes are at the corners
        return Interval(max(0.0, _down(min(cands), 2)), _up(max(cands), 2))
