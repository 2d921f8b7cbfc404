"""Closed-loop scenarios: TOML files, validated into a :class:`Scenario`.

A scenario is a shipped name (``runtime/sim/scenarios/<name>.toml``: the paper's ``nominal``,
``backstepping`` and ``low-fast``; ``cleared``, the configuration the tool recommends; ``governed``,
the authority-aware command filter) or a path. Every key is listed in the docs (reference:
scenario files, generated from this module); an unknown, missing or invalid key is rejected with a
message naming it (``nominal.toml: [initial] speed_m_s must be > 0``).
"""

from __future__ import annotations

import copy
import dataclasses
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from model import controller_params as cp
from model import datafiles
from model.layout import (
    ATTITUDE,
    ATTITUDE_NAMES,
    IDX,
    LOOP_PARAM,
    LOOP_PARAM_DEFAULT,
    LOOP_PARAM_NAMES,
    NNOISE,
    NX,
    PLANT_PARAM,
    PLANT_PARAM_DEFAULT,
    PLANT_PARAM_RANGE,
    RATES,
)
from model.units import DEG2RAD, RAD2DEG
from model.vehicle import VEHICLE_DIR, VehicleError, load_vehicle
from runtime import atomic_files, paths, validation
from runtime.errors import InputError
from runtime.sim import values

SCENARIO_DIR = paths.SCENARIOS
Array = npt.NDArray[np.float64]
#: The two controllers a scenario can fly: the paper's NESO-assisted one and the plain baseline.
CONTROLLERS = ("neso", "backstepping")

_TOP = {"name", "description", "vehicle", "controller", "duration_s", "initial", "command", "disturbance",
        "plant", "controller_params", "actuator", "sensor", "plant_ramp"}
_INITIAL = {"altitude_m", "speed_m_s", "theta_deg", "sigma_deg", "lambda_deg", "phi_deg", "gammaV_deg",
            "beta_deg", "alpha_deg", "rates_rad_s"}
_COMMAND = {"gammaV_deg", "beta_deg", "alpha_deg", "step_time_s"}
_DIST = {"moment_N_m", "form", "omega_rad_s", "ramp_s", "seed"}
_ACTUATOR = {"tau_s", "rate_limit_rad_s", "bias_deg"}
_SENSOR = {"bias_deg", "rate_bias_rad_s", "delay", "noise_deg", "rate_noise_rad_s", "seed"}
_RAMP = {"param", "to", "start_s", "duration_s"}
MD_FORMS = ("constant", "sine", "ramp", "random")


class ScenarioError(InputError):
    """A scenario file that cannot be used; the message names the file and the key."""


#: The loop parameters' indices of the attitude sensors' biases [γV, β, α].
_SENSOR_BIAS = [LOOP_PARAM_NAMES.index(f"sensor_bias_{q}") for q in ATTITUDE_NAMES]
#: The sensor noise of a period of the ideal loop.
_NO_NOISE = np.zeros(NNOISE)
_NO_NOISE.flags.writeable = False


def first_sample_at(n: int, period: float, t0: float) -> int:
    """The first k < ``n`` whose sample time k·T (``period`` T > 0 [s], the product as
    ``numpy.arange(n) * T`` rounds it) is at or after ``t0`` [s]; ``n`` when none is."""
    k = min(max(math.ceil(t0 / period), 0), n)  # the estimate, then exact on the products themselves
    while k > 0 and (k - 1) * period >= t0:
        k -= 1
    while k < n and k * period < t0:
        k += 1
    return k


