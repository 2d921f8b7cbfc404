"""The worst case of a campaign spec by optimisation over the box of its dispersions.

Each dispersion gives only its box (:meth:`runtime.campaign.spec.Dispersion.bounds`: the support,
±4 sd for a normal); the search moves in unit coordinates u ∈ [0, 1]^d of the quantities whose box
is not a point. The objective is the run's normalised robustness (the ``robustness`` column of a
campaign row: the smallest criterion margin, each divided by its limit, negative when violated),
minimised. Every evaluation flies with the random streams of run 0 (sensor noise, a random
disturbance), so that the robustness is a function of the sample alone and the exported scenario
flies it again bit for bit.

A trial stops before its budget once it holds a run the objective cannot rank lower (a departure
or a run that raised: robustness −∞): there is nothing worse left to find.

One trial: scipy's ``differential_evolution`` (vectorised: each generation is one batch through
:class:`runtime.campaign.engine.Evaluator`, so it runs on local cores or a Dask cluster), its first
generation the campaign's worst runs when a campaign table is given and the spec's own first samples
otherwise, with about 70 % of the budget; then a compass search from the best point with the rest
(each poll of the 2d neighbours one batch; the step halves when no neighbour is worse). Failures
sit at the edges of the box, where the compass search's clipped steps land.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pyarrow as pa
from scipy.optimize import differential_evolution

from runtime import atomic_files, strict_json, validation
from runtime.backend import binding
from runtime.campaign.engine import Evaluator, identity_runs, table_identity
from runtime.campaign.runner import base_document, column_factors, criteria_margins, document_for
from runtime.campaign.sampling import from_unit, run_seed, samples
from runtime.campaign.spec import CampaignSpec
from runtime.errors import InputError
from runtime.run_files import fly_scenario, run_scenario
from runtime.sim import scenario as scn

Array = npt.NDArray[np.float64]
#: The robustness the optimiser sees for a departure (its row says -inf): worse than any violated
#: criterion's margin, but finite (the optimiser's arithmetic needs it).
FLOOR = -1.0e6
#: What it sees for a run that raised: it tells nothing of the point, so the search is not drawn to it
#: (and the worst point is never one).
RAISED = 1.0e6
#: Share of a trial's budget for the global phase; the rest refines locally.
GLOBAL_SHARE = 0.7
#: The smallest budget a trial can use: a first generation of five points and one poll.
MIN_BUDGET = 10


def check_budget(budget: object, flag: str = "--budget") -> int:
    """A search budget: an integer with MIN_BUDGET <= budget <= 1,000,000 (a first generation and one poll)."""
    if isinstance(budget, bool) or not isinstance(budget, int) or not MIN_BUDGET <= budget <= 1_000_000:
        raise InputError(f"{flag} must satisfy {MIN_BUDGET} <= {flag} <= 1000000 (an integer: a first generation "
                         f"and one poll), got {budget!r}")
    return budget
#: The run whose random streams every evaluation uses.
SEED_RUN = 0
#: The stream of the root seed that seeds trial k's optimiser (run_seed(root, k, SEARCH_STREAM)).
SEARCH_STREAM = 2


@dataclass
class Trial:
    """One trial's result: the worst point and every evaluation."""

    seed: int
    worst_values: Array
    worst_robustness: float
    evaluations: list[dict[str, Any]] = field(default_factory=list)


class Box:
    """The search box of a spec: the dispersions whose box is not a point, in unit coordinates."""

    def __init__(self, spec: CampaignSpec) -> None:
        self.spec = spec
        b = np.array([d.bounds() for d in spec.dispersions], dtype=np.float64).reshape(-1, 2)
        self.lo, self.hi = b[:, 0], b[:, 1]
        self.free = np.nonzero(self.hi > self.lo)[0]
        if self.free.size == 0:
            raise InputError(f"{spec.source}: no dispersion has a box to search (every one is fixed)")

    @property
    def dims(self) -> int:
        """The number of searched quantities."""
        return int(self.free.size)

    def values(self, u: Array) -> Array:
        """(k, dispersions) values of unit points u (k, dims); fixed quantities at their value, a
        ``choice`` at one of its values (the sampler's map: u in [j/n, (j+1)/n) gives the j-th), so
        that every point searched is one the campaign can draw."""
        u = np.clip(np.atleast_2d(u), 0.0, 1.0)
        out = np.repeat(self.lo[None, :], u.shape[0], axis=0)
        out[:, self.free] = self.lo[self.free] + u * (self.hi[self.free] - self.lo[self.free])
        for j, k in enumerate(self.free):
            if self.spec.dispersions[k].dist == "choice":
                out[:, k] = from_unit(self.spec.dispersions[k], u[:, j])
        return out

    def unit(self, values: Array) -> Array:
        """Unit coordinates of values (k, dispersions), clipped to the box (a ``choice`` value: the
        middle of its interval, the nearest value's for any other)."""
        v = np.atleast_2d(values)[:, self.free]
        u = np.asarray(np.clip((v - self.lo[self.free]) / (self.hi[self.free] - self.lo[self.free]), 0.0, 1.0))
        for j, k in enumerate(self.free):
            d = self.spec.dispersions[k]
            if d.dist == "choice":
                vals = np.asarray(d.args["values"], dtype=np.float64)
                near = np.abs(v[:, j, None] - vals[None, :]).argmin(axis=1)
                u[:, j] = (near + 0.5) / len(vals)
        return u


