"""Which uncertainty matters: variance-based global sensitivity (Sobol indices) of a spec's
robustness margin and metrics, on the campaign engine (local processes or Dask).

The inputs are the spec's continuous dispersions, independent, each with its own distribution
(:func:`runtime.clearance.rare_event.distribution`); a ``fixed`` one is held at its value. The
design is Saltelli's (OpenTURNS ``SobolIndicesExperiment``: two independent samples A and B of
``base_runs`` points and, per input, A with that column of B: ``base_runs · (d + 2)`` runs), the
estimator Martinez's (``MartinezSensitivityAlgorithm``: first order S_i and total order S_Ti from
correlation coefficients, the most accurate of OpenTURNS' pick-freeze estimators for a modest
sample), the intervals by bootstrap. Each run is a campaign run with the spec's criteria
(:func:`runtime.campaign.runner.run_batch`); every run uses the random streams of run 0 (its sensor
noise and random disturbance held fixed), so that the output is a function of the dispersions alone.

The outputs: the robustness margin (the run's smallest criterion margin; a departure's is −∞,
which no variance has, so a departure, and a run that raised, takes the smallest finite margin of
the design) and the metrics asked for (campaign table columns). An output that is undefined in
some run (a settling time of a run that never settles) is reported with the count of those runs
instead of indices, and one that is the same in every run with its value.

Validated on the Ishigami function against its exact indices (:func:`ishigami`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from runtime.campaign.spec import CampaignSpec
from runtime.errors import InputError

Array = np.ndarray
#: The metrics reported beside the robustness margin by default (campaign table columns).
DEFAULT_METRICS = ("bank_settling_time_s", "sideslip_peak_deg")
#: The bootstrap's resamples and the intervals' confidence.
BOOTSTRAP = 200
CONFIDENCE = 0.9


def indices(x: Any, y: Array, base_runs: int, names: Sequence[str], bootstrap: int = BOOTSTRAP,
            confidence: float = CONFIDENCE) -> dict[str, Any]:
    """Martinez's first- and total-order indices of the output ``y`` (one column) on the Saltelli
    design ``x`` (OpenTURNS Sample), with bootstrap intervals at ``confidence``."""
    import openturns as ot

    algo = ot.MartinezSensitivityAlgorithm(x, ot.Sample(np.asarray(y, dtype=float).reshape(-1, 1)), base_runs)
    algo.setBootstrapSize(bootstrap)
    algo.setConfidenceLevel(confidence)
    algo.setUseAsymptoticDistribution(False)
    first, total = algo.getFirstOrderIndices(), algo.getTotalOrderIndices()
    fi, ti = algo.getFirstOrderIndicesInterval(), algo.getTotalOrderIndicesInterval()
    return {name: {"first": float(first[i]), "total": float(total[i]),
                   "first_interval": [float(fi.getLowerBound()[i]), float(fi.getUpperBound()[i])],
                   "total_interval": [float(ti.getLowerBound()[i]), float(ti.getUpperBound()[i])]}
            for i, name in enumerate(names)}


def design(marginals: Sequence[Any], base_runs: int, seed: int) -> Any:
    """Saltelli's design of ``base_runs`` base points over the independent ``marginals`` (OpenTURNS)."""
    import openturns as ot

    ot.RandomGenerator.SetSeed(int(seed % (2**32)))
    return ot.SobolIndicesExperiment(ot.JointDistribution(list(marginals)), base_runs, False).generate()


#: The Ishigami function's exact indices (a = 7, b = 0.1), inputs uniform on [−π, π]³.
ISHIGAMI_FIRST = (0.3139, 0.4424, 0.0)
ISHIGAMI_TOTAL = (0.5576, 0.4424, 0.2437)


def ishigami(base_runs: int = 4096, seed: int = 1, bootstrap: int = BOOTSTRAP) -> dict[str, Any]:
    """The estimator on the Ishigami function (a = 7, b = 0.1): the indices with their intervals
    beside the exact ones."""
    import openturns as ot

    x = design([ot.Uniform(-math.pi, math.pi)] * 3, base_runs, seed)
    a = np.asarray(x)
    y = np.sin(a[:, 0]) + 7.0 * np.sin(a[:, 1]) ** 2 + 0.1 * a[:, 2] ** 4 * np.sin(a[:, 0])
    got = indices(x, y, base_runs, ("x1", "x2", "x3"), bootstrap)
    for i, name in enumerate(("x1", "x2", "x3")):
        got[name]["exact_first"], got[name]["exact_total"] = ISHIGAMI_FIRST[i], ISHIGAMI_TOTAL[i]
    return {"base_runs": base_runs, "evaluations": len(a), "indices": got}


def _robustness(rows: list[dict[str, Any]]) -> Array:
    """The runs' robustness, a departure's (−∞) and a raised run's at the smallest finite one."""
    y = np.array([float(r["robustness"]) for r in rows])
    ok = np.isfinite(y)
    return np.where(ok, y, y[ok].min()) if ok.any() else y


