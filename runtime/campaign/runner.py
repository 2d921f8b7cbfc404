"""One campaign run: its scenario document, its flight through the generated whole-run summary
(:func:`runtime.sim.closed_loop_run.fly_summary`: the metrics' reductions folded in C), its row.

A run's scenario is the base scenario's document with each dispersion applied (a key set, or its
base value scaled), the controller set, and its own seeds for the sensor noise and a random
disturbance (:func:`runtime.campaign.sampling.run_seed`). The document is parsed by the scenario
parser like any file, so a run exported as TOML flies bit for bit the same.
"""

from __future__ import annotations

import math
import signal
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from model.layout import ATTITUDE_NAMES, RUN_SERIES
from model.vehicle import load_vehicle
from runtime.backend import binding
from runtime.backend.selection import library_for
from runtime.campaign import spec as cs
from runtime.campaign.sampling import run_seed
from runtime.campaign.spec import CampaignSpec, Dispersion, SpecError
from runtime.errors import InputError
from runtime.sim import document, metrics, run_summary
from runtime.sim import scenario as scn
from runtime.sim.closed_loop_run import FlightInputs, flight_inputs, fly_summary
from runtime.sim.run_summary import Summary
from runtime.stability import in_flight

#: Every how many samples a run's signals are kept for the report's percentile envelopes (0.1 s).
SERIES_EVERY = 5
#: The key under which a row carries its signals until the engine writes them apart.
SERIES_KEY = "_series"
#: Streams of a run: the sensor noise, the random disturbance.
NOISE_STREAM, DISTURBANCE_STREAM = 0, 1
Array = npt.NDArray[np.float64]
#: Scenario keys a dispersion may not address, each with the reason.
FIXED_KEYS = {
    ("controller_params", "use_neso"): "the spec's 'controllers' sets it for every run",
    ("sensor", "seed"): "every run draws its own noise seed from the spec's seed",
    ("disturbance", "seed"): "every run draws its own disturbance seed from the spec's seed",
    ("controller_params", "period_s"): "its valid values are not an interval (a run's duration_s must be a whole "
                                     "multiple of it); set it in the base scenario",
}
#: Scenario keys with integer values: dispersed only with op "set" by a choice or fixed of integers.
INTEGER_KEYS = {("controller_params", "window_samples"), ("sensor", "delay")}


def base_document(spec: CampaignSpec) -> dict[str, Any]:
    """The base scenario's parsed TOML (malformed TOML refused, naming the file; a vehicle file
    beside it named by its absolute path, :func:`runtime.sim.scenario.with_vehicle_beside`) with
    the spec's changes to it (``spec.overrides``) applied: :meth:`CampaignSpec.base_document`."""
    return spec.base_document()


def base_scenario(spec: CampaignSpec) -> scn.Scenario:
    """The scenario every run of ``spec`` starts from: the base scenario with the spec's changes."""
    return scn.parse(base_document(spec), base_name(spec))


def nominal_scenario(spec: CampaignSpec, controller: str | None = None) -> scn.Scenario:
    """The undispersed flight of ``spec``: its base scenario with the spec's changes and its
    ``fixed`` dispersions applied as every run flies them (a fixed dispersion is a change every
    run makes: a tracking cost or a map of the nominal flight flies it too). A random stream it then
    draws without a seed of its own (a fixed sensor noise) takes run 0's (:func:`seed_streams`).
    ``controller``: flown by that controller of the spec's, as :func:`document_for` sets it (default:
    the base scenario's)."""
    doc = document.copy_document(base_document(spec))
    fixed = [(d, op) for d, op in zip(spec.dispersions, flown_ops(spec, doc)) if d.dist == "fixed"]
    for d, op in fixed:
        document.apply(doc, d.key, float(d.args["value"]), op, f"{spec.source}: dispersion", SpecError)
    seed_streams(doc, spec, 0, unseeded_only=True)
    if controller is not None:
        _set_controller(doc, controller)
    return scn.parse(doc, base_name(spec) + (" with its fixed dispersions" if fixed else ""))


def base_name(spec: CampaignSpec) -> str:
    """The base scenario as a report names it: the scenario, and the changes to it when there are any."""
    return spec.scenario + ("" if not spec.overrides else " with " + ", ".join(
        f"{k} = {v!r}" for k, v in spec.overrides))