def campaign_table(spec: CampaignSpec, campaign: Path, name: str = "--campaign") -> pa.Table:
    """The table of ``--campaign`` (a campaign folder or its table), refused (:class:`InputError`)
    unless it is a readable Parquet table of a campaign of ``spec`` on this model, at any number of
    runs (its identity: :func:`runtime.campaign.engine.table_identity`); ``name``: the setting's
    name in the messages."""
    table, got = table_identity(campaign, name)
    if got is None:
        raise InputError(f"{name} {campaign}: the table carries no campaign identity and has no manifest.json "
                         "beside it, so it cannot be told to be of this spec; give the campaign's folder")
    lib = binding.load(auto_build=True)
    ident = {"spec_sha256": spec.digest, "model_sha256": lib.manifest["model_sha256"]}
    runs = identity_runs(got.get("runs"))
    if got["model_sha256"] != ident["model_sha256"] or got["spec_sha256"] != (
            spec.digest if runs is None else dataclasses.replace(spec, runs=runs).digest):
        raise InputError(f"{name} {campaign} holds another campaign (spec {got['spec_sha256'][:12]}, model "
                         f"{got['model_sha256'][:12]}), not one of this spec ({spec.name}, at any runs) on this model "
                         f"({ident['model_sha256'][:12]}): its worst runs are not this configuration's; give a "
                         "campaign of this spec")
    return table


def campaign_worst(spec: CampaignSpec, table: pa.Table, controller: str, k: int, name: str = "--campaign"
                   ) -> tuple[Array, list[float]]:
    """The k worst runs of ``controller`` in a campaign table of ``spec``: their samples and
    robustness (``name``: the table's setting, for the messages)."""
    keys = [d.column for d in spec.dispersions]
    missing = [key for key in keys if key not in table.column_names]
    if missing:
        raise InputError(f"{name}: the table is not of this spec (no column {missing[0]!r})")
    flag = ["error"] if "error" in table.column_names else []
    rows = [r for r in table.select(["controller", "run", "robustness", *keys, *flag]).to_pylist()
            if r["controller"] == controller and not r.get("error")]  # a run that raised tells nothing of its point
    if not rows:
        raise InputError(f"{name}: the table has no runs of controller {controller!r} flown to their end")
    worst = sorted(rows, key=lambda r: (r["robustness"], r["run"]))[:k]
    flown = np.array([[r[key] for key in keys] for r in worst], dtype=np.float64).reshape(len(worst), len(keys))
    # the table holds the values flown: a factor key's sample times the base value (column_factors)
    return flown / column_factors(spec, base_document(spec)), [float(r["robustness"]) for r in worst]


class _Objective:
    """The robustness of unit points, each batch flown through the evaluator; every evaluation kept."""

    def __init__(self, box: Box, ev: Evaluator, controller: str, budget: int) -> None:
        self.box, self.ev, self.controller, self.budget = box, ev, controller, budget
        self.evaluations: list[dict[str, Any]] = []
        self.samples: list[Array] = []  # each evaluation's sample (its row holds the values flown)
        self.phase = "global"

    @property
    def left(self) -> int:
        return self.budget - len(self.evaluations)

    def __call__(self, u: Array) -> Array:
        """Robustness of points u (k, dims) (the optimiser's FLOOR for a departure, RAISED for a run
        that raised)."""
        u = np.atleast_2d(u)
        values = self.box.values(u)
        rows = self.ev.rows(values, self.controller, len(self.evaluations), SEED_RUN)
        for r in rows:
            r["phase"] = self.phase
        self.evaluations.extend(rows)
        self.samples.extend(values)
        return np.array([RAISED if r.get("error") else max(float(r["robustness"]), FLOOR) for r in rows])

    def worst(self) -> tuple[dict[str, Any], Array]:
        """The evaluation of smallest robustness (the first of equals) and its sample, among those
        flown to their end; InputError naming the first status when every one raised."""
        flown = [i for i, r in enumerate(self.evaluations) if not r.get("error")]
        if not flown:
            raise InputError(f"every evaluation of the worst-case search raised (the first: "
                             f"{self.evaluations[0]['status']}); nothing was flown to its end")
        j = min(flown, key=lambda i: (float(self.evaluations[i]["robustness"]), i))
        return self.evaluations[j], self.samples[j]


