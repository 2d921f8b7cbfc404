"""Transient and steady-state metrics of a closed-loop run (this docstring is the definitions page of the docs).

* rise time: 10 % to 90 % of the commanded change (first crossings), seconds;
* settling time: from the command step to the last exit from the 2 % band around the command
  (2 % of the commanded change), seconds; NaN when the run never settles;
* overshoot: the largest excursion beyond the final command in the direction of the change,
  degrees (0 when none);
* steady-state error: max ``|x − x1c|`` over the last 5 s, per channel [γV, β, α], degrees; NaN for a
  run that departed or left its model (it has no steady state), and so is its settling time;
* measured steady-state error: the same of the measured attitude without its noise (the true
  attitude plus the sensor's bias): what the controller can control, its own accuracy;
* sensor error bound: per attitude channel the run's ``|bias| + 3σ`` of its noise, degrees; the
  steady-state error beyond it, ``max(0, true − bound)``, is what remains when the sensor is allowed
  its error (a true error within limit + bound passes a limit on it);
* body-rate peaks: the signed value of largest magnitude per axis, rad/s;
* deflection peaks: max ``|δ|`` per surface, degrees; saturated fraction: share of samples at
  which the commanded deflection reached the limit.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from model.units import RAD2DEG
from runtime.sim import run_summary
from runtime.sim.closed_loop_run import ClosedLoopResult, summary_of
from runtime.sim.run_summary import Summary
from runtime.sim.scenario import Scenario

Array = npt.NDArray[np.float64]

#: Every key of a run's ``metrics.json``: its unit ("" for a name, a flag or a share) and meaning. A
#: list holds one value per channel: [γV, β, α] for the attitude, [x, y, z] for the surfaces, rates
#: and uncertainties, [attitude, rates] for the two observer groups. The one home of these words:
#: the metrics reference and the campaign-table column reference are generated from it.
METRICS: dict[str, tuple[str, str]] = {
    "scenario": ("", "the scenario's name"),
    "controller": ("", "the controller flown: neso or backstepping"),
    "backend": ("", "what evaluated the run: run (the generated whole-run C), step (the C step per period) or "
                    "casadi (CasADi's VM)"),
    "duration_s": ("s", "the run's length"),
    "alpha_rise_time_s": ("s", "α's rise time: from 10 % to 90 % of the commanded change (first crossings)"),
    "alpha_settling_time_s": ("s", "α's settling time: from the command step to the last exit from the 2 % band "
                                   "around the command; null when it never settles or the run departed"),
    "alpha_overshoot_deg": ("deg", "α's largest excursion beyond the final command in the direction of the "
                                   "change (0 when none)"),
    "bank_rise_time_s": ("s", "the bank angle γV's rise time (10 % to 90 % of the commanded change)"),
    "bank_settling_time_s": ("s", "γV's settling time (the 2 % band); null when it never settles or the run "
                                  "departed"),
    "bank_overshoot_deg": ("deg", "γV's largest excursion beyond the final command"),
    "sideslip_peak_deg": ("deg", "max |β| over the run"),
    "steady_state_error_deg": ("deg", "per attitude channel [γV, β, α], max |x − x1c| over the last 5 s (the "
                                      "true attitude against the command); null for a run that departed"),
    "measured_steady_state_error_deg": ("deg", "the same of the measured attitude without its noise (the true "
                                               "attitude plus the sensor's bias)"),
    "sensor_error_bound_deg": ("deg", "per attitude channel, the sensor's |bias| + 3σ of its noise"),
    "steady_state_error_beyond_sensor_deg": ("deg", "per attitude channel, max(0, steady-state error − sensor "
                                                    "error bound)"),
    "max_body_rate_rad_s": ("rad/s", "per body axis [x, y, z], the signed rate of largest magnitude"),
    "max_deflection_deg": ("deg", "per surface [δx aileron, δy rudder, δz elevator], max |δ|"),
    "saturated_fraction": ("", "per surface, the share of samples at which the commanded deflection reached "
                               "its limit"),
    "mode_switches": ("", "per observer group [attitude, rates], how often the variable structure switched (a "
                          "switch of any of the group's channel modes between two samples counts once)"),
    "trusted_fraction": ("", "per observer group, the share of samples at which all three of its modes trusted "
                             "the NESO's estimate"),
    "d1_estimate_error_peak": ("rad/s", "per attitude channel [x, y, z], max |d̂1 − d1| over the run: the "
                                        "attitude observer's error on the true lumped uncertainty (eq. 32)"),
    "d2_estimate_error_peak": ("rad/s²", "per body axis, max |d̂2 − d2| over the run: the rate observer's error "
                                         "on the true lumped uncertainty (eq. 32)"),
    "diverged": ("", "true when the run departed (attitude more than 90° from its reference) or left its "
                     "model (altitude outside the atmosphere, a non-finite state)"),
    "status": ("", "ok, or why the run stopped or departed, in words"),
    "warnings": ("", "what the run did outside what the model was fitted for (each: name, message, samples, "
                     "first time), e.g. alpha_outside_aero_tables"),
}


def step_response(values: Array, m: int, y0: float, yc: float, period: float, t_step: float) -> dict[str, float]:
    """Rise time, settling time [s] and overshoot [same unit as y] of a step from y0 to yc, from its
    summary block ``values`` = [first sample at 10 %, at 90 %, last outside the band, overshoot]."""
    i10, i90, last, over = values.tolist()
    if yc - y0 == 0.0 or m == 0:
        return {"rise": math.nan, "settling": math.nan, "overshoot": math.nan}
    rise = i90 * period - i10 * period if i10 >= 0 and i90 >= 0 else math.nan
    if last < 0:
        settling = 0.0
    elif int(last) == m - 1:
        settling = math.nan
    else:
        settling = (last + 1) * period - t_step
    return {"rise": rise, "settling": settling, "overshoot": max(0.0, over)}


def diagnostics(smy: Summary) -> dict[str, Any]:
    """What the controller did, for the failure analysis of campaigns (none asserts a requirement):

    * ``mode_switches``: how often the variable structure switched, per group [attitude, rates]
      (a switch of any channel's mode between two samples counts once);
    * ``trusted_fraction``: the share of samples whose group's three modes trusted the NESO;
    * ``d1_estimate_error_peak``, ``d2_estimate_error_peak``: max |d̂ − d| per axis over the run,
      the observers' error on the true lumped uncertainties (eq. 32) [rad/s, rad/s²].
    """
    v, n = smy.values, smy.samples
    err = smy.peak("d_error_peak")
    return {"mode_switches": [int(c) for c in v["switches"].tolist()],
            "trusted_fraction": [c / n if n else math.nan for c in v["trusted"].tolist()],
            "d1_estimate_error_peak": err[:3], "d2_estimate_error_peak": err[3:]}


def sensor_error_bound_deg(sc: Scenario) -> Array:
    """Per attitude channel [γV, β, α] the sensor's error bound of the run: ``|bias| + 3σ`` [deg]."""
    return (np.abs(sc.attitude_sensor_bias()) + 3.0 * sc.noise_sigma[:3]) * RAD2DEG


def compute(r: ClosedLoopResult) -> dict[str, Any]:
    """The metrics.json content of a run."""
    return from_summary(summary_of(r), r.scenario, r.backend)


def from_summary(smy: Summary, sc: Scenario, backend: str) -> dict[str, Any]:
    """The metrics.json content of a run of ``sc`` with summary ``smy``. A run that departed or left
    its model has no steady state: its steady-state errors and settling times are NaN (``null`` in
    every JSON file, printout and table)."""
    v, m, T = smy.values, smy.samples, sc.period
    alpha, bank = (step_response(v[b], m, *run_summary.step_ends(sc, b), T, sc.step_time)
                   for b in ("step_alpha", "step_bank"))
    if smy.diverged:
        alpha["settling"] = bank["settling"] = math.nan
    steady = m == sc.steps and not smy.diverged
    # plain floats from here: the same IEEE operations as numpy's, a fraction of its cost per number
    ss = smy.peak("steady_error", RAD2DEG) if steady else [math.nan] * 3
    ss_measured = smy.peak("steady_error_measured", RAD2DEG) if steady else [math.nan] * 3
    bound = sensor_error_bound_deg(sc).tolist()
    return {
        "scenario": sc.name,
        "controller": sc.controller,
        "backend": backend,
        "duration_s": float(sc.duration),
        "alpha_rise_time_s": alpha["rise"],
        "alpha_settling_time_s": alpha["settling"],
        "alpha_overshoot_deg": alpha["overshoot"] * RAD2DEG,
        "bank_rise_time_s": bank["rise"],
        "bank_settling_time_s": bank["settling"],
        "bank_overshoot_deg": bank["overshoot"] * RAD2DEG,
        "sideslip_peak_deg": smy.peak("beta_peak", RAD2DEG)[0],
        "steady_state_error_deg": ss,
        "measured_steady_state_error_deg": ss_measured,
        "sensor_error_bound_deg": bound,
        "steady_state_error_beyond_sensor_deg": [max(0.0, e - b) if math.isfinite(e) else math.nan
                                                 for e, b in zip(ss, bound)],
        "max_body_rate_rad_s": v["rate_peak"].tolist(),
        "max_deflection_deg": smy.peak("delta_peak", RAD2DEG),
        "saturated_fraction": [c / m if m else math.nan for c in v["saturated"].tolist()],
        **diagnostics(smy),
        "diverged": bool(smy.diverged),
        "status": smy.status,
        "warnings": smy.warnings,
    }