def base_value(spec: CampaignSpec, doc: dict[str, Any], d: Dispersion) -> Any:
    """What ``doc`` gives the key of ``d`` before ``d`` applies (:func:`runtime.sim.document.current`:
    its entry, else the schema's default). Raises SpecError naming the key when there is none or
    it is not a number (or a list of numbers)."""
    cur = document.current(doc, d.key, f"{spec.source}: dispersion", SpecError)
    if not all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in (cur if isinstance(cur, list)
                                                                                 else [cur])):
        table, name, _ = d.path
        raise SpecError(f"{spec.source}: dispersion key '{d.key}': [{table}] {name} is not a number "
                        f"(it is {cur!r}), so it cannot be dispersed")
    return cur


def check_dispersible(spec: CampaignSpec, d: Dispersion) -> None:
    """Refuse a dispersion of a key no dispersion may address (:data:`FIXED_KEYS`) or of an integer
    key (:data:`INTEGER_KEYS`) whose distribution can give a non-integer."""
    table, name, _ = d.path
    where = f"{spec.source}: dispersion key '{d.key}'"
    if (table, name) in FIXED_KEYS:
        raise SpecError(f"{where} cannot be dispersed: {FIXED_KEYS[(table, name)]}")
    if (table, name) in INTEGER_KEYS:
        vals = d.args.get("values", [d.args.get("value")])
        if d.op == "scale" or d.dist not in ("choice", "fixed") or any(v is None or v != round(v) for v in vals):
            raise SpecError(f"{where} takes integer values: disperse it with dist = \"choice\" (or \"fixed\") of "
                            f"integers and no op = \"scale\", got op = \"{d.op}\", dist = \"{d.dist}\" {d.args}")


def reference_value(key: str) -> Any:
    """What ``key`` is unless a scenario changes it: the schema's default
    (:func:`runtime.sim.document.default`; one element of a list for an indexed key), None where
    the schema has none (``initial.*``, ``command.*``, ``disturbance.moment_N_m``: every scenario
    gives its own)."""
    table, name, i = document.parse_key(key)
    ref = document.default(table, name)
    if i is not None:
        return ref[i] if isinstance(ref, list) and i < len(ref) else None
    return ref


def _box_text(d: Dispersion) -> str:
    a = d.args
    if d.dist in ("uniform", "loguniform"):
        return f"{d.dist}({a['lo']:g}, {a['hi']:g})"
    if d.dist == "fixed":
        return f"fixed {a['value']:g}"
    if d.dist == "choice":
        return f"choice {[float(v) for v in a['values']]}"
    return f"{d.dist}(mean {a['mean']:g}, sd {a['sd']:g}" + (f", [{a['lo']:g}, {a['hi']:g}])" if "lo" in a else ")")


def flown_ops(spec: CampaignSpec, base: dict[str, Any]) -> list[str]:
    """How each dispersion of ``spec`` flies on the base document ``base``: "scale" (the base value
    times the sample) or "set" (the sample). An "auto" dispersion (:data:`runtime.campaign.spec.OPS`)
    of a factor key (:func:`runtime.sim.document.is_factor`) composes with the base: "scale"; of any
    other key it sets the sample, which is refused (SpecError naming the key, the base's value, the
    default and the box) where the key has no default or the base gives it another value than its
    default (:func:`reference_value`), unless every value the dispersion gives is the base's: the
    dispersion would discard the base's value without a word."""
    ops = []
    ramped = {r.get("param"): r for r in base.get("plant_ramp", []) if isinstance(r, dict)}
    for d in spec.dispersions:
        table, name, i = d.path
        if table == "plant" and name in ramped:
            r = ramped[name]
            raise SpecError(f"{spec.source}: dispersion key '{d.key}': the base scenario ramps {name} to {r.get('to')} "
                            f"from {r.get('start_s')} s, so every run would end the ramp at that value whatever it "
                            "drew; disperse a key the base does not ramp")
        if d.op != "auto":
            ops.append(d.op)
            continue
        if document.is_factor(table, name):
            if base_value(spec, base, d) == 0:
                raise SpecError(f"{spec.source}: dispersion key '{d.key}' ({_box_text(d)}) multiplies the base "
                                "scenario's value 0, so it would disperse nothing; write op = \"set\" to fly the box "
                                "as written")
            ops.append("scale")
            continue
        cur = base_value(spec, base, d)
        mine = cur[i] if i is not None else cur
        ref = reference_value(d.key)
        same = all(v == mine for v in (_support(d) if d.dist in ("fixed", "choice") else [math.nan]))
        if (ref is None or mine != ref) and not same:  # a fixed value equal to the base's discards nothing
            told = "a key every scenario gives its own value" if ref is None else f"the key's default: {ref!r}"
            raise SpecError(f"{spec.source}: dispersion key '{d.key}' ({_box_text(d)}) would replace the base "
                            f"scenario's value {mine!r} ({told}); write op = \"set\" to fly the box as written, "
                            "or op = \"scale\" to disperse around the base's value")
        ops.append("set")
    return ops


