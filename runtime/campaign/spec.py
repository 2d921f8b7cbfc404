"""Campaign specs: TOML files, validated into a :class:`CampaignSpec` (docs/howto/campaign.md).

A spec names a base scenario and the values it changes there (``[set]``: a vehicle that differs
from the scenario's, ``"plant.control_scale_y" = 0.7``), the quantities to disperse and how, the sampler, the number of
runs, one root seed, the pass criteria and the controllers to compare on the same samples.
Each dispersion addresses a key of the scenario document (``plant.moment_scale``,
``actuator.tau_s[2]``, ``disturbance.moment_N_m``) and disperses it around the base scenario
(:data:`OPS`): a factor key (a plant ``*_scale*``) is multiplied by the sample, any other key is
set to it where the base leaves it at its default (a base value it would discard is refused), or
the spec says ``op = "set"`` or ``op = "scale"`` explicitly. A run *is* a scenario document:
exported as a file, ``python -m runtime run`` flies it bit for bit. Every key is checked; a
misspelt one is refused by name.
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from model import datafiles, units
from runtime import paths, validation
from runtime.errors import InputError
from runtime.sim import document
from runtime.sim import scenario as scn
from runtime.sim.scenario import CONTROLLERS, SCENARIO_DIR

SPEC_DIR = paths.CAMPAIGN_SPECS
DISTRIBUTIONS = ("uniform", "normal", "truncnormal", "loguniform", "choice", "fixed")
SAMPLERS = ("random", "lhs", "sobol")
#: How a dispersion's sample meets the base scenario's value (docs/howto/campaign.md):
#: "auto" (the default): a factor key's base value times the sample; any other key the sample,
#: refused where the base sets the key to another value than its default (it would be discarded);
#: "set": the sample, whatever the base says; "scale": the base value times the sample (a factor).
OPS = ("auto", "set", "scale")
#: The pass criteria a spec may name: each a limit on a metric of metrics.json (booleans: required).
CRITERIA = {
    "no_departure": "the run neither left the plant model nor departed (bool)",
    "finite_outputs": "every metric of the run is finite (bool)",
    "steady_state_error_deg": "max over the three channels of the steady-state error <= limit [deg]",
    "measured_steady_state_error_deg": "max over the channels of the measured attitude's steady-state error "
                                       "<= limit: what the controller can control [deg]",
    "steady_state_error_beyond_sensor_deg": "max over the channels of the true steady-state error beyond the "
                                            "sensor's error bound <= limit, i.e. true <= limit + bound [deg]",
    "sideslip_peak_deg": "sideslip peak <= limit [deg]",
    "saturated_fraction": "max over the three surfaces of the saturated fraction <= limit [-]",
}
#: The longest campaign a spec may ask for (runs per controller).
MAX_RUNS = 1_000_000
_TOP = {"name", "description", "scenario", "set", "runs", "seed", "sampler", "controllers", "criteria",
        "dispersion", "batch_size"}
_DIST_KEYS = {"key", "op", "dist", "lo", "hi", "mean", "sd", "values", "value"}


class SpecError(InputError):
    """A campaign spec that cannot be used; the message names the file and the key."""


@dataclass(frozen=True)
class Dispersion:
    """One dispersed quantity: the scenario key it addresses, set or scaled, and its distribution."""

    key: str  # "table.name" or "table.name[i]"
    op: str  # "auto" | "set" | "scale" (:data:`OPS`)
    dist: str
    args: dict[str, Any]

    @property
    def path(self) -> tuple[str, str, int | None]:
        """(table, name, index or None) (:func:`runtime.sim.document.parse_key`; a dispersion's key has a table)."""
        table, name, i = document.parse_key(self.key)
        assert table is not None
        return table, name, i

    @property
    def column(self) -> str:
        """The campaign table's column of this dispersion: the key, holding the value flown (in the
        key's unit), for ops "auto" and "set"; ``"<key> (factor)"``, holding the sampled unitless
        factor, for op "scale"."""
        return f"{self.key} (factor)" if self.op == "scale" else self.key

    def bounds(self) -> tuple[float, float]:
        """The box the quantity lives in (its support; normal: ±4 sd), for the worst-case search."""
        a = self.args
        if self.dist in ("uniform", "loguniform", "truncnormal"):
            return float(a["lo"]), float(a["hi"])
        if self.dist == "normal":
            return float(a["mean"]) - 4 * float(a["sd"]), float(a["mean"]) + 4 * float(a["sd"])
        if self.dist == "choice":
            return float(min(a["values"])), float(max(a["values"]))
        return float(a["value"]), float(a["value"])


@dataclass
class CampaignSpec:
    """A validated campaign spec."""

    name: str
    description: str
    scenario: str  # a shipped scenario name or a path (resolved)
    runs: int
    seed: int
    sampler: str
    controllers: tuple[str, ...]
    criteria: dict[str, float | bool]
    dispersions: list[Dispersion] = field(default_factory=list)
    batch_size: int = 20
    source: str = ""
    text: str = ""  # the file's text, hashed into the manifest
    #: the base scenario's keys the spec changes, each with its value (``[set]``, ``--set``, ``overrides=``),
    #: in the scenario file's units (:mod:`runtime.sim.document`), applied before any dispersion
    overrides: tuple[tuple[str, Any], ...] = ()
    #: the :attr:`digest` a campaign (or an evaluator) began with, set by the engine: a batch whose
    #: base scenario or vehicle file no longer reads so refuses to fly (:func:`runtime.campaign.runner.run_batch`);
    #: empty, nothing checked. Not part of the spec's meaning: no equality, document or digest holds it.
    pinned: str = field(default="", compare=False)

    @property
    def digest(self) -> str:
        """sha256 of the spec's meaning: its parsed content (not its formatting), the base scenario's
        text and the content of that scenario's vehicle file; not where the files lie, so that the
        same campaign has the same identity from any working directory."""
        from model.vehicle import load_vehicle
        from runtime.sim import scenario as scn

        doc = {"name": self.name, "runs": self.runs, "seed": self.seed,
               "sampler": self.sampler, "controllers": list(self.controllers), "criteria": self.criteria,
               "dispersions": [[d.key, d.op, d.dist, d.args] for d in self.dispersions],
               "scenario_text": self.scenario_path().read_text(),
               "vehicle_sha256": load_vehicle(scn.load(self.scenario_path()).vehicle).digest}
        if self.overrides:  # a spec without changes keeps the identity it has always had
            base = self.base_document()
            # a number by its value: `--set duration_s=1` and overrides={"duration_s": 1.0} are one campaign
            doc["set"] = [[k, float(v) if isinstance(v, int) and not isinstance(v, bool) else v]
                          for k, v in self.overrides]
            doc["vehicle_sha256"] = load_vehicle(scn.parse(base, self.source).vehicle).digest  # a changed vehicle's
        return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()

    def base_document(self) -> dict[str, Any]:
        """The base scenario's parsed TOML (malformed TOML refused, naming the file; a vehicle file
        beside it named by its absolute path, :func:`runtime.sim.scenario.with_vehicle_beside`) with
        the spec's changes to it (``overrides``) applied."""
        path = self.scenario_path()
        try:
            doc = scn.with_vehicle_beside(tomllib.loads(path.read_text()), path)
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise SpecError(f"{self.source}: its base scenario {path} is malformed TOML: {exc}") from None
        for key, value in self.overrides:
            document.apply(doc, key, value, where=f"{self.source}: set", error=SpecError)
        return doc

    def scenario_path(self) -> Path:
        """The base scenario's file."""
        return datafiles.resolve(self.scenario, SCENARIO_DIR, "scenario", SpecError)


def with_runs(spec: CampaignSpec, runs: object, flag: str = "--runs") -> CampaignSpec:
    """``spec`` with ``runs`` per controller (an integer with 1 <= runs <= :data:`MAX_RUNS`; None: the spec's)."""
    import dataclasses

    if runs is None:
        return spec
    if isinstance(runs, bool) or not isinstance(runs, int) or not 1 <= runs <= MAX_RUNS:
        raise SpecError(f"{flag} must satisfy 1 <= {flag} <= {MAX_RUNS} (an integer), got {runs!r}")
    return dataclasses.replace(spec, runs=runs)


def overrides_of(items: object, where: str) -> tuple[tuple[str, Any], ...]:
    """Changes to a base scenario as a spec holds them: ``items`` a mapping of scenario keys
    (:func:`runtime.sim.document.parse_key`) to values (numpy numbers taken as numbers); ``where``
    names the setting in a refusal. Whether each value is valid is judged with the base scenario."""
    if not isinstance(items, dict):
        raise SpecError(f"{where} must be a table of scenario keys and values (\"plant.control_scale_y\" = 0.7), "
                        f"got {type(items).__name__}")
    out = []
    for k, v in items.items():
        document.parse_key(k, f"{where} key")
        out.append((k, document.plain(v)))
    return tuple(out)


def with_overrides(spec: CampaignSpec, items: object, where: str = "overrides") -> CampaignSpec:
    """``spec`` with more changes to its base scenario (``items``: :func:`overrides_of`); a key it
    already changes takes the new value. The base with them is checked by
    :func:`runtime.campaign.runner.check_spec`."""
    import dataclasses

    if items is None:
        return spec
    new = dict(spec.overrides)
    new.update(overrides_of(items, where))
    return dataclasses.replace(spec, overrides=tuple(new.items()))


def with_seed(spec: CampaignSpec, seed: object, flag: str = "--seed") -> CampaignSpec:
    """``spec`` with another root seed (an integer with 0 <= seed < 2**63; None: the spec's)."""
    import dataclasses

    if seed is None:
        return spec
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        raise SpecError(f"{flag} must satisfy 0 <= {flag} < 2**63 (an integer), got {seed!r}")
    return dataclasses.replace(spec, seed=seed)


def _err(src: str, msg: str) -> SpecError:
    return SpecError(f"{src}: {msg}")


def _number(v: Any, what: str, src: str) -> float:
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)) \
            or not math.isfinite(float(v)):
        raise _err(src, f"{what} must be a finite number, got {v!r}")
    return float(v)


