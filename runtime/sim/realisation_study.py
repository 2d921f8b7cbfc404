"""How far each discrete realisation of the controller is from the continuous-time reference.

For the nominal scenario (or any), at each period T of :data:`PERIODS`: the reference
(:mod:`runtime.sim.reference_run`) with its fine RK4 and, as its own error, the same with the RK4
step halved; each realisation of :data:`model.controller.FORMS` flown in CasADi's VM; the
largest attitude and deflection differences to the reference over the run [deg], and the
observed order of convergence between consecutive periods, log2(diff(T)/diff(T/2)) (NaN where
either run departed).
``python -m runtime realisation`` writes the result as JSON and a table.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from model import controller_params as cp
from model.interface import FORMS
from model.layout import ATTITUDE
from model.units import RAD2DEG
from runtime import validation
from runtime.errors import InputError
from runtime.sim.closed_loop_run import simulate
from runtime.sim.reference_run import ReferenceResult, fine_substeps, simulate_reference
from runtime.sim.scenario import Scenario

#: The controller periods of the study [s].
PERIODS = (0.02, 0.01, 0.005)


def at_period(sc: Scenario, period: float) -> Scenario:
    """``sc`` with controller period ``period`` [s] (the filter factor h0 raised to it if below)."""
    p = sc.params.copy()
    p[cp.OFFSET["period"]] = period
    p[cp.OFFSET["cmd_h0"]] = max(p[cp.OFFSET["cmd_h0"]], period)
    return dataclasses.replace(sc, params=p)


def _max_abs(a: np.ndarray) -> float:
    return float(np.max(np.abs(a))) if np.isfinite(a).all() else math.nan


def _differences(ref: ReferenceResult, x: np.ndarray, delta: np.ndarray) -> dict[str, float]:
    n = min(ref.delta.shape[0], delta.shape[0], x.shape[0])  # the samples both have
    return {"attitude_deg": _max_abs((x[:n, ATTITUDE] - ref.x[:n, ATTITUDE]) * RAD2DEG),
            "deflection_deg": _max_abs((delta[:n] - ref.delta[:n]) * RAD2DEG)}


def _order(coarse: float, fine: float) -> float:
    if not (coarse > 0 and fine > 0 and math.isfinite(coarse) and math.isfinite(fine)):
        return math.nan
    return math.log2(coarse / fine)


def study(sc: Scenario, periods: tuple[float, ...] = PERIODS, name: str = "--period") -> dict[str, Any]:
    """The differences of every realisation to the reference at each period, and the orders
    (``name``: the periods' setting in the messages)."""
    lo, hi = cp.ENTRY["period"].lo, cp.ENTRY["period"].hi
    if not periods or any(not (lo <= T <= hi) for T in periods):
        raise InputError(f"every {name} must satisfy {lo:g} <= period <= {hi:g} s, got {list(periods)!r}")
    for T in periods:
        validation.sample_count("the scenario's duration_s", sc.duration, name, T)
    rows = []
    for T in periods:
        s = at_period(sc, T)
        m = fine_substeps(T)
        ref = simulate_reference(s, m)
        ref2 = simulate_reference(s, 2 * m)
        row: dict[str, Any] = {"period_s": T, "reference_substeps": m, "reference_finite": ref.finite,
                               "reference_self": _differences(ref2, ref.x, ref.delta)}
        for form in FORMS:
            r = simulate(s, None, "casadi", form)
            row[form] = {"status": r.status, **_differences(ref, r.x, r.telemetry["delta"])}
        rows.append(row)
    orders: dict[str, Any] = {}
    for form in FORMS:
        # an order only between two runs that both flew: a departure is not a discretisation error
        orders[form] = [{"periods_s": [a["period_s"], b["period_s"]],
                         **{q: _order(a[form][q], b[form][q]) if a[form]["status"] == b[form]["status"] == "ok"
                            else math.nan for q in ("attitude_deg", "deflection_deg")}}
                        for a, b in zip(rows, rows[1:])]
    return {"scenario": sc.name, "rows": rows, "orders": orders}


def table(result: dict[str, Any]) -> str:
    """A plain-text table of :func:`study`'s result."""
    lines = [f"scenario {result['scenario']}: largest difference to the continuous-time reference [deg]",
             f"{'T [s]':>7} {'form':>11} {'attitude':>10} {'deflection':>11}  status"]
    for row in result["rows"]:
        for form in FORMS:
            d = row[form]
            lines.append(f"{row['period_s']:7.3f} {form:>11} {d['attitude_deg']:10.3g} {d['deflection_deg']:11.3g}  "
                         f"{d['status']}")
        rs = row["reference_self"]
        lines.append(f"{row['period_s']:7.3f} {'ref. self':>11} {rs['attitude_deg']:10.3g} {rs['deflection_deg']:11.3g}"
                     f"  ({row['reference_substeps']} vs {2 * row['reference_substeps']} RK4 steps per period)")
    lines.append("observed order of convergence, log2(diff(T) / diff(T/2)):")
    for form, rows in result["orders"].items():
        for o in rows:
            lines.append(f"  {form:>11} T = {o['periods_s'][0]:g} -> {o['periods_s'][1]:g}: attitude "
                         f"{o['attitude_deg']:.2f}, deflection {o['deflection_deg']:.2f}")
    return "\n".join(lines)