def column_factors(spec: CampaignSpec, base: dict[str, Any]) -> Array:
    """Per dispersion, what its sample is multiplied by in the campaign table's column (so that the
    column holds the value flown, :attr:`runtime.campaign.spec.Dispersion.column`): the base's value
    for an "auto" dispersion of a factor key, else 1."""
    out = np.ones(len(spec.dispersions))
    for j, d in enumerate(spec.dispersions):
        if d.op == "auto" and document.is_factor(*d.path[:2]):
            out[j] = float(base_value(spec, base, d))
    return out


def flown_dispersions(spec: CampaignSpec, base: dict[str, Any]) -> list[dict[str, Any]]:
    """Per dispersion, what a run flies, for the manifest and the report: the key, the op as written
    and as flown, the base scenario's value, the distribution as written and the box of the value
    flown (the sample's box times the base value where the base value multiplies it; per element
    for a list)."""
    out = []
    for d, op in zip(spec.dispersions, flown_ops(spec, base)):
        cur = base_value(spec, base, d)
        i = d.path[2]
        b = cur[i] if i is not None and isinstance(cur, list) else cur
        lo, hi = d.bounds()
        if op == "set":
            flown: Any = [lo, hi]
        else:
            flown = [sorted([float(v) * lo, float(v) * hi]) for v in (b if isinstance(b, list) else [b])]
            flown = flown if isinstance(b, list) else flown[0]
        out.append({"key": d.key, "op": d.op, "flown_as": "base value × sample" if op == "scale" else "sample",
                    "base_value": b, "dist": d.dist, "args": d.args, "box_flown": flown,
                    "box_is": "mean ± 4 sd (a normal is unbounded)" if d.dist == "normal" else "the support"})
    return out


def check_not_set_by(spec: CampaignSpec, keys: list[str], command: str) -> None:
    """Refuse a spec dispersion of a key that ``command`` sets itself (each row flies what it reports)."""
    owned = [Dispersion(k, "set", "fixed", {"value": 0.0}).path for k in keys]
    for d in spec.dispersions:
        t, n, i = d.path
        for ot, on, oi in owned:
            if (t, n) == (ot, on) and (i is None or oi is None or i == oi):
                raise SpecError(f"{spec.source}: dispersion key '{d.key}' is set by {command} itself; remove "
                                "that dispersion from the spec")


def document_for(spec: CampaignSpec, base: dict[str, Any], values: np.ndarray, index: int,
                 controller: str, ops: list[str] | None = None) -> dict[str, Any]:
    """Run ``index``'s scenario document (``values``: its sample, in the spec's dispersion order;
    ``ops``: :func:`flown_ops` of ``spec`` and ``base``, given by a caller that makes many)."""
    doc = document.copy_document(base)
    for d, v, op in zip(spec.dispersions, values, flown_ops(spec, base) if ops is None else ops):
        document.apply(doc, d.key, float(v), op, f"{spec.source}: dispersion", SpecError)
    doc["name"] = f"{spec.name}-{controller}-{index:06d}"
    _set_controller(doc, controller)
    seed_streams(doc, spec, index)
    return doc


def _set_controller(doc: dict[str, Any], controller: str) -> None:
    """``doc`` flown by ``controller`` (which sets ``use_neso``), in place."""
    doc["controller"] = controller
    if "controller_params" in doc and isinstance(doc["controller_params"], dict):
        doc["controller_params"].pop("use_neso", None)  # the controller sets it