def repeated_column(column: Array, n: int) -> Array:
    """A read-only (len(column), n) view of ``column`` at every one of ``n`` periods: a zero stride,
    no copy (``numpy.broadcast_to``'s result, at less than half its cost per call: a campaign makes
    three per run)."""
    col = np.ascontiguousarray(column, dtype=np.float64)
    out: Array = np.ndarray((col.size, n), dtype=np.float64, buffer=col, strides=(col.itemsize, 0))
    out.flags.writeable = False
    return out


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
    #: actuators and sensors (:data:`model.layout.LOOP_PARAM`); defaults: the ideal loop
    loop_params: Array = field(default_factory=lambda: np.array(LOOP_PARAM_DEFAULT))
    #: sensor noise: standard deviations [Ω rad, ω rad/s] and the seed of its sequence
    noise_sigma: Array = field(default_factory=lambda: np.zeros(NNOISE))
    noise_seed: int = 0
    #: plant parameters ramped during the run: (index into PLANT_PARAM, to, start [s], duration [s])
    plant_ramps: list[tuple[int, float, float, float]] = field(default_factory=list)
    md_ramp: float = 0.0  # [s] rise time of the "ramp" disturbance
    md_seed: int = 0  # seed of the "random" disturbance

    __eq__ = values.fields_equal  # its arrays compared by their elements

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
        n = self.steps
        k = first_sample_at(n, self.period, self.step_time)
        out = np.empty((n, 3))  # period by period, as the whole-run functions take them
        out[:k], out[k:] = self.x0[ATTITUDE], self.command
        return out.T

    def disturbances(self) -> Array:
        """Md at every period start, (3, steps) [N·m], by ``md_form``:

        * ``constant``: Md;
        * ``sine``: Md·sin(ω t);
        * ``ramp``: Md·min(t / ramp_s, 1);
        * ``random``: band-limited noise of standard deviation Md per axis: white Gaussian samples
          (seeded by ``md_seed``) through a first-order low-pass of corner ω [rad/s], discretised
          exactly at the period and scaled to unit variance in steady state.

        A constant Md is a read-only view of one column (a campaign's run writes it into the C
        function's inputs and needs no copy of its own).
        """
        n, T = self.steps, self.period
        if self.md_form == "sine":
            return self.md[:, None] * np.sin(self.md_omega * (np.arange(n) * T))[None, :]
        if self.md_form == "ramp":
            return self.md[:, None] * np.minimum(np.arange(n) * T / self.md_ramp, 1.0)[None, :]
        if self.md_form == "random":
            a = math.exp(-self.md_omega * T)
            gain = math.sqrt(-math.expm1(-2.0 * self.md_omega * T))  # sqrt(1 - a²), exact for a tiny ω too
            z = np.random.default_rng(self.md_seed).standard_normal((3, n))
            out = np.empty((3, n))
            acc = z[:, 0]  # the first-order filter, started in its stationary distribution
            out[:, 0] = acc
            for k in range(1, n):
                acc = a * acc + gain * z[:, k]
                out[:, k] = acc
            return self.md[:, None] * out
        return repeated_column(self.md, n)

    def plant_params_sequence(self) -> Array:
        """The plant parameters at every period, (NP, steps): the [plant] values, with each ramp
        going linearly from the value before it to ``to`` over [start, start + duration] (without
        a ramp, a read-only view of one column)."""
        if not self.plant_ramps:
            return repeated_column(self.plant_params, self.steps)
        seq = np.repeat(self.plant_params[:, None], self.steps, axis=1)
        t = np.arange(self.steps) * self.period
        for i, to, start, dur in self.plant_ramps:
            frac = np.clip((t - start) / dur, 0.0, 1.0) if dur > 0 else (t >= start).astype(np.float64)
            seq[i] = seq[i] + frac * (to - seq[i])
        return seq

    def noise_sequence(self) -> Array:
        """The sensor noise of every period, (6, steps): Gaussian, seeded by ``noise_seed``
        (without noise, a read-only view of zeros: the ideal loop stays bit for bit the paper's)."""
        if not self.noise_sigma.any():
            return repeated_column(_NO_NOISE, self.steps)
        return self.noise_sigma[:, None] * np.random.default_rng(self.noise_seed).standard_normal((NNOISE, self.steps))

    def attitude_sensor_bias(self) -> Array:
        """The attitude sensors' biases [γV, β, α] [rad] (the loop parameters ``sensor_bias_*``)."""
        return self.loop_params[_SENSOR_BIAS]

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
    deg_keys = [f"{t} {k}_deg" for t in ("[initial]", "[command]") for k in ("gammaV", "beta", "alpha")]
    bad = validation.controller_input_violations(
        np.concatenate((x0[ATTITUDE], x0[RATES], x0[:2], command)),
        [*deg_keys[:3], *(f"[initial] rates_rad_s[{i}]" for i in range(3)), "[initial] altitude_m",
         "[initial] speed_m_s", *deg_keys[3:]], [True] * 3 + [False] * 5 + [True] * 3)
    if bad:
        raise ScenarioError(f"{src}: " + "; ".join(bad))
    step_time = _num(cmd_t, "step_time_s", "[command]", src)
    if step_time < 0:
        raise ScenarioError(f"{src}: [command] step_time_s must be >= 0, got {step_time}")

    dist = _table(data, "disturbance", _DIST, src)
    md = _vec(dist, "moment_N_m", 3, "[disturbance]", src)
    form = dist.get("form", "constant")
    if not isinstance(form, str) or form not in MD_FORMS:
        raise ScenarioError(f"{src}: [disturbance] form must be one of {list(MD_FORMS)}, got {form!r}")
    # each key is checked whenever given and required by the form that uses it
    omega = _num(dist, "omega_rad_s", "[disturbance]", src, positive=True) \
        if form in ("sine", "random") or "omega_rad_s" in dist else 1.0
    md_ramp = _num(dist, "ramp_s", "[disturbance]", src, positive=True) if form == "ramp" or "ramp_s" in dist \
        else 0.0
    md_seed = _seed(dist, "[disturbance]", src, required=form == "random")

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
    named = [k for k in data.get("controller_params", {}) if k in cp.RENAMED] \
        if isinstance(data.get("controller_params"), dict) else []
    if named:  # the entry's name without its unit: a value meant in other units would be taken silently
        raise ScenarioError(f"{src}: [controller_params] " + "; ".join(
            f"{k} is written {cp.RENAMED[k]} (its unit, {cp.ENTRY[k].unit}, in its name)" for k in named))
    for k, v in _table(data, "controller_params", set(cp.KEYS), src, required=False).items():
        e = cp.BY_KEY[k]
        vals = [v] if e.size == 1 and not isinstance(v, list) else v
        if not isinstance(vals, list) or len(vals) != e.size:
            what = "a number" if e.size == 1 else f"a list of {e.size} numbers"
            raise ScenarioError(f"{src}: [controller_params] {k} must be {what}")
        prm[cp.slice_of(e.name)] = _vec({k: vals}, k, e.size, "[controller_params]", src)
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
    loop, sigma, noise_seed = _loop(data, src)
    ramps = _ramps(data, pp, src)
    return Scenario(name, description, vehicle, controller, duration, x0, command, step_time,
                    md, form, omega, pp, prm, src, loop, sigma, noise_seed, ramps, md_ramp, md_seed)


