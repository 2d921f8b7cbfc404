"""The observer-error bound simulation: Theorem 1's ultimate bound G0 checked on eq. (12), ḋ adversarial.

From a grid of initial errors, the error dynamics (12) are integrated with ḋ(t) = ±dv switched
to push outward, by two strategies:

* ``static``: ḋ = −dv·sgn(x̃1), the constant worst case that holds x̃1 away from 0 (its
  equilibrium is |x̃1| = p1, x̃2 = β1·x̃1);
* ``resonant``: ḋ = −dv·sgn(dx̃1/dt), which pumps energy into the lightly damped error
  oscillation (ẍ̃1 + β1·ẋ̃1 + β2·fal(x̃1) = −ḋ).

The observed ultimate bound is max |x̃1| and |x̃2| over the last quarter of the run, over all
initial points. The whole run is one CasADi call (the RK4 step of eq. 12 from
:func:`model.interface.error_bound_step_function`, ``mapaccum`` over the steps, ``map`` over the
initial points); it is repeated with half the step to state the integration tolerance.
"""

from __future__ import annotations

import math
from typing import Any

import casadi as ca
import numpy as np

from model import interface

STRATEGIES = ("static", "resonant")


def _horizon(beta1: float, beta2: float, a: float, delta: float, r0: float) -> tuple[float, float]:
    """(T, h): T covers 60 time constants of the slowest error mode near |x̃1| = r0 (the bound is
    read over the last quarter, when the transients from the grid have decayed by e^-45);
    h resolves the stiffest mode (the linear zone, or the β1 pole)."""
    k0 = beta2 * a * r0 ** (a - 1.0)
    disc = beta1**2 - 4.0 * k0
    slow = beta1 / 2.0 if disc <= 0 else (beta1 - math.sqrt(disc)) / 2.0
    k_lin = beta2 * delta ** (a - 1.0)
    fast = max(math.sqrt(k_lin), beta1, math.sqrt(k0))
    return 60.0 / slow, 0.02 / fast


def simulate_bound(beta1: float, beta2: float, a: float, delta: float, dv: float, r0: float,
                   grid: int = 5) -> dict[str, Any]:
    """The observed ultimate bound of (|x̃1|, |x̃2|) beside r0 and β1·r0."""
    t_end, h = _horizon(beta1, beta2, a, delta, r0)
    g1 = np.linspace(-3.0 * r0, 3.0 * r0, grid)
    g2 = np.linspace(-3.0 * beta1 * r0, 3.0 * beta1 * r0, grid)
    x0 = np.array([[u, v] for u in g1 for v in g2]).T  # (2, n)
    p = [beta1, beta2, a, delta, dv]
    out: dict[str, Any] = {"by_strategy": {}}
    worst = {"x1": 0.0, "x2": 0.0}
    diffs = []
    for strat in STRATEGIES:
        step = interface.error_bound_step_function(strat)
        results = []
        for hh in (h, h / 2.0):
            n = int(math.ceil(t_end / hh))
            run = step.mapaccum(n).map(x0.shape[1])
            traj = np.asarray(run(ca.DM(x0), ca.repmat(ca.DM(p), 1, x0.shape[1]), hh))  # (2, n·n_ic)
            traj = traj.reshape(2, x0.shape[1], n)  # per initial point, per step
            tail = traj[:, :, (3 * n) // 4:]
            results.append((float(np.max(np.abs(tail[0]))), float(np.max(np.abs(tail[1])))))
        (b1_, b2_), (c1_, c2_) = results
        diffs.append(max(abs(b1_ - c1_) / r0, abs(b2_ - c2_) / (beta1 * r0)))
        out["by_strategy"][strat] = {"x1": c1_, "x2": c2_, "x1_over_r0": c1_ / r0,
                                     "x2_over_beta1_r0": c2_ / (beta1 * r0)}
        worst["x1"] = max(worst["x1"], c1_)
        worst["x2"] = max(worst["x2"], c2_)
    tol = max(diffs)
    out.update({
        "x1": worst["x1"],
        "x2": worst["x2"],
        "r0": r0,
        "beta1_r0": beta1 * r0,
        "x1_over_r0": worst["x1"] / r0,
        "x2_over_beta1_r0": worst["x2"] / (beta1 * r0),
        "exceeds_G0": bool(worst["x1"] > r0 * (1 + tol + 1e-9) or worst["x2"] > beta1 * r0 * (1 + tol + 1e-9)),
        "integration": {"scheme": "RK4", "h": h / 2.0, "T": t_end, "initial_points": int(x0.shape[1]),
                        "relative_change_with_h_halved": tol},
    })
    return out
