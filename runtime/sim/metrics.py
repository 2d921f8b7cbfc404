"""Transient and steady-state metrics of a closed-loop run (definitions in the README).

* rise time: 10 % to 90 % of the commanded change (first crossings), seconds;
* settling time: from the command step to the last exit from the 2 % band around the command
  (2 % of the commanded change), seconds; NaN when the run never settles;
* overshoot: the largest excursion beyond the final command in the direction of the change,
  degrees (0 when none);
* steady-state error: max |x − x1c| over the last 5 s, per channel [γV, β, α], degrees;
* body-rate peaks: the signed value of largest magnitude per axis, rad/s;
* deflection peaks: max |δ| per surface, degrees; saturated fraction: share of samples at
  which the commanded deflection reached the limit.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from model.layout import ATTITUDE, IDX, RATES
from model.units import RAD2DEG
from model.vehicle import load_vehicle
from runtime.sim.closed_loop_run import ClosedLoopResult

Array = npt.NDArray[np.float64]


def step_response(t: Array, y: Array, y0: float, yc: float, t_step: float) -> dict[str, float]:
    """Rise time, settling time [s] and overshoot [same unit as y] of a step from y0 to yc."""
    dy = yc - y0
    if dy == 0.0 or y.size == 0:
        return {"rise": math.nan, "settling": math.nan, "overshoot": math.nan}
    frac = (y - y0) / dy
    i10 = np.argmax(frac >= 0.1) if (frac >= 0.1).any() else None
    i90 = np.argmax(frac >= 0.9) if (frac >= 0.9).any() else None
    rise = float(t[i90] - t[i10]) if i10 is not None and i90 is not None else math.nan
    outside = np.abs(y - yc) > 0.02 * abs(dy)
    if not outside.any():
        settling = 0.0
    elif outside[-1]:
        settling = math.nan
    else:
        last = int(np.nonzero(outside)[0][-1])
        settling = float(t[last + 1] - t_step)
    over = float(max(0.0, np.max((y - yc) * math.copysign(1.0, dy))))
    return {"rise": rise, "settling": settling, "overshoot": over}


def diagnostics(r: ClosedLoopResult) -> dict[str, Any]:
    """What the controller did, for the failure analysis of campaigns (none asserts a requirement):

    * ``mode_switches``: how often the variable structure switched, per group [attitude, rates]
      (a switch of any channel's mode between two samples counts once);
    * ``trusted_fraction``: the share of samples whose group's three modes trusted the NESO;
    * ``d1_estimate_error_peak``, ``d2_estimate_error_peak``: max |d̂ − d| per axis over the run,
      the observers' error on the true lumped uncertainties (eq. 32) [rad/s, rad/s²].
    """
    tel = r.telemetry
    mode = tel["mode"]
    n = mode.shape[0]
    if n == 0:
        nan3 = [math.nan] * 3
        return {"mode_switches": [0, 0], "trusted_fraction": [math.nan, math.nan],
                "d1_estimate_error_peak": nan3, "d2_estimate_error_peak": nan3}
    # column by column: numpy's any/all over an axis of three is slower than two | and two &, and a
    # campaign computes this for every run
    m = np.ascontiguousarray(mode.T)
    changed, one = m[:, 1:] != m[:, :-1], m == 1.0
    switched = [int(np.count_nonzero(changed[g] | changed[g + 1] | changed[g + 2])) for g in (0, 3)]
    trusted = [np.count_nonzero(one[g] & one[g + 1] & one[g + 2]) / n for g in (0, 3)]
    err = np.nanmax(np.abs(np.hstack((tel["d1_hat"], tel["d2_hat"])) - np.hstack((tel["d1_true"], tel["d2_true"]))),
                    axis=0).tolist()
    return {"mode_switches": switched, "trusted_fraction": trusted,
            "d1_estimate_error_peak": err[:3], "d2_estimate_error_peak": err[3:]}


def compute(r: ClosedLoopResult) -> dict[str, Any]:
    """The metrics.json content of a run."""
    sc = r.scenario
    veh = load_vehicle(sc.vehicle)
    t = r.t
    # each signal as a contiguous row: the reductions below run along rows (a campaign computes
    # these for every run, and along a column of an (n, k) array numpy is several times slower)
    xt = np.ascontiguousarray(r.x[: t.size].T)
    ia, ig = IDX["alpha"], IDX["gammaV"]
    alpha = step_response(t, xt[ia], sc.x0[ia], sc.command[2], sc.step_time)
    bank = step_response(t, xt[ig], sc.x0[ig], sc.command[0], sc.step_time)
    last = t >= t[-1] - 5.0 + 1e-9 if t.size else t
    err = np.abs(xt[ATTITUDE][:, last] - r.command[last].T) * RAD2DEG if t.size else np.full((3, 1), np.nan)
    rates = xt[RATES]
    peak_idx = np.nanargmax(np.abs(rates), axis=1) if t.size else [0, 0, 0]
    delta = np.ascontiguousarray(r.telemetry["delta"].T)
    cmd = np.ascontiguousarray(r.telemetry["delta_cmd"].T)
    limits = np.asarray(veh.deflection_max)
    complete = t.size == sc.steps
    ss = np.max(err, axis=1) if complete else np.full(3, np.nan)
    return {
        "scenario": sc.name,
        "controller": sc.controller,
        "backend": r.backend,
        "duration_s": float(sc.duration),
        "alpha_rise_time_s": alpha["rise"],
        "alpha_settling_time_s": alpha["settling"],
        "alpha_overshoot_deg": alpha["overshoot"] * RAD2DEG,
        "bank_rise_time_s": bank["rise"],
        "bank_settling_time_s": bank["settling"],
        "bank_overshoot_deg": bank["overshoot"] * RAD2DEG,
        "sideslip_peak_deg": float(np.nanmax(np.abs(xt[IDX["beta"]]))) * RAD2DEG,
        "steady_state_error_deg": [float(v) for v in ss],
        "max_body_rate_rad_s": [float(rates[i, peak_idx[i]]) for i in range(3)],
        "max_deflection_deg": [float(v) for v in np.nanmax(np.abs(delta), axis=1) * RAD2DEG],
        "saturated_fraction": [float(v) for v in np.mean(np.abs(cmd) >= limits[:, None], axis=1)],
        **diagnostics(r),
        "diverged": bool(r.diverged),
        "status": r.status,
        "warnings": r.warnings,
    }