def _seed(t: dict[str, Any], where: str, src: str, required: bool) -> int:
    if "seed" not in t:
        if required:
            raise ScenarioError(f"{src}: missing key 'seed' in {where}")
        return 0
    v = t["seed"]
    if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v < 2**63:
        raise ScenarioError(f"{src}: {where} seed must be an integer with 0 <= seed < 2**63, got {v!r}")
    return int(v)


def _in_loop_range(name: str, v: float, where: str, src: str) -> float:
    _, _, lo, hi, _ = LOOP_PARAM[LOOP_PARAM_NAMES.index(name)]
    if not lo <= v <= hi:
        raise ScenarioError(f"{src}: {where} gives {name} = {v:g}, which must satisfy {lo:g} <= {name} <= {hi:g}")
    return v


def _loop(data: dict[str, Any], src: str) -> tuple[Array, Array, int]:
    """[actuator] and [sensor]: the loop parameters, the noise's standard deviations and seed."""
    u = np.array(LOOP_PARAM_DEFAULT)
    a = _table(data, "actuator", _ACTUATOR, src, required=False)
    for key, prefix, scale in (("tau_s", "act_tau", 1.0), ("rate_limit_rad_s", "act_rate", 1.0),
                               ("bias_deg", "act_bias", DEG2RAD)):
        if key in a:
            for i, v in enumerate(_vec(a, key, 3, "[actuator]", src)):
                name = f"{prefix}_{'xyz'[i]}"
                u[LOOP_PARAM_NAMES.index(name)] = _in_loop_range(name, v * scale, f"[actuator] {key}", src)
    sn = _table(data, "sensor", _SENSOR, src, required=False)
    for key, names, scale in (("bias_deg", ("gammaV", "beta", "alpha"), DEG2RAD),
                              ("rate_bias_rad_s", ("wx1", "wy1", "wz1"), 1.0)):
        if key in sn:
            for q, v in zip(names, _vec(sn, key, 3, "[sensor]", src)):
                name = f"sensor_bias_{q}"
                u[LOOP_PARAM_NAMES.index(name)] = _in_loop_range(name, v * scale, f"[sensor] {key}", src)
    if "delay" in sn:
        d = sn["delay"]
        if isinstance(d, bool) or d not in (0, 1):
            raise ScenarioError(f"{src}: [sensor] delay must be 0 or 1 (periods), got {d!r}")
        u[LOOP_PARAM_NAMES.index("sensor_delay")] = float(d)
    sigma = np.zeros(NNOISE)
    for key, sl, scale in (("noise_deg", slice(0, 3), DEG2RAD), ("rate_noise_rad_s", slice(3, 6), 1.0)):
        if key in sn:
            v = _vec(sn, key, 3, "[sensor]", src)
            if (v < 0).any() or (v * scale > 0.1).any():
                raise ScenarioError(f"{src}: [sensor] {key} must hold standard deviations >= 0 (at most 0.1 "
                                    f"rad or rad/s), got {v.tolist()}")
            sigma[sl] = v * scale
    seed = _seed(sn, "[sensor]", src, required=bool(sigma.any()))
    return u, sigma, seed