def _dispersion(t: Any, j: int, src: str) -> Dispersion:
    where = f"[[dispersion]] #{j + 1}"
    if not isinstance(t, dict):
        raise _err(src, f"{where} must be a table")
    unknown = sorted(set(t) - _DIST_KEYS)
    if unknown:
        raise _err(src, f"unknown key(s) {unknown} in {where}; allowed: {sorted(_DIST_KEYS)}")
    key = t.get("key")
    if not isinstance(key, str) or not document.KEY.match(key) or "." not in key.split("[")[0]:
        raise _err(src, f"{where} key must look like \"plant.moment_scale\" or \"actuator.tau_s[2]\", got {key!r}")
    op = t.get("op", "auto")
    if op not in OPS:
        raise _err(src, f"{where} op must be one of {list(OPS)}, got {op!r}")
    dist = t.get("dist")
    if dist not in DISTRIBUTIONS:
        raise _err(src, f"{where} dist must be one of {list(DISTRIBUTIONS)}, got {dist!r}")
    need = {"uniform": ("lo", "hi"), "loguniform": ("lo", "hi"), "normal": ("mean", "sd"),
            "truncnormal": ("mean", "sd", "lo", "hi"), "choice": ("values",), "fixed": ("value",)}[dist]
    extra = sorted(set(t) - {"key", "op", "dist", *need})
    if extra:
        raise _err(src, f"{where} ({dist}) takes {list(need)}, not {extra}")
    args: dict[str, Any] = {}
    for k in need:
        if k not in t:
            raise _err(src, f"{where} ({dist}) needs '{k}'")
        if k == "values":
            vals = t[k]
            if not isinstance(vals, list) or not vals:
                raise _err(src, f"{where} values must be a non-empty list of numbers")
            args[k] = [_number(v, f"{where} values[{i}]", src) for i, v in enumerate(vals)]
        else:
            args[k] = _number(t[k], f"{where} {k}", src)
    if "lo" in args and not args["lo"] < args["hi"]:
        raise _err(src, f"{where} ({dist}) needs lo < hi (a single value is dist = \"fixed\"), got lo = "
                        f"{args['lo']:g}, hi = {args['hi']:g}")
    if dist == "truncnormal" and not args["lo"] <= args["mean"] <= args["hi"]:
        raise _err(src, f"{where} (truncnormal) needs lo <= mean <= hi, got mean = {args['mean']:g} outside "
                        f"[{args['lo']:g}, {args['hi']:g}]")
    if dist == "loguniform" and not args["lo"] > 0:
        raise _err(src, f"{where} (loguniform) needs lo > 0, got {args['lo']:g}")
    if "sd" in args and not args["sd"] > 0:
        raise _err(src, f"{where} needs sd > 0, got {args['sd']:g}")
    return Dispersion(key, op, dist, args)


