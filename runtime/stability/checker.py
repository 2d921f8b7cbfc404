"""Sound check of Theorem 1's conditions dVj/dt < 0 in the regions G1..G4 (paper eqs. 13-25).

Method (an exact reduction to one-variable inequalities, then rigorous bounds):

1. From the symbolic model (:mod:`model.lyapunov`, through :mod:`model.interface`), dVj/dt along eq. (12) is affine in
   (x̃1, x̃2, ḋ, φ) with φ = fal(x̃1): W = c0 + c1·x̃1 + c2·x̃2 + cd·ḋ + cf·φ. The affinity is
   verified symbolically and the coefficients, and those of the regions' affine constraints, are
   evaluated *exactly* in rational arithmetic from the user's floats (:mod:`runtime.stability.exact`), so a
   cancellation such as β1/2·β1 − β1²/2 is exactly 0.
2. The worst case over ḋ ∈ [−dv, dv] is exact: ḋ = dv·sgn(cd). For fixed x̃1 the region is an
   interval of x̃2 bounded by the constraint lines, and W is affine in x̃2, so its supremum over
   x̃2 is at one bound (attained if that constraint is non-strict, approached if strict).
3. The x̃1 axis is cut at every exact breakpoint (line intersections, x̃1-only constraints, 0 and
   ±δ for the branches of fal). On each piece the bound line is fixed, leaving
   s(x̃1) = P + Q·x̃1 + cf·φ(x̃1) with exact P, Q.
4. Each piece is bounded by best-first branch-and-bound in outward-rounded interval arithmetic
   (:mod:`runtime.stability.interval`). An unbounded piece is closed by a monotonicity argument: an
   interval enclosure of s'(x̃1) = Q + cf·a·|x̃1|^(a−1) over [T, ∞) (or (−∞, −T]) proves s
   monotone there, so its supremum on the tail is its value at ±T; if instead s grows without
   bound the piece fails with an explicit point.

Verdicts per region and branch: "holds" when every piece is proved (dVj/dt < 0 at every point,
or ≤ 0 on the bound itself when that bound is excluded from the region, which makes every
member point strictly negative since c2 ≠ 0); "fails" with a counterexample (x̃1, x̃2, ḋ) inside
the region, re-evaluated on the symbolic expression; "unknown" when the iteration budget ran out.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import casadi as ca

from model import interface
from runtime.stability.exact import evaluate
from runtime.stability.interval import Interval, frac_down, frac_up

METHOD = (
    "exact reduction + rigorous 1-D bounds: dV/dt is verified affine in (x1, x2, d_dot, fal) and its "
    "coefficients are computed in exact rational arithmetic; the worst d_dot and the supremum over x2 "
    "(a constraint line) are exact; the remaining one-variable function is bounded on every piece between "
    "exact breakpoints by branch-and-bound in outward-rounded interval arithmetic, unbounded pieces closed "
    "by an interval proof of monotonicity of the derivative"
)
MAX_ITER = 4000  # best-first iterations per piece
REL_TOL = 1e-10  # refinement tolerance of the supremum, relative to the function's scale


@dataclass(frozen=True)
class Params:
    """One NESO design as the checker sees it (floats; converted exactly to rationals)."""

    beta1: float
    beta2: float
    a: float
    delta: float
    r0: float
    dv: float

    def vector(self) -> list[Fraction]:
        """The parameters [β1, β2, a, δ, r0] as exact rationals."""
        return [Fraction(v) for v in (self.beta1, self.beta2, self.a, self.delta, self.r0)]

    def floats(self) -> list[float]:
        """The parameters [β1, β2, a, δ, r0] as floats."""
        return [self.beta1, self.beta2, self.a, self.delta, self.r0]


@dataclass
class Case:
    """The result for one region and one branch of fal."""

    region: str
    branch: str  # "all" | "nonlinear" | "linear"
    verdict: str = "holds"
    sup: float = -math.inf  # best value found (a lower bound of the supremum)
    sup_upper: float = -math.inf  # rigorous upper bound of the supremum
    sup_at: dict[str, float] | None = None
    sup_note: str = ""
    counterexample: dict[str, float] | None = None
    detail: str = ""

    def as_dict(self) -> dict[str, Any]:
        """The JSON form of the case (infinities as strings)."""
        return {
            "branch": self.branch,
            "domain": {"all": "all x1", "nonlinear": "|x1| > delta", "linear": "|x1| <= delta"}[self.branch],
            "verdict": self.verdict,
            "sup": json_num(self.sup),
            "sup_upper": json_num(self.sup_upper),
            "sup_at": self.sup_at,
            "sup_note": self.sup_note,
            "counterexample": self.counterexample,
            "detail": self.detail,
        }


def json_num(v: float) -> float | str:
    """A float for strict JSON: infinities as the strings \"inf\" / \"-inf\"."""
    return v if math.isfinite(v) else ("inf" if v > 0 else "-inf")