def _ramps(data: dict[str, Any], pp: Array, src: str) -> list[tuple[int, float, float, float]]:
    """[[plant_ramp]]: plant parameters changed linearly during the run."""
    if "plant_ramp" not in data:
        return []
    items = data["plant_ramp"]
    if not isinstance(items, list) or not all(isinstance(t, dict) for t in items):
        raise ScenarioError(f"{src}: plant_ramp must be an array of tables ([[plant_ramp]])")
    out: list[tuple[int, float, float, float]] = []
    for j, t in enumerate(items):
        where = f"[[plant_ramp]] #{j + 1}"
        unknown = sorted(set(t) - _RAMP)
        if unknown:
            raise ScenarioError(f"{src}: unknown key(s) {unknown} in {where}; allowed: {sorted(_RAMP)}")
        name = t.get("param")
        if name not in PLANT_PARAM:
            raise ScenarioError(f"{src}: {where} param must be one of {list(PLANT_PARAM)}, got {name!r}")
        i = PLANT_PARAM.index(name)
        lo, hi = PLANT_PARAM_RANGE[i]
        to = _num(t, "to", where, src)
        if not lo <= to <= hi:
            raise ScenarioError(f"{src}: {where} to = {to:g} must satisfy {lo:g} <= {name} <= {hi:g}")
        start = _num(t, "start_s", where, src)
        dur = _num(t, "duration_s", where, src)
        if start < 0 or dur < 0:
            raise ScenarioError(f"{src}: {where} start_s and duration_s must be >= 0, got {start:g}, {dur:g}")
        for k, (i2, _, s2, d2) in enumerate(out):
            if i2 == i and start < s2 + d2 and s2 < start + dur or i2 == i and start == s2:
                raise ScenarioError(f"{src}: {where} ramps {name} over [{start:g}, {start + dur:g}] s, which overlaps "
                                    f"[[plant_ramp]] #{k + 1}'s [{s2:g}, {s2 + d2:g}] s: one ramp of a parameter at "
                                    "a time")
        out.append((i, to, start, dur))
    return out


def _field(sc: Scenario, name: str, n: int | None = None) -> Any:
    """The field ``name`` of ``sc`` as a float (``n`` None) or a list of ``n`` floats, for
    :func:`to_document`; raises :class:`ScenarioError` naming the field when it is neither."""
    v = getattr(sc, name)
    try:
        a = np.asarray(v, dtype=np.float64)
    except (TypeError, ValueError):
        a = None
    if a is None or a.shape != (() if n is None else (n,)):
        what = "a number" if n is None else f"{n} numbers"
        raise ScenarioError(f"Scenario {sc.name!r}: field {name} must be {what}, got {v!r}")
    return float(a) if n is None else a.tolist()


