"""Level-glide trim of a vehicle: θ̇ = 0 at θ = 0 and zero pitch moment (docs/plant.md §7.1, §8).

At θ = 0, wings level (γV = β = 0), no body rates and no lateral deflections, the trim angle of
attack α solves θ̇(α) = 0, i.e. L = m(g − V²/r), and the elevator cancels the pitch moment,
δz = −M0z/Cδzz (the moment is affine in δ by construction, §5). Evaluated with CasADi's own
evaluation of the plant Functions, so it works for any vehicle file without regeneration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from model import interface
from model.layout import IDX, NX, PLANT_PARAM_DEFAULT
from model.vehicle import Vehicle
from runtime import validation
from runtime.errors import InputError


class NoTrimError(InputError):
    """No level-glide trim exists inside the vehicle's α and deflection limits."""


@dataclass(frozen=True)
class Trim:
    """A level-glide trim point: the flight condition, α and the elevator that hold it.

    Attributes
    ----------
    altitude : float
        The altitude [m].
    speed : float
        The speed [m/s].
    alpha : float
        The angle of attack that holds level flight [rad].
    delta_z : float
        The elevator deflection that holds zero pitch moment [rad].
    mach : float
        The Mach number there.
    qbar : float
        The dynamic pressure [Pa].
    vehicle : str
        The vehicle's name (``B1``).
    """

    altitude: float  # [m]
    speed: float  # [m/s]
    alpha: float  # [rad]
    delta_z: float  # elevator [rad]
    mach: float
    qbar: float  # [Pa]
    vehicle: str = ""

    def state(self) -> np.ndarray:
        """The trimmed plant state (θ = σ = λ = φ = γV = β = 0, ω = 0)."""
        x = np.zeros(NX)
        x[IDX["H"]], x[IDX["V"]], x[IDX["alpha"]] = self.altitude, self.speed, self.alpha
        return x

    def as_dict(self) -> dict[str, float | str]:
        """The trim in the CLI's units (degrees where the key says so): the ``trim`` command's JSON."""
        return {
            "vehicle": self.vehicle,
            "altitude_m": self.altitude,
            "speed_m_s": self.speed,
            "alpha_deg": math.degrees(self.alpha),
            "elevator_deg": math.degrees(self.delta_z),
            "mach": self.mach,
            "qbar_Pa": self.qbar,
        }


def level_glide(veh: Vehicle, altitude: float, speed: float) -> Trim:
    """Solve the level-glide trim at ``altitude`` [m], ``speed`` [m/s] for ``veh``.

    Raises :class:`InputError` for a speed ≤ 0 or an altitude outside the atmosphere model and
    :class:`NoTrimError` when α or δz would leave the vehicle's limits.
    """
    h = validation.altitude("altitude", altitude)
    v = validation.positive("speed", speed)
    f = interface.dynamics_function(veh)
    aero = interface.aero_function(veh)
    p = ca.DM(PLANT_PARAM_DEFAULT)
    zero3 = ca.DM.zeros(3)

    def state(alpha: float) -> ca.DM:
        x = np.zeros(NX)
        x[IDX["H"]], x[IDX["V"]], x[IDX["alpha"]] = h, v, alpha
        return ca.DM(x)

    def theta_dot(alpha: float) -> float:
        return float(f(state(alpha), zero3, zero3, p)[2])

    lo, hi = veh.alpha_min, veh.alpha_max
    f_lo, f_hi = theta_dot(lo), theta_dot(hi)
    if f_lo * f_hi > 0.0:
        side = "more lift than" if f_hi < 0.0 else "less lift than"
        raise NoTrimError(
            f"no level-glide trim for vehicle {veh.name} at altitude {h} m, speed {v} m/s: level flight "
            f"needs {side} the vehicle gives at alpha in [{math.degrees(lo):g}, {math.degrees(hi):g}] deg "
            f"(theta_dot = {f_lo:.4g} .. {f_hi:.4g} rad/s)"
        )
    alpha = float(brentq(theta_dot, lo, hi, xtol=1e-13, rtol=1e-15, maxiter=200))
    _, m0, c_delta = aero(state(alpha), zero3, p)
    delta_z = -float(m0[2]) / float(c_delta[2, 2])
    limit = veh.deflection_max[2]
    if abs(delta_z) > limit:
        raise NoTrimError(
            f"no level-glide trim for vehicle {veh.name} at altitude {h} m, speed {v} m/s: alpha = "
            f"{math.degrees(alpha):.4f} deg needs elevator {math.degrees(delta_z):.3f} deg, beyond the "
            f"limit |delta_z| <= {math.degrees(limit):g} deg"
        )
    atm = interface.atmosphere_function()(h)
    a, rho = float(atm[3]), float(atm[2])
    return Trim(h, v, alpha, delta_z, v / a, 0.5 * rho * v * v, veh.name)
