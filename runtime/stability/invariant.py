"""Invariant sets of the NESO's observation error: the bound that holds, continuous and sampled, with noise.

Theorem 1's region conditions (:mod:`runtime.stability.checker`) do not make G0 invariant. Here a set
S_c = {V ≤ c} of the smooth candidate V of :mod:`model.invariant` (shape q = [ε, ε·β1, 1]) is

* found in floating point: ε by a golden-section search, c as the largest V where the worst
  admissible input can make V grow (continuous) or the smallest c whose set the one-period map
  sends into itself on a dense sample (sampled);
* proved soundly, on boxes in the (x̃1, v) plane (v = x̃2 − β1·x̃1) enclosed in outward-rounded
  interval arithmetic (:mod:`runtime.stability.interval_graph`, on the model's own CasADi graphs):

  - continuous time (eq. 12, |ḋ| ≤ dv, |n| ≤ n̄): every box meeting the level set {V = c} has
    dV/dt < 0 over the box × every input; then no trajectory leaves S_c (the vector field points
    strictly inward on its boundary, for every admissible input);
  - sampled (the generated observer's period, :func:`model.invariant.sampled_error_map`): every box
    meeting S_c is mapped, for every input σ ∈ [−dv, dv], J ∈ [−dv·T, dv·T], n0, n1 ∈ [−n̄, n̄],
    into S_c (V of the image's enclosure ≤ c); then S_c is invariant under the discrete map.

  A box that proves neither is split; when the budget runs out the verdict is "unknown", or "fails"
  with a point of S_c and an input that leave it (the violation proved in interval arithmetic).

The bound is the box [−X1, X1] × [−X2, X2] around S_c in (x̃1, x̃2): X1 from V ≥ ½(k − ε²)·x̃1² +
β2·Φ(x̃1), increasing in |x̃1|; X2 the hull of the boxes that meet S_c. Both are sound outer bounds.
The floats the observer computes with are not part of the proof (real-arithmetic RK4, as the
generated C computes it up to rounding of about 1e-16 relative).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from functools import cache
from typing import Any

import casadi as ca
import numpy as np

from model import interface
from runtime.stability.interval_graph import IA, evaluate

#: Refinement levels and the largest number of boxes per level of a sound check.
MAX_LEVELS = 18
MAX_BOXES = 40_000
#: The largest number of items (state box × input cell) per level of a sampled check.
MAX_ITEMS = 160_000
#: The same for a proof of a wider set, tried when the narrower ones are not proved
#: (:data:`runtime.stability.bounds.WIDER`; about 0.9 GB at its peak).
MAX_ITEMS_WIDE = 3_000_000
#: Items per vectorised enclosure of the sampled map.
CHUNK = 20_000
#: The proofs' first parts of the ramp σ's range and of each measurement error's range (refined where
#: an item does not prove).
SIGMA_CELLS = 4
NOISE_CELLS = 1
#: The search's grid (per axis) and its golden-section iterations for ε.
GRID = 121
EPS_ITER = 9


@dataclass(frozen=True)
class Channel:
    """One NESO channel: gains β1 [1/s], β2 [1/s²], fal's a and δ, the rate bound dv of ḋ, and the
    measurement error bound n̄ (noise plus bias, the channel's unit: rad for group 1, rad/s for 2)."""

    beta1: float
    beta2: float
    a: float
    delta: float
    dv: float
    noise: float = 0.0

    @property
    def p(self) -> list[float]:
        """[β1, β2, a, δ]."""
        return [self.beta1, self.beta2, self.a, self.delta]

    def scale(self) -> float:
        """A length of x̃1 for grids: the static worst case's equilibrium (dv/β2)^(1/a) (eq. 28's p1)
        or the measurement error, whichever is larger."""
        return max((self.dv / self.beta2) ** (1.0 / self.a), self.noise, 1e-300)


@dataclass
class Certificate:
    """A sound verdict on S_c = {V ≤ c} and the bound it gives.

    Attributes
    ----------
    kind : str
        "continuous" or "sampled".
    verdict : str
        "holds" (S_c proved invariant), "fails" (``counterexample``: a point of S_c and an input that
        leave it) or "unknown" (the refinement budget ran out).
    eps, c : float
        The candidate's shape ε (q = [ε, ε·β1, 1]) and level.
    x1_bound, x2_bound : float
        Sound bounds of |x̃1| [channel unit] and |x̃2| [unit/s] over S_c.
    margin : float
        Continuous: the largest upper bound of dV/dt on the boundary boxes (< 0 when proved);
        sampled: the largest V(F(box)) − c (≤ 0 when proved).
    boxes : int
        Boxes enclosed in the proof.
    seconds : float
        Its wall time.
    """

    kind: str
    verdict: str
    eps: float
    c: float
    x1_bound: float
    x2_bound: float
    margin: float
    boxes: int
    seconds: float
    period: float | None = None
    substeps: int | None = None
    noise: float = 0.0
    counterexample: dict[str, float] | None = None
    detail: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """The JSON form."""
        return asdict(self)


# ---- the model's functions -------------------------------------------------------------------------
@cache
def _functions(substeps: int = 0) -> tuple[ca.Function, ...]:
    if substeps:
        return (interface.sampled_error_map_function(substeps), interface.sampled_level_function(substeps),
                interface.sampled_worst_jump_function(substeps))
    return (interface.invariant_candidate_function(), interface.invariant_rate_function(),
            interface.invariant_rate_with_gradient_function())


def shape(ch: Channel, eps: float) -> list[float]:
    """q = [ε, ε·β1, 1]: k = ε·β1 cancels the x̃1·v term of dV/dt, λ = 1 its fal·v term."""
    return [eps, eps * ch.beta1, 1.0]


def _vf(e1: np.ndarray, v: np.ndarray, q: list[float], ch: Channel) -> np.ndarray:
    f = _functions()[0]
    n = e1.size
    return np.asarray(f.map(n)(e1.reshape(1, -1), v.reshape(1, -1), q, ch.p)).ravel()


def _dvf(e1: np.ndarray, v: np.ndarray, w: float, nn: float, q: list[float], ch: Channel) -> np.ndarray:
    f = _functions()[1]
    n = e1.size
    return np.asarray(f.map(n)(e1.reshape(1, -1), v.reshape(1, -1), w, nn, q, ch.p)).ravel()


def _noise_points(ch: Channel) -> list[float]:
    return [0.0] if ch.noise == 0.0 else list(np.linspace(-ch.noise, ch.noise, 5))


# ---- bounds of S_c -----------------------------------------------------------------------------------
def _vmin_lo(x: float, q: list[float], ch: Channel) -> float:
    """A rigorous lower bound of min over v of V(x, v) = V(x, −ε·x) (q = [ε, k, λ], k ≥ ε²)."""
    f = _functions()[0]
    xi = IA.of(x)
    vi = IA.of(-np.nextafter(q[0] * x, np.inf), -np.nextafter(q[0] * x, -np.inf))
    out = evaluate(f, [[xi], [vi], [IA.of(t) for t in q], [IA.of(t) for t in ch.p]])[0][0]
    return float(out.lo)


def x1_extent(c: float, q: list[float], ch: Channel) -> float:
    """A float X1 with V > c wherever |x̃1| ≥ X1 (proved: V(x̃1, ·) ≥ V(x̃1, −ε·x̃1), increasing in |x̃1|)."""
    eps, k, lam = q
    if not (k >= eps * eps and lam > 0.0):  # exact comparisons of floats: the argument needs k ≥ ε²
        raise ValueError("the candidate needs k >= eps^2 and lam > 0")
    lo, hi = 0.0, ch.scale()
    while _vmin_lo(hi, q, ch) <= c:
        lo, hi = hi, 2.0 * hi
        if hi > 1e150:
            raise ValueError("the level set is unbounded in x1")
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if _vmin_lo(mid, q, ch) > c:
            hi = mid
        else:
            lo = mid
    return hi


def v_extent(c: float, q: list[float]) -> float:
    """A float bound of |v| on S_c: V ≥ ½(1 − ε²/k)·v² (minimising ½k·x̃1² + ε·x̃1·v over x̃1, Φ ≥ 0)."""
    eps, k, _ = q
    frac = 1.0 - eps * eps / k
    return float(np.nextafter(math.sqrt(2.0 * c / frac) * (1.0 + 1e-12), np.inf))


# ---- the float search ---------------------------------------------------------------------------------
def boundary_points(c: float, q: list[float], ch: Channel, n: int = 2000) -> tuple[np.ndarray, np.ndarray]:
    """n points of {V = c} in floats (bisection along rays of the scaled (x̃1, v) plane)."""
    X1, vb = x1_extent(c, q, ch), v_extent(c, q)
    th = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
    u1, u2 = X1 * np.cos(th), vb * np.sin(th)
    lo, hi = np.zeros(n), np.full(n, 1.0)  # S_c lies inside the box [−X1, X1] × [−vb, vb]: ray end outside
    for _ in range(55):
        m = 0.5 * (lo + hi)
        inside = _vf(m * u1, m * u2, q, ch) < c
        lo, hi = np.where(inside, m, lo), np.where(inside, hi, m)
    return lo * u1, lo * u2


def _max_rate(e1: np.ndarray, v: np.ndarray, q: list[float], ch: Channel) -> np.ndarray:
    out = np.full(e1.size, -np.inf)
    for nn in _noise_points(ch):
        for w in (-ch.dv, ch.dv):
            out = np.maximum(out, _dvf(e1, v, w, nn, q, ch))
    return out


def continuous_level(ch: Channel, eps: float, grid: int = GRID, refine: bool = True) -> float:
    """The smallest level (in floats) whose boundary has dV/dt < 0 for every |ḋ| ≤ dv, |n| ≤ n̄ tried: the
    largest V on a grid where dV/dt can be ≥ 0, raised by 1 % steps until no point of the level set
    (sampled densely) can grow. To be proved by :func:`prove_continuous`."""
    q = shape(ch, eps)
    s = ch.scale()
    half = 8.0 * s
    c = None
    for _ in range(12):
        g1, g2 = np.meshgrid(np.linspace(-half, half, grid), np.linspace(-half * ch.beta1, half * ch.beta1, grid))
        e1, v = g1.ravel(), g2.ravel()
        grow = _max_rate(e1, v, q, ch) >= 0.0
        edge = (np.abs(e1) >= 0.999 * half) | (np.abs(v) >= 0.999 * half * ch.beta1)
        if not np.any(grow & edge):
            vals = _vf(e1, v, q, ch)
            c = float(vals[grow].max()) if np.any(grow) else float(np.min(vals[vals > 0.0]))
            break
        half *= 2.0
    if c is None:
        raise ValueError("dV/dt >= 0 reaches the edge of every grid: no bounded invariant sublevel set found")
    if not refine:
        return c
    for _ in range(400):
        b1, b2 = boundary_points(c, q, ch)
        if float(np.max(_max_rate(b1, b2, q, ch))) < 0.0:
            return c
        c *= 1.01
    raise ValueError("no level of the candidate found whose boundary points inward")


def _golden(f: Any, lo: float, hi: float, iters: int) -> tuple[float, float]:
    g = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = lo, hi
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(iters):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = f(d)
    return (c, fc) if fc < fd else (d, fd)


def best_continuous(ch: Channel, grid: int = GRID, iters: int = EPS_ITER) -> tuple[float, float]:
    """(ε, c): the shape with the smallest x̃1 extent of its continuous level (golden section in log ε)."""
    def extent(log_eps: float) -> float:
        eps = ch.beta1 * math.exp(log_eps)
        q = shape(ch, eps)
        return x1_extent(continuous_level(ch, eps, grid, refine=False), q, ch)

    log_eps, _ = _golden(extent, math.log(1e-3), math.log(0.9), iters)
    eps = ch.beta1 * math.exp(log_eps)
    return eps, continuous_level(ch, eps, grid)


# ---- sound checks ------------------------------------------------------------------------------------
def _grid_boxes(x1: float, vb: float, n: int) -> tuple[np.ndarray, ...]:
    edges1, edges2 = np.linspace(-x1, x1, n + 1), np.linspace(-vb, vb, n + 1)
    lo1, lo2 = np.meshgrid(edges1[:-1], edges2[:-1])
    hi1, hi2 = np.meshgrid(edges1[1:], edges2[1:])
    return lo1.ravel(), hi1.ravel(), lo2.ravel(), hi2.ravel()


def _split(b: tuple[np.ndarray, ...], mask: np.ndarray) -> tuple[np.ndarray, ...]:
    lo1, hi1, lo2, hi2 = (x[mask] for x in b)
    m1, m2 = 0.5 * lo1 + 0.5 * hi1, 0.5 * lo2 + 0.5 * hi2
    return (np.concatenate([lo1, m1, lo1, m1]), np.concatenate([m1, hi1, m1, hi1]),
            np.concatenate([lo2, lo2, m2, m2]), np.concatenate([m2, m2, hi2, hi2]))


def _v_enclosure(b: tuple[np.ndarray, ...], q: list[float], ch: Channel) -> IA:
    return evaluate(_functions()[0], [[IA.of(b[0], b[1])], [IA.of(b[2], b[3])], [IA.of(t) for t in q],
                                      [IA.of(t) for t in ch.p]])[0][0]


def _e2_hull(b: tuple[np.ndarray, ...], ch: Channel) -> float:
    """max |x̃2| = |v + β1·x̃1| over the boxes, outward-rounded."""
    e1 = IA.of(b[0], b[1])
    v = IA.of(b[2], b[3])
    prod_lo = np.nextafter(np.minimum(ch.beta1 * e1.lo, ch.beta1 * e1.hi), -np.inf)
    prod_hi = np.nextafter(np.maximum(ch.beta1 * e1.lo, ch.beta1 * e1.hi), np.inf)
    lo = np.nextafter(v.lo + prod_lo, -np.inf)
    hi = np.nextafter(v.hi + prod_hi, np.inf)
    return float(max(np.max(-lo), np.max(hi))) if lo.size else 0.0


def _centered_parts(f: ca.Function, lo: list[np.ndarray], hi: list[np.ndarray], fixed: list[list[float]]
                    ) -> tuple[IA, list[np.ndarray]]:
    """An enclosure of output 0 of ``f`` (output 1: its gradient in the first len(lo) inputs) over the
    boxes [lo, hi], the mean-value form f(m) + ∇f(box)·(box − m) intersected with the natural one, and,
    per input, its share of the enclosure's excess: the width of the
    gradient's enclosure times the input's width (the dimension whose split tightens the form most)."""
    box = [[IA.of(a, b)] for a, b in zip(lo, hi)]
    rest = [[IA.of(t) for t in vals] for vals in fixed]
    nat = evaluate(f, box + rest)
    mids = [0.5 * a + 0.5 * b for a, b in zip(lo, hi)]
    at_m = evaluate(f, [[IA.of(m)] for m in mids] + rest)[0][0]
    out = at_m
    shares = []
    for i, (a, b, m) in enumerate(zip(lo, hi, mids)):
        dx = IA(np.nextafter(a - m, -np.inf), np.nextafter(b - m, np.inf))
        g = nat[1][i]
        out = out + g * dx
        shares.append(np.broadcast_to((g.hi - g.lo) * (b - a), np.shape(a)))
    return out.intersect(nat[0][0]), shares


def _split_choice(shares: list[np.ndarray], inputs: list[int], rel: list[np.ndarray]) -> np.ndarray:
    """Per item, which to halve: −1 the state box (both axes), or k the k-th of the splittable ``inputs``
    (indices into ``shares``), whichever carries the largest share of the enclosure's excess. Where a
    share is not finite (a gradient unbounded over the item: fal's |e|^(a−1) where e = x̃1 − n spans 0),
    the widest relative to its whole range (``rel``, indexed as ``shares``) is halved instead."""
    state = np.maximum(shares[0], shares[1])
    if not inputs:
        return np.full(state.shape, -1)
    other = np.stack([shares[i] for i in inputs])
    best = np.argmax(other, axis=0)
    by_share = np.where(np.take_along_axis(other, best[None], 0)[0] > state, best, -1)
    r_state = np.maximum(rel[0], rel[1])
    r_other = np.stack([rel[i] for i in inputs])
    r_best = np.argmax(r_other, axis=0)
    by_width = np.where(np.take_along_axis(r_other, r_best[None], 0)[0] > r_state, r_best, -1)
    finite = np.isfinite(state) & np.all(np.isfinite(other), axis=0)
    return np.where(finite, by_share, by_width)


def _relative_widths(lo: list[np.ndarray], hi: list[np.ndarray], ranges: list[float]) -> list[np.ndarray]:
    """Each dimension's width over its whole range (0 for a range of 0: never halved for its width)."""
    return [(b - a) / r if r > 0.0 else np.zeros(np.shape(a)) for a, b, r in zip(lo, hi, ranges)]


def _split_items(b: tuple[np.ndarray, ...], mask: np.ndarray, choice: np.ndarray) -> tuple[np.ndarray, ...]:
    """The items b[mask] halved as ``choice`` says (:func:`_split_choice`): the state box (ends 0..3) into
    four, or input k (ends 4 + 2k, 5 + 2k) into two. The children cover their parent."""
    sel = tuple(x[mask] for x in b)
    n_inputs = (len(b) - 4) // 2
    # An item whose choice names no part would be dropped unproved: the proof would be unsound, so refuse loudly.
    if choice.shape != sel[0].shape or np.any((choice < -1) | (choice >= n_inputs)):
        raise ValueError(f"choice: each entry must be -1 (the state box) or an input index in [0, {n_inputs}) "
                         f"for each of the {sel[0].size} items; got {choice!r}")
    parts: list[tuple[np.ndarray, ...]] = []
    st = choice < 0
    if np.any(st):
        parts.append(_split(sel[:4], st) + tuple(np.tile(x[st], 4) for x in sel[4:]))
    for k in range(n_inputs):
        sk = choice == k
        if not np.any(sk):
            continue
        s = [x[sk] for x in sel]
        lo, hi = s[4 + 2 * k], s[5 + 2 * k]
        mid = 0.5 * lo + 0.5 * hi
        for a, z in ((lo, mid), (mid, hi)):
            t = list(s)
            t[4 + 2 * k], t[5 + 2 * k] = a, z
            parts.append(tuple(t))
    if not parts:
        return tuple(np.zeros(0) for _ in b)
    return tuple(np.concatenate([p[i] for p in parts]) for i in range(len(b)))


def _with_cells(boxes: tuple[np.ndarray, ...], cells: np.ndarray) -> tuple[np.ndarray, ...]:
    """Every state box paired with every input cell (rows of input ends): the items of a proof."""
    nb, nc = boxes[0].size, cells.shape[0]
    return tuple(np.repeat(x, nc) for x in boxes) + tuple(np.tile(cells[:, i], nb) for i in range(cells.shape[1]))


def _first_items(ch: Channel, eps: float, c: float, cells: np.ndarray, start: int
                 ) -> tuple[list[float], float, float, tuple[np.ndarray, ...]]:
    """A proof's start: V's shape, the set's bounds X1 on |x̃1| and vb on |v|, and the items of a
    start × start grid of S_c's bounding box paired with every input cell."""
    q = shape(ch, eps)
    X1, vb = x1_extent(c, q, ch), v_extent(c, q)
    return q, X1, vb, _with_cells(_grid_boxes(X1, vb, start), cells)


def prove_continuous(ch: Channel, eps: float, c: float, start: int = 48) -> Certificate:
    """Soundly check that S_c is invariant for eq. (12) (|ḋ| ≤ dv, |n| ≤ n̄): dV/dt < 0 on every box
    meeting {V = c}, for every input.

    The items are state boxes × cells of the measurement error n; an item not proved is halved where
    its enclosure's excess lies (the state box into four, or its n cell into two), so a wide n̄ does not
    keep an excess no refinement of the state removes. ḋ enters dV/dt affinely and is kept whole."""
    t0 = time.perf_counter()
    fgrad = _functions()[2]
    ne = np.linspace(-ch.noise, ch.noise, NOISE_CELLS + 1) if ch.noise > 0.0 else np.zeros(2)
    q, X1, vb, todo = _first_items(ch, eps, c, np.column_stack([ne[:-1], ne[1:]]), start)
    count, margin = 0, -math.inf
    kept: list[tuple[np.ndarray, ...]] = []
    verdict, detail, cx = "holds", "", None
    for level in range(MAX_LEVELS + 1):
        count += todo[0].size
        vv = _v_enclosure(todo, q, ch)
        meets = vv.lo <= c
        kept.append(tuple(x[meets & (vv.hi < c)] for x in todo[:4]))  # inside S_c, off its boundary
        boundary = meets & (vv.hi >= c)
        if not np.any(boundary):
            break
        bd = tuple(x[boundary] for x in todo)
        k = bd[0].size
        dv_, shares = _centered_parts(fgrad, [bd[0], bd[2], np.full(k, -ch.dv), bd[4]],
                                      [bd[1], bd[3], np.full(k, ch.dv), bd[5]], [q, ch.p])
        proved = dv_.hi < 0.0
        if np.any(proved):
            margin = max(margin, float(np.max(dv_.hi[proved])))
            kept.append(tuple(x[proved] for x in bd[:4]))
        open_ = ~proved
        if not np.any(open_):
            break
        if level == MAX_LEVELS or 4 * int(np.count_nonzero(open_)) > MAX_BOXES:
            cx = _continuous_counterexample(ch, q, c, tuple(x[open_] for x in bd[:4]))
            verdict = "fails" if cx else "unknown"
            detail = (f"{int(np.count_nonzero(open_))} boundary boxes unproved after {level} refinements"
                      if cx is None else "the vector field points outward at a boundary point for an admissible input")
            margin = float(np.max(dv_.hi[open_]))
            kept.append(tuple(x[open_] for x in bd[:4]))
            break
        rel = _relative_widths([bd[0], bd[2], bd[4]], [bd[1], bd[3], bd[5]], [2.0 * X1, 2.0 * vb, 2.0 * ch.noise])
        rel.insert(2, np.zeros(k))  # ḋ is kept whole
        todo = _split_items(bd, open_, _split_choice([s[open_] for s in shares], [3], [r[open_] for r in rel]))
    allb = tuple(np.concatenate([k[i] for k in kept]) for i in range(4))
    return Certificate("continuous", verdict, eps, c, X1, _e2_hull(allb, ch), margin, count,
                       time.perf_counter() - t0, noise=ch.noise, counterexample=cx, detail=detail)


def _continuous_counterexample(ch: Channel, q: list[float], c: float, bd: tuple[np.ndarray, ...]
                               ) -> dict[str, float] | None:
    """A boundary point where dV/dt > 0 for a fixed admissible input, proved on a segment crossing {V = c}."""
    fv, fdv = _functions()[:2]
    cen1, cen2 = 0.5 * (bd[0] + bd[1]), 0.5 * (bd[2] + bd[3])
    for k in range(min(cen1.size, 50)):
        x1, v = float(cen1[k]), float(cen2[k])
        for nn in _noise_points(ch) + [ch.noise, -ch.noise]:
            for w in (-ch.dv, ch.dv):
                # bisect along the ray from the origin for V = c
                lo, hi = 0.0, 1.0
                val = float(fv(x1, v, q, ch.p))
                if val <= 0.0:
                    continue
                while float(fv(hi * x1, hi * v, q, ch.p)) < c:
                    hi *= 2.0
                for _ in range(80):
                    m = 0.5 * (lo + hi)
                    if float(fv(m * x1, m * v, q, ch.p)) < c:
                        lo = m
                    else:
                        hi = m
                a1, a2, b1_, b2_ = lo * x1, lo * v, hi * x1, hi * v
                seg = (np.array([min(a1, b1_)]), np.array([max(a1, b1_)]), np.array([min(a2, b2_)]),
                       np.array([max(a2, b2_)]))
                d = evaluate(fdv, [[IA.of(seg[0], seg[1])], [IA.of(seg[2], seg[3])], [IA.of(w)], [IA.of(nn)],
                                   [IA.of(t) for t in q], [IA.of(t) for t in ch.p]])[0][0]
                vin = _v_enclosure((np.array([a1]), np.array([a1]), np.array([a2]), np.array([a2])), q, ch)
                vout = _v_enclosure((np.array([b1_]), np.array([b1_]), np.array([b2_]), np.array([b2_])), q, ch)
                if float(d.lo[0]) > 0.0 and float(vin.hi[0]) <= c and float(vout.lo[0]) >= c:
                    return {"x1": a1, "v": a2, "x2": a2 + ch.beta1 * a1, "d_dot": w, "n": nn,
                            "dVdt_lower": float(d.lo[0])}
    return None


def input_cells(ch: Channel, m: int = SIGMA_CELLS, m_noise: int = NOISE_CELLS) -> np.ndarray:
    """Boxes covering the ramp σ ∈ [−dv, dv] and the measurement errors n0, n1 ∈ [−n̄, n̄] of one
    period, rows [σ_lo, σ_hi, n0_lo, n0_hi, n1_lo, n1_hi] (σ in m parts, each n in m_noise; the jump J is
    maximised exactly, :func:`model.invariant.sampled_worst_jump_level`)."""
    se = np.linspace(-ch.dv, ch.dv, m + 1)
    ne = np.linspace(-ch.noise, ch.noise, m_noise + 1) if ch.noise > 0.0 else np.array([0.0, 0.0])
    rows = [[se[i], se[i + 1], ne[a], ne[a + 1], ne[b], ne[b + 1]]
            for i in range(m) for a in range(len(ne) - 1) for b in range(len(ne) - 1)]
    return np.array(rows)


def _level_upper(b: tuple[np.ndarray, ...], ch: Channel, q: list[float], period: float, substeps: int
                 ) -> tuple[np.ndarray, list[np.ndarray]]:
    """Per item (state box × input cell, ends as :func:`_with_cells` pairs them), an upper bound of
    V(F(box, inputs)) over the cell's inputs (mean-value form) and the inputs' shares of its excess."""
    f = _functions(substeps)[2]
    out, shares = _centered_parts(f, [b[0], b[2], b[4], b[6], b[8]], [b[1], b[3], b[5], b[7], b[9]],
                                  [q, ch.p, [period], [ch.dv]])
    return out.hi, shares


def prove_sampled(ch: Channel, eps: float, c: float, period: float, substeps: int, start: int = 48,
                  max_items: int = MAX_ITEMS) -> Certificate:
    """Soundly check F(S_c × inputs) ⊂ S_c for the generated observer's one-period error map F.

    The items are state boxes × cells of (σ, n0, n1) (the jump is maximised exactly); an item not
    proved is halved where its enclosure's excess lies: the state box into four, or one input cell
    into two (:func:`_split_choice`)."""
    t0 = time.perf_counter()
    q, X1, vb, todo = _first_items(ch, eps, c, input_cells(ch), start)
    count, margin = 0, -math.inf
    kept: list[tuple[np.ndarray, ...]] = []
    verdict, detail, cx = "holds", "", None
    for level in range(MAX_LEVELS + 1):
        count += todo[0].size
        vv = _v_enclosure(todo, q, ch)
        meets = vv.lo <= c
        if not np.any(meets):
            break
        bx = tuple(x[meets] for x in todo)
        parts = [_level_upper(tuple(x[i:i + CHUNK] for x in bx), ch, q, period, substeps)
                 for i in range(0, bx[0].size, CHUNK)]
        hi = np.concatenate([p[0] for p in parts])
        shares = [np.concatenate([p[1][j] for p in parts]) for j in range(5)]
        proved = hi <= c
        kept.append(tuple(x[proved] for x in bx[:4]))
        if np.any(proved):
            margin = max(margin, float(np.max(hi[proved])) - c)
        open_ = ~proved
        if not np.any(open_):
            break
        if level == 0:  # a violation far from the boundary shows at once: look before refining
            cx = _sampled_counterexample(ch, q, c, period, substeps, tuple(x[open_] for x in bx[:4]), 12)
            if cx is not None:
                kept.append(tuple(x[open_] for x in bx[:4]))
                verdict, margin = "fails", float(np.max(hi[open_])) - c
                detail = "a point of S_c is mapped outside it by an admissible input"
                break
        if level == MAX_LEVELS or 4 * int(np.count_nonzero(open_)) > max_items:
            rest = tuple(x[open_] for x in bx[:4])
            kept.append(rest)
            cx = _sampled_counterexample(ch, q, c, period, substeps, rest)
            verdict = "fails" if cx else "unknown"
            margin = float(np.max(hi[open_])) - c
            detail = (f"{int(np.count_nonzero(open_))} items (state box × input cell) of S_c not proved mapped "
                      f"into it after {level} refinements" if cx is None else
                      "a point of S_c is mapped outside it by an admissible input")
            break
        rel = _relative_widths([bx[0], bx[2], bx[4], bx[6], bx[8]], [bx[1], bx[3], bx[5], bx[7], bx[9]],
                               [2.0 * X1, 2.0 * vb, 2.0 * ch.dv, 2.0 * ch.noise, 2.0 * ch.noise])
        todo = _split_items(bx, open_, _split_choice([s[open_] for s in shares], [2, 3, 4], [r[open_] for r in rel]))
    allb = tuple(np.concatenate([k[i] for k in kept]) for i in range(4)) if kept else (np.zeros(0),) * 4
    return Certificate("sampled", verdict, eps, c, X1, _e2_hull(allb, ch), margin, count, time.perf_counter() - t0,
                       period=period, substeps=substeps, noise=ch.noise, counterexample=cx, detail=detail)


def _input_corners(ch: Channel, period: float) -> list[tuple[float, float, float, float]]:
    """The vertices and edge midpoints of |σ|·T + |J| ≤ dv·T, with n0, n1 at ±n̄."""
    jb = ch.dv * period
    ns = [0.0] if ch.noise == 0.0 else [-ch.noise, ch.noise]
    sj = [(ch.dv, 0.0), (-ch.dv, 0.0), (0.0, jb), (0.0, -jb)]
    sj += [(sa * ch.dv / 2.0, sb * jb / 2.0) for sa in (-1.0, 1.0) for sb in (-1.0, 1.0)]
    return [(s, j, n0, n1) for s, j in sj for n0 in ns for n1 in ns]


def _sampled_counterexample(ch: Channel, q: list[float], c: float, period: float, substeps: int,
                            bx: tuple[np.ndarray, ...], tries: int = 200) -> dict[str, float] | None:
    """A point of S_c (proved) and an input corner whose image is outside S_c (proved): the centres of
    up to ``tries`` of the boxes ``bx``, every input corner, enclosed at once."""
    f = _functions(substeps)[0]
    pick: Any = np.unique(np.linspace(0, bx[0].size - 1, min(bx[0].size, tries)).astype(int)) if bx[0].size else []
    cen1, cen2 = 0.5 * (bx[0][pick] + bx[1][pick]), 0.5 * (bx[2][pick] + bx[3][pick])
    inside = _v_enclosure((cen1, cen1, cen2, cen2), q, ch).hi <= c
    cen1, cen2 = cen1[inside], cen2[inside]
    for s, j, n0, n1 in _input_corners(ch, period):
        if not cen1.size:
            return None
        out = evaluate(f, [[IA.of(cen1)], [IA.of(cen2)], [IA.of(s)], [IA.of(j)], [IA.of(n0)], [IA.of(n1)],
                           [IA.of(t) for t in ch.p], [IA.of(period)]])
        img = (out[0][0].lo, out[0][0].hi, out[1][0].lo, out[1][0].hi)
        leaves = np.broadcast_to(_v_enclosure(img, q, ch).lo > c, cen1.shape)
        if np.any(leaves):
            k = int(np.argmax(leaves))
            return {"x1": float(cen1[k]), "v": float(cen2[k]), "x2": float(cen2[k] + ch.beta1 * cen1[k]),
                    "sigma": s, "jump": j, "n0": n0, "n1": n1}
    return None


# ---- the sampled level's float search -----------------------------------------------------------------
def _float_map(e1: np.ndarray, v: np.ndarray, inp: tuple[float, float, float, float], ch: Channel, period: float,
               substeps: int) -> tuple[np.ndarray, np.ndarray]:
    f = _functions(substeps)[0]
    n = e1.size
    r = f.map(n)(e1.reshape(1, -1), v.reshape(1, -1), inp[0], inp[1], inp[2], inp[3], ch.p, period)
    return np.asarray(r[0]).ravel(), np.asarray(r[1]).ravel()


def sampled_excess(ch: Channel, eps: float, c: float, period: float, substeps: int, grid: int = 101) -> float:
    """max over a grid of S_c and the input corners of V(F(x, w)) − c (≤ 0: S_c looks invariant)."""
    q = shape(ch, eps)
    X1, vb = x1_extent(c, q, ch), v_extent(c, q)
    g1, g2 = np.meshgrid(np.linspace(-X1, X1, grid), np.linspace(-vb, vb, grid))
    e1, v = g1.ravel(), g2.ravel()
    inside = _vf(e1, v, q, ch) <= c
    e1, v = e1[inside], v[inside]
    worst = -math.inf
    for inp in _input_corners(ch, period):
        a, b = _float_map(e1, v, inp, ch, period, substeps)
        good = np.isfinite(a) & np.isfinite(b)
        if not np.all(good):
            return math.inf
        worst = max(worst, float(np.max(_vf(a, b, q, ch))) - c)
    return worst


def sampled_level(ch: Channel, eps: float, c_cont: float, period: float, substeps: int) -> float | None:
    """The smallest level (bisection on a dense sample, between a tenth and 1e4 times the continuous one)
    whose set the sampled map looks to keep; None when even the largest does not."""
    hi = c_cont
    while sampled_excess(ch, eps, hi, period, substeps) > -1e-9 * hi:
        hi *= 2.0
        if hi > 1e4 * c_cont:
            return None
    lo = 0.1 * c_cont
    if sampled_excess(ch, eps, lo, period, substeps) <= -1e-9 * lo:
        return lo
    for _ in range(8):
        mid = math.sqrt(lo * hi)
        if sampled_excess(ch, eps, mid, period, substeps) <= -1e-9 * mid:
            hi = mid
        else:
            lo = mid
    return hi


# ---- the resonant adversary of the sampled observer ---------------------------------------------------
def simulate_sampled(ch: Channel, period: float, substeps: int, periods: int, r0: float, grid: int = 5
                     ) -> dict[str, float]:
    """The sampled observer's error under the resonant adversary: each period the ramp σ = −dv·sgn(v)
    (``ramp``) or the jump J = −dv·T·sgn(v) (``jump``), from a grid of initial errors in ±3·r0,
    ±3·β1·r0; with a measurement error bound n̄ > 0 (``ch.noise``) each combined with the error at the
    next sample n = n̄·sgn(x̃1) (``outward``: the innovation pulls the estimate away) or n = n̄·sgn(v)
    (``resonant``), the error linear between samples as in the map. The peak of |x̃1| and |x̃2| over the
    last quarter of ``periods`` periods, per strategy and overall."""
    f = _functions(substeps)[0]
    g1 = np.linspace(-3.0 * r0, 3.0 * r0, grid)
    g2 = np.linspace(-3.0 * ch.beta1 * r0, 3.0 * ch.beta1 * r0, grid)
    e10 = np.repeat(g1, grid)
    v0 = np.tile(g2, grid) - ch.beta1 * e10
    fm = f.map(e10.size)
    out: dict[str, float] = {}
    noises = ("outward", "resonant") if ch.noise > 0.0 else ("",)
    for strat in ("ramp", "jump"):
        for nz in noises:
            e1, v = e10.copy(), v0.copy()
            n0 = np.zeros(e1.size)
            p1 = p2 = 0.0
            for k in range(periods):
                sg = -np.sign(v)
                s_, j_ = (ch.dv * sg, 0.0 * sg) if strat == "ramp" else (0.0 * sg, ch.dv * period * sg)
                n1 = ch.noise * (np.sign(e1) if nz == "outward" else np.sign(v)) if nz else n0
                r = fm(e1.reshape(1, -1), v.reshape(1, -1), s_.reshape(1, -1), j_.reshape(1, -1), n0.reshape(1, -1),
                       n1.reshape(1, -1), ch.p, period)
                e1, v, n0 = np.asarray(r[0]).ravel(), np.asarray(r[1]).ravel(), n1
                if not (np.all(np.isfinite(e1)) and np.all(np.isfinite(v))):
                    raise ValueError("the sampled observer's error diverged under the resonant adversary")
                if k >= (3 * periods) // 4:
                    p1 = max(p1, float(np.max(np.abs(e1))))
                    p2 = max(p2, float(np.max(np.abs(v + ch.beta1 * e1))))
            name = f"{strat}_{nz}" if nz else strat
            out[f"{name}_x1"], out[f"{name}_x2"] = p1, p2
    out["x1"] = max(v for k, v in out.items() if k.endswith("_x1"))
    out["x2"] = max(v for k, v in out.items() if k.endswith("_x2"))
    return out
