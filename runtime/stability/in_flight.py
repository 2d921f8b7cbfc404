"""Theorem 1 checked along a flown run: the rate the lumped uncertainties really had, the radius the
theorem guarantees at that rate for the observer parameters flown, and the errors observed.

Per NESO group g (1: attitude, d1 [rad/s]; 2: body rates, d2 [rad/s²]) and channel [x, y, z]:

* ``ddot_peak``: max |ḋ| of the true lumped uncertainty (eq. 32, the plant's ``hgv_uncertainty``
  along the trajectory, in the telemetry's ``d1_true``/``d2_true``), as the difference of
  consecutive samples over the period. The controller's deflections are held over a period, so a
  deflection change is a jump of d2 at the sample; it counts here as its difference over T;
* ``r0``: Theorem 1's radius (eq. 26, :func:`runtime.stability.design.given`) for the group's
  (β1, β2, a, δ) at dv = that peak; NaN where condition (9) (β2 > dv) fails: no certificate;
* ``obs_error_peak``: max |x̃1| = |z1 − y| (the telemetry's ``obs_error``) from
  :data:`runtime.sim.run_summary.CONVERGED_S` on, the transient of the observers' start and of the
  command step left out;
* ``certificate_ratio``: obs_error_peak / r0 (≤ 1: inside the certified set G0's |x̃1| ≤ r0);
* ``estimate_ratio``: max |d̂ − d| from CONVERGED_S on over β1·r0 (G0's |x̃2| ≤ β1·r0);
* per group, ``design_dv``: the dv for which the flown exponent a is optimal (eq. 28,
  :func:`runtime.stability.design.inverse`), and ``inside_design``: every channel's ḋ peak ≤ it.

The theorem is a statement about the continuous-time error dynamics (eq. 12) under a bounded ḋ;
the flown observer is its RK4 discretisation with sampled inputs. A ratio above 1 where (9) holds
is therefore a measured departure from the continuous-time guarantee, not a contradiction of it.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from model import controller_params as cp
from model import theorem1 as th
from runtime.sim.closed_loop_run import ClosedLoopResult, summary_of
from runtime.sim.run_summary import Summary
from runtime.stability import design

#: (group name in the parameter vector, its d), in the summary's order of the six channels
GROUPS = (("neso1", "d1"), ("neso2", "d2"))
AXES = "xyz"


#: design_dv's values by (β1, β2, a, δ): a campaign's client computes those of its controllers and
#: its workers are given them (:func:`remember`), so that a worker needs no root finding, and
#: imports no root finder, unless a run flies observer parameters of its own (a dispersed gain)
_DESIGN_DV: dict[tuple[float, float, float, float], float] = {}


def design_dv(beta1: float, beta2: float, a: float, delta: float) -> float:
    """The dv making ``a`` the optimal exponent (eq. 28); NaN when (9)'s β1²/2 > β2 fails."""
    key = (float(beta1), float(beta2), float(a), float(delta))
    if key not in _DESIGN_DV:
        try:
            _DESIGN_DV[key] = design.inverse(*key).dv
        except design.Eq9Error:
            _DESIGN_DV[key] = math.nan
    return _DESIGN_DV[key]


def group_parameters(params: np.ndarray) -> list[tuple[float, float, float, float]]:
    """(β1, β2, a, δ) of each NESO group (:data:`GROUPS`) in the controller parameters ``params``."""
    out = []
    for group, _ in GROUPS:
        b1, b2, a, dl = (float(v) for v in params[cp.slice_of(group)])
        out.append((b1, b2, a, dl))
    return out


def designs(params: np.ndarray) -> dict[tuple[float, float, float, float], float]:
    """:func:`design_dv` of each NESO group of ``params``, by its (β1, β2, a, δ)."""
    return {g: design_dv(*g) for g in group_parameters(params)}


def remember(known: dict[tuple[float, float, float, float], float]) -> None:
    """Take ``known`` values of :func:`design_dv` (from :func:`designs` in another process)."""
    _DESIGN_DV.update(known)


