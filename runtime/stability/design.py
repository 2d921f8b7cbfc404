"""Theorem 1's design procedure (paper Remark 1) and its inverse, on top of :mod:`model.theorem1`.

Design (β1, β2, dv given): check (9), find the optimal exponent a* where p1 and p2 cross
(eq. 28), take Remark 1's δ (or a given one), and report p1, p2, p3, r0 = max{p1, p2, p3}
(eq. 26) and whether (11)/(29) hold.

Inverse (β1, β2, a, δ given, e.g. a design someone already has): the dv for which that a is the
optimal exponent, then the same report: the r0 the theorem actually guarantees for that δ.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass

from model import theorem1 as th
from runtime import validation
from runtime.errors import InputError
from runtime.validation import finite_positive as fp


@dataclass(frozen=True)
class Design:
    """A NESO group's Theorem 1 quantities: gains, dv, a, δ, p1, p2, p3, r0 and the conditions (9), (11).

    The observer error's units: x̃1 in the channel's angle or rate (rad, rad/s), x̃2 per second more;
    the theorem's quantities are numbers of the channel's units, so none is written here.

    Attributes
    ----------
    beta1, beta2 : float
        The observer gains β1 [1/s] and β2 [1/s²] (eq. 8).
    dv : float
        The bound dv >= abs(ḋ) of the disturbance's rate the design is for (given, or in inverse mode the
        one that makes ``a`` optimal).
    a : float
        fal's exponent: a* (eq. 28) in design mode, the given a otherwise; 0 < a < 1.
    delta : float
        fal's linear-zone width δ (Remark 1's, or given).
    p1, p2, p3 : float
        The three radii of eq. 26.
    r0 : float
        The radius Theorem 1 guarantees, max(p1, p2, p3).
    eq9 : bool
        Whether condition (9), β1²/2 > β2 > dv, holds; ``eq9_detail`` says how.
    eq9_detail : str
        "holds", or the failing inequalities.
    eq11 : bool
        Whether (11) (at a*) or (29) (at a given a) holds: p3 <= p2.
    mode : str
        "design" (dv given), "given" (a, δ and dv given) or "inverse" (a and δ given).
    delta_source : str
        "remark1" (δ from Remark 1) or "given".
    """

    beta1: float
    beta2: float
    dv: float
    a: float  # a* in design mode, the given a in inverse mode
    delta: float
    p1: float
    p2: float
    p3: float
    r0: float
    eq9: bool
    eq9_detail: str
    eq11: bool
    mode: str  # "design" | "given" | "inverse"
    delta_source: str  # "remark1" | "given"

    def as_dict(self) -> dict[str, object]:
        """The JSON form (``a_star`` in design mode, ``a`` otherwise)."""
        d = asdict(self)
        d["a_star" if self.mode == "design" else "a"] = d.pop("a")
        return d



def check_eq9(beta1: float, beta2: float, dv: float) -> tuple[bool, str]:
    """Condition (9): β1²/2 > β2 > dv; the detail names the part that fails."""
    ok = bool(th.eq9(beta1, beta2, dv))
    parts = []
    if not beta1**2 / 2.0 > beta2:
        parts.append(f"beta1^2/2 > beta2 fails ({beta1**2 / 2.0:g} <= {beta2:g})")
    if not beta2 > dv:
        parts.append(f"beta2 > dv fails ({beta2:g} <= {dv:g})")
    return ok, ("holds" if ok else "; ".join(parts))


def _root(f: Callable[[float], float], lo: float, hi: float, xtol: float) -> float:
    """The root of ``f`` in [lo, hi] (a sign change) by scipy's ``brentq``, to rtol 1e-15. Imported
    here, not with the module: a campaign worker imports this module with the campaign runner, and
    scipy.optimize was most of a worker's start (0.4 of 0.6 s), for a root it is given
    (:func:`runtime.stability.in_flight.remember`)."""
    from scipy.optimize import brentq

    return float(brentq(f, lo, hi, xtol=xtol, rtol=1e-15, maxiter=500))


def optimal_a(beta1: float, beta2: float, dv: float) -> float:
    """a* ∈ (0, 1) with p1(a*) = p2(a*) (eq. 28); requires (9)."""
    f = lambda a: th.p1(a, beta1, beta2, dv) - th.p2(a, beta1, beta2, dv)
    lo, hi = 1e-6, 1.0 - 1e-9
    f_lo, f_hi = f(lo), f(hi)
    if not f_lo < 0.0 < f_hi:
        raise InputError(f"p1 and p2 do not cross in (0, 1) for beta1={beta1}, beta2={beta2}, dv={dv}")
    return _root(f, lo, hi, 1e-15)


def dv_for_a(beta1: float, beta2: float, a: float) -> float:
    """The dv ∈ (0, β2) for which ``a`` is the optimal exponent a* (p1(a) = p2(a))."""
    f = lambda dv: th.p1(a, beta1, beta2, dv) - th.p2(a, beta1, beta2, dv)
    lo, hi = beta2 * 1e-14, beta2 * (1.0 - 1e-12)
    if not f(lo) < 0.0 < f(hi):
        raise InputError(f"no dv in (0, beta2) makes a = {a} optimal for beta1={beta1}, beta2={beta2} "
                         f"(condition (9) needs beta1^2/2 > beta2)")
    return _root(f, lo, hi, 1e-300)


def _report(beta1: float, beta2: float, dv: float, a: float, delta: float, mode: str, source: str) -> Design:
    q1, q2, q3 = th.p1(a, beta1, beta2, dv), th.p2(a, beta1, beta2, dv), th.p3(a, beta1, beta2, dv, delta)
    ok9, detail = check_eq9(beta1, beta2, dv)
    # (11) compares p3 with the common value p1 = p2 at a*; at a given a it is (29): p3 <= p2.
    return Design(beta1, beta2, dv, a, delta, q1, q2, q3, float(th.r0(a, beta1, beta2, dv, delta)), ok9, detail,
                  q3 <= q2, mode, source)


def design(beta1: float, beta2: float, dv: float, delta: float | None = None) -> Design:
    """Remark 1's procedure. Raises InputError on bad numbers or when (9) fails (no a*)."""
    b1, b2, d = fp("beta1", beta1), fp("beta2", beta2), fp("dv", dv)
    if delta is not None:
        fp("delta", delta)
    ok9, detail = check_eq9(b1, b2, d)
    if not ok9:
        raise Eq9Error(b1, b2, d, detail)
    a = optimal_a(b1, b2, d)
    dl = th.remark1_delta(a, b1, b2) if delta is None else float(delta)
    return _report(b1, b2, d, a, dl, "design", "remark1" if delta is None else "given")