def parse(data: dict[str, Any], src: str) -> CampaignSpec:
    """Validate a parsed spec mapping: every key, type and distribution. Whether the dispersions make
    valid scenarios is checked by :func:`runtime.campaign.runner.check_spec` (:func:`runtime.campaign.runner.load`)."""
    unknown = sorted(set(data) - _TOP)
    if unknown:
        raise _err(src, f"unknown key(s) {unknown}; allowed: {sorted(_TOP)}")
    name = data.get("name")
    if not isinstance(name, str) or not name:
        raise _err(src, "key 'name' must be a non-empty string")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise _err(src, f"key 'description' must be a string, got {description!r}")
    scenario = data.get("scenario", "nominal")
    if not isinstance(scenario, str) or not scenario:
        raise _err(src, f"key 'scenario' must be a scenario name or path, got {scenario!r}")
    if scenario.lower() in datafiles.shipped_names(SCENARIO_DIR):  # a shipped name, any case (as everywhere)
        scenario = scenario.lower()
    else:
        sp = Path(scenario)
        scenario = str(sp if sp.is_absolute() else (Path(src).parent / sp).absolute())
    overrides = overrides_of(data.get("set", {}), "[set]") if "set" in data else ()
    runs = data.get("runs", 100)
    if isinstance(runs, bool) or not isinstance(runs, int) or not 1 <= runs <= MAX_RUNS:
        raise _err(src, f"key 'runs' must be an integer with 1 <= runs <= {MAX_RUNS}, got {runs!r}")
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        raise _err(src, f"key 'seed' must be an integer with 0 <= seed < 2**63, got {seed!r}")
    sampler = data.get("sampler", "random")
    if sampler not in SAMPLERS:
        raise _err(src, f"key 'sampler' must be one of {list(SAMPLERS)}, got {sampler!r}")
    ctrls = data.get("controllers", ["neso"])
    if not isinstance(ctrls, list) or not ctrls or any(c not in CONTROLLERS for c in ctrls) or len(set(ctrls)) != len(
            ctrls):
        raise _err(src, f"key 'controllers' must be a list of distinct names from {list(CONTROLLERS)}, got {ctrls!r}")
    batch = data.get("batch_size", 20)
    if isinstance(batch, bool) or not isinstance(batch, int) or not 1 <= batch <= 10_000:
        raise _err(src, f"key 'batch_size' must be an integer with 1 <= batch_size <= 10000, got {batch!r}")
    crit_t = data.get("criteria", {"no_departure": True})
    if not isinstance(crit_t, dict):
        raise _err(src, "[criteria] must be a table")
    crit: dict[str, float | bool] = {}
    for k, v in crit_t.items():
        if k not in CRITERIA:
            raise _err(src, f"unknown criterion '{k}' in [criteria]; allowed: {sorted(CRITERIA)}")
        if k in ("no_departure", "finite_outputs"):
            if not isinstance(v, bool):
                raise _err(src, f"[criteria] {k} must be true or false, got {v!r}")
            crit[k] = v
        else:
            lim = _number(v, f"[criteria] {k}", src)
            if lim < 0:
                raise _err(src, f"[criteria] {k} must be >= 0, got {lim:g}")
            crit[k] = lim
    disp_t = data.get("dispersion", [])
    if not isinstance(disp_t, list):
        raise _err(src, "dispersion must be an array of tables ([[dispersion]])")
    disps = [_dispersion(t, j, src) for j, t in enumerate(disp_t)]
    keys = [d.key for d in disps]
    dup = sorted({k for k in keys if keys.count(k) > 1})
    if dup:
        raise _err(src, f"each key may be dispersed once; repeated: {dup}")
    whole = {d.path[:2]: d.key for d in disps if d.path[2] is None}
    both = sorted(f"{whole[d.path[:2]]} and {d.key}" for d in disps if d.path[2] is not None and d.path[:2] in whole)
    if both:
        raise _err(src, f"a list and one of its elements may not both be dispersed (the element would fly both "
                        f"samples at once); repeated: {both}")
    return CampaignSpec(name, description, scenario, runs, seed, sampler, tuple(ctrls), crit, disps, batch, src,
                        overrides=overrides)