def _integer(v: Any) -> Any:
    """``v`` as a Python int where it is a numpy integer (a file's TOML integer), else as it is."""
    return int(v) if isinstance(v, np.integer) else v


def to_document(sc: Scenario) -> dict[str, Any]:
    """The scenario file's document of ``sc``: every key a file can give, in the file's units
    (degrees where it takes degrees), so that :func:`parse` of it is ``sc`` again (its angles to
    within the degree conversion's rounding) and meets a file's every rule. Raises
    :class:`ScenarioError` naming a field that is not of its shape."""
    x0, u, sigma = _field(sc, "x0", NX), _field(sc, "loop_params", len(LOOP_PARAM)), _field(sc, "noise_sigma", NNOISE)
    prm, pp, md = _field(sc, "params", cp.NPARAM), _field(sc, "plant_params", len(PLANT_PARAM)), _field(sc, "md", 3)
    command = _field(sc, "command", 3)

    def loop(prefix: str, names: str | tuple[str, ...], scale: float = 1.0) -> list[float]:
        return [u[LOOP_PARAM_NAMES.index(f"{prefix}_{q}")] * scale for q in names]

    dist: dict[str, Any] = {"moment_N_m": md, "form": sc.md_form}
    if sc.md_form in ("sine", "random"):  # the keys the form uses: a file gives just those
        dist["omega_rad_s"] = _field(sc, "md_omega")
    if sc.md_form == "ramp":
        dist["ramp_s"] = _field(sc, "md_ramp")
    if sc.md_form == "random":
        dist["seed"] = _integer(sc.md_seed)
    ramps = []
    for j, ramp in enumerate(sc.plant_ramps):
        i = _integer(ramp[0]) if isinstance(ramp, (tuple, list)) and len(ramp) == 4 else None
        if not isinstance(i, int) or isinstance(i, bool) or not 0 <= i < len(PLANT_PARAM):
            raise ScenarioError(f"Scenario {sc.name!r}: plant_ramps[{j}] must be (an index into PLANT_PARAM, to, "
                                f"start [s], duration [s]), got {ramp!r}")
        ramps.append({"param": PLANT_PARAM[i], "to": ramp[1], "start_s": ramp[2], "duration_s": ramp[3]})
    doc: dict[str, Any] = {
        "name": sc.name, "description": sc.description, "vehicle": sc.vehicle, "controller": sc.controller,
        "duration_s": _field(sc, "duration"),
        "initial": {"altitude_m": x0[IDX["H"]], "speed_m_s": x0[IDX["V"]],
                    **{f"{q}_deg": x0[IDX[q]] * RAD2DEG
                       for q in ("theta", "sigma", "lambda", "phi", "gammaV", "beta", "alpha")},
                    "rates_rad_s": [x0[i] for i in range(RATES.start, RATES.stop)]},
        "command": {**{f"{q}_deg": c * RAD2DEG for q, c in zip(ATTITUDE_NAMES, command)},
                    "step_time_s": _field(sc, "step_time")},
        "disturbance": dist,
        "plant": dict(zip(PLANT_PARAM, pp)),
        "controller_params": {e.key: prm[cp.OFFSET[e.name]] if e.size == 1 else prm[cp.slice_of(e.name)]
                              for e in cp.TABLE},
        "actuator": {"tau_s": loop("act_tau", "xyz"), "rate_limit_rad_s": loop("act_rate", "xyz"),
                     "bias_deg": loop("act_bias", "xyz", RAD2DEG)},
        "sensor": {"bias_deg": loop("sensor_bias", ATTITUDE_NAMES, RAD2DEG),
                   "rate_bias_rad_s": loop("sensor_bias", ("wx1", "wy1", "wz1")),
                   "delay": u[LOOP_PARAM_NAMES.index("sensor_delay")],
                   "noise_deg": [v * RAD2DEG for v in sigma[:3]], "rate_noise_rad_s": sigma[3:],
                   "seed": _integer(sc.noise_seed)},
    }
    if ramps:
        doc["plant_ramp"] = ramps
    return doc