def given(beta1: float, beta2: float, a: float, delta: float, dv: float) -> Design:
    """A complete design (β1, β2, a, δ) at a given dv: what the theorem guarantees there."""
    b1, b2, d = fp("beta1", beta1), fp("beta2", beta2), fp("dv", dv)
    return _report(b1, b2, d, validation.open_unit("a", a), fp("delta", delta), "given", "given")


def inverse(beta1: float, beta2: float, a: float, delta: float) -> Design:
    """For a given (β1, β2, a, δ): the dv making a optimal, and what the theorem guarantees."""
    b1, b2 = fp("beta1", beta1), fp("beta2", beta2)
    a = validation.open_unit("a", a)
    dl = fp("delta", delta)
    if not b1**2 / 2.0 > b2:
        raise Eq9Error(b1, b2, float("nan"), f"beta1^2/2 > beta2 fails ({b1**2 / 2.0:g} <= {b2:g})")
    return _report(b1, b2, dv_for_a(b1, b2, a), float(a), dl, "inverse", "given")


def check_settings(beta1: object, beta2: object, dv: object, a: object, delta: object,
                   names: Mapping[str, str] = validation.FLAGS) -> None:
    """``beta1``, ``beta2``, ``dv`` and ``delta`` (where given) finite, > 0 and bounded
    (:func:`runtime.validation.neso_value`), ``a`` in (0, 1); ``names``: how the messages name them."""
    for key, v in (("beta1", beta1), ("beta2", beta2), ("dv", dv), ("delta", delta)):
        if v is not None:
            validation.neso_value(names[key], v)
    if a is not None:
        validation.open_unit(names["a"], a)


def from_settings(beta1: float, beta2: float, dv: float | None = None, a: float | None = None,
                  delta: float | None = None, names: Mapping[str, str] = validation.FLAGS) -> Design:
    """``design-neso``: Remark 1's design (``dv``, optionally ``delta``), or for an existing design
    (``a`` and ``delta``) what the theorem guarantees at ``dv`` (:func:`given`) or the dv that makes
    ``a`` optimal (:func:`inverse`). Raises :class:`Eq9Error` when (9) fails; ``names``: how the
    messages name the settings (:data:`runtime.validation.FLAGS` or ``ARGUMENTS``)."""
    check_settings(beta1, beta2, dv, a, delta, names)
    if dv is not None and a is None:
        return design(beta1, beta2, dv, delta)
    if a is not None and delta is not None:
        return given(beta1, beta2, a, delta, dv) if dv is not None else inverse(beta1, beta2, a, delta)
    n = names
    raise InputError(f"give {n['dv']} (a design; {n['delta']} optional) or {n['a']} and {n['delta']} (an existing "
                     "design)")


class Eq9Error(InputError):
    """Condition (9) fails: Theorem 1's design (the optimality of a*) does not apply."""

    def __init__(self, beta1: float, beta2: float, dv: float, detail: str) -> None:
        self.beta1, self.beta2, self.dv, self.detail = beta1, beta2, dv, detail
        super().__init__(f"condition (9) beta1^2/2 > beta2 > dv does not hold: {detail}")