def seed_streams(doc: dict[str, Any], spec: CampaignSpec, index: int, unseeded_only: bool = False) -> None:
    """The random streams ``doc`` draws (:func:`streams_of`) seeded as run ``index``'s of ``spec``
    (``unseeded_only``: only those the document gives no seed)."""
    drawn = streams_of(doc)
    for stream, table, which in (("sensor noise", "sensor", NOISE_STREAM),
                                 ("random disturbance", "disturbance", DISTURBANCE_STREAM)):
        if stream in drawn and not (unseeded_only and "seed" in doc[table]):
            doc[table]["seed"] = run_seed(spec.seed, index, which)


def streams_of(doc: dict[str, Any]) -> tuple[str, ...]:
    """The random streams a run document draws, by name: ``"sensor noise"`` when a sensor noise
    (attitude [deg] or rate [rad/s], any channel) is not zero, ``"random disturbance"`` when the
    disturbance's form is ``random``. Each takes its run's seed (:func:`document_for`)."""
    out: list[str] = []
    sensor = doc.get("sensor")
    if isinstance(sensor, dict) and any(float(x) != 0.0 for k in ("noise_deg", "rate_noise_rad_s")
                                        for x in sensor.get(k, [])):
        out.append("sensor noise")
    dist = doc.get("disturbance")
    if isinstance(dist, dict) and dist.get("form") == "random":
        out.append("random disturbance")
    return tuple(out)


def random_streams(spec: CampaignSpec) -> tuple[str, ...]:
    """The random streams some run of ``spec`` draws (:func:`streams_of`), judged at the samples
    :func:`check_spec` flies (each dispersion's ends and middle, the joint corners): empty for a
    spec whose runs are a function of their sample alone."""
    base = base_document(spec)
    ops = flown_ops(spec, base)
    found: set[str] = set()
    for values in _trials(spec):
        found.update(streams_of(document_for(spec, base, values, 0, spec.controllers[0], ops)))
    return tuple(s for s in ("sensor noise", "random disturbance") if s in found)


#: How far out :func:`check_spec` checks a normal dispersion [sd]: a sample beyond it (2e-9 of them)
#: that makes an invalid scenario is a run that raises.
NORMAL_CHECKED_SD = 6.0


def _support(d: Dispersion) -> list[float]:
    """The values a dispersion can give that the check flies: each choice, the fixed value, or the
    ends and the middle of a continuous distribution's box (a normal's: ±:data:`NORMAL_CHECKED_SD`)."""
    if d.dist == "choice":
        return [float(v) for v in d.args["values"]]
    if d.dist == "fixed":
        return [float(d.args["value"])]
    if d.dist == "normal":  # unbounded: checked out to ±6 sd (beyond: 2e-9 of the samples)
        m, sd = float(d.args["mean"]), float(d.args["sd"])
        return [m - NORMAL_CHECKED_SD * sd, m, m + NORMAL_CHECKED_SD * sd]
    lo, hi = d.bounds()
    return [lo, 0.5 * (lo + hi), hi]


#: The most dispersions of one table whose joint corners :func:`check_spec` parses (2**12 corners);
#: beyond it, the corners of every pair of them and of each parameter's elements together.
MAX_JOINT = 12