#: The fields of a :class:`Scenario` that are arrays, with their lengths.
_ARRAYS = {"x0": NX, "command": 3, "md": 3, "plant_params": len(PLANT_PARAM), "params": cp.NPARAM,
           "loop_params": len(LOOP_PARAM), "noise_sigma": NNOISE}
_NUMBERS = ("duration", "step_time", "md_omega", "md_ramp")
_INTEGERS = ("noise_seed", "md_seed")
_STRINGS = ("name", "description", "vehicle", "controller", "md_form", "source")


def _real(v: Any) -> bool:
    """A real number: a Python or numpy integer or float, not a bool."""
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def normalised(sc: Scenario) -> Scenario:
    """A copy of ``sc`` with every field in its own type, its values unchanged: the arrays float64
    arrays of their lengths (from any sequence of real numbers), the numbers floats, the seeds ints,
    ``plant_ramps`` a list of (index, to, start, duration) tuples (from a list or tuple); raises
    :class:`ScenarioError` naming the field that is not of its kind (a string, None, a generator:
    what a generator yields is read once, so it could not be both checked and flown)."""
    bad = f"Scenario {sc.name!r}: field"
    out: dict[str, Any] = {}
    for name, n in _ARRAYS.items():
        v = getattr(sc, name)
        ok = isinstance(v, (list, tuple, np.ndarray)) and len(v) == n and all(_real(x) for x in np.asarray(v).ravel())
        if not ok or np.asarray(v).shape != (n,):
            raise ScenarioError(f"{bad} {name} must be {n} real numbers (a list, tuple or array), got {v!r}")
        out[name] = np.array(v, dtype=np.float64)
    for name in _NUMBERS:
        v = getattr(sc, name)
        if not _real(v):
            raise ScenarioError(f"{bad} {name} must be a real number, got {v!r}")
        out[name] = float(v)
    for name in _INTEGERS:
        v = getattr(sc, name)
        if not isinstance(v, (int, np.integer)) or isinstance(v, (bool, np.bool_)):
            raise ScenarioError(f"{bad} {name} must be an integer, got {v!r}")
        out[name] = int(v)
    for name in _STRINGS:
        if not isinstance(getattr(sc, name), str):
            raise ScenarioError(f"{bad} {name} must be a string, got {getattr(sc, name)!r}")
    ramps = sc.plant_ramps
    if not isinstance(ramps, (list, tuple)):
        raise ScenarioError(f"{bad} plant_ramps must be a list of (an index into PLANT_PARAM, to, start [s], "
                            f"duration [s]), got {ramps!r}")
    out["plant_ramps"] = [_ramp(r) for r in ramps]
    return dataclasses.replace(sc, **out)


def _ramp(r: Any) -> Any:
    """A ramp as a tuple of Python numbers (index, to, start, duration) where it is a sequence of
    four real numbers; as it is otherwise (:func:`to_document` names what is wrong)."""
    if isinstance(r, (list, tuple)) and len(r) == 4 and all(_real(x) for x in r):
        return (int(r[0]) if isinstance(r[0], (int, np.integer)) else r[0], *(float(x) for x in r[1:]))
    return tuple(r) if isinstance(r, (list, tuple)) else r


def check(sc: Scenario) -> Scenario:
    """``sc`` in its fields' own types (:func:`normalised`) once it meets every rule a scenario file
    meets (:func:`parse` of :func:`to_document`); raises :class:`ScenarioError` naming the key and
    the condition. A :class:`Scenario` is a plain dataclass: what a caller changed in one after it
    was loaded is checked here before it flies, and what flies is the object checked."""
    sc = normalised(sc)
    implied = 1.0 if sc.controller == "neso" else 0.0
    if sc.controller in CONTROLLERS and sc.params[cp.OFFSET["use_neso"]] != implied:
        raise ScenarioError(f"Scenario {sc.name!r}: field controller = {sc.controller!r} but params' use_neso = "
                            f"{sc.params[cp.OFFSET['use_neso']]:g} (the other controller's); change the controller "
                            f"with sc.with_controller({sc.controller!r}) or runtime.fly(sc, controller=...)")
    parse(to_document(sc), f"Scenario {sc.name!r} (its file's keys)")
    return sc


