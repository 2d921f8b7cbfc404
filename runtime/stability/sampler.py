"""The second, independent engine: dense sampling plus local maximisation of dVj/dt.

It evaluates the same symbolic dVj/dt (:func:`model.interface.dvdt_function`, fal's branch
fixed) in floating point at many points of the region, found by its own float membership test,
for ḋ ∈ {−dv, 0, dv}, then refines the best points with Nelder-Mead inside the region. It proves
nothing; it exists to disagree with the rigorous engine if that one is wrong.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.optimize import minimize

from model import interface
from runtime.stability.checker import Params


@dataclass
class Sampled:
    """The largest dVj/dt the sampler found, where, and how many points it evaluated."""

    max_value: float
    point: dict[str, float] | None
    evaluated: int


def _members(g: ca.Function, strict: list[bool], x1: np.ndarray, x2: np.ndarray, p: list[float]) -> np.ndarray:
    vals = np.asarray(g.map(x1.size)(x1[None, :], x2[None, :], ca.repmat(ca.DM(p), 1, x1.size)))
    ok = np.ones(x1.size, dtype=bool)
    for i, s in enumerate(strict):
        ok &= vals[i] > 0.0 if s else vals[i] >= 0.0
    return ok


def sample(region: str, branch: str, prm: Params, seed: int = 0) -> Sampled:
    """The largest dVj/dt found in ``region`` on fal's ``branch`` ("all" for no split)."""
    rng = np.random.default_rng(seed)
    f = interface.dvdt_function(region, None if branch == "all" else branch)
    g = interface.constraint_function(region)
    strict = list(interface.region_info(region).strict)
    p = prm.floats()
    r0, b1, dl = prm.r0, prm.beta1, prm.delta
    scales = [r0, dl]
    mags = np.concatenate([np.geomspace(1e-3, 1e4, 90) * s for s in scales])
    special = np.array([r0, dl, r0 * (1 - 1e-9), r0 * (1 + 1e-9), dl * (1 - 1e-9), dl * (1 + 1e-9)])
    x1s = np.concatenate([mags, -mags, special, -special, np.linspace(-3 * r0, 3 * r0, 121),
                          rng.uniform(-5 * r0, 5 * r0, 100)])
    if branch == "nonlinear":
        x1s = x1s[np.abs(x1s) > dl]
    elif branch == "linear":
        x1s = np.concatenate([x1s[np.abs(x1s) <= dl], np.linspace(-dl, dl, 101)])
    rel = np.concatenate([-np.geomspace(1e-12, 1e3, 40), [0.0], np.geomspace(1e-12, 1e3, 40)])
    pts1, pts2 = [], []
    for x1 in x1s:
        lines = [b1 * x1, 0.5 * b1 * (x1 + r0), 0.5 * b1 * (x1 - r0), 0.0]
        cands = [ln + rel * max(abs(ln), b1 * r0) for ln in lines]
        cands.append(b1 * r0 * np.linspace(-4, 4, 41))
        c = np.concatenate(cands)
        pts1.append(np.full(c.size, x1))
        pts2.append(c)
    x1v, x2v = np.concatenate(pts1), np.concatenate(pts2)
    inside = _members(g, strict, x1v, x2v, p)
    x1v, x2v = x1v[inside], x2v[inside]
    if x1v.size == 0:
        return Sampled(-math.inf, None, 0)
    fm = f.map(x1v.size)
    best_vals = np.full(x1v.size, -math.inf)
    best_dd = np.zeros(x1v.size)
    for dd in (-prm.dv, 0.0, prm.dv):
        w = np.asarray(fm(x1v[None, :], x2v[None, :], dd, ca.repmat(ca.DM(p), 1, x1v.size))).ravel()
        better = w > best_vals
        best_vals = np.where(better, w, best_vals)
        best_dd = np.where(better, dd, best_dd)
    order = np.argsort(best_vals)[::-1][:8]
    best = (float(best_vals[order[0]]), float(x1v[order[0]]), float(x2v[order[0]]), float(best_dd[order[0]]))

    def in_branch(x1: float) -> bool:
        return branch == "all" or (abs(x1) > dl if branch == "nonlinear" else abs(x1) <= dl)

    def neg(z: np.ndarray, s1: float, s2: float, dd: float) -> float:
        x1, x2 = z[0] * s1, z[1] * s2
        if not in_branch(x1) or not _members(g, strict, np.array([x1]), np.array([x2]), p)[0]:
            return math.inf
        return -float(f(x1, x2, dd, p))

    for k in order:
        dd = float(best_dd[k])
        s1, s2 = max(abs(x1v[k]), r0), max(abs(x2v[k]), b1 * r0)
        res = minimize(neg, np.array([x1v[k] / s1, x2v[k] / s2]), args=(s1, s2, dd), method="Nelder-Mead",
                       options={"xatol": 1e-13, "fatol": 1e-18, "maxiter": 400})
        if np.isfinite(res.fun) and -res.fun > best[0]:
            best = (float(-res.fun), float(res.x[0] * s1), float(res.x[1] * s2), dd)
    return Sampled(best[0], {"x1": best[1], "x2": best[2], "d_dot": best[3]}, int(x1v.size) * 3)