def to_document(spec: CampaignSpec) -> dict[str, Any]:
    """The spec file's document of ``spec``: every key a file gives, so that :func:`parse` of it is
    ``spec`` again and meets a file's every rule."""
    dispersions = [{"key": d.key, "op": d.op, "dist": d.dist, **d.args} if isinstance(d, Dispersion) else d
                   for d in spec.dispersions]
    doc = {"name": spec.name, "description": spec.description, "scenario": spec.scenario, "runs": spec.runs,
           "seed": spec.seed, "sampler": spec.sampler, "controllers": list(spec.controllers),
           "batch_size": spec.batch_size, "criteria": spec.criteria, "dispersion": dispersions}
    if spec.overrides:
        doc["set"] = dict(spec.overrides)
    return doc


def check(spec: CampaignSpec) -> CampaignSpec:
    """``spec`` as parsed from its document (:func:`to_document`), with its own source and text:
    equal to ``spec`` when it meets every rule a spec file meets, its values in the parsed types
    (a dispersion given as a table becomes a :class:`Dispersion`); raises :class:`SpecError`
    naming the key and the condition. A :class:`CampaignSpec` is a plain dataclass: what a caller
    changed in one after it was loaded (``dataclasses.replace``) is checked here before it flies,
    a numpy number taken as the number it holds (``runs=np.int64(5)``: 5), as a Scenario's."""
    import dataclasses

    doc = to_document(spec)
    for key in ("runs", "seed", "batch_size"):
        doc[key] = document.plain(doc[key])
    parsed = parse(doc, f"CampaignSpec {spec.name!r} (its file's keys)")
    return dataclasses.replace(parsed, source=spec.source, text=spec.text)