@dataclass(frozen=True)
class Line:
    """x̃2 = m·x̃1 + n from constraint ``index`` (exact), with the constraint's strictness."""

    m: Fraction
    n: Fraction
    strict: bool
    index: int

    def at(self, x: Fraction) -> Fraction:
        """x̃2 on the line at x̃1 = x (exact)."""
        return self.m * x + self.n


@dataclass
class _Piece:
    lo: Fraction | None  # None = −∞
    hi: Fraction | None  # None = +∞
    point: bool = False


@dataclass
class _Reduced:
    """s(x1) = P + Q·x1 + cf·φ(x1) on a piece, with what must be proved about it."""

    P: Fraction
    Q: Fraction
    cf: Fraction
    line: Line | None
    nonstrict: bool  # True: s <= 0 suffices (the bound is excluded); False: s < 0 needed
    best_x: float = math.nan
    best: float = -math.inf
    upper: float = -math.inf
    status: str = "proved"
    iv: tuple[Interval, Interval, Interval] | None = None  # cached enclosures of P, Q, cf

    def intervals(self) -> tuple[Interval, Interval, Interval]:
        """Enclosures of P, Q and cf (computed once)."""
        if self.iv is None:
            self.iv = (Interval.point(self.P), Interval.point(self.Q), Interval.point(self.cf))
        return self.iv


