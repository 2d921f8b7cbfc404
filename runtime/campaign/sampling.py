"""The samples of a campaign: one row of values per run, in the spec's dispersion order.

The sampler draws points of the unit hypercube, one coordinate per dispersion: ``random``
(independent uniforms), ``lhs`` (Latin hypercube) or ``sobol`` (scrambled Sobol), the last two
from :mod:`scipy.stats.qmc`. Each coordinate goes through its distribution's inverse CDF. The whole
design depends only on the root seed and the number of runs: never on the workers or the
engine. Each run's own random streams (sensor noise, a random disturbance) come from
``numpy.random.SeedSequence(root, spawn_key=(index,))``.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from runtime.campaign.spec import CampaignSpec, Dispersion

Array = npt.NDArray[np.float64]


def unit_design(sampler: str, runs: int, dims: int, seed: int) -> Array:
    """(runs, dims) points in [0, 1): the sampler's design for ``seed``."""
    # scipy.stats is imported where it is used: every campaign worker imports this module for
    # run_seed, and scipy.stats took 0.55 of a worker's 0.8 s start-up
    from scipy.stats import qmc

    if dims == 0:
        return np.zeros((runs, 0))
    if sampler == "lhs":
        return np.asarray(qmc.LatinHypercube(d=dims, seed=np.random.default_rng(seed)).random(runs))
    if sampler == "sobol":
        m = max(0, math.ceil(math.log2(runs)))
        pts = qmc.Sobol(d=dims, scramble=True, seed=np.random.default_rng(seed)).random_base2(m)
        return np.asarray(pts[:runs])  # the first runs of a balanced 2^m design
    return np.random.default_rng(seed).random((runs, dims))


def from_unit(d: Dispersion, u: Array) -> Array:
    """The dispersion's values at unit coordinates ``u`` (its inverse CDF)."""
    from scipy import stats  # see unit_design

    a = d.args
    if d.dist == "uniform":
        return a["lo"] + u * (a["hi"] - a["lo"])
    if d.dist == "loguniform":
        return np.exp(math.log(a["lo"]) + u * (math.log(a["hi"]) - math.log(a["lo"])))
    if d.dist == "normal":
        return np.asarray(stats.norm.ppf(u, loc=a["mean"], scale=a["sd"]))
    if d.dist == "truncnormal":
        lo, hi = (a["lo"] - a["mean"]) / a["sd"], (a["hi"] - a["mean"]) / a["sd"]
        return np.asarray(stats.truncnorm.ppf(u, lo, hi, loc=a["mean"], scale=a["sd"]))
    if d.dist == "choice":
        vals = np.asarray(a["values"], dtype=np.float64)
        return vals[np.minimum((u * len(vals)).astype(int), len(vals) - 1)]
    return np.full(u.shape, float(a["value"]))


def samples(spec: CampaignSpec) -> Array:
    """(runs, dispersions): every run's sampled values."""
    u = unit_design(spec.sampler, spec.runs, len(spec.dispersions), spec.seed)
    cols = [from_unit(d, u[:, j]) for j, d in enumerate(spec.dispersions)]
    return np.column_stack(cols) if cols else np.zeros((spec.runs, 0))


def run_seed(root: int, index: int, stream: int) -> int:
    """The seed of run ``index``'s random stream ``stream`` (sensor noise, random disturbance), in
    [0, 2^63): from ``SeedSequence(root, spawn_key=(index, stream))``."""
    state = np.random.SeedSequence(root, spawn_key=(index, stream)).generate_state(1, dtype=np.uint64)
    return int(state[0] >> np.uint64(1))
