"""The vehicle flown in JSBSim: the model's 12 states set as JSBSim's initial conditions, the
model's deflections and disturbance written to the aircraft's properties, JSBSim stepped, and its
state read back as the model's 12 states (docs/plant.md §1; the frames of :mod:`model.frames`).

JSBSim (``pip install .[jsbsim]``) is imported on first use: the rest of the runtime never needs it.
Its settings here are the closest to the model's that it allows: the aircraft's own planet
(spherical, non-rotating, the model's radius and μ), GM/r² gravity (``simulation/gravity-model``
0), US 1976 atmosphere, no wind, and the integrators chosen by :data:`INTEGRATORS`.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np
import numpy.typing as npt

from model import frames
from model.layout import IDX, NX, PLANT_PARAM, PLANT_PARAM_DEFAULT, PLANT_PARAM_RANGE
from runtime.errors import HGVError, InputError
from runtime.paths import GENERATED

Array = npt.NDArray[np.float64]

#: Where the committed JSBSim aircraft are (``python -m codegen.jsbsim`` writes them).
AIRCRAFT = GENERATED / "jsbsim"
#: Metres in a foot (exact) and newtons in a pound-force (exact).
FT = 0.3048
LBF = 4.4482216152605
#: Kilograms in a slug (1 lbf·s²/ft), exact.
SLUG = LBF / FT
#: The deflection and disturbance properties of the aircraft (codegen.jsbsim.aircraft).
DEFLECTIONS = ("fcs/hgv-delta-x-rad", "fcs/hgv-delta-y-rad", "fcs/hgv-delta-z-rad")
DISTURBANCE = ("hgv/md-x-nm", "hgv/md-y-nm", "hgv/md-z-nm")
#: JSBSim's integrator numbers (FGPropagate::eIntegrateType): 1 Euler, 2 trapezoidal, 3-5 and 9
#: Adams-Bashforth 2-4 and 5.
INTEGRATOR_NAMES = {"euler": 1, "trapezoidal": 2, "ab2": 3, "ab3": 4, "ab4": 5, "ab5": 9}
#: The integrator of each of JSBSim's four integrations: its default (rotational rate and position
#: Euler, translational rate AB2, position AB3) or the highest order it has (AB5 throughout).
INTEGRATORS = {
    "default": {"rate/rotational": "euler", "rate/translational": "ab2", "position/rotational": "euler",
                "position/translational": "ab3"},
    "ab5": {"rate/rotational": "ab5", "rate/translational": "ab5", "position/rotational": "ab5",
            "position/translational": "ab5"},
}


#: The states JSBSim gives wrapped and the model integrates continuously: γV, σ and λ.
CONTINUED = (IDX["gammaV"], IDX["sigma"], IDX["lambda"])


class JSBSimMissing(HGVError):
    """JSBSim is not installed: ``pip install .[jsbsim]``."""


def _jsbsim() -> Any:
    try:
        import jsbsim
    except ImportError:
        raise JSBSimMissing("JSBSim is not installed: pip install '.[jsbsim]' (or pip install jsbsim)") from None
    return jsbsim


def require_jsbsim() -> None:
    """Raise :class:`JSBSimMissing` when JSBSim cannot be imported: a command that needs it says so
    before it flies anything."""
    _jsbsim()


def _quiet_exec(jsbsim: Any) -> Any:
    """A new ``FGFDMExec``, made with JSBSim's debug level 0 (it reads ``JSBSIM_DEBUG`` when an
    executive is made): its banner and load log stay off the command's output. The caller's own
    ``JSBSIM_DEBUG`` is used where set, and the environment is left as it was."""
    import os

    saved = os.environ.get("JSBSIM_DEBUG")
    os.environ.setdefault("JSBSIM_DEBUG", "0")
    try:
        return jsbsim.FGFDMExec(None)
    finally:
        if saved is None:
            os.environ.pop("JSBSIM_DEBUG", None)


def _frame_functions() -> tuple[ca.Function, ca.Function]:
    """(L_BA from the trajectory angles and α, β; the elementary matrices' L_BV and L_TA): the
    model's frames as numeric functions."""
    th, sg, gv, b, a = (ca.SX.sym(n) for n in ("theta", "sigma", "gamma_v", "beta", "alpha"))
    l_ba = ca.Function("l_ba", [th, sg, gv, b, a], [frames.body_from_ground(th, sg, gv, b, a)])
    pitch, yaw, roll = ca.SX.sym("pitch"), ca.SX.sym("yaw"), ca.SX.sym("roll")
    # L_BA = Lx(γ)·Lz(ϑ)·Ly(ψ) from the body Euler angles, and from it γV: Lx(γV) = L_BV^T·L_BA·L_TA^T
    euler = frames.rot_x(roll) @ frames.rot_z(pitch) @ frames.rot_y(yaw)
    m = frames.body_from_trajectory(ca.SX(0), b, a).T @ euler @ frames.trajectory_from_ground(th, sg).T
    bank = ca.Function("bank", [pitch, yaw, roll, th, sg, b, a], [ca.atan2(m[1, 2], m[1, 1])])
    return l_ba, bank


_FRAMES: tuple[ca.Function, ca.Function] | None = None


def _frames() -> tuple[ca.Function, ca.Function]:
    global _FRAMES
    if _FRAMES is None:
        _FRAMES = _frame_functions()
    return _FRAMES


def _finite(name: str, value: Any, n: int) -> Array:
    """``value`` as ``n`` finite floats, or InputError naming ``name``."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be {n} finite numbers, got {value!r}") from None
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be {n} finite numbers, got {a.tolist()!r}")
    return a


def initial_conditions(x: Array) -> dict[str, float]:
    """JSBSim's initial-condition properties of the model's state ``x`` (12, SI and rad): position,
    body velocity (u, v, w in JSBSim's body axes), body Euler angles (JSBSim's ψ, θ, φ from the
    model's L_BA: ψ = −ψ_model about the up axis, θ = ϑ, φ = γ) and body rates (p, q, r)."""
    l_ba, _ = _frames()
    h, v = x[IDX["H"]], x[IDX["V"]]
    theta, sigma, lam, phi = x[IDX["theta"]], x[IDX["sigma"]], x[IDX["lambda"]], x[IDX["phi"]]
    gv, beta, alpha = x[IDX["gammaV"]], x[IDX["beta"]], x[IDX["alpha"]]
    dcm = np.asarray(l_ba(theta, sigma, gv, beta, alpha))
    pitch = math.atan2(dcm[0, 1], math.hypot(dcm[0, 0], dcm[0, 2]))
    yaw = math.atan2(-dcm[0, 2], dcm[0, 0])
    roll = math.atan2(-dcm[2, 1], dcm[1, 1])
    ca_, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
    return {
        "ic/h-sl-ft": h / FT, "ic/lat-gc-rad": phi, "ic/long-gc-rad": lam,
        "ic/u-fps": v * ca_ * cb / FT, "ic/v-fps": v * sb / FT, "ic/w-fps": v * sa * cb / FT,
        "ic/psi-true-rad": -yaw, "ic/theta-rad": pitch, "ic/phi-rad": roll,
        "ic/p-rad_sec": x[IDX["wx1"]], "ic/q-rad_sec": x[IDX["wz1"]], "ic/r-rad_sec": -x[IDX["wy1"]],
    }


@dataclass
class JSBSimPlant:
    """A vehicle's aircraft in JSBSim, stepped at ``dt`` [s] with the given ``integrators``.

    ``limits``: the deflection limits [rad] the written deflections are saturated at (the model's
    saturation; JSBSim's aircraft has no FCS). ``deflections``: the properties [rad] the model's
    δx, δy, δz are written to (a shipped aircraft's own surface positions, :mod:`runtime.jsbsim.second_airframe`);
    ``disturbance``: the properties [N·m] of Md, or None for an aircraft that has none (Md must then be 0)."""

    aircraft: str
    limits: tuple[float, float, float]
    dt: float = 1.0 / 1200.0
    integrators: str = "ab5"
    root: Path = AIRCRAFT
    deflections: tuple[str, str, str] = DEFLECTIONS
    disturbance: tuple[str, str, str] | None = DISTURBANCE
    #: The last angles read (γV, σ, λ), from which :meth:`state` continues them (None before :meth:`start`).
    _angles: dict[int, float] | None = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.integrators not in INTEGRATORS:
            raise InputError(f"integrators must be one of {list(INTEGRATORS)}, got {self.integrators!r}")
        if isinstance(self.dt, (bool, np.bool_)) or not isinstance(self.dt, (int, float, np.integer, np.floating)) \
                or not 1e-5 <= float(self.dt) <= 0.02:
            raise InputError(f"dt must be a number of seconds, 1e-5 <= dt <= 0.02, got {self.dt!r}")
        self.dt = float(self.dt)
        self.fdm = _quiet_exec(_jsbsim())
        self.fdm.set_debug_level(0)
        self.fdm.set_aircraft_path(str(self.root))
        if not self.fdm.load_model(self.aircraft):
            raise InputError(f"JSBSim could not load the aircraft {self.aircraft!r} from {self.root}")
        self.fdm.set_dt(self.dt)
        self.fdm["simulation/gravity-model"] = 0  # GM/r², the model's
        for key, name in INTEGRATORS[self.integrators].items():
            self.fdm[f"simulation/integrator/{key}"] = INTEGRATOR_NAMES[name]

    @classmethod
    def of(cls, vehicle: str | Path, plant: npt.ArrayLike | None = None, dt: float = 1.0 / 1200.0,
           integrators: str = "ab5") -> JSBSimPlant:
        """The vehicle file ``vehicle`` (a name or a path) in JSBSim, its plant dispersed by ``plant``
        (the model's plant parameters, :data:`model.layout.PLANT_PARAM`; default nominal).

        The aerodynamic and density scales are written to the aircraft's properties
        (:data:`codegen.jsbsim.aircraft.PLANT_PROPERTIES`); the mass and inertia scales go into the
        aircraft file JSBSim loads (it reads them from the file only), written for the run into a
        temporary folder, as is the aircraft of a vehicle that has none committed. A non-zero
        ``earth_rate`` is refused: the aircraft's planet does not rotate (the agreement's)."""
        from codegen.jsbsim.aircraft import AIRCRAFT_NAME, FILE_PARAMS, PLANT_PROPERTIES, aircraft_xml
        from model.vehicle import load_vehicle

        raw = np.asarray(PLANT_PARAM_DEFAULT if plant is None else plant)
        if raw.dtype.kind not in "iuf" or raw.shape != (len(PLANT_PARAM),) or not np.all(np.isfinite(raw)):
            raise InputError(f"plant must be {len(PLANT_PARAM)} finite numbers, the plant parameters "
                             f"(model.layout.PLANT_PARAM), got {raw.dtype} of shape {raw.shape}")
        p = raw.astype(float)
        outside = [f"{n} = {v!r} (range [{lo:g}, {hi:g}])" for n, v, (lo, hi) in zip(PLANT_PARAM, p.tolist(),
                                                                                     PLANT_PARAM_RANGE)
                   if not lo <= v <= hi and n != "earth_rate"]
        if outside:
            raise InputError(f"plant: {'; '.join(outside)}")
        values = dict(zip(PLANT_PARAM, p.tolist()))
        if values["earth_rate"] != 0.0:
            raise InputError(f"earth_rate = {values['earth_rate']!r}: JSBSim's aircraft flies the non-rotating planet "
                             "of the model's agreement; give earth_rate 0")
        if not isinstance(vehicle, (str, Path)):
            raise InputError(f"vehicle must be a shipped vehicle's name or a vehicle file's path, got "
                             f"{type(vehicle).__name__}")
        veh = load_vehicle(vehicle)
        # the vehicle's name as JSBSim's folder and file name only when it is a plain one: a name with a
        # "/" or ".." ("../notes") would write the run's aircraft outside its temporary folder
        name = veh.name.lower() if AIRCRAFT_NAME.fullmatch(veh.name.lower()) else "vehicle"
        text = aircraft_xml(veh, {k: values[k] for k in FILE_PARAMS})
        committed = AIRCRAFT / name / f"{name}.xml"
        if committed.is_file() and committed.read_text(encoding="utf-8") == text:
            js = cls(name, veh.deflection_max, dt, integrators)
        else:  # JSBSim reads the file when it loads the model: the folder is not needed after that
            with tempfile.TemporaryDirectory(prefix="hgv-jsbsim-") as tmp:
                (Path(tmp) / name).mkdir()
                (Path(tmp) / name / f"{name}.xml").write_text(text, encoding="utf-8")
                js = cls(name, veh.deflection_max, dt, integrators, Path(tmp))
        for key, prop in PLANT_PROPERTIES.items():
            js.fdm[prop] = values[key]
        return js

    def start(self, x: Array, delta: Array, md: Array) -> None:
        """Set the state ``x`` (the model's 12), the deflections and the disturbance, and initialise."""
        x = _finite("x", x, NX)
        self._angles = {i: float(x[i]) for i in CONTINUED}
        for key, value in initial_conditions(x).items():
            self.fdm[key] = float(value)
        self.set_inputs(delta, md)
        if not self.fdm.run_ic():
            raise HGVError("JSBSim refused the initial conditions")

    def set_inputs(self, delta: Array, md: Array) -> None:
        """The deflections [rad] (saturated at :attr:`limits`, the model's signs) and the disturbance [N·m],
        three finite numbers each (a NaN would fly JSBSim on a NaN surface; a shorter list leave a surface
        at its previous deflection)."""
        delta, md = _finite("delta", delta, 3), _finite("md", md, 3)
        for name, d, lim in zip(self.deflections, delta, self.limits):
            self.fdm[name] = float(min(max(float(d), -lim), lim))
        if self.disturbance is None:
            if np.any(np.asarray(md, dtype=float) != 0.0):
                raise InputError(f"the aircraft {self.aircraft!r} has no disturbance-moment input: Md must be 0")
            return
        for name, m in zip(self.disturbance, md):
            self.fdm[name] = float(m)

    def advance(self, duration: float) -> None:
        """Step JSBSim until ``duration`` [s] more have passed: a whole number of its steps, else refused
        (a rounded count would fly JSBSim for another time than the caller's)."""
        steps = float(duration) / self.dt if isinstance(duration, (int, float, np.integer, np.floating)) \
            and not isinstance(duration, (bool, np.bool_)) else math.nan
        if not (math.isfinite(steps) and steps >= 0 and abs(steps - round(steps)) <= 1e-6 * max(1.0, steps)):
            raise InputError(f"duration must be a whole number of JSBSim's steps (dt = {self.dt:.6g} s), >= 0, got "
                             f"{duration!r}")
        for _ in range(int(round(steps))):
            if not self.fdm.run():
                raise HGVError(f"JSBSim stopped at t = {self.time():.6g} s")

    def time(self) -> float:
        return float(self.fdm["simulation/sim-time-sec"])

    def state(self) -> Array:
        """The model's 12 states of JSBSim's: H, V, θ (flight-path angle), σ (= −the track angle),
        λ, φ, γV (from the body Euler angles, α and β through the model's frames), β, α, ω."""
        _, bank = _frames()
        f = self.fdm
        theta, sigma = f["flight-path/gamma-rad"], -f["flight-path/psi-gt-rad"]
        alpha, beta = f["aero/alpha-rad"], f["aero/beta-rad"]
        gv = float(bank(f["attitude/theta-rad"], -f["attitude/psi-rad"], f["attitude/phi-rad"], theta, sigma, beta,
                        alpha))
        x = np.empty(NX)
        x[IDX["H"]], x[IDX["V"]] = f["position/h-sl-meters"], f["velocities/vt-fps"] * FT
        x[IDX["theta"]], x[IDX["sigma"]] = theta, sigma
        x[IDX["lambda"]], x[IDX["phi"]] = f["position/long-gc-rad"], f["position/lat-gc-rad"]
        x[IDX["gammaV"]], x[IDX["beta"]], x[IDX["alpha"]] = gv, beta, alpha
        x[IDX["wx1"]], x[IDX["wy1"]], x[IDX["wz1"]] = f["velocities/p-rad_sec"], -f["velocities/r-rad_sec"], \
            f["velocities/q-rad_sec"]
        if self._angles is not None:  # JSBSim's angles are wrapped (γV in ±180°, the track in 0…360°): the
            for i, last in self._angles.items():  # model's are continuous, so each is taken nearest its last value
                if math.isfinite(x[i]):
                    x[i] = last + math.remainder(x[i] - last, 2.0 * math.pi)
                    self._angles[i] = float(x[i])
        return x

    def loads(self) -> dict[str, Array]:
        """The aerodynamic loads JSBSim computes, in the model's terms: ``forces`` (drag, lift, side
        force [N], velocity frame) and ``moments`` (Mx1, My1, Mz1 [N·m], body axes, Md included)."""
        f = self.fdm
        nm = LBF * FT
        return {"forces": np.array([f["hgv/drag_lbs"], f["hgv/lift_lbs"], f["hgv/side_lbs"]]) * LBF,
                "moments": np.array([f["hgv/roll_ftlbs"], -f["hgv/yaw_ftlbs"], f["hgv/pitch_ftlbs"]]) * nm}