class Checker:
    """The rigorous engine for one design (:class:`Params`)."""

    def __init__(self, params: Params) -> None:
        self.p = params
        self.pv = params.vector()
        self.dv = Fraction(params.dv)
        a = Fraction(params.a)
        self.a_iv = Interval.point(a)
        self.a_minus_1 = Interval.point(a - 1)
        # K = δ^(a−1), the slope of the linear branch of fal
        self.k_lin = Interval.point(Fraction(params.delta)).pow_pos(self.a_minus_1)
        self.delta = Fraction(params.delta)
        self._cons: dict[str, list[tuple[Fraction, Fraction, Fraction, bool]]] = {}

    # ---- exact structure -------------------------------------------------------------------
    def _coefficients(self, f: ca.Function) -> list[Fraction]:
        """The exact coefficients [c0, c_x1, c_x2, c_ddot, c_phi] of an affine coefficient Function."""
        return [Fraction(v) for v in evaluate(f, [self.pv])[0]]

    def constraints(self, region: str) -> list[tuple[Fraction, Fraction, Fraction, bool]]:
        """(e0, e1, e2, strict) of each constraint e0 + e1·x̃1 + e2·x̃2 (>|≥) 0, exact."""
        if region in self._cons:
            return self._cons[region]
        out = []
        info = interface.region_info(region)
        for k, (g, strict) in enumerate(zip(interface.constraint_coefficient_functions(region), info.strict)):
            c0, c1, c2, cd, cf = self._coefficients(g)
            if cd or cf:
                raise ValueError(f"{region}: constraint {info.constraint_text[k]} depends on d_dot or fal")
            out.append((c0, c1, c2, strict))
        self._cons[region] = out
        return out

    def member(self, region: str, x1: Fraction, x2: Fraction) -> bool:
        """Exact membership of (x̃1, x̃2) in a region."""
        for e0, e1, e2, strict in self.constraints(region):
            g = e0 + e1 * x1 + e2 * x2
            if g < 0 or (strict and g == 0):
                return False
        return True

    # ---- the check ------------------------------------------------------------------------
    def check(self, region: str) -> list[Case]:
        """The cases (per branch of fal) of one region, each with its verdict and supremum."""
        c0, c1, c2, cd, cf = self._coefficients(interface.dvdt_coefficient_function(region))
        d_star = self.dv if cd > 0 else -self.dv if cd < 0 else Fraction(0)
        c0s = c0 + abs(cd) * self.dv
        cons = self.constraints(region)
        branches = ["all"] if cf == 0 else ["nonlinear", "linear"]
        cases = []
        for br in branches:
            case = Case(region, br)
            for piece in self._pieces(cons, br):
                red = self._reduce(piece, cons, c0s, c1, c2, cf)
                if red is None:
                    continue  # empty part of the region
                self._analyze(red, piece, br)
                self._merge(case, red, piece, region, c2, d_star)
            if case.sup_at is None and case.verdict == "holds":
                case.detail = "the region is empty on this branch"
                case.sup = case.sup_upper = -math.inf
            cases.append(case)
        return cases

    def _pieces(self, cons: list[tuple[Fraction, Fraction, Fraction, bool]], branch: str) -> list[_Piece]:
        pts: set[Fraction] = {Fraction(0), self.delta, -self.delta}
        x1_only = [(e0, e1) for e0, e1, e2, _ in cons if e2 == 0 and e1 != 0]
        pts.update(-e0 / e1 for e0, e1 in x1_only)
        lines = [(-e1 / e2, -e0 / e2) for e0, e1, e2, _ in cons if e2 != 0]
        for i in range(len(lines)):
            for j in range(i + 1, len(lines)):
                (m1, n1), (m2, n2) = lines[i], lines[j]
                if m1 != m2:
                    pts.add((n2 - n1) / (m1 - m2))
        # restrict to the branch's domain: nonlinear |x1| > δ, linear |x1| ≤ δ
        if branch == "linear":
            lo, hi = -self.delta, self.delta
            xs = sorted(p for p in pts if lo <= p <= hi)
            out = [_Piece(x, x, True) for x in xs]
            out += [_Piece(a, b) for a, b in zip(xs, xs[1:])]
            return out
        xs = sorted(pts)
        out = [_Piece(None, xs[0]), _Piece(xs[-1], None)]
        out += [_Piece(a, b) for a, b in zip(xs, xs[1:])]
        out += [_Piece(x, x, True) for x in xs]
        if branch == "nonlinear":
            d = self.delta

            def inside(pc: _Piece) -> bool:
                if pc.point:
                    return abs(pc.lo) > d  # type: ignore[arg-type]
                lo = pc.lo if pc.lo is not None else -d - 1
                hi = pc.hi if pc.hi is not None else d + 1
                return hi <= -d or lo >= d  # open pieces lie wholly on one side of ±δ

            out = [pc for pc in out if inside(pc)]
        return out

    @staticmethod
    def _sample(pc: _Piece) -> Fraction:
        lo, hi = pc.lo, pc.hi
        if lo is not None and (pc.point or hi is None):
            return lo if pc.point else lo + 1 + abs(lo)
        if hi is not None:
            return hi - 1 - abs(hi) if lo is None else (lo + hi) / 2
        return Fraction(0)

    def _reduce(self, pc: _Piece, cons: list[tuple[Fraction, Fraction, Fraction, bool]], c0s: Fraction,
                c1: Fraction, c2: Fraction, cf: Fraction) -> _Reduced | None:
        xs = self._sample(pc)
        lower: list[tuple[Fraction, Line]] = []
        upper: list[tuple[Fraction, Line]] = []
        for i, (e0, e1, e2, strict) in enumerate(cons):
            if e2 == 0:
                g = e0 + e1 * xs
                if g < 0 or (strict and g == 0):
                    return None
                continue
            line = Line(-e1 / e2, -e0 / e2, strict, i)
            (lower if e2 > 0 else upper).append((line.at(xs), line))

        def envelope(items: list[tuple[Fraction, Line]], pick: Any) -> tuple[Fraction, Line] | None:
            if not items:
                return None
            best = pick(v for v, _ in items)
            tied = [ln for v, ln in items if v == best]
            # on an open piece lines that tie at the sample coincide there; a strict one excludes it
            ln = next((t for t in tied if t.strict), tied[0])
            return best, ln

        lo_b, hi_b = envelope(lower, max), envelope(upper, min)
        if lo_b and hi_b:
            if lo_b[0] > hi_b[0] or (lo_b[0] == hi_b[0] and (lo_b[1].strict or hi_b[1].strict)):
                return None
        if c2 == 0:
            return _Reduced(c0s, c1, cf, None, False)
        chosen = hi_b if c2 > 0 else lo_b
        if chosen is None:
            # W grows without bound in x2 inside the region
            red = _Reduced(c0s, c1, cf, None, False, status="unbounded")
            red.best, red.upper, red.best_x = math.inf, math.inf, float(xs)
            return red
        ln = chosen[1]
        return _Reduced(c0s + c2 * ln.n, c1 + c2 * ln.m, cf, ln, ln.strict)

    # ---- one-variable bounds --------------------------------------------------------------
    def _phi(self, x: Interval, branch: str) -> Interval:
        if branch == "linear":
            return x * self.k_lin
        if branch == "all":
            return Interval(0.0, 0.0)
        if x.lo >= 0.0:
            return x.pow_pos(self.a_iv)
        return -Interval(-x.hi, -x.lo).pow_pos(self.a_iv)

    def _s(self, red: _Reduced, x: Interval, branch: str) -> Interval:
        p, q, cf = red.intervals()
        out = p + q * x
        if red.cf != 0:
            out = out + cf * self._phi(x, branch)
        return out

    def _violates(self, red: _Reduced, lo_bound: float) -> bool:
        return lo_bound > 0.0 if red.nonstrict else lo_bound >= 0.0

    def _proved(self, red: _Reduced, hi_bound: float) -> bool:
        return hi_bound <= 0.0 if red.nonstrict else hi_bound < 0.0

    def _tail(self, red: _Reduced, start: float, sign: int, branch: str) -> float | None:
        """T ≥ |start| beyond which s is monotone toward the finite end; None if s → +∞ there."""
        q, cf = red.Q, red.cf
        if sign > 0 and (q > 0 or (q == 0 and cf > 0)):
            return None
        if sign < 0 and (q < 0 or (q == 0 and cf < 0)):
            return None
        scale = max(abs(start), float(self.delta), self.p.r0, 1e-300)
        t = abs(start) + scale
        for _ in range(400):
            # s' = Q + cf·a·|x|^(a−1), |x|^(a−1) ∈ (0, t^(a−1)] for |x| ≥ t
            w = Interval(0.0, Interval.point(t).pow_pos(self.a_minus_1).hi) if branch == "nonlinear" else Interval(
                0.0, 0.0)
            ds = Interval.point(q) + Interval.point(cf) * self.a_iv * w
            if (sign > 0 and ds.hi <= 0.0) or (sign < 0 and ds.lo >= 0.0):
                return t
            t *= 2.0
        return None

    def _analyze(self, red: _Reduced, pc: _Piece, branch: str) -> None:
        if red.status == "unbounded":
            return
        if pc.point:
            x = Interval.point(pc.lo)  # type: ignore[arg-type]
            s = self._s(red, x, branch)
            red.best, red.upper, red.best_x = s.lo, s.hi, float(pc.lo)  # type: ignore[arg-type]
            red.status = "violated" if self._violates(red, s.lo) else "proved" if self._proved(red, s.hi) else "open"
            return
        lo = frac_up(pc.lo) if pc.lo is not None else None
        hi = frac_down(pc.hi) if pc.hi is not None else None
        if lo is None:
            t = self._tail(red, hi if hi is not None else 0.0, -1, branch)
            if t is None:
                self._diverges(red, hi, -1, branch)
                return
            lo = -t if hi is None or -t < hi else hi - 1.0
        if hi is None:
            t = self._tail(red, lo, +1, branch)
            if t is None:
                self._diverges(red, lo, +1, branch)
                return
            hi = t if t > lo else lo + 1.0
        self._branch_and_bound(red, lo, hi, branch)

    def _diverges(self, red: _Reduced, start: float | None, sign: int, branch: str) -> None:
        x = (abs(start) if start is not None else 1.0) + max(self.p.r0, 1.0)
        for _ in range(2000):
            xv = sign * x
            s = self._s(red, Interval.point(xv), branch)
            if self._violates(red, s.lo):
                red.status, red.best, red.upper, red.best_x = "violated", s.lo, math.inf, xv
                return
            x *= 2.0
        red.status, red.upper = "open", math.inf

    def _branch_and_bound(self, red: _Reduced, lo: float, hi: float, branch: str) -> None:
        def upper(a: float, b: float) -> float:
            return self._s(red, Interval(a, b), branch).hi

        def point(x: float) -> float:
            return self._s(red, Interval(x, x), branch).lo

        heap: list[tuple[float, float, float]] = [(-upper(lo, hi), lo, hi)]
        best, best_x = -math.inf, lo
        for x in (lo, hi, 0.5 * lo + 0.5 * hi):  # ends of the closure: for the supremum only
            v = point(x)
            if v > best:
                best, best_x = v, x
        violation: tuple[float, float] | None = None
        for _ in range(MAX_ITER):
            neg_ub, a, b = heapq.heappop(heap)
            ub = -neg_ub
            scale = abs(best) + abs(ub) + 1e-300
            if ub - best <= REL_TOL * scale or b - a <= 4 * math.ulp(max(abs(a), abs(b))):
                heapq.heappush(heap, (neg_ub, a, b))
                break
            m = 0.5 * a + 0.5 * b
            v = point(m)
            if v > best:
                best, best_x = v, m
            if violation is None and self._violates(red, v):
                violation = (v, m)
            heapq.heappush(heap, (-upper(a, m), a, m))
            heapq.heappush(heap, (-upper(m, b), m, b))
        global_ub = -heap[0][0]
        red.best, red.best_x, red.upper = best, best_x, global_ub
        if violation is not None:
            red.status, red.best, red.best_x = "violated", violation[0], violation[1]
        elif self._proved(red, global_ub):
            red.status = "proved"
        else:
            red.status = "open"

    # ---- assembling the case --------------------------------------------------------------
    def _merge(self, case: Case, red: _Reduced, pc: _Piece, region: str, c2: Fraction, d_star: Fraction) -> None:
        if red.status == "unbounded":
            x1 = Fraction(red.best_x)
            case.verdict = "fails"
            case.sup = case.sup_upper = math.inf
            case.counterexample = self._counterexample(region, x1, None, c2, d_star)
            case.detail = "dV/dt is unbounded above in the region (no x2 bound on the side it grows)"
            return
        if red.upper > case.sup_upper:
            case.sup_upper = red.upper
        if red.best > case.sup or case.sup_at is None:
            case.sup = red.best
            bx = red.best_x
            x2 = float(red.line.at(Fraction(bx))) if red.line is not None else math.nan
            case.sup_at = {"x1": bx, "x2": x2, "d_dot": float(d_star)}
            notes = []
            if red.line is not None and red.line.strict:
                notes.append(f"approached on the excluded boundary of constraint {red.line.index} "
                             f"({_constraint_text(region, red.line.index)})")
            elif red.line is not None:
                notes.append(f"attained on the boundary of constraint {red.line.index} "
                             f"({_constraint_text(region, red.line.index)})")
            else:
                notes.append("attained")
            ends = [e for e in (pc.lo, pc.hi) if e is not None and abs(float(e) - bx) <= 1e-12 * (abs(bx) + 1e-300)]
            if ends and not pc.point:
                notes.append(f"x1 -> {float(ends[0]):.17g}, an end of the piece")
            case.sup_note = "; ".join(notes)
        if red.status == "violated":
            cx = self._counterexample(region, Fraction(red.best_x), red.line, c2, d_star)
            if cx is not None:
                case.verdict, case.detail = "fails", ""
                if case.counterexample is None or cx["dVdt"] > case.counterexample["dVdt"]:
                    case.counterexample = cx
            elif case.verdict == "holds":
                case.verdict = "unknown"
                case.detail = "a violating point was bounded but could not be placed inside the region in floats"
        elif red.status == "open" and case.verdict == "holds":
            case.verdict = "unknown"
            case.detail = "the bounds did not separate the supremum from 0 within the iteration budget"

    def _counterexample(self, region: str, x1: Fraction, line: Line | None, c2: Fraction,
                        d_star: Fraction) -> dict[str, float] | None:
        """A float point inside the region where the symbolic dV/dt (re-evaluated) is >= 0."""
        x1f = float(x1)
        x1e = Fraction(x1f)
        if line is None:
            # any feasible x2; W does not depend on it (c2 = 0) or grows with it (unbounded)
            base = 0.0
            cands = [base + s * 10.0**k for k in range(0, 300, 3) for s in (1.0, -1.0)] + [0.0]
        else:
            on = line.at(x1e)
            step = abs(float(on)) * 1e-15 + 1e-300
            cands = []
            for k in range(60):
                inward = step * 2.0**k * (-1.0 if c2 > 0 else 1.0)
                cands.append(float(on) + inward)
        f = interface.dvdt_function(region, None)
        for x2f in cands:
            if not self.member(region, x1e, Fraction(x2f)):
                continue
            val = float(f(x1f, x2f, float(d_star), self.p.floats()))
            if val >= 0.0:
                return {"x1": x1f, "x2": x2f, "d_dot": float(d_star), "dVdt": val}
        return None


def _constraint_text(region: str, index: int) -> str:
    return interface.region_info(region).constraint_text[index]


def check_all(params: Params) -> dict[str, list[Case]]:
    """Every region's cases for one design."""
    ch = Checker(params)
    return {g: ch.check(g) for g in interface.REGIONS}


def aggregate(verdicts: list[str]) -> str:
    """One verdict from several (cases of a region, regions of a group): fails > unknown > holds."""
    return "fails" if "fails" in verdicts else "unknown" if "unknown" in verdicts else "holds"


def verdict_of(cases: list[Case]) -> str:
    """A region's verdict from its cases."""
    return aggregate([c.verdict for c in cases])
