"""Rare-event estimation: a controller's failure probability under a spec's dispersions, by subset
simulation on the graded robustness, with OpenTURNS' ``SubsetSampling``.

The input space is the spec's dispersions as OpenTURNS distributions (:func:`distribution`; a fixed
one is held at its value, a ``choice`` is refused: subset simulation moves through a continuous
space). The limit state is a run's robustness (the smallest criterion margin, −∞ for a departure,
given to OpenTURNS as :data:`FLOOR`), failure where it is negative. Every evaluation flies with run
0's random streams, as the worst-case search does, so that the limit state is a function of the
sample alone (on a spec with sensor noise or a random disturbance the estimate is conditional on
that one realisation); the samples go to the campaign engine's :class:`runtime.campaign.engine.Evaluator` a
level's block at a time (local processes or a Dask cluster).

Subset simulation gives an **estimate**, not a bound: OpenTURNS' coefficient of variation ignores the
correlation of the Markov chains, so the spread over independent repeats is reported beside it. The
requirement's evidence stays the Clopper-Pearson bound of plain Monte Carlo (``campaign``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from runtime import strict_json
from runtime.campaign.runner import base_document, document_for
from runtime.campaign.spec import CampaignSpec, Dispersion, SpecError
from runtime.errors import InputError
from runtime.sim import scenario as scn

#: The limit state OpenTURNS sees for a run of robustness −∞ (a departure, a run that raised).
FLOOR = -1e6
#: Failure samples exported as scenario files, at most.
MAX_EXPORTED = 10
#: Levels a subset simulation may take: p0**MAX_LEVELS is the smallest probability it resolves (1e-6 at
#: p0 = 0.1); a failure domain it has not reached by then is reported as below that.
MAX_LEVELS = 6


class _LevelsExhausted(Exception):
    """Raised inside the limit state once the level budget is spent."""


def distribution(d: Dispersion) -> Any:
    """The OpenTURNS distribution of a continuous dispersion."""
    import openturns as ot

    a = d.args
    if d.dist == "uniform":
        return ot.Uniform(a["lo"], a["hi"])
    if d.dist == "normal":
        return ot.Normal(a["mean"], a["sd"])
    if d.dist == "truncnormal":
        return ot.TruncatedNormal(a["mean"], a["sd"], a["lo"], a["hi"])
    if d.dist == "loguniform":
        return ot.LogUniform(math.log(a["lo"]), math.log(a["hi"]))
    raise SpecError(f"dispersion '{d.key}': subset simulation needs continuous inputs, and {d.dist!r} is not "
                    "(make it 'fixed' or continuous)")


@dataclass
class Estimate:
    """One subset simulation: the estimate, OpenTURNS' coefficient of variation, the evaluations,
    the thresholds and conditional probabilities per level, and the failure samples found. When
    ``reached`` is False the failure domain was not reached within :data:`MAX_LEVELS` levels and
    ``probability`` is the bound p0**MAX_LEVELS it lies below (an estimate's statement, not a proof)."""

    probability: float
    cov: float
    evaluations: int
    thresholds: list[float]
    failures: np.ndarray  # (k, dispersions): the samples of the last level in the failure domain
    reached: bool = True


class LimitState:
    """The robustness of samples of the spec's free dispersions (the fixed ones inserted), flown in
    blocks through an Evaluator; counts its evaluations."""

    def __init__(self, spec: CampaignSpec, controller: str, evaluator: Any) -> None:
        self.spec, self.controller, self.ev = spec, controller, evaluator
        self.free = [j for j, d in enumerate(spec.dispersions) if d.dist != "fixed"]
        self.fixed = {j: float(d.args["value"]) for j, d in enumerate(spec.dispersions) if d.dist == "fixed"}
        self.evaluations = 0

    def full(self, free: np.ndarray) -> np.ndarray:
        """Samples of the free dispersions completed with the fixed ones, in the spec's order."""
        out = np.empty((free.shape[0], len(self.spec.dispersions)))
        out[:, self.free] = free
        for j, v in self.fixed.items():
            out[:, j] = v
        return out

    def __call__(self, free: np.ndarray) -> np.ndarray:
        rows = self.ev.rows(self.full(np.asarray(free, dtype=np.float64)), self.controller, seed_index=0)
        self.evaluations += len(rows)
        return np.array([[max(float(r["robustness"]), FLOOR)] for r in rows])


def estimate(limit: Any, marginals: list[Any], n_per_level: int, p0: float, seed: int, block: int = 100
             ) -> Estimate:
    """One subset simulation of P(limit(x) < 0) for independent ``marginals``: ``n_per_level`` samples
    per level, conditional probability ``p0``, OpenTURNS' generator seeded with ``seed``; ``limit``
    maps an (n, d) array to an (n, 1) array."""
    import openturns as ot

    ot.RandomGenerator.SetSeed(int(seed) % (2**31))
    dim = len(marginals)
    counted = [0]

    budget = n_per_level * MAX_LEVELS

    def f(x: Any) -> Any:
        arr = np.asarray(x, dtype=np.float64).reshape(-1, dim)
        if counted[0] >= budget:
            raise _LevelsExhausted
        counted[0] += arr.shape[0]
        return limit(arr)

    g = ot.PythonFunction(dim, 1, func_sample=f)
    vector = ot.RandomVector(ot.JointDistribution(marginals))
    event = ot.ThresholdEvent(ot.CompositeRandomVector(g, vector), ot.Less(), 0.0)
    algo = ot.SubsetSampling(event)
    block = max(1, min(block, n_per_level))
    algo.setBlockSize(block)
    algo.setMaximumOuterSampling(max(1, n_per_level // block))
    algo.setConditionalProbability(p0)
    algo.setKeepSample(True)
    try:
        algo.run()
    except Exception:  # OpenTURNS re-raises the limit state's exception as its own
        if counted[0] < budget:
            raise
        return Estimate(p0 ** MAX_LEVELS, math.nan, counted[0], [], np.zeros((0, dim)), reached=False)
    res = algo.getResult()
    steps = algo.getStepsNumber()
    thresholds = [float(t) for t in algo.getThresholdPerStep()]
    if not thresholds or thresholds[-1] > 0.0:  # it stalled above the failure domain: not reached
        return Estimate(p0 ** max(steps, 1), math.nan, counted[0], thresholds, np.zeros((0, dim)), reached=False)
    fail = np.asarray(algo.getInputSample(steps - 1, ot.SubsetSampling.EVENT1), dtype=np.float64) if steps else \
        np.zeros((0, dim))
    return Estimate(float(res.getProbabilityEstimate()), float(res.getCoefficientOfVariation()), counted[0],
                    thresholds, fail.reshape(-1, dim))


def check(n_per_level: int, p0: float, repeats: int) -> None:
    """The algorithm's settings, each refused by name (its command line flag, as the other clearance
    settings are in the Python API's messages too)."""
    if isinstance(n_per_level, bool) or not isinstance(n_per_level, int) or not 100 <= n_per_level <= 1_000_000:
        raise InputError(f"--per-level must satisfy 100 <= --per-level <= 1000000 (an integer), got {n_per_level!r}")
    if isinstance(p0, bool) or not isinstance(p0, (int, float)) or not 0.0 < p0 <= 0.5:
        raise InputError(f"--p0 must satisfy 0 < --p0 <= 0.5 (the conditional probability of a level), got {p0!r}")
    if isinstance(repeats, bool) or not isinstance(repeats, int) or not 1 <= repeats <= 100:
        raise InputError(f"--repeats must satisfy 1 <= --repeats <= 100 (an integer), got {repeats!r}")


def monte_carlo_runs(p: float, cov: float) -> float:
    """Plain Monte Carlo runs for the same coefficient of variation: (1 − p)/(p·cov²)."""
    return math.inf if p <= 0 or cov <= 0 else (1.0 - p) / (p * cov * cov)


def rare_event(spec: CampaignSpec, out: Path, controller: str = "neso", n_per_level: int = 1000, p0: float = 0.1,
               repeats: int = 3, workers: int | None = None, scheduler: str | None = None) -> dict[str, Any]:
    """``repeats`` independent subset simulations of the spec's failure probability; writes
    ``rare_event.json``, ``rare_event.md`` and ``failures/*.toml`` (failure samples as scenarios)."""
    from runtime.campaign.engine import Evaluator

    check(n_per_level, p0, repeats)
    if controller not in spec.controllers:
        raise InputError(f"--controller must be one of the spec's controllers {list(spec.controllers)}, "
                         f"got {controller!r}")
    marginals = [distribution(d) for d in spec.dispersions if d.dist != "fixed"]
    if not marginals:
        raise InputError(f"{spec.source}: no dispersion is continuous (every one is fixed): nothing to simulate")
    runs: list[Estimate] = []
    with Evaluator(spec, workers, scheduler) as ev:
        limit = LimitState(spec, controller, ev)
        for k in range(repeats):
            runs.append(estimate(limit, marginals, n_per_level, p0, spec.seed + k, block=spec.batch_size * 5))
        failures = limit.full(np.vstack([r.failures for r in runs])) if runs else np.zeros((0, 0))
    probs = np.array([r.probability for r in runs])
    mean = float(probs.mean())
    spread = float(probs.std(ddof=1) / mean) if repeats > 1 and mean > 0 else math.nan
    out.mkdir(parents=True, exist_ok=True)
    exported = _export(spec, failures, controller, out / "failures")
    res: dict[str, Any] = {
        "spec": spec.source, "scenario": spec.scenario, "controller": controller, "n_per_level": n_per_level,
        "p0": p0, "repeats": repeats, "probability": mean,
        "cov_library": [r.cov for r in runs], "cov_over_repeats": spread,
        "reached": all(r.reached for r in runs),
        "runs": [{"probability": r.probability, "reached": r.reached, "cov": r.cov, "evaluations": r.evaluations,
                  "thresholds": r.thresholds, "failures_found": int(r.failures.shape[0])} for r in runs],
        "evaluations": int(sum(r.evaluations for r in runs)),
        "monte_carlo_runs_for_the_same_cov": monte_carlo_runs(mean, spread if math.isfinite(spread) else
                                                              float(np.mean([r.cov for r in runs]))),
        "failure_scenarios": [p.name for p in exported],
        "note": "an estimate, not a bound: the requirement's evidence is plain Monte Carlo's Clopper-Pearson bound",
    }
    strict_json.write(out / "rare_event.json", res)
    _write_md(out / "rare_event.md", res)
    return res


def _export(spec: CampaignSpec, failures: np.ndarray, controller: str, folder: Path) -> list[Path]:
    base = base_document(spec)
    paths = []
    for i, v in enumerate(failures[:MAX_EXPORTED]):
        doc = document_for(spec, base, v, 0, controller)
        doc["name"] = f"{spec.name}-rare-failure-{i:02d}"
        folder.mkdir(parents=True, exist_ok=True)
        p = folder / f"failure-{i:02d}.toml"
        p.write_text(scn.to_toml(doc))
        paths.append(p)
    return paths


def _write_md(path: Path, res: dict[str, Any]) -> None:
    lines = [f"# Rare-event estimate ({res['controller']}, spec `{res['spec']}`, scenario `{res['scenario']}`)", "",
             f"Subset simulation (OpenTURNS SubsetSampling), {res['n_per_level']} samples per level, p0 = "
             f"{res['p0']:g}, {res['repeats']} independent repeat(s), {res['evaluations']} runs flown.", "",
             (f"**Failure probability ≈ {res['probability']:.3g}** (the mean over the repeats)." if res["reached"] else
              "**The failure domain was not reached in some repeat** (see the levels below): the failure probability "
              f"is below about {res['probability']:.3g} as far as the samples tell.") + " This is an "
             "estimate, not a bound; the requirement's evidence is plain Monte Carlo's Clopper-Pearson bound.", "",
             f"Coefficient of variation: over the repeats {res['cov_over_repeats']:.3g}; OpenTURNS' (which ignores "
             "the chains' correlation): " + ", ".join(f"{c:.3g}" for c in res["cov_library"]) + ".", "",
             f"Plain Monte Carlo would need about {res['monte_carlo_runs_for_the_same_cov']:.3g} runs for the same "
             "coefficient of variation.", "", "| repeat | estimate | CoV (OpenTURNS) | runs | thresholds per level |",
             "|---|---|---|---|---|"]
    for k, r in enumerate(res["runs"]):
        lines.append(f"| {k} | {r['probability']:.3g} | {r['cov']:.3g} | {r['evaluations']} | "
                     + ", ".join(f"{t:.3g}" for t in r["thresholds"]) + " |")
    if res["failure_scenarios"]:
        lines += ["", "Failure samples found (scenario files, flown again by `python -m runtime run --scenario`): "
                  + ", ".join(f"`failures/{n}`" for n in res["failure_scenarios"]) + "."]
    path.write_text("\n".join(lines) + "\n")
