"""The loop around the plant: actuators and sensors (their parameters: :data:`model.layout.LOOP_PARAM`).

Actuators, per channel (x aileron, y rudder, z elevator): the command δc plus a bias b, saturated
at the vehicle's limits, is the target δt = sat(δc + b) of a first-order lag

    δ̇a = clip((δt − δa)/τ, −R, R)      (τ > 0; R = 0: no rate limit)

and with τ = 0 the deflection is the target at once (δa = δt over the whole period), so that the
default loop is the paper's ideal actuator bit for bit. The rate limit acts only with a lag: an
ideal actuator has no state to limit.

Sensors: the controller receives y = [Ω, ω] + bias + noise(k), the noise a per-period input
sequence (reproducible data, not hidden state), and with ``sensor_delay`` = 1 the previous
period's y (a one-period transport delay; the first period sees its own). Altitude and speed,
the flight condition, reach the controller exact.
"""

from __future__ import annotations

from typing import Any

import casadi as ca

from model.layout import LOOP_PARAM_NAMES
from model.plant import clip, saturate


def loop_params(u: ca.SX) -> dict[str, ca.SX]:
    """The loop parameter vector by name."""
    return {name: u[i] for i, name in enumerate(LOOP_PARAM_NAMES)}


def target(delta_cmd: ca.SX, u: ca.SX, limits: tuple[float, float, float]) -> ca.SX:
    """δt = sat(δc + bias) per channel [rad] (the vehicle's deflection limits, the plant's one saturation)."""
    k = loop_params(u)
    return saturate(delta_cmd + ca.vertcat(*(k[f"act_bias_{a}"] for a in "xyz")), limits)


def lagged(u: ca.SX) -> ca.SX:
    """1 per channel whose actuator has a lag (τ > 0), else 0."""
    k = loop_params(u)
    return ca.vertcat(*(k[f"act_tau_{a}"] > 0 for a in "xyz"))


def actuator_rate(delta_a: ca.SX, delta_t: ca.SX, u: ca.SX) -> ca.SX:
    """δ̇a [rad/s] of the lagged channels (0 for an ideal one)."""
    k = loop_params(u)
    out = []
    for i, a in enumerate("xyz"):
        tau, r = k[f"act_tau_{a}"], k[f"act_rate_{a}"]
        raw = (delta_t[i] - delta_a[i]) / ca.if_else(tau > 0, tau, 1.0)
        limited = ca.if_else(r > 0, clip(raw, r), raw)  # clip keeps a NaN (fmin/fmax would drop it)
        out.append(ca.if_else(tau > 0, limited, 0.0))
    return ca.vertcat(*out)


def applied(delta_a: ca.SX, delta_t: ca.SX, u: ca.SX) -> ca.SX:
    """What the plant sees: the lag's state on a lagged channel, the target on an ideal one."""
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