def _first_generation(box: Box, spec: CampaignSpec, seeds: Array | None, size: int) -> Array:
    """The campaign's worst runs (``seeds``), then the spec's own first samples, ``size`` in all."""
    own = box.unit(samples(dataclasses.replace(spec, runs=max(spec.runs, size)))[:size])
    if seeds is None or len(seeds) == 0:
        return own
    u = box.unit(seeds)[:size]
    return np.vstack((u, own[: size - len(u)]))


def _compass(obj: _Objective, start: Array, start_rob: float) -> None:
    """Poll the 2d neighbours at the current step; move to the worst if worse, else halve the step."""
    obj.phase = "local"
    x, fx, h = start.copy(), start_rob, 0.25
    while obj.left > 0 and h >= 1e-3 and fx > FLOOR:  # nothing ranks below the floor: done
        pts = []
        for j in range(x.size):
            for s in (-h, h):
                p = x.copy()
                p[j] = min(1.0, max(0.0, p[j] + s))
                if p[j] != x[j]:
                    pts.append(p)
        pts = pts[: obj.left]
        if not pts:
            h /= 2
            continue
        f = obj(np.array(pts))
        if f.size and f.min() < fx:
            k = int(np.argmin(f))
            x, fx = pts[k], float(f[k])
        else:
            h /= 2


