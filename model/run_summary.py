"""A closed-loop run's reductions as a fold over its periods: what metrics.json and a campaign row
are computed from, in the generated whole-run summary and over a recorded run alike.

One period k contributes its sample: the state x(k) at its start (the plant's Ω, ω), the telemetry
of the period (:data:`model.layout.CLOSED_LOOP_TELEMETRY`: the controller's outputs at the sample,
the true lumped uncertainties d1, d2 of eq. (32), the estimates d̂ of the NESO, eqs. (13) and
(33)), and the command x1c(k). The reductions (:data:`model.layout.RUN_SUMMARY`) are maxima,
counts and first or last sample indices, so that folding sample by sample gives what a reduction
over the whole recorded run gives, exactly (the maxima ignore a NaN, as ``numpy.nanmax`` does).

A sample counts while the run is inside its model and before its ``steps``-th period. The plant
leaves its model in period k when its ``ok`` flag is not 1 or x(k+1) is not finite: sample k is
the last counted, and x(k), x(k+1) are kept for the message that names the condition.

What each reduction means, with the runtime's definitions of the metrics built on them:

* step response of α and γV to the command step: the first samples at 10 % and 90 % of the
  commanded change (rise time), the last sample outside the ±2 % band (settling time), the largest
  excursion beyond the command in the direction of the change (overshoot);
* max |β| (sideslip peak); max |Ω − x1c| from the sample ``k_steady`` on (steady-state error, not
  wrapped), and the same of the measured attitude without its noise, Ω + the sensor's bias (what the
  controller can control: it tracks the biased attitude, and no controller removes the noise of a
  sample); ω at its first largest magnitude per axis (body-rate peak);
* max |δ| and the number of samples with |δ_cmd| at its limit per surface (deflection peak,
  saturated fraction);
* per NESO group [attitude (modes 1-3), rates (4-6)]: the samples at which any mode changed from the
  previous sample (the variable structure switching) and those at which all three trusted the NESO;
* max |d̂ − d| per channel over the run and from ``k_converged`` on, max |x̃1| from ``k_converged``
  on (x̃1 = z − y, the telemetry's ``obs_error``) and max |d(k) − d(k−1)| (ḋ over the period: the
  rate bound dv of Theorem 1, eq. (9));
* the samples outside the aerodynamic tables' grid (Mach, α) and the first of them;
* the first sample whose attitude error from the filtered reference x1r exceeds :data:`DEPARTURE`.
"""

from __future__ import annotations

import math

import casadi as ca

from model.layout import (
    ATTITUDE,
    CLOSED_LOOP_TELEMETRY_SLICES,
    IDX,
    NCLOSED_LOOP_TELEMETRY,
    NRUN_SUMMARY,
    NRUN_SUMMARY_SETTING,
    NX,
    RATES,
    RUN_SUMMARY,
    RUN_SUMMARY_SETTING_SLICES,
    RUN_SUMMARY_SLICES,
)

#: An attitude error beyond this from the filtered reference x1r is a departure [rad].
DEPARTURE = math.radians(90.0)
_START = {"k": 0.0, "alive": 1.0, "samples": 0.0, "left_at": -1.0, "departed_at": -1.0, "rate_peak_abs": -1.0}
_STEP_START = (-1.0, -1.0, -1.0, -math.inf)  # i10, i90, last outside, overshoot
_PEAKS = ("beta_peak", "steady_error", "steady_error_measured", "delta_peak", "d_error_peak", "d_step_peak",
          "obs_error_peak", "d_error_peak_converged")


def initial() -> list[float]:
    """The summary before the first period (:data:`model.layout.RUN_SUMMARY`)."""
    out: list[float] = []
    for name, size in RUN_SUMMARY:
        if name.startswith("step_"):
            out += list(_STEP_START)
        elif name in _PEAKS:
            out += [-math.inf] * size
        elif name == "aero_first":
            out += [-1.0] * size
        else:
            out += [_START.get(name, 0.0)] * size
    assert len(out) == NRUN_SUMMARY
    return out


def wrapped_error(a: ca.SX, b: ca.SX) -> ca.SX:
    """|a − b| with the difference wrapped into [−π, π) [rad] (a bank of ±180° is one attitude):
    the floored modulo of numpy's and Python's ``%``, written with C's ``fmod``."""
    v = ca.fmod(a - b + math.pi, 2.0 * math.pi)
    v = ca.if_else(v < 0.0, v + 2.0 * math.pi, v)
    return ca.fabs(v - math.pi)


def _any(c: ca.SX) -> ca.SX:
    out = c[0]
    for i in range(1, c.numel()):
        out = ca.logic_or(out, c[i])
    return out


def _all(c: ca.SX) -> ca.SX:
    out = c[0]
    for i in range(1, c.numel()):
        out = ca.logic_and(out, c[i])
    return out


