"""A CasADi SX Function's algorithm evaluated in outward-rounded interval arithmetic, on arrays of boxes.

The invariant-set certificates (:mod:`runtime.stability.invariant`) enclose a Lyapunov candidate, its
derivative and the sampled observer's one-period map over thousands of boxes at once. This walks the
Function's instruction list (as :mod:`runtime.stability.exact` does with rationals) with numpy arrays
of lower and upper ends, one entry per box, so the expressions are the model's own, never rewritten.

Rounding: numpy's +, −, ×, ÷ and sqrt are IEEE-754 correctly rounded, and every result's ends are
moved outward by one ulp (``numpy.nextafter``). exp and log are not correctly rounded; their ends are
moved by 2⁻⁴⁰ relatively (about 4000 ulp, far beyond the few ulp of numpy's and glibc's errors) and a
denormal absolutely. pow is exp(y·log x) in these operations. The comparisons give [0, 0], [1, 1] or
[0, 1] (undecided); ``if_else`` (CasADi's ``if_else_zero(c, x) + if_else_zero(!c, y)``) is
recognised and gives x, y or their hull, so an undecided branch costs no more than the two values.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

_INF = np.inf
_REL = 2.0**-40  # widening of exp and log (relative)
_TINY = 5e-324


def _dn(x: np.ndarray) -> np.ndarray:
    return np.nextafter(x, -_INF)


def _up(x: np.ndarray) -> np.ndarray:
    return np.nextafter(x, _INF)


_ids = itertools.count()


@dataclass
class IA:
    """Intervals [lo, hi] elementwise over arrays (broadcastable shapes)."""

    lo: np.ndarray
    hi: np.ndarray
    uid: int = field(default_factory=lambda: next(_ids))
    negates: int | None = None  # uid of the condition this one is the NOT of
    branch: tuple[int, IA] | None = None  # (condition uid, value) of an if_else_zero

    def __add__(self, o: IA) -> IA:
        return IA(_dn(self.lo + o.lo), _up(self.hi + o.hi))

    def __mul__(self, o: IA) -> IA:
        return _mul(self, o)

    def intersect(self, o: IA) -> IA:
        """The intersection of two enclosures of the same quantity (both hold, so their meet does)."""
        return IA(np.maximum(self.lo, o.lo), np.minimum(self.hi, o.hi))

    @staticmethod
    def of(lo: Any, hi: Any | None = None) -> IA:
        """[lo, hi] (or the point lo) as arrays of float64."""
        lo_a = np.asarray(lo, dtype=float)
        hi_a = lo_a if hi is None else np.asarray(hi, dtype=float)
        if np.any(np.isnan(lo_a)) or np.any(np.isnan(hi_a)) or np.any(lo_a > hi_a):
            raise ValueError("invalid interval: NaN or lo > hi")
        return IA(lo_a, hi_a)


def _mul_ends(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        p = a * b
    return np.where((a == 0.0) | (b == 0.0), 0.0, p)  # an end 0 times an unbounded end counts as 0


def _add(a: IA, b: IA) -> IA:
    if a.branch is not None and b.branch is not None:
        (ua, xa), (ub, xb) = a.branch, b.branch
        na, nb = _CONDS.get(ua), _CONDS.get(ub)
        picked: tuple[IA, IA, IA] | None = None
        if nb is not None and nb.negates == ua and na is not None:
            picked = (na, xa, xb)  # if_else(cond_a, xa, xb)
        elif na is not None and na.negates == ub and nb is not None:
            picked = (nb, xb, xa)
        if picked is not None:
            cond, xt, xf = picked
            t, f = cond.lo == 1.0, cond.hi == 0.0
            lo = np.where(t, xt.lo, np.where(f, xf.lo, np.minimum(xt.lo, xf.lo)))
            hi = np.where(t, xt.hi, np.where(f, xf.hi, np.maximum(xt.hi, xf.hi)))
            return IA(lo, hi)
    return IA(_dn(a.lo + b.lo), _up(a.hi + b.hi))


def _mul(a: IA, b: IA) -> IA:
    c = [_mul_ends(x, y) for x in (a.lo, a.hi) for y in (b.lo, b.hi)]
    return IA(_dn(np.minimum.reduce(c)), _up(np.maximum.reduce(c)))


def _div(a: IA, b: IA) -> IA:
    zero = (b.lo <= 0.0) & (b.hi >= 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        c = [x / y for x in (a.lo, a.hi) for y in (b.lo, b.hi)]
    lo, hi = _dn(np.minimum.reduce(c)), _up(np.maximum.reduce(c))
    return IA(np.where(zero, -_INF, lo), np.where(zero, _INF, hi))


def _exp(a: IA) -> IA:
    with np.errstate(over="ignore"):
        lo, hi = np.exp(a.lo), np.exp(a.hi)
    return IA(np.maximum(0.0, lo - lo * _REL - _TINY), hi + hi * _REL + _TINY)


def _log(a: IA) -> IA:
    if np.any(a.hi < 0.0):
        raise ValueError("log of an interval below 0")
    with np.errstate(divide="ignore", invalid="ignore"):
        lo = np.where(a.lo > 0.0, np.log(np.maximum(a.lo, _TINY)), -_INF)
        hi = np.where(a.hi > 0.0, np.log(np.maximum(a.hi, _TINY)), -_INF)
    return IA(lo - np.abs(lo) * _REL - _TINY, hi + np.abs(hi) * _REL + _TINY)


def _fabs(a: IA) -> IA:
    lo = np.where(a.lo >= 0.0, a.lo, np.where(a.hi <= 0.0, -a.hi, 0.0))
    hi = np.maximum(np.abs(a.lo), np.abs(a.hi))
    return IA(lo, hi)


def _sq(a: IA) -> IA:
    r = _fabs(a)
    return IA(_dn(r.lo * r.lo), _up(r.hi * r.hi))


def _lt(a: IA, b: IA, strict: bool) -> IA:
    if strict:
        t, f = a.hi < b.lo, a.lo >= b.hi
    else:
        t, f = a.hi <= b.lo, a.lo > b.hi
    return IA(np.where(t, 1.0, 0.0), np.where(f, 0.0, 1.0))


def _if_else_zero(c: IA, x: IA) -> IA:
    t, f = c.lo == 1.0, c.hi == 0.0
    lo = np.where(t, x.lo, np.where(f, 0.0, np.minimum(0.0, x.lo)))
    hi = np.where(t, x.hi, np.where(f, 0.0, np.maximum(0.0, x.hi)))
    out = IA(lo, hi)
    out.branch = (c.uid, x)
    return out


_CONDS: dict[int, IA] = {}  # the conditions of the Function being evaluated, by uid


def _binary(op: int, a: IA, b: IA) -> IA:
    if op == ca.OP_ADD:
        return _add(a, b)
    if op == ca.OP_SUB:
        return _add(a, IA(-b.hi, -b.lo))
    if op == ca.OP_MUL:
        return _mul(a, b)
    if op == ca.OP_DIV:
        return _div(a, b)
    if op in (ca.OP_POW, ca.OP_CONSTPOW):
        return _exp(_mul(b, _log(a)))
    if op == ca.OP_LT:
        return _remember(_lt(a, b, True))
    if op == ca.OP_LE:
        return _remember(_lt(a, b, False))
    if op == ca.OP_IF_ELSE_ZERO:
        return _if_else_zero(a, b)
    if op == ca.OP_FMIN:
        return IA(np.minimum(a.lo, b.lo), np.minimum(a.hi, b.hi))
    if op == ca.OP_FMAX:
        return IA(np.maximum(a.lo, b.lo), np.maximum(a.hi, b.hi))
    raise NotImplementedError(f"interval evaluation of CasADi operation {op}")


def _remember(c: IA) -> IA:
    _CONDS[c.uid] = c
    return c


def _unary(op: int, a: IA) -> IA:
    if op == ca.OP_ASSIGN:
        return a
    if op == ca.OP_NEG:
        return IA(-a.hi, -a.lo)
    if op == ca.OP_TWICE:
        return IA(_dn(2.0 * a.lo), _up(2.0 * a.hi))
    if op == ca.OP_SQ:
        return _sq(a)
    if op == ca.OP_INV:
        return _div(IA.of(1.0), a)
    if op == ca.OP_FABS:
        return _fabs(a)
    if op == ca.OP_SIGN:
        return IA(np.sign(a.lo), np.sign(a.hi))
    if op == ca.OP_EXP:
        return _exp(a)
    if op == ca.OP_LOG:
        return _log(a)
    if op == ca.OP_SQRT:
        if np.any(a.lo < 0.0):
            raise ValueError("sqrt of an interval below 0")
        return IA(_dn(np.sqrt(a.lo)).clip(0.0), _up(np.sqrt(a.hi)))
    if op == ca.OP_NOT:
        out = _remember(IA(1.0 - a.hi, 1.0 - a.lo))
        out.negates = a.uid
        return out
    raise NotImplementedError(f"interval evaluation of CasADi operation {op}")


_UNARY_OPS = {ca.OP_ASSIGN, ca.OP_NEG, ca.OP_TWICE, ca.OP_SQ, ca.OP_INV, ca.OP_FABS, ca.OP_SIGN, ca.OP_EXP,
              ca.OP_LOG, ca.OP_SQRT, ca.OP_NOT}


def evaluate(f: ca.Function, inputs: Sequence[Sequence[IA]]) -> list[list[IA]]:
    """Enclosures of ``f``'s outputs (per output, per nonzero) over the interval ``inputs`` (per input,
    per nonzero, each an :class:`IA` of arrays broadcasting together)."""
    if not f.is_a("SXFunction"):
        raise TypeError(f"{f.name()} is not an SXFunction")
    _CONDS.clear()
    work: dict[int, IA] = {}
    outs: list[list[IA]] = [[IA.of(0.0)] * f.nnz_out(i) for i in range(f.n_out())]
    try:
        for k in range(f.n_instructions()):
            op = f.instruction_id(k)
            ins, res = f.instruction_input(k), f.instruction_output(k)
            if op == ca.OP_CONST:
                work[res[0]] = IA.of(f.instruction_constant(k))
            elif op == ca.OP_INPUT:
                work[res[0]] = inputs[ins[0]][ins[1]]
            elif op == ca.OP_OUTPUT:
                outs[res[0]][res[1]] = work[ins[0]]
            elif op in _UNARY_OPS:
                work[res[0]] = _unary(op, work[ins[0]])
            else:
                work[res[0]] = _binary(op, work[ins[0]], work[ins[1]])
    finally:
        _CONDS.clear()
    return outs


def point(x: Any) -> IA:
    """The thin interval of a float or array."""
    return IA.of(x)
