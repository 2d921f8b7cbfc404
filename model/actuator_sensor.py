"""The loop around the plant: actuators and sensors (their parameters: :data:`model.layout.LOOP_PARAM`).

Actuators, per channel (x aileron, y rudder, z elevator): the command δc plus a bias b, saturated
at the vehicle's limits, is the target δt = sat(δc + b) of a first-order lag with a rate limit

    δ̇a = clip((δt − δa)/τ, −R, R)      (τ ≥ 0 [s]; R = 0: no rate limit [rad/s])

Within a period δt is held, so the lag has a closed-form solution (:func:`lag_over`): the error
e = δt − δa closes at the rate R while |e| > Rτ, then decays as exp(−t/τ). The loop evaluates that
solution instead of integrating the lag numerically, so it is exact and stable for every τ ≥ 0:
an explicit integrator of the lag would diverge once its step exceeded 2.785 τ. As τ → 0 the
solution tends to the ideal actuator (R = 0) or to a pure rate limiter (R > 0), and τ = 0 is that
limit itself. With τ = 0 and R = 0 (the default) the deflection is the target at once, so that the
default loop is the paper's ideal actuator bit for bit.

Sensors: the controller receives y = [Ω, ω] + bias + noise(k), the noise a per-period input
sequence (reproducible data, not hidden state), and with ``sensor_delay`` = 1 the previous
period's y (a one-period transport delay; the first period sees its own). Altitude and speed,
the flight condition, reach the controller exact.
"""

from __future__ import annotations

from typing import Any

import casadi as ca

from model.layout import LOOP_PARAM_NAMES
from model.plant import saturate


def loop_params(u: ca.SX) -> dict[str, ca.SX]:
    """The loop parameter vector by name."""
    return {name: u[i] for i, name in enumerate(LOOP_PARAM_NAMES)}


def target(delta_cmd: ca.SX, u: ca.SX, limits: tuple[float, float, float]) -> ca.SX:
    """δt = sat(δc + bias) per channel [rad] (the vehicle's deflection limits, the plant's one saturation)."""
    k = loop_params(u)
    return saturate(delta_cmd + ca.vertcat(*(k[f"act_bias_{a}"] for a in "xyz")), limits)


def lagged(u: ca.SX) -> ca.SX:
    """1 per channel whose actuator has a state (τ > 0 or R > 0), else 0 (the ideal actuator)."""
    k = loop_params(u)
    return ca.vertcat(*(ca.logic_or(k[f"act_tau_{a}"] > 0, k[f"act_rate_{a}"] > 0) for a in "xyz"))


def lag_over(delta_a: ca.SX, delta_t: ca.SX, u: ca.SX, h: ca.SX | float) -> tuple[ca.SX, ca.SX]:
    """The lag's exact solution over h [s] from δa with δt held: (the mean of δa over h, δa at h) [rad].

    With e0 = δt − δa and a = |e0|: if R > 0 and a > Rτ, |e| falls linearly at R until
    t1 = (a − Rτ)/R, where |e| = Rτ; from then on (from t = 0 otherwise) |e| decays as
    exp(−(t − t1)/τ), and with τ = 0 it is 0. The mean is the exact integral over h divided by h.
    An ideal channel (τ = R = 0) gives δt for both.
    """
    k = loop_params(u)
    mean, end = [], []
    for i, a_ in enumerate("xyz"):
        tau, r = k[f"act_tau_{a_}"], k[f"act_rate_{a_}"]
        e0 = delta_t[i] - delta_a[i]
        a, s = ca.fabs(e0), ca.sign(e0)
        ramp = ca.logic_and(r > 0, a > r * tau)
        t1 = ca.if_else(ramp, (a - r * tau) / ca.if_else(r > 0, r, 1.0), 0.0)
        m = ca.fmin(t1, h)  # time spent at the rate limit within h
        a1 = ca.if_else(ramp, r * tau, a)  # |e| where the exponential part starts
        rest = h - m
        tau_safe = ca.if_else(tau > 0, tau, 1.0)
        # 1 - exp(-x) loses at most eps/x relatively: x >= h/1 s = 0.01 at the largest accepted τ
        decay = ca.exp(-rest / tau_safe)
        exp_area = ca.if_else(tau > 0, a1 * tau * (1.0 - decay), 0.0)
        exp_end = ca.if_else(tau > 0, a1 * decay, 0.0)
        area = a * m - 0.5 * r * m * m + exp_area
        e_end = ca.if_else(ca.logic_and(ramp, h <= t1), a - r * h, exp_end)
        mean.append(delta_t[i] - s * area / h)
        end.append(delta_t[i] - s * e_end)
    return ca.vertcat(*mean), ca.vertcat(*end)


def applied(delta_a: ca.SX, delta_t: ca.SX, u: ca.SX) -> ca.SX:
    """What the plant sees at a sample: the actuator's state on a stateful channel, the target on an ideal one."""
    lag = lagged(u)
    return ca.vertcat(*(ca.if_else(lag[i], delta_a[i], delta_t[i]) for i in range(3)))


def measurement(y_true: ca.SX, noise: ca.SX, u: ca.SX) -> ca.SX:
    """y = [Ω, ω] + bias + noise (6)."""
    k = loop_params(u)
    bias = ca.vertcat(*(k[f"sensor_bias_{q}"] for q in ("gammaV", "beta", "alpha", "wx1", "wy1", "wz1")))
    return y_true + bias + noise


def seen(y: ca.SX, y_delayed: ca.SX, u: ca.SX) -> Any:
    """The measurement the controller is given: y, or the previous period's with the delay on."""
    k = loop_params(u)
    return ca.if_else(k["sensor_delay"] > 0.5, y_delayed, y)