def radius(beta1: float, beta2: float, a: float, delta: float, dv: float) -> float:
    """Theorem 1's r0 (eq. 26) at the rate bound ``dv``: :func:`model.theorem1.r0` on floats, the
    arithmetic of :func:`runtime.stability.design.given`, so that the two agree bit for bit (numpy's
    vectorised ``pow`` differs from libm's in the last bit for about 5 % of rates in (0, β2)); NaN where
    condition (9) fails or ``dv`` is not finite."""
    dv = max(dv, 1e-300)  # a rate of 0 (a constant d) has the radius of the smallest positive one
    if not (math.isfinite(dv) and th.eq9(beta1, beta2, dv)):
        return math.nan
    return float(th.r0(a, beta1, beta2, dv, delta))


def certificate(res: ClosedLoopResult) -> dict[str, Any]:
    """The in-flight Theorem 1 quantities of a recorded run (see the module docstring), keyed
    ``<quantity>_<d1|d2>_<axis>`` per channel and ``<quantity>_<d1|d2>`` per group."""
    return from_summary(summary_of(res), res.scenario.params, res.scenario.period)


#: The keys of :func:`from_summary`'s values per group: its own, then per channel (axis order).
#: The columns Theorem 1 in flight adds to a campaign's table, per quantity of the module docstring
#: (``<quantity>_<group>_<axis>``, the group d1 or d2, the axis x, y or z; per group ``design_dv_<group>``
#: and ``inside_design_<group>``), with their meanings: the campaign-table reference is generated from it.
COLUMNS = {
    "ddot_peak": "max |ḋ| of the group's true lumped uncertainty along the run [rad/s² for d1, rad/s³ for d2]",
    "r0": "Theorem 1's radius (eq. 26) at dv = that peak [rad for d1, rad/s for d2]; null where β2 > dv fails",
    "obs_error_peak": "max |x̃1| = |z1 − y| after the observers' convergence [rad for d1, rad/s for d2]",
    "certificate_ratio": "obs_error_peak / r0 (≤ 1: inside the certified set G0) [-]",
    "estimate_ratio": "max |d̂ − d| after convergence over β1·r0 (G0's bound on |x̃2|) [-]",
    "design_dv": "the dv for which the flown fal exponent a is optimal (eq. 28) [rad/s² for d1, rad/s³ for d2]",
    "inside_design": "true when every channel's ḋ peak is at most design_dv",
}
_KEYS = {d: (f"design_dv_{d}", f"inside_design_{d}",
             [tuple(f"{q}_{d}_{ax}" for q in ("ddot_peak", "r0", "obs_error_peak", "certificate_ratio",
                                               "estimate_ratio")) for ax in AXES]) for _, d in GROUPS}


def from_summary(smy: Summary, params: np.ndarray, period: float) -> dict[str, Any]:
    """:func:`certificate` from a run's summary (its observer parameters ``params``, period [s])."""
    step, e1s, e2s = (smy.peak(q) for q in ("d_step_peak", "obs_error_peak", "d_error_peak_converged"))
    out: dict[str, Any] = {}
    for g, ((_, d), (b1, b2, a, dl)) in enumerate(zip(GROUPS, group_parameters(params))):
        cols = slice(3 * g, 3 * g + 3)
        rates = [q / period for q in step[cols]] if smy.samples > 1 else [math.nan] * 3
        dv = design_dv(b1, b2, a, dl)
        own, inside, channel_keys = _KEYS[d]
        out[own] = dv
        out[inside] = all(q <= dv for q in rates)  # False for a NaN rate or dv
        for keys, q, e1, e2 in zip(channel_keys, rates, e1s[cols], e2s[cols]):
            r = radius(b1, b2, a, dl, q)
            ceiling = b1 * r  # G0's bound on |x̃2|; an underflow to 0 leaves its ratio undefined, as r0 = 0 does
            out.update(zip(keys, (q, r, e1, e1 / r if r > 0 else math.nan, e2 / ceiling if ceiling > 0 else math.nan)))
    return out