def load(name_or_path: str | Path) -> CampaignSpec:
    """A shipped spec by name (``standard``, ``realism``) or a spec file by path."""
    p = datafiles.resolve(validation.name_or_path("campaign spec", name_or_path, SpecError), SPEC_DIR, "campaign spec",
                          SpecError)
    try:
        data = tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{p}: malformed TOML: {exc}") from None
    spec = parse(data, str(p))
    spec.text = p.read_text()
    return spec


def shipped() -> list[str]:
    """Names of the shipped specs."""
    return datafiles.shipped_names(SPEC_DIR)


def _largest_sensor_values(spec: CampaignSpec, name: str) -> list[float]:
    """Per element of the sensor key ``name`` (``sensor.<name>``), the largest |value| a run of ``spec``
    flies: where a dispersion addresses the element, the largest over its box's ends (a normal's: ±4 sd)
    applied to the base as a run applies it (:func:`runtime.sim.document.apply`; a sensor key is no
    factor key, so op "auto" sets it), else the base scenario's value (with the spec's changes; the
    schema's default where it gives none)."""
    base = spec.base_document()
    key = f"sensor.{name}"
    where = f"{spec.source}: sensor"

    def flown(doc: dict[str, Any]) -> list[float]:
        cur = document.current(doc, key, where, SpecError)
        return [abs(float(v)) for v in (cur if isinstance(cur, list) else [cur])]

    values = flown(base)
    for d in spec.dispersions:
        table, dname, i = d.path
        if (table, dname) != ("sensor", name):
            continue
        ends = []
        for end in d.bounds():  # the value is linear in the sample: its box's ends hold its extremes
            doc = document.copy_document(base)
            document.apply(doc, d.key, end, "scale" if d.op == "scale" else "set", where, SpecError)
            ends.append(flown(doc))
        for j in (range(len(values)) if i is None else [i]):  # the dispersion replaces the base's value there
            values[j] = max(e[j] for e in ends)
    return values


def sensor_error(spec: str | Path | CampaignSpec = "realism") -> tuple[float, float]:
    """The NESO groups' measurement error bound n̄ over every run of a campaign spec (a shipped name, a
    file, or a :class:`CampaignSpec` object: its base scenario with its changes and its dispersions as
    flown, :func:`_largest_sensor_values`), for ``verify --invariant`` and the campaigns' noisy sampled
    bound: per channel 3σ of the noise + |bias|, the largest over the three channels, of the attitude
    [rad] (group 1: γV, β, α) and of the body rates [rad/s] (group 2); 0 for perfect sensors. 3σ of a
    Gaussian noise is the project's sensor error bound (:func:`runtime.sim.metrics.sensor_error_bound_deg`),
    not a hard one: about 0.27 % of a channel's samples exceed it."""
    sp = spec if isinstance(spec, CampaignSpec) else load(spec)
    att = [3.0 * s + b for s, b in zip(_largest_sensor_values(sp, "noise_deg"), _largest_sensor_values(sp, "bias_deg"))]
    rate = [3.0 * s + b for s, b in zip(_largest_sensor_values(sp, "rate_noise_rad_s"),
                                        _largest_sensor_values(sp, "rate_bias_rad_s"))]
    return max(att) * units.DEG2RAD, max(rate)


def sensor_delay(spec: CampaignSpec) -> float:
    """The largest sensor delay a run of ``spec`` flies [periods] (``sensor.delay``: 0 or 1)."""
    return max(_largest_sensor_values(spec, "delay"))


def with_sensor_errors(specs: list[Any]) -> list[Any]:
    """``verify``'s group specs (:class:`runtime.stability.report.GroupSpec`) with the measurement error
    of the campaign named in their ``sensors`` (group i of the paper's: :func:`sensor_error`'s i-th)."""
    import dataclasses

    return [dataclasses.replace(s, noise=sensor_error(s.sensors)[i], sensors=None) if s.sensors else s
            for i, s in enumerate(specs)]