def _toml_value(v: Any, where: str) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ScenarioError(f"{where}: {v!r} has no TOML form")
        return repr(v)  # the shortest repr reads back as the same double
    if isinstance(v, str):
        return json.dumps(v)  # a TOML basic string
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(e, where) for e in v) + "]"
    raise ScenarioError(f"{where}: cannot write {type(v).__name__} {v!r} to TOML")


def to_toml(doc: dict[str, Any]) -> str:
    """A scenario document as TOML text that :func:`load` reads back to the same document (floats
    by their shortest repr, so bit for bit): top-level keys, then tables, then arrays of tables."""
    lines: list[str] = []
    scalars = {k: v for k, v in doc.items() if not isinstance(v, dict) and not (
        isinstance(v, list) and v and all(isinstance(e, dict) for e in v))}
    lines += [f"{k} = {_toml_value(v, k)}" for k, v in scalars.items()]
    for k, v in doc.items():
        if isinstance(v, dict):
            lines += ["", f"[{k}]"] + [f"{kk} = {_toml_value(vv, f'[{k}] {kk}')}" for kk, vv in v.items()]
    for k, v in doc.items():
        if isinstance(v, list) and v and all(isinstance(e, dict) for e in v):
            for e in v:
                lines += ["", f"[[{k}]]"] + [f"{kk} = {_toml_value(vv, f'[[{k}]] {kk}')}" for kk, vv in e.items()]
    return "\n".join(lines) + "\n"


def write_files(folder: Path, docs: dict[str, dict[str, Any]]) -> list[Path]:
    """Scenario documents as the files ``folder/<name>.toml`` (:func:`to_toml`), the folder's
    other ``*.toml`` files removed: what an export writes is exactly what is there afterwards (a
    file of an earlier export does not stand beside it as if it were this one's). The export is
    whole or not at all: every file is written into a folder beside ``folder`` first, and only
    when all are written do they replace the earlier export's (a full disk mid-export leaves the
    earlier export as it was, never a mix of the two). A file or the folder that cannot be written
    raises :class:`runtime.atomic_files.NotWritten` naming it (the file as it is named in ``folder``)."""
    import shutil

    staging = atomic_files.temporary(folder)
    try:
        staging.mkdir(parents=True)
    except OSError as exc:
        raise atomic_files.NotWritten(folder, exc) from None
    try:
        for name, doc in docs.items():
            try:
                (staging / f"{name}.toml").write_text(to_toml(doc))
            except OSError as exc:
                raise atomic_files.NotWritten(folder / f"{name}.toml", exc) from None
        try:
            folder.mkdir(parents=True, exist_ok=True)
            for old in folder.glob("*.toml"):
                if old.stem not in docs:
                    old.unlink()
            for name in docs:  # renames within one file system: no space is needed
                os.replace(staging / f"{name}.toml", folder / f"{name}.toml")
        except OSError as exc:
            raise atomic_files.NotWritten(Path(exc.filename) if exc.filename else folder, exc) from None
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return [folder / f"{name}.toml" for name in docs]


def load(name_or_path: str | Path) -> Scenario:
    """A shipped scenario by name or a scenario file by path."""
    p = datafiles.resolve(validation.name_or_path("scenario", name_or_path, ScenarioError), SCENARIO_DIR, "scenario",
                          ScenarioError)
    data, _ = datafiles.read_toml(p, ScenarioError)
    return parse(with_vehicle_beside(data, p), p.name)


def with_vehicle_beside(data: dict[str, Any], path: Path) -> dict[str, Any]:
    """A scenario file's document (``data``, read from ``path``) whose ``vehicle`` is a relative
    path to a file beside the scenario (``path``'s folder) with that path made absolute: a
    scenario flies the same vehicle from any working directory. A shipped vehicle's name, an
    absolute path and a path with no file beside the scenario are left as they are."""
    v = data.get("vehicle")
    if not isinstance(v, str) or Path(v).is_absolute() or (Path(v).suffix != ".toml"
                                                            and v.lower() in datafiles.shipped_names(VEHICLE_DIR)):
        return data
    beside = path.parent / v
    return {**data, "vehicle": str(beside.resolve())} if beside.is_file() else data