def sensitivity(spec: CampaignSpec, controller: str = "neso", base_runs: int = 256,
                metrics: Sequence[str] = DEFAULT_METRICS, workers: int | None = None,
                scheduler: str | None = None, bootstrap: int = BOOTSTRAP,
                progress: Callable[[int, int], None] | None = None) -> dict[str, Any]:
    """The Sobol indices of ``spec``'s robustness margin and ``metrics`` for ``controller`` from
    ``base_runs`` base points (the module docstring), with the campaign's pass rate over the
    design's A sample (independent draws from the box) beside them."""
    from runtime.campaign.engine import Evaluator
    from runtime.campaign.runner import LIST_COLUMNS, SCALAR_COLUMNS
    from runtime.clearance.rare_event import distribution

    if controller not in spec.controllers:
        raise InputError(f"controller must be one of the spec's controllers {list(spec.controllers)}, got "
                         f"{controller!r}")
    if isinstance(base_runs, bool) or not isinstance(base_runs, int) or not 8 <= base_runs <= 100_000:
        raise InputError(f"base_runs must be an integer with 8 <= base_runs <= 100000, got {base_runs!r}")
    known = set(SCALAR_COLUMNS) | {c for _, cols in LIST_COLUMNS for c in cols}
    bad = [m for m in metrics if m not in known]
    if bad or isinstance(metrics, str):
        raise InputError(f"metrics: unknown column {bad[0] if bad else metrics!r}; use campaign table columns "
                         f"such as {sorted(known)[:6]}")
    live = [j for j, d in enumerate(spec.dispersions) if d.dist != "fixed"]
    if not live:
        raise InputError(f"{spec.source}: no dispersion is continuous (every one is fixed): no sensitivity")
    marginals = [distribution(spec.dispersions[j]) for j in live]
    names = [spec.dispersions[j].column for j in live]
    x = design(marginals, base_runs, spec.seed)
    pts = np.asarray(x)
    full = np.empty((len(pts), len(spec.dispersions)))
    for j, d in enumerate(spec.dispersions):
        if d.dist == "fixed":
            full[:, j] = float(d.args["value"])
    full[:, live] = pts
    rows: list[dict[str, Any]] = []
    chunk = max(1, len(full) // 20)
    with Evaluator(spec, workers, scheduler) as ev:
        for k in range(0, len(full), chunk):
            rows += ev.rows(full[k:k + chunk], controller, first_index=k, seed_index=0)
            if progress:
                progress(len(rows), len(full))
    raised = [r["status"] for r in rows if r.get("error")]

    def output(y: Array) -> dict[str, Any]:
        bad_runs = int(np.sum(~np.isfinite(y)))
        if bad_runs:
            return {"undefined_runs": bad_runs}
        if float(np.ptp(y)) == 0.0:  # no variance to share out
            return {"constant": float(y[0])}
        return {"indices": indices(x, y, base_runs, names, bootstrap)}

    outputs: dict[str, Any] = {"robustness": output(_robustness(rows))}
    for m in metrics:
        outputs[m] = output(np.array([np.nan if r.get(m) is None else float(r[m]) for r in rows]))
    a_rows = rows[:base_runs]  # the design's first block: A, independent draws from the box
    failed = np.array([not bool(r.get("passed")) for r in a_rows])
    rank: dict[str, float | None] = {}
    for j, name in enumerate(names):  # the campaign report's failure driver, on the same draws
        from scipy import stats

        rho = float(stats.spearmanr(pts[:base_runs, j], failed).statistic) if 0 < failed.sum() < base_runs else None
        rank[name] = None if rho is None or not math.isfinite(rho) else rho
    return {"spec": spec.name, "source": str(spec.source), "controller": controller, "base_runs": base_runs,
            "evaluations": len(rows), "inputs": names, "seed": spec.seed, "bootstrap": bootstrap,
            "confidence": CONFIDENCE, "departed_or_raised": int(sum(not math.isfinite(float(r["robustness"]))
                                                                    for r in rows)), "raised": len(raised),
            "pass_rate_A": sum(bool(r.get("passed")) for r in a_rows) / len(a_rows),
            "spearman_with_failure_A": rank, "outputs": outputs}


def markdown(res: dict[str, Any], top: int = 6) -> str:
    """A table per output of its ``top`` inputs by total index: first and total order with intervals."""
    lines = [f"`{res['spec']}`, {res['controller']}: {res['evaluations']} runs ({res['base_runs']} base points, "
             f"{len(res['inputs'])} inputs; pass rate over the independent draws {res['pass_rate_A']:.1%}).", ""]
    for out, r in res["outputs"].items():
        if "undefined_runs" in r:
            lines += [f"{out}: not computed ({r['undefined_runs']} runs leave it undefined).", ""]
            continue
        if "constant" in r:
            lines += [f"{out}: not computed (it is {r['constant']:.4g} in every run: no variance to share).", ""]
            continue
        ranked = sorted(r["indices"].items(), key=lambda kv: -kv[1]["total"])[:top]
        rank = res.get("spearman_with_failure_A", {})
        lines += [f"| {out}: input | first order S [90 % interval] | total S_T [90 % interval] | Spearman with "
                  "failure |", "|---|---|---|---|"]
        lines += [f"| {k} | {v['first']:.3f} [{v['first_interval'][0]:.3f}, {v['first_interval'][1]:.3f}] | "
                  f"{v['total']:.3f} [{v['total_interval'][0]:.3f}, {v['total_interval'][1]:.3f}] | "
                  + ("–" if rank.get(k) is None else f"{rank[k]:+.3f}") + " |"
                  for k, v in ranked]
        lines.append("")
    return "\n".join(lines)
