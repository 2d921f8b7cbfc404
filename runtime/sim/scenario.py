"""Closed-loop scenarios: TOML files, validated into a :class:`Scenario`.

A scenario is a shipped name (``runtime/scenarios/<name>.toml``: ``nominal``, ``backstepping``,
``low-fast``) or a path. Every key is documented in the README; an unknown, missing or invalid
key is rejected with a message naming it (``nominal.toml: [initial] speed_m_s must be > 0``).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from model import controller_params as cp
from model import datafiles
from model.layout import ATTITUDE, IDX, NX, PLANT_PARAM, PLANT_PARAM_DEFAULT, PLANT_PARAM_RANGE, RATES
from model.units import DEG2RAD
from model.vehicle import VehicleError, load_vehicle
from runtime import paths, validation
from runtime.errors import InputError

SCENARIO_DIR = paths.SCENARIOS
Array = npt.NDArray[np.float64]
#: The two controllers a scenario can fly: the paper's NESO-assisted one and the plain baseline.
CONTROLLERS = ("neso", "backstepping")

_TOP = {"name", "description", "vehicle", "controller", "duration_s", "initial", "command", "disturbance",
        "plant", "controller_params"}
_INITIAL = {"altitude_m", "speed_m_s", "theta_deg", "sigma_deg", "lambda_deg", "phi_deg", "gammaV_deg",
            "beta_deg", "alpha_deg", "rates_rad_s"}
_COMMAND = {"gammaV_deg", "beta_deg", "alpha_deg", "step_time_s"}
_DIST = {"moment_N_m", "form", "omega_rad_s"}


class ScenarioError(InputError):
    """A scenario file that cannot be used; the message names the file and the key."""


@dataclass
class Scenario:
    """A validated closed-loop scenario: initial state, commands, disturbance and parameters (SI, rad)."""

    name: str
    description: str
    vehicle: str
    controller: str  # "neso" | "backstepping"
    duration: float  # [s]
    x0: Array  # plant state (12)
    command: Array  # x1c after the step [γV, β, α] [rad]
    step_time: float  # [s]
    md: Array  # disturbance amplitude [N·m]
    md_form: str  # "constant" | "sine"
    md_omega: float  # [rad/s] for "sine"
    plant_params: Array = field(default_factory=lambda: np.array(PLANT_PARAM_DEFAULT))
    params: Array = field(default_factory=lambda: np.array(cp.DEFAULT))
    source: str = ""

    @property
    def period(self) -> float:
        """The controller period T [s]."""
        return float(self.params[cp.OFFSET["period"]])

    @property
    def steps(self) -> int:
        """The number of controller periods of the run."""
        return int(round(self.duration / self.period))

    def commands(self) -> Array:
        """x1c at every period start, (3, steps): the initial attitude before the step time."""
        t = np.arange(self.steps) * self.period
        before = (t < self.step_time)[None, :]
        return np.where(before, self.x0[ATTITUDE, None], self.command[:, None])

    def disturbances(self) -> Array:
        """Md at every period start, (3, steps)."""
        t = np.arange(self.steps) * self.period
        if self.md_form == "sine":
            return self.md[:, None] * np.sin(self.md_omega * t)[None, :]
        return np.repeat(self.md[:, None], self.steps, axis=1)

    def with_controller(self, controller: str) -> Scenario:
        """A copy flying ``controller`` ("neso" or "backstepping")."""
        if controller not in CONTROLLERS:
            raise InputError(f"controller must be one of {CONTROLLERS}, got {controller!r}")
        s = copy.deepcopy(self)
        s.controller = controller
        s.params[cp.OFFSET["use_neso"]] = 1.0 if controller == "neso" else 0.0
        return s


def shipped() -> list[str]:
    """Names of the shipped scenarios."""
    return datafiles.shipped_names(SCENARIO_DIR)


def _num(t: dict[str, Any], key: str, where: str, src: str, *, positive: bool = False) -> float:
    if key not in t:
        raise ScenarioError(f"{src}: missing key '{key}' in {where}")
    v = t[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        raise ScenarioError(f"{src}: {where} {key} must be a finite number, got {v!r}")
    if positive and v <= 0:
        raise ScenarioError(f"{src}: {where} {key} must be > 0, got {v!r}")
    return float(v)


def _vec(t: dict[str, Any], key: str, n: int, where: str, src: str) -> Array:
    if key not in t:
        raise ScenarioError(f"{src}: missing key '{key}' in {where}")
    v = t[key]
    if not isinstance(v, list) or len(v) != n or any(isinstance(e, bool) or not isinstance(e, (int, float))
                                                     or not math.isfinite(float(e)) for e in v):
        raise ScenarioError(f"{src}: {where} {key} must be a list of {n} finite numbers, got {v!r}")
    return np.asarray(v, dtype=np.float64)


def _table(data: dict[str, Any], key: str, allowed: set[str], src: str, required: bool = True) -> dict[str, Any]:
    if key not in data:
        if required:
            raise ScenarioError(f"{src}: missing table [{key}]")
        return {}
    t = data[key]
    if not isinstance(t, dict):
        raise ScenarioError(f"{src}: [{key}] must be a table")
    unknown = sorted(set(t) - allowed)
    if unknown:
        raise ScenarioError(f"{src}: unknown key(s) {unknown} in [{key}]; allowed: {sorted(allowed)}")
    return t


def parse(data: dict[str, Any], src: str) -> Scenario:
    """Validate a parsed scenario mapping."""
    unknown = sorted(set(data) - _TOP)
    if unknown:
        raise ScenarioError(f"{src}: unknown key(s) {unknown}; allowed: {sorted(_TOP)}")
    name = data.get("name")
    if not isinstance(name, str) or not name:
        raise ScenarioError(f"{src}: key 'name' must be a non-empty string")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise ScenarioError(f"{src}: key 'description' must be a string, got {description!r}")
    controller = data.get("controller", "neso")
    if controller not in CONTROLLERS:
        raise ScenarioError(f"{src}: key 'controller' must be \"neso\" or \"backstepping\", got {controller!r}")
    vehicle = data.get("vehicle", "b1")
    if not isinstance(vehicle, str) or not vehicle:
        raise ScenarioError(f"{src}: key 'vehicle' must be a vehicle name or path (a string), got {vehicle!r}")
    try:
        load_vehicle(vehicle)
    except VehicleError as exc:
        raise ScenarioError(f"{src}: key 'vehicle': {exc}") from None
    duration = _num(data, "duration_s", "the top level", src, positive=True)

    ini = _table(data, "initial", _INITIAL, src)
    x0 = np.zeros(NX)
    x0[IDX["H"]] = _num(ini, "altitude_m", "[initial]", src)
    if not 0.0 <= x0[0] <= validation.Z_TOP:
        raise ScenarioError(f"{src}: [initial] altitude_m = {x0[0]} must satisfy 0 <= altitude_m <= "
                            f"{validation.Z_TOP:.0f} (US76)")
    x0[IDX["V"]] = _num(ini, "speed_m_s", "[initial]", src, positive=True)
    for key, state in (("theta_deg", "theta"), ("sigma_deg", "sigma"), ("lambda_deg", "lambda"), ("phi_deg", "phi"),
                       ("gammaV_deg", "gammaV"), ("beta_deg", "beta"), ("alpha_deg", "alpha")):
        x0[IDX[state]] = _num(ini, key, "[initial]", src) * DEG2RAD
    for key, i in (("theta_deg", 2), ("beta_deg", 7), ("phi_deg", 5)):
        if abs(x0[i]) >= 0.5 * math.pi:
            raise ScenarioError(f"{src}: [initial] {key} must satisfy |{key}| < 90")
    x0[RATES] = _vec(ini, "rates_rad_s", 3, "[initial]", src)

    cmd_t = _table(data, "command", _COMMAND, src)
    command = np.array([_num(cmd_t, k, "[command]", src) for k in ("gammaV_deg", "beta_deg", "alpha_deg")]) * DEG2RAD
    step_time = _num(cmd_t, "step_time_s", "[command]", src)
    if step_time < 0:
        raise ScenarioError(f"{src}: [command] step_time_s must be >= 0, got {step_time}")

    dist = _table(data, "disturbance", _DIST, src)
    md = _vec(dist, "moment_N_m", 3, "[disturbance]", src)
    form = dist.get("form", "constant")
    if not isinstance(form, str) or form not in ("constant", "sine"):
        raise ScenarioError(f"{src}: [disturbance] form must be \"constant\" or \"sine\", got {form!r}")
    if form == "sine" or "omega_rad_s" in dist:  # checked whenever given, used only by the sine
        omega = _num(dist, "omega_rad_s", "[disturbance]", src, positive=True)
    else:
        omega = 1.0

    pp = np.array(PLANT_PARAM_DEFAULT)
    for k, v in _table(data, "plant", set(PLANT_PARAM), src, required=False).items():
        i = PLANT_PARAM.index(k)
        lo, hi = PLANT_PARAM_RANGE[i]
        val = _num({k: v}, k, "[plant]", src)
        try:
            pp[i] = validation.in_range(k, val, lo, hi)
        except InputError as exc:
            raise ScenarioError(f"{src}: [plant] {exc}") from None

    prm = np.array(cp.DEFAULT)
    for k, v in _table(data, "controller_params", set(cp.NAMES), src, required=False).items():
        e = cp.ENTRY[k]
        vals = [v] if e.size == 1 and not isinstance(v, list) else v
        if not isinstance(vals, list) or len(vals) != e.size:
            what = "a number" if e.size == 1 else f"a list of {e.size} numbers"
            raise ScenarioError(f"{src}: [controller_params] {k} must be {what}")
        prm[cp.slice_of(k)] = _vec({k: vals}, k, e.size, "[controller_params]", src)
    implied = 1.0 if controller == "neso" else 0.0
    cparams = data.get("controller_params", {})
    if "use_neso" in cparams and prm[cp.OFFSET["use_neso"]] != implied:
        raise ScenarioError(f"{src}: [controller_params] use_neso = {cparams['use_neso']!r} contradicts "
                            f"controller = \"{controller}\" (which sets use_neso = {implied:g}); remove one of them")
    prm[cp.OFFSET["use_neso"]] = implied
    bad = validation.controller_param_violations(prm)
    if bad:
        raise ScenarioError(f"{src}: [controller_params] " + "; ".join(bad))
    period = float(prm[cp.OFFSET["period"]])
    try:
        validation.sample_count("duration_s", duration, "the period", period)
    except InputError as exc:
        raise ScenarioError(f"{src}: {exc}") from None
    return Scenario(name, description, vehicle, controller, duration, x0, command, step_time,
                    md, form, omega, pp, prm, src)


def load(name_or_path: str | Path) -> Scenario:
    """A shipped scenario by name or a scenario file by path."""
    p = datafiles.resolve(name_or_path, SCENARIO_DIR, "scenario", ScenarioError)
    data, _ = datafiles.read_toml(p, ScenarioError)
    return parse(data, p.name)
