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
    out: dict[str, Any] = {}
    if mode.shape[0] == 0:
        nan3 = [math.nan] * 3
        return {"mode_switches": [0, 0], "trusted_fraction": [math.nan, math.nan],
                "d1_estimate_error_peak": nan3, "d2_estimate_error_peak": nan3}
    switches, trusted = [], []
    for g in (slice(0, 3), slice(3, 6)):
        m = mode[:, g]
        switches.append(int(np.any(m[1:] != m[:-1], axis=1).sum()))
        trusted.append(float(np.mean(np.all(m == 1.0, axis=1))))
    out["mode_switches"], out["trusted_fraction"] = switches, trusted
    for k in ("d1", "d2"):
        err = np.abs(tel[f"{k}_hat"] - tel[f"{k}_true"])
        out[f"{k}_estimate_error_peak"] = [float(v) for v in np.nanmax(err, axis=0)]
    return out


def compute(r: ClosedLoopResult) -> dict[str, Any]:
    """The metrics.json content of a run."""
    sc = r.scenario
    veh = load_vehicle(sc.vehicle)
    t, x = r.t, r.x[: r.t.size]
    ia, ig = IDX["alpha"], IDX["gammaV"]
    alpha = step_response(t, x[:, ia], sc.x0[ia], sc.command[2], sc.step_time)
    bank = step_response(t, x[:, ig], sc.x0[ig], sc.command[0], sc.step_time)
    last = t >= t[-1] - 5.0 + 1e-9 if t.size else t
    err = np.abs(x[last, ATTITUDE] - r.command[last]) * RAD2DEG if t.size else np.full((1, 3), np.nan)
    rates = x[:, RATES]
    peak_idx = np.nanargmax(np.abs(rates), axis=0) if t.size else [0, 0, 0]
    delta = r.telemetry["delta"]
    cmd = r.telemetry["delta_cmd"]
    limits = np.asarray(veh.deflection_max)
    complete = t.size == sc.steps
    ss = np.max(err, axis=0) if complete else np.full(3, np.nan)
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
        "sideslip_peak_deg": float(np.nanmax(np.abs(x[:, IDX["beta"]]))) * RAD2DEG,
        "steady_state_error_deg": [float(v) for v in ss],
        "max_body_rate_rad_s": [float(rates[peak_idx[i], i]) for i in range(3)],
        "max_deflection_deg": [float(v) for v in np.nanmax(np.abs(delta), axis=0) * RAD2DEG],
        "saturated_fraction": [float(v) for v in np.mean(np.abs(cmd) >= limits[None, :], axis=0)],
        **diagnostics(r),
        "diverged": bool(r.diverged),
        "status": r.status,
        "warnings": r.warnings,
    }