def update(acc: ca.SX, x: ca.SX, x_next: ca.SX, tel: ca.SX, command: ca.SX, setting: ca.SX) -> tuple[ca.SX, ca.SX]:
    """One period's contribution: (the summary after it, the sample's :data:`model.layout.RUN_SERIES`)."""
    a = {n: acc[s] for n, s in RUN_SUMMARY_SLICES.items()}
    st = {n: setting[s] for n, s in RUN_SUMMARY_SETTING_SLICES.items()}
    t = {n: tel[s] for n, s in CLOSED_LOOP_TELEMETRY_SLICES.items()}
    k = a["k"]
    counted = ca.logic_and(a["alive"] == 1.0, k < st["steps"])
    first_counted = a["samples"] == 0.0

    def peak(cur: ca.SX, v: ca.SX, when: ca.SX = counted) -> ca.SX:
        # a comparison, not fmax: C's fmax is a libm call at every period for every peak (a NaN v
        # compares false and leaves the peak, as fmax and numpy.nanmax leave it)
        return ca.if_else(ca.logic_and(when, v > cur), v, cur)

    def count(cur: ca.SX, cond: ca.SX) -> ca.SX:
        return cur + ca.if_else(ca.logic_and(counted, cond), 1.0, 0.0)

    def first(cur: ca.SX, cond: ca.SX) -> ca.SX:
        return ca.if_else(ca.logic_and(ca.logic_and(counted, cond), cur < 0.0), k, cur)

    finite = _all(ca.fabs(x_next) < math.inf)
    left = ca.logic_and(counted, ca.logic_or(t["ok"] != 1.0, ca.logic_not(finite)))
    att, rate = x[ATTITUDE], x[RATES]
    new: dict[str, ca.SX] = {"k": k + 1.0, "alive": ca.if_else(left, 0.0, a["alive"]),
                             "samples": a["samples"] + ca.if_else(counted, 1.0, 0.0),
                             "left_at": ca.if_else(left, k, a["left_at"]),
                             "x_left": ca.if_else(left, x, a["x_left"]),
                             "x_left_next": ca.if_else(left, x_next, a["x_left_next"]),
                             "departed_at": first(a["departed_at"], _any(wrapped_error(att, t["x1r"]) > DEPARTURE))}
    for name, q in (("step_alpha", "alpha"), ("step_bank", "gammaV")):
        y, (y0, dy, yc, sign, band) = x[IDX[q]], (st[name][i] for i in range(5))
        frac = (y - y0) / dy
        i10, i90, out, over = (a[name][i] for i in range(4))
        new[name] = ca.vertcat(first(i10, frac >= 0.1), first(i90, frac >= 0.9),
                               ca.if_else(ca.logic_and(counted, ca.fabs(y - yc) > band), k, out),
                               peak(over, (y - yc) * sign))
    new["beta_peak"] = peak(a["beta_peak"], ca.fabs(x[IDX["beta"]]))
    steady = ca.logic_and(counted, k >= st["k_steady"])
    new["steady_error"] = peak(a["steady_error"], ca.fabs(att - command), steady)
    new["steady_error_measured"] = peak(a["steady_error_measured"], ca.fabs(att + st["sensor_bias"] - command),
                                        steady)
    larger = ca.logic_and(counted, ca.fabs(rate) > a["rate_peak_abs"])
    new["rate_peak_abs"] = ca.if_else(larger, ca.fabs(rate), a["rate_peak_abs"])
    new["rate_peak"] = ca.if_else(larger, rate, a["rate_peak"])
    new["delta_peak"] = peak(a["delta_peak"], ca.fabs(t["delta"]))
    new["saturated"] = ca.vertcat(*(count(a["saturated"][i], ca.fabs(t["delta_cmd"][i]) >= st["deflection_max"][i])
                                    for i in range(3)))
    mode, prev = t["mode"], a["mode_prev"]
    new["mode_prev"] = ca.if_else(counted, mode, prev)
    group = (slice(0, 3), slice(3, 6))
    new["switches"] = ca.vertcat(*(count(a["switches"][g], ca.logic_and(ca.logic_not(first_counted),
                                                                         _any(mode[group[g]] != prev[group[g]])))
                                   for g in range(2)))
    new["trusted"] = ca.vertcat(*(count(a["trusted"][g], _all(mode[group[g]] == 1.0)) for g in range(2)))
    d_true = ca.vertcat(t["d1_true"], t["d2_true"])
    d_err = ca.fabs(ca.vertcat(t["d1_hat"], t["d2_hat"]) - d_true)
    converged = ca.logic_and(counted, k >= st["k_converged"])
    new["d_error_peak"] = peak(a["d_error_peak"], d_err)
    new["d_true_prev"] = ca.if_else(counted, d_true, a["d_true_prev"])
    new["d_step_peak"] = peak(a["d_step_peak"], ca.fabs(d_true - a["d_true_prev"]),
                              ca.logic_and(counted, ca.logic_not(first_counted)))
    new["obs_error_peak"] = peak(a["obs_error_peak"], ca.fabs(t["obs_error"]), converged)
    new["d_error_peak_converged"] = peak(a["d_error_peak_converged"], d_err, converged)
    outside = t["aero_outside"] == 1.0
    new["aero_outside"] = ca.vertcat(*(count(a["aero_outside"][j], outside[j]) for j in range(2)))
    new["aero_first"] = ca.vertcat(*(first(a["aero_first"][j], outside[j]) for j in range(2)))
    series = ca.vertcat(wrapped_error(att, command), x[IDX["beta"]], t["delta"])
    return ca.vertcat(*(new[name] for name, _ in RUN_SUMMARY)), series


def update_function() -> ca.Function:
    """``run_summary_update(summary, x, x_next, telemetry, command, setting) -> (summary_next, series)``."""
    acc, x, xn = ca.SX.sym("summary", NRUN_SUMMARY), ca.SX.sym("x", NX), ca.SX.sym("x_next", NX)
    tel, cmd = ca.SX.sym("telemetry", NCLOSED_LOOP_TELEMETRY), ca.SX.sym("command", 3)
    st = ca.SX.sym("setting", NRUN_SUMMARY_SETTING)
    nxt, series = update(acc, x, xn, tel, cmd, st)
    return ca.Function("hgv_run_summary_update", [acc, x, xn, tel, cmd, st], [nxt, series],
                       ["summary", "x", "x_next", "telemetry", "command", "setting"], ["summary_next", "series"],
                       {"cse": True})