def run_trial(spec: CampaignSpec, ev: Evaluator, controller: str, budget: int, seed: int,
              seeds: Array | None = None) -> Trial:
    """One trial of the search with ``budget`` evaluations (``seeds``: campaign values to start from)."""
    check_budget(budget)
    box = Box(spec)
    obj = _Objective(box, ev, controller, budget)
    glob = int(budget * GLOBAL_SHARE)
    size = max(5, min(5 * box.dims, glob // 4))
    init = _first_generation(box, spec, seeds, size)
    generations = max(0, glob // size - 1)

    def at_floor(intermediate_result: Any) -> bool:  # stop: no run can rank below one that is there
        return bool(intermediate_result.fun <= FLOOR)

    if generations == 0:
        obj(init)
    else:  # a vectorised objective gets the population as columns, (dims, size)
        differential_evolution(lambda x: obj(x.T), [(0.0, 1.0)] * box.dims, init=init, maxiter=generations,
                               rng=np.random.default_rng(seed), vectorized=True, updating="deferred", polish=False,
                               tol=0.0, atol=0.0, callback=at_floor)
    w, vals = obj.worst()
    _compass(obj, box.unit(vals[None, :])[0], max(float(w["robustness"]), FLOOR))
    w, vals = obj.worst()
    for r in obj.evaluations:
        r["trial_seed"] = seed
    return Trial(seed, vals, float(w["robustness"]), obj.evaluations)


def scenario_document(spec: CampaignSpec, values: Array, controller: str, robustness: float) -> dict[str, Any]:
    """The scenario document that flies the point ``values`` again exactly (run 0's streams)."""
    doc = document_for(spec, base_document(spec), values, SEED_RUN, controller)
    doc["name"] = f"{spec.name}-{controller}-worst-case"
    doc["description"] = (f"worst case of campaign spec {spec.name} ({controller}) found by the search: "
                          f"robustness {robustness:.6g}; flown again exactly by 'python -m runtime run'")
    return doc


def _cell(v: Any) -> str:
    """A CSV cell: a number by its shortest repr, empty where it is undefined (a run that raised has
    no margins: its status says why)."""
    return "" if v is None else repr(float(v))


def write_evaluations(path: Path, spec: CampaignSpec, trials: list[Trial]) -> None:
    """Every evaluation of every trial as CSV: trial seed, evaluation number, phase, the sample,
    the robustness and each criterion's margin (ARCH-COMP falsification style)."""
    keys = [d.column for d in spec.dispersions]
    head = ["trial_seed", "evaluation", "phase", *keys, "robustness", *[f"margin_{c}" for c in spec.criteria],
            "status"]
    with atomic_files.writing(path) as fh:
        w = csv.writer(fh)
        w.writerow(head)
        for t in trials:
            for r in t.evaluations:
                w.writerow([t.seed, r["run"], r["phase"], *[_cell(r[k]) for k in keys], _cell(r["robustness"]),
                            *[_cell(r[f"margin_{c}"]) for c in spec.criteria], r["status"]])


def export(spec: CampaignSpec, trial: Trial, controller: str, path: Path) -> Path:
    """The trial's worst point as a scenario file."""
    atomic_files.write_text(path, scn.to_toml(scenario_document(spec, trial.worst_values, controller,
                                                                 trial.worst_robustness)))
    return path


def spread(trials: list[Trial]) -> dict[str, float]:
    """The spread of the trials' worst robustness: min, median, max."""
    v = np.array([t.worst_robustness for t in trials])
    return {"min": float(v.min()), "median": float(np.median(v)), "max": float(v.max()),
            "finite": bool(np.isfinite(v).all())} if v.size else {"min": math.nan, "median": math.nan,
                                                                 "max": math.nan, "finite": False}


def replayed_robustness(spec: CampaignSpec, metrics: dict[str, Any]) -> float:
    """The robustness of a flown scenario's metrics under the spec's criteria (as a campaign row's)."""
    margins = criteria_margins(spec, metrics)
    return min(margins.values()) if margins else 0.0


def search(spec: CampaignSpec, out: Path, budget: int, trials: int = 1, controller: str = "neso",
           campaign: Path | None = None, workers: int | None = None, scheduler: str | None = None,
           names: Mapping[str, str] = validation.FLAGS, replay_files: bool = True) -> dict[str, Any]:
    """``trials`` searches of ``budget`` evaluations each; writes into ``out``: ``evaluations.csv``,
    ``trial-<k>.toml`` per trial, ``worst_case.toml`` (the worst of all) flown again into
    ``worst_case_run/`` (its CSV, metrics and figures; flown without them when ``replay_files`` is
    False: a caller whose folder is removed after the call), and ``worst_case.json``; returns the
    latter. ``names``: how the messages name the settings (:data:`runtime.validation.FLAGS` or ``ARGUMENTS``)."""
    validation.count(names["trials"], trials, 1, 100)
    if controller not in spec.controllers:
        raise InputError(f"{names['controller']} must be one of the spec's controllers {list(spec.controllers)}, "
                         f"got {controller!r}")
    seeds_vals: Array | None = None
    campaign_worst_rob: float | None = None
    if campaign is not None:
        seeds_vals, robs = campaign_worst(spec, campaign_table(spec, campaign, names["campaign"]), controller,
                                          5 * Box(spec).dims, names["campaign"])
        campaign_worst_rob = robs[0]
    results = []
    with Evaluator(spec, workers, scheduler) as ev:
        for t in range(trials):
            results.append(run_trial(spec, ev, controller, budget, run_seed(spec.seed, t, SEARCH_STREAM), seeds_vals))
    out.mkdir(parents=True, exist_ok=True)
    write_evaluations(out / "evaluations.csv", spec, results)
    for k, trial in enumerate(results):
        export(spec, trial, controller, out / f"trial-{k}.toml")
    worst = min(results, key=lambda t: t.worst_robustness)
    path = export(spec, worst, controller, out / "worst_case.toml")
    try:
        if replay_files:
            metrics = run_scenario(str(path), out / "worst_case_run")["metrics"]
        else:
            metrics = fly_scenario(str(path))[2]
        replay, status = replayed_robustness(spec, metrics), metrics["status"]
    except InputError as exc:  # a corner of the box no scenario accepts: the search's row said so too
        replay, status = -math.inf, f"error: {type(exc).__name__}: {exc}"
    res = {
        "spec": spec.source, "controller": controller, "budget": budget, "trials": trials,
        "worst_robustness": worst.worst_robustness, "replayed_robustness": replay,
        "replay_exact": replay == worst.worst_robustness,
        "worst_values": {d.column: float(v) for d, v in zip(
            spec.dispersions, worst.worst_values * column_factors(spec, base_document(spec)))},  # as flown
        "worst_status": status,
        "trial_worst_robustness": [t.worst_robustness for t in results], "spread": spread(results),
        "evaluations_per_trial": [len(t.evaluations) for t in results],
        "failing_evaluations_per_trial": [sum(1 for r in t.evaluations if not r["passed"] and not r.get("error"))
                                          for t in results],
        "raised_evaluations_per_trial": [sum(1 for r in t.evaluations if r.get("error")) for t in results],
        # ARCH-COMP's count: the evaluations up to and including the first failing one (None: none failed)
        "evaluations_to_first_failure": [next((j + 1 for j, r in enumerate(t.evaluations)
                                               if not r["passed"] and not r.get("error")), None) for t in results],
        "campaign_worst_robustness": campaign_worst_rob,
        "scenario": str(path),
    }
    strict_json.write(out / "worst_case.json", res)
    return res