def _trials(spec: CampaignSpec) -> list[np.ndarray]:
    """The samples :func:`check_spec` parses: the middle of the box; each dispersion alone at each of
    its support's values; and the joint corners (each dispersion at an end of its support) of the
    dispersions of each table: a table's conditions may tie its keys together (the observer's
    sub-step bound |h·λ| is a function of its four entries and the period that grows with β1 and,
    in β2, δ and a, first falls and then rises, so that its largest value over a box is at a
    corner). A table with more than :data:`MAX_JOINT` dispersed keys: every pair's corners and the
    joint corners of each parameter's elements (``neso2[1]``, ``[2]`` and ``[3]`` are one
    condition's)."""
    import itertools

    supports = [_support(d) for d in spec.dispersions]
    mid = np.array([s[len(s) // 2] for s in supports])
    trials = [mid]
    for j, sup in enumerate(supports):
        for value in sup:
            v = mid.copy()
            v[j] = value
            trials.append(v)
    by_table: dict[str, list[int]] = {}
    by_name: dict[tuple[str, str], list[int]] = {}
    for j, d in enumerate(spec.dispersions):
        if len(supports[j]) > 1:
            by_table.setdefault(d.path[0], []).append(j)
            by_name.setdefault(d.path[:2], []).append(j)
    for table, cols in by_table.items():
        groups = [cols] if len(cols) <= MAX_JOINT else [list(p) for p in itertools.combinations(cols, 2)] + [
            g for (t, _), g in by_name.items() if t == table]  # and a parameter's elements together (a NESO group)
        for g in groups:
            if len(g) < 2:
                continue
            for ends in itertools.product(*[(min(supports[j]), max(supports[j])) for j in g]):
                v = mid.copy()
                v[g] = ends
                trials.append(v)
    return trials


def check_spec(spec: CampaignSpec) -> None:
    """Refuse a spec whose base scenario or dispersed keys do not make a valid scenario flown by the
    generated library: every key dispersible (:func:`check_dispersible`) with a number as its base
    value and flown as the spec says it (:func:`flown_ops`); the base scenario's vehicle with a
    library (its own generated and compiled here, once, when it is not the committed one); and a
    valid scenario at every sample of :func:`_trials` (the joint corners of each table's
    dispersions among them), the failing values named."""
    base = base_document(spec)
    try:
        sc = scn.parse(document.copy_document(base), f"{spec.scenario_path()}" + (
            "" if not spec.overrides else " with the spec's [set]"))
    except InputError as exc:
        raise SpecError(f"{spec.source}: its base scenario is invalid: {exc}") from None
    _library(sc.vehicle)  # the vehicle's C, generated and compiled here once when it is not the committed one
    for d in spec.dispersions:
        check_dispersible(spec, d)
        base_value(spec, base, d)
    ops, factors = flown_ops(spec, base), column_factors(spec, base)
    for values in _trials(spec):
        for ctrl in spec.controllers:
            doc = document_for(spec, base, values, 0, ctrl, ops)
            try:
                scn.parse(doc, f"{spec.source} (run document)")
            except InputError as exc:  # the point as the table would give it: the values flown
                at = ", ".join(f"{d.key} = {float(v):g}" for d, v in zip(spec.dispersions, values * factors))
                raise SpecError(f"{spec.source}: the dispersions make an invalid scenario at a point of their box "
                                f"({at}): {exc}") from None


def load(name_or_path: str | Path) -> CampaignSpec:
    """A spec loaded (:func:`runtime.campaign.spec.load`) and checked against its base scenario."""
    spec = cs.load(name_or_path)
    check_spec(spec)
    return spec


def _library(vehicle: str) -> binding.Library:
    """This thread's library of ``vehicle`` (:func:`runtime.backend.selection.library_for`: one per
    thread, as a Dask worker runs a task per thread and ``dask worker`` starts one per core)."""
    return library_for(load_vehicle(vehicle))


def criteria_margins(spec: CampaignSpec, m: dict[str, Any]) -> dict[str, float]:
    """Each criterion's normalised margin: (limit − value)/limit for a limit (negative when
    violated; a limit of 0 gives −value; −∞ for a metric the run did not produce), +1 when a boolean
    one holds and −∞ when not (a departure or non-finite outputs: nothing ranks below them)."""
    out: dict[str, float] = {}
    for name, lim in spec.criteria.items():
        if name == "no_departure":
            out[name] = -math.inf if m["diverged"] else 1.0
        elif name == "finite_outputs":
            out[name] = 1.0 if _finite_metrics(m) else -math.inf
        else:
            vals = m[name]
            v = max(vals) if isinstance(vals, list) else vals
            if v is None or not math.isfinite(float(v)):
                out[name] = -math.inf
            else:
                out[name] = (float(lim) - float(v)) / float(lim) if float(lim) > 0 else -float(v)
    return out


def _finite_metrics(m: dict[str, Any]) -> bool:
    for k in ("steady_state_error_deg", "sideslip_peak_deg", "max_deflection_deg", "max_body_rate_rad_s"):
        v = m[k]
        for x in (v if isinstance(v, list) else [v]):
            if x is None or not math.isfinite(float(x)):
                return False
    return True


#: Which run's random streams a run flies: None for its own index, one index for every run of a
#: batch, or one per run (:func:`run_one`, :func:`run_batch`).
SeedIndex = int | list[int] | None


def seed_indices(seed_index: SeedIndex, indices: list[int]) -> list[int]:
    """The index whose random streams each of the runs ``indices`` flies (``seed_index``:
    :data:`SeedIndex`); a list must hold one index per run."""
    if seed_index is None:
        return list(indices)
    if isinstance(seed_index, list):
        if len(seed_index) != len(indices):
            raise ValueError(f"seed_index: {len(seed_index)} indices for {len(indices)} runs")
        return [int(k) for k in seed_index]
    return [int(seed_index)] * len(indices)


def run_one(spec: CampaignSpec, base: dict[str, Any], values: np.ndarray, index: int, controller: str,
            seed_index: int | None = None) -> dict[str, Any]:
    """Fly one run; its table row. A run that raises is recorded with its status, never raised.
    ``seed_index``: the run whose random streams it uses (default its own ``index``)."""
    return _rows(spec, base, values[None, :], [index], controller, seed_index)[0]


#: The status of a run that raised begins with this (its ``error`` column is true).
ERROR_STATUS = "error: "


def raised(status: object) -> bool:
    """Whether a row's ``status`` is that of a run that raised (:func:`_failed`): counted in no rate."""
    return isinstance(status, str) and status.startswith(ERROR_STATUS)


def _failed(spec: CampaignSpec, row: dict[str, Any], exc: Exception) -> None:
    """Mark ``row`` as a run that raised ``exc``: a run must never stop the campaign, its row says why.
    It was not flown to the end, so it neither passed nor failed a criterion: its ``error`` is true,
    its criteria and ``diverged`` null, and a rate counts it apart (:func:`runtime.campaign.report.summary`);
    its robustness is −∞ so that nothing ranks below it."""
    row.update({"status": f"{ERROR_STATUS}{type(exc).__name__}: {exc}", "error": True, "diverged": None,
                "passed": False, "robustness": -math.inf})
    for name in spec.criteria:
        row[f"pass_{name}"] = None
        row[f"margin_{name}"] = None


def _rows(spec: CampaignSpec, base: dict[str, Any], values: np.ndarray, indices: list[int], controller: str,
          seed_index: SeedIndex) -> list[dict[str, Any]]:
    """The rows of a batch, in three passes: every run's scenario and flight inputs, then the
    flights back to back, then every row. The C calls sweep the processor's caches; between two of
    them only the inputs of the next run are written and its summary kept, so the Python work of a
    batch runs on warm caches (each piece of it is slower right after a C call: ``make bench`` measures
    by how much, "the run's Python between its batch's C calls")."""
    rows: list[dict[str, Any]] = []
    prepared: list[tuple[scn.Scenario, binding.Library, FlightInputs] | None] = []
    ops, factors = flown_ops(spec, base), column_factors(spec, base)
    columns = [d.column for d in spec.dispersions]
    for v, i, k in zip(values, indices, seed_indices(seed_index, indices)):
        row: dict[str, Any] = {"controller": controller, "run": i}
        row.update(zip(columns, (v * factors).tolist()))  # the values flown (column_factors)
        rows.append(row)
        try:
            doc = document_for(spec, base, v, k, controller, ops)
            sc = scn.parse(doc, f"run {i}")
            lib = _library(sc.vehicle)
            prepared.append((sc, lib, flight_inputs(sc, lib)))
        except Exception as exc:
            _failed(spec, row, exc)
            prepared.append(None)
    flights: list[tuple[Array, Array] | None] = []
    for row, ready in zip(rows, prepared):
        try:
            flights.append(None if ready is None else fly_summary(*ready))
        except Exception as exc:
            _failed(spec, row, exc)
            flights.append(None)
    for row, ready, flown in zip(rows, prepared, flights):
        if ready is None or flown is None:
            continue
        try:
            sc = ready[0]
            row.update(_results(spec, sc, run_summary.read(flown[0], sc.period), flown[1]))
        except Exception as exc:
            _failed(spec, row, exc)
    for row in rows:  # an undefined metric is null in the table, as in every JSON file (±inf stays)
        row.update({k: None for k, v in row.items() if isinstance(v, float) and v != v})  # v != v: NaN
    return rows


#: The metrics that are lists, each with its columns (one per channel), and those that are numbers.
LIST_COLUMNS = tuple((k, tuple(f"{k}_{c}" for c in names)) for k, names in (
    ("steady_state_error_deg", ATTITUDE_NAMES), ("measured_steady_state_error_deg", ATTITUDE_NAMES),
    ("steady_state_error_beyond_sensor_deg", ATTITUDE_NAMES), ("max_deflection_deg", "xyz"),
    ("saturated_fraction", "xyz"), ("max_body_rate_rad_s", "xyz"), ("mode_switches", ("attitude", "rates")),
    ("trusted_fraction", ("attitude", "rates")), ("d1_estimate_error_peak", "xyz"), ("d2_estimate_error_peak", "xyz")))
SCALAR_COLUMNS = ("sideslip_peak_deg", "alpha_rise_time_s", "alpha_settling_time_s", "alpha_overshoot_deg",
                   "bank_rise_time_s", "bank_settling_time_s", "bank_overshoot_deg")


def _results(spec: CampaignSpec, sc: scn.Scenario, smy: Summary, signals: Array) -> dict[str, Any]:
    """A flown run's columns: its metrics, Theorem 1 in flight, the criteria, its signals."""
    m = metrics.from_summary(smy, sc, "run")
    margins = criteria_margins(spec, m)
    row: dict[str, Any] = {"status": m["status"], "error": False, "diverged": bool(m["diverged"])}
    for k, columns in LIST_COLUMNS:
        row.update(zip(columns, (math.nan if v is None else float(v) for v in m[k])))
    row.update((k, math.nan if m[k] is None else float(m[k])) for k in SCALAR_COLUMNS)
    row.update(in_flight.from_summary(smy, sc.params, sc.period))  # Theorem 1 in flight
    row["warnings"] = ",".join(w["name"] for w in m["warnings"])
    for name, mg in margins.items():
        row[f"pass_{name}"] = bool(mg >= 0)
        row[f"margin_{name}"] = float(mg)
    row["passed"] = all(row[f"pass_{n}"] for n in spec.criteria)
    row["robustness"] = min(margins.values()) if margins else 0.0
    departed = int(smy.values["departed_at"][0])
    row[SERIES_KEY] = series(signals, smy.samples if departed < 0 else min(smy.samples, departed + 1))
    return row


def series(signals: Array, samples: int) -> dict[str, Array]:
    """The run's signals (:data:`model.layout.RUN_SERIES`, (7, steps) [rad]) at every
    :data:`SERIES_EVERY`-th sample in degrees, NaN after ``samples`` (a run that stopped early, or
    departed: the envelopes draw it up to its departure): the tracking errors |Ω − x1c|, the
    sideslip and the deflections."""
    kept = signals[:, 0:samples:SERIES_EVERY]
    sig = np.full((len(range(0, signals.shape[1], SERIES_EVERY)), len(RUN_SERIES)), np.nan)
    sig[:kept.shape[1]] = np.degrees(kept.T)
    names = [f"tracking_error_{q}_deg" for q in ATTITUDE_NAMES] + ["sideslip_deg"] + [
        f"deflection_{a}_deg" for a in "xyz"]
    return {name: np.ascontiguousarray(col) for name, col in zip(names, sig.T)}


#: :func:`runtime.stability.in_flight.design_dv` values by their observer parameters
Designs = dict[tuple[float, float, float, float], float]


def designs(spec: CampaignSpec, values: np.ndarray, controllers: tuple[str, ...] | None = None) -> Designs:
    """The Theorem 1 design values (:func:`runtime.stability.in_flight.designs`) of each controller
    of ``spec`` (or ``controllers``) at the sample ``values`` (one row): computed once by a
    campaign's client and given to every task (:func:`runtime.stability.in_flight.remember`), for
    the workers' runs of the same observer parameters. A scenario that does not parse gives none
    (its runs say why)."""
    base, out = base_document(spec), {}
    for c in controllers or spec.controllers:
        try:
            out.update(in_flight.designs(scn.parse(document_for(spec, base, values, 0, c), "designs").params))
        except InputError:
            continue
    return out


def worker_start() -> None:
    """A local worker's start: it leaves Ctrl-C to the main process, which stops the campaign (no
    traceback per worker). Here with :func:`task`, for the reason given there."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


#: A batch or a task of runs: (controller, run indices).
Batch = tuple[str, list[int]]


@dataclass
class Part:
    """A task's rows by column, what the engine writes as one Parquet part: built on the worker, so
    that what travels back is a few lists and arrays, not a dict per run (measured on a task of 80
    runs: pickled in 0.3 ms against 2.4, and the client's two tables made in 1.2 ms against 5.6).

    ``columns``: every key of any row, in the order the rows first give them, each with the rows'
    values (None where a row has none: the results of a run that raised). ``signal_runs``: the
    runs with signals; ``offsets``: where each one's values start in the flat arrays (one more
    than those runs); ``signals``: per signal its values, run after run (empty when no run has
    signals)."""

    controller: str
    columns: dict[str, list[Any]]
    signal_runs: npt.NDArray[np.int64]
    offsets: npt.NDArray[np.int32]
    signals: dict[str, Array]

    @property
    def runs(self) -> list[int]:
        return list(self.columns["run"])

    @property
    def passed(self) -> list[bool]:
        return [bool(p) for p in self.columns["passed"]]


def part(controller: str, rows: list[dict[str, Any]]) -> Part:
    """The rows of a task as a :class:`Part` (their signals, :data:`SERIES_KEY`, apart)."""
    keys = list(dict.fromkeys(k for r in rows for k in r if k != SERIES_KEY))
    sig = [r for r in rows if SERIES_KEY in r]
    names = list(sig[0][SERIES_KEY]) if sig else []
    offsets = np.zeros(len(sig) + 1, dtype=np.int32)
    if sig:
        np.cumsum([np.size(r[SERIES_KEY][names[0]]) for r in sig], out=offsets[1:])
    return Part(controller, {k: [r.get(k) for r in rows] for k in keys},
                np.array([r["run"] for r in sig], dtype=np.int64), offsets,
                {n: np.concatenate([np.asarray(r[SERIES_KEY][n], dtype=np.float64) for r in sig]) for n in names})


def task(spec: CampaignSpec, rows: np.ndarray, batch: Batch, known: Designs) -> Part:
    """One task of a campaign on a worker (:func:`runtime.campaign.engine.tasks`): ``rows`` are the
    task's own samples (only they travel to the worker: the whole sample matrix of a 100,000-run
    campaign is 13 MB, pickled again for every task); ``known``: the controllers' Theorem 1 design
    values (:func:`designs`). Here, not in the engine: a worker then imports no more than this
    module, which its fork server preloads (the engine's pyarrow would be 0.08 s of its start and a
    thread in it)."""
    in_flight.remember(known)
    ctrl, idx = batch
    return part(ctrl, run_batch(spec, rows, idx, ctrl))


def evaluate_task(spec: CampaignSpec, values: np.ndarray, indices: list[int], controller: str,
                  seed_index: SeedIndex, known: Designs) -> list[dict[str, Any]]:
    """:func:`task` for :class:`runtime.campaign.engine.Evaluator`: the rows without their signals."""
    in_flight.remember(known)
    rows = run_batch(spec, values, indices, controller, seed_index)
    for r in rows:
        r.pop(SERIES_KEY, None)
    return rows


def run_batch(spec: CampaignSpec, values: np.ndarray, indices: list[int], controller: str,
              seed_index: SeedIndex = None) -> list[dict[str, Any]]:
    """A batch of runs of one controller (``values``: their samples, one row each): their rows
    (``seed_index``: :data:`SeedIndex`). Each worker reads the base scenario and its vehicle file
    again: with ``spec.pinned``, a batch is refused before and after it flies when they no longer
    read as the campaign began with (:func:`check_unchanged`), never mixed into its table."""
    check_unchanged(spec)
    rows = _rows(spec, base_document(spec), np.asarray(values, dtype=np.float64).reshape(len(indices), -1),
                 list(indices), controller, seed_index)
    check_unchanged(spec)
    return rows


def check_unchanged(spec: CampaignSpec) -> None:
    """Raise :class:`SpecError` when ``spec.pinned`` is set and the spec's inputs (its base scenario's
    text, its vehicle file's content: :attr:`CampaignSpec.digest`, about 0.4 ms) no longer are the
    ones it names: a file edited while the campaign flew, or another copy of it on a worker."""
    if not spec.pinned or spec.digest == spec.pinned:
        return
    try:
        vehicle = f" or its vehicle file {base_scenario(spec).vehicle}"
    except InputError:
        vehicle = " or its vehicle file"
    raise SpecError(f"{spec.source}: its base scenario {spec.scenario_path()}{vehicle} changed while the runs flew "
                    "(or reads otherwise on a worker): no run flies content other than the campaign began with. A "
                    "campaign keeps the batches flown before the change: put the file back and the same command "
                    "finishes it, or fly the new content into another --out")


def spec_library(spec: CampaignSpec) -> binding.Library:
    """The library the runs of ``spec`` fly: its base scenario's vehicle's (:func:`_library`)."""
    return _library(base_scenario(spec).vehicle)
