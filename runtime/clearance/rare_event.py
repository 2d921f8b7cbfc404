"""Rare-event estimation: a controller's failure probability under a spec's dispersions, by subset
simulation on the graded robustness, with OpenTURNS' ``SubsetSampling``.

The input space is the spec's dispersions as OpenTURNS distributions (:func:`distribution`; a fixed
one is held at its value, a ``choice`` is refused: subset simulation moves through a continuous
space), and, on a spec whose runs draw random streams (sensor noise, a random disturbance:
:func:`runtime.campaign.runner.random_streams`), the **noise input** U ~ Uniform(0, 1). The limit
state is a run's robustness (the smallest criterion margin, −∞ for a departure, given to OpenTURNS
as :data:`FLOOR`), failure where it is negative; the samples go to the campaign engine's
:class:`runtime.campaign.engine.Evaluator` a level's block at a time (local processes or a Dask
cluster).

**Which question it answers.** A campaign run i flies the streams seeded from the spec's root seed
and i (:func:`runtime.campaign.sampling.run_seed`), so a Monte Carlo campaign estimates the failure
probability over the dispersions *and* the noise. Here an evaluation flies the streams of stream
index k = ⌊U · :data:`NOISE_STREAMS`⌋ (:func:`noise_index`): the limit state is a deterministic
function of (dispersions, U), U selects one of 2^52 independent realisations with equal
probability, and the estimate answers the campaign's question (``noise: "sampled"``, the
default). ``fixed_noise`` holds every evaluation at run 0's streams instead (``noise: "fixed"``):
the failure probability conditional on that one realisation, another question, kept to show the
difference. A spec without random streams has no noise input (``noise: "none"``). The result's
``question`` says which in words.

**Why OpenTURNS' own Markov chains stay valid with the noise input.** ``SubsetSampling`` works in
the standard space (every input mapped to a standard normal ξ by its iso-probabilistic
transformation: ξ_U = Φ⁻¹(U)) and moves each chain by the modified Metropolis step of Au and Beck:
every component gets a symmetric uniform random-walk proposal of width ``ProposalRange`` (default 2,
one width for all components), accepted with probability min(1, φ(ξ')/φ(ξ)); the candidate is
then kept only when its limit state lies below the level's threshold. It offers no other proposal
for one component (no independent redraw from the prior), and needs none: the component step is
reversible with respect to φ, so it keeps the standard normal prior of ξ_U invariant, and the
accept-if-below-threshold step makes the chain's stationary law the prior conditioned on the
level, for U as for any input. What the random walk means for U: a step of ξ_U of order 1 moves U
by order 0.1, across about 10^14 stream indices, so an accepted move of U flies a new, independent
noise realisation, as an independence sampler would; the limit state is a step function of U with
2^52 steps whose heights are independent draws, with no grade along U. The levels therefore follow
the grade of the dispersions alone, and the noise enters as the spread of the robustness at a
point: where it dominates, fewer moves are accepted and the chains correlate more (a larger spread
over repeats), never a biased estimate. The test suite checks the stationarity on a synthetic
limit state with a noise input (the chains' U uniform, the estimate the exact probability).

Subset simulation gives an **estimate**, not a bound: OpenTURNS' coefficient of variation ignores the
correlation of the Markov chains, so the spread over independent repeats is reported beside it. The
requirement's evidence stays the Clopper-Pearson bound of plain Monte Carlo (``campaign``).

Subset simulation is only as good as the grade of its limit state. Two shapes defeat it and are
said so, never averaged into an estimate:

* **a tie at a level's quantile** (a plateau: with only pass/fail criteria almost every run has
  robustness exactly 1): the level's conditional probability is then not ``p0``; the run is refused
  (:class:`Tied`, an :class:`runtime.errors.InputError` naming the criteria on the plateau);
* **a cliff**: the last level before failure still sat at a margin of :data:`CLIFF` or more and its
  failures are all departures (robustness −∞): the levels followed a margin that does not lead to
  the failure, a repeat's estimate scatters widely, and the estimate is flagged ``graded: false``
  with a warning (the results page's validation measures the spread over seeds against Monte Carlo).

Undefined values (a coefficient of variation of one repeat, OpenTURNS' −1 for an undefined one) are
``None``: ``null`` in the JSON and in the printout, each with its reason (the result's ``undefined``,
and each repeat's). At most :data:`MAX_EXPORTED` distinct failure samples are exported, each with the
random streams it failed with (so that it fails again when flown); the result says how many there
were (``failures_distinct``) and how many are exported (``failures_exported``).
"""

from __future__ import annotations

import math
import re
import signal
import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from runtime import atomic_files, strict_json, validation
from runtime.atomic_files import NotWritten
from runtime.campaign.runner import base_document, document_for, random_streams
from runtime.campaign.spec import CampaignSpec, Dispersion, SpecError
from runtime.errors import InputError, OutputWriteError
from runtime.sim import scenario as scn

#: The limit state OpenTURNS sees for a run of robustness −∞ (a departure).
FLOOR = -1e6
#: What it sees for a run that raised: no failure (the run says nothing of its point); the result
#: counts such runs apart (``raised_evaluations``) and warns.
RAISED = 1e6
#: Failure samples exported as scenario files, at most (distinct samples, each once).
MAX_EXPORTED = 10
#: Levels a subset simulation may take: p0**MAX_LEVELS is the smallest probability it resolves (1e-6 at
#: p0 = 0.1); a failure domain it has not reached by then is reported as below that.
MAX_LEVELS = 6
#: A reached estimate whose last level before failure had a threshold of this normalised margin or more,
#: and whose failures are all departures, crossed a cliff (see the module docstring).
CLIFF = 0.1
#: A level's quantile is tied when more than this share of p0 × n samples hold exactly its value.
TIE_SHARE = 0.2
#: The realisations of the random streams the noise input U selects among, with equal probability:
#: stream index ⌊U · NOISE_STREAMS⌋ (:func:`noise_index`). 2^52: a double's mantissa, so that every
#: U OpenTURNS draws in [0.5, 1) gives its own index; two of a simulation's 10^4 evaluations share a
#: realisation with a chance of about 10^-8.
NOISE_STREAMS = 2**52
#: The noise input's name (the last column of a failure sample when the noise is sampled).
NOISE_INPUT = "noise"
#: What each noise setting answers (the result's ``noise`` → its ``question``).
QUESTIONS = {
    "sampled": "P(failure) over the dispersions and the random streams ({streams}), the streams a sampled input: "
               "the question a Monte Carlo campaign of the spec answers",
    "fixed": "P(failure | run 0's random streams ({streams})): conditional on one realisation held fixed for every "
             "evaluation (fixed noise), not the question a Monte Carlo campaign of the spec answers",
    "none": "P(failure) over the dispersions (the spec's runs draw no random streams): the question a Monte Carlo "
            "campaign of the spec answers",
}


class _LevelsExhausted(Exception):
    """Raised inside the limit state once the level budget is spent."""


class _Interrupted(Exception):
    """Ctrl-C inside the limit state, carried through OpenTURNS (which turns a KeyboardInterrupt raised
    in a Python function into its own error) and raised again as KeyboardInterrupt after it."""


class Tied(InputError):
    """A level's p0-quantile of the limit state is tied: subset simulation cannot split that level."""


def repeat_seed(spec_seed: int, repeat: int) -> int:
    """The OpenTURNS seed of repeat ``repeat`` of a spec seeded ``spec_seed``: drawn from numpy's
    ``SeedSequence((spec_seed, repeat))``, so that seeds s and s + 1 do not share repeats, as
    consecutive seeds would; 31 bits (OpenTURNS seeds its generator with 32), so two pairs share a
    stream with a chance of about 2^-31."""
    return int(np.random.SeedSequence([int(spec_seed) % 2**63, int(repeat)]).generate_state(1, np.uint32)[0]
               >> 1)


def noise_index(u: Any) -> list[int]:
    """The stream index each noise input ``u`` in [0, 1] selects: ⌊u · :data:`NOISE_STREAMS`⌋, u = 1
    (Φ of a standard-space ξ beyond 8.3 rounds to 1) the last; a run of stream index k flies the
    streams campaign run k would (:func:`runtime.campaign.runner.document_for`)."""
    k = np.floor(np.asarray(u, dtype=np.float64).ravel() * NOISE_STREAMS)
    return [int(x) for x in np.clip(k, 0, NOISE_STREAMS - 1)]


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


def _defined(v: float) -> float | None:
    """A coefficient of variation as reported: None where undefined (NaN, ±∞, OpenTURNS' −1)."""
    return float(v) if math.isfinite(v) and v >= 0.0 else None


@dataclass
class Estimate:
    """One subset simulation: the estimate (None when not ``reached``), OpenTURNS' coefficient of
    variation (None where undefined), the evaluations, the thresholds per level, the failure samples
    found and its seed. When ``reached`` is False the failure domain was not reached within
    :data:`MAX_LEVELS` levels and ``below`` is the bound p0**levels it lies below (an estimate's
    statement, not a proof). ``cliff``: the threshold the last level fell from to departures only
    (:data:`CLIFF`), None when the levels were graded to failure."""

    probability: float | None
    cov: float | None
    evaluations: int
    thresholds: list[float]
    failures: np.ndarray  # (k, dispersions): the samples of the last level in the failure domain
    reached: bool = True
    below: float | None = None
    seed: int = 0
    cliff: float | None = None


class LimitState:
    """The robustness of samples of the spec's free dispersions (the fixed ones inserted), flown in
    blocks through an Evaluator; counts its evaluations and remembers, per robustness value, the
    criteria that set it (for :class:`Tied`'s message). With ``noise``, a sample's last column is the
    noise input U and a run flies the random streams of stream index :func:`noise_index` (U);
    without, every run flies run 0's."""

    def __init__(self, spec: CampaignSpec, controller: str, evaluator: Any, noise: bool = False) -> None:
        self.spec, self.controller, self.ev, self.noise = spec, controller, evaluator, noise
        self.free = [j for j, d in enumerate(spec.dispersions) if d.dist != "fixed"]
        self.fixed = {j: float(d.args["value"]) for j, d in enumerate(spec.dispersions) if d.dist == "fixed"}
        self.evaluations = 0
        self.raised: list[str] = []  # the status of each evaluation that raised (counted apart)
        self.setters: dict[float, set[str]] = {}

    def full(self, free: np.ndarray) -> np.ndarray:
        """Samples of the free dispersions (and the noise input, dropped) completed with the fixed
        ones, in the spec's order."""
        free = np.asarray(free, dtype=np.float64)
        out = np.empty((free.shape[0], len(self.spec.dispersions)))
        out[:, self.free] = free[:, :len(self.free)]
        for j, v in self.fixed.items():
            out[:, j] = v
        return out

    def seed_indices(self, free: np.ndarray) -> list[int]:
        """The stream index each sample flies: :func:`noise_index` of its noise input, or run 0's."""
        free = np.asarray(free, dtype=np.float64)
        return noise_index(free[:, -1]) if self.noise else [0] * free.shape[0]

    def criteria(self, value: float) -> list[str]:
        """The criteria whose margin set a robustness of ``value`` in some run flown."""
        return sorted(self.setters.get(float(value), set()))

    def __call__(self, free: np.ndarray) -> np.ndarray:
        arr = np.asarray(free, dtype=np.float64)
        rows = self.ev.rows(self.full(arr), self.controller, seed_index=self.seed_indices(arr))
        self.evaluations += len(rows)
        # a run that raised tells nothing of its point: not a failure (RAISED), counted apart
        out = np.array([[RAISED if r.get("error") else max(float(r["robustness"]), FLOOR)] for r in rows])
        self.raised += [str(r["status"]) for r in rows if r.get("error")]
        for r, (g,) in zip(rows, out):
            if r.get("error"):
                continue
            if len(self.setters) < 100_000 or float(g) in self.setters:
                self.setters.setdefault(float(g), set()).update(
                    n for n in self.spec.criteria if float(r.get(f"margin_{n}", math.nan)) == float(r["robustness"]))
        return out


def _tie(values: np.ndarray, inputs: np.ndarray, p0: float) -> tuple[float, int] | None:
    """(the tied value, the distinct samples at it) when the p0-quantile of a level's ``values`` is
    tied: more than :data:`TIE_SHARE` × p0 × n samples, two distinct ones at least, hold exactly
    that value (so the share below the threshold is off from p0 by that much); None otherwise. A
    Markov chain (1/p0 states) repeats a value when it rejects a move (or moves along an input the
    limit state does not depend on): equal values up to two chains' length, 2/p0, are no plateau."""
    v = np.asarray(values, dtype=np.float64).ravel()
    k = min(len(v) - 1, max(0, int(p0 * len(v))))
    q = float(np.sort(v)[k])
    if q <= 0.0:  # the failure domain: the level is the last, its threshold is 0
        return None
    same = v == q
    if same.sum() <= max(TIE_SHARE * p0 * len(v), 2.0 / p0):
        return None
    n = len(np.unique(np.asarray(inputs, dtype=np.float64).reshape(len(v), -1)[same], axis=0))
    return (q, int(same.sum())) if n >= 2 else None


def _tied_message(q: float, n: int, total: int, level: int, p0: float, criteria: list[str]) -> str:
    named = ", ".join(criteria) if criteria else "unknown"
    return (f"subset simulation: the limit state's {p0:g}-quantile at level {level} is tied: {n} samples of {total} "
            f"have robustness exactly {q:.6g}, set by the criteria {named} (a pass/fail criterion's "
            "margin is 1 while it holds); the level's conditional probability is then not p0 and the estimate "
            "is biased. Add a criterion graded towards the failure (a limit on a metric) or use a Monte Carlo "
            "campaign")


class _SigintHandler:
    """The C-level SIGINT handler in place when OpenTURNS starts, put back in place at each call of
    the limit state. OpenTURNS 1.28 installs a C handler of its own for the length of every call of a
    Python function, which throws ``OT::InterruptionException`` from the signal and aborts the
    process (SIGABRT); a thread that does not block SIGINT (numpy's BLAS threads start before any
    mask is set) would run it. Put back, Python's own handler notes the signal instead."""

    def __init__(self) -> None:
        self.libc: Any = None
        self.handler: int | None = None
        try:
            import ctypes

            libc = ctypes.CDLL(None)
            libc.signal.restype = ctypes.c_void_p
            libc.signal.argtypes = [ctypes.c_int, ctypes.c_void_p]
        except (OSError, AttributeError):
            return  # no C library to call: OpenTURNS' handler stays (the mask still covers two threads)
        self.libc = libc
        self.handler = libc.signal(int(signal.SIGINT), 1)  # read by setting SIG_IGN for a moment
        libc.signal(int(signal.SIGINT), self.handler)

    def restore(self) -> None:
        """Put the handler back (called inside the limit state, while OpenTURNS' would be in place)."""
        if self.libc is not None:
            self.libc.signal(int(signal.SIGINT), self.handler)


def _run_guarded(run: Callable[[], None], interrupted: list[BaseException]) -> None:
    """``run()`` (OpenTURNS' ``algo.run``) on a thread of its own, with SIGINT blocked in this thread
    and in every thread started from it while it runs; the main thread takes a pending SIGINT with
    ``sigtimedwait``, and Python's handler, while it runs, only notes the signal (one delivered to a
    thread that does not block it). A KeyboardInterrupt raised while OpenTURNS waits in a Python
    function crashes it, and OpenTURNS' own C handler throws (:class:`_SigintHandler`). Ctrl-C is
    noted in ``interrupted``, the limit state stops the run at its next call (the end of the level
    being flown), and KeyboardInterrupt is raised here once OpenTURNS has returned. Called off the
    main thread, where the platform has no ``sigtimedwait``, or with SIGINT ignored (a background
    job's, kept as a campaign keeps it), ``run()`` runs in place."""
    if (threading.current_thread() is not threading.main_thread() or not hasattr(signal, "sigtimedwait")
            or signal.getsignal(signal.SIGINT) is signal.SIG_IGN):
        run()
        return
    failed: list[BaseException] = []

    def note(signum: int, frame: Any) -> None:
        if not interrupted:
            interrupted.append(KeyboardInterrupt())

    def target() -> None:
        try:
            run()
        except BaseException as exc:  # handed to the main thread
            failed.append(exc)

    t = threading.Thread(target=target, name="subset-simulation", daemon=True)
    previous = signal.getsignal(signal.SIGINT)
    # blocked before the thread starts: it and every thread it starts (the pool's) inherit the mask
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        if callable(previous):  # a caller's SIG_IGN or SIG_DFL is kept as it is
            signal.signal(signal.SIGINT, note)
        t.start()
        while t.is_alive():
            if signal.sigtimedwait({signal.SIGINT}, 0.1) is not None and not interrupted:
                interrupted.append(KeyboardInterrupt())
        t.join()
        while signal.sigtimedwait({signal.SIGINT}, 0) is not None:  # one that came as it ended
            interrupted.append(KeyboardInterrupt())
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        if callable(previous):
            signal.signal(signal.SIGINT, previous)
    if interrupted:
        raise KeyboardInterrupt
    if failed:
        raise failed[0]


def _thresholds(algo: Any) -> list[float]:
    """The threshold of every level OpenTURNS' ``SubsetSampling`` ``algo`` has flown (kept when the
    level budget stopped it: the levels a repeat that did not reach the failure domain went through)."""
    try:
        return [float(t) for t in algo.getThresholdPerStep()]
    except Exception:  # OpenTURNS raises its own errors, none of them an OSError or a ValueError
        return []


def estimate(limit: Any, marginals: list[Any], n_per_level: int, p0: float, seed: int,
             criteria: Any = None) -> Estimate:
    """One subset simulation of P(limit(x) < 0) for independent ``marginals``: ``n_per_level`` samples
    per level (each level one call of ``limit``), conditional probability ``p0``, OpenTURNS'
    generator seeded with ``seed``; ``limit`` maps an (n, d) array to an (n, 1) array.
    ``criteria(value)``: the names :class:`Tied` gives for a tied value. Raises :class:`Tied` when a
    level's quantile is tied, KeyboardInterrupt after Ctrl-C. A repeat that does not reach the
    failure domain gives the thresholds of the levels it flew all the same."""
    import openturns as ot

    ot.RandomGenerator.SetSeed(int(seed) % (2**31))
    dim = len(marginals)
    counted = [0]
    interrupted: list[BaseException] = []
    tied: list[str] = []
    budget = n_per_level * MAX_LEVELS
    handler = _SigintHandler()

    def f(x: Any) -> Any:
        handler.restore()  # first: OpenTURNS' own SIGINT handler is in place while this runs
        arr = np.asarray(x, dtype=np.float64).reshape(-1, dim)
        if interrupted:
            raise _Interrupted
        if counted[0] >= budget:
            raise _LevelsExhausted
        try:
            out = limit(arr)
        except KeyboardInterrupt as exc:
            interrupted.append(exc)
            raise _Interrupted from None
        if interrupted:
            raise _Interrupted
        if counted[0] == 0:  # level 0: plain Monte Carlo, refused before more is flown when tied
            t = _tie(out[:, 0], arr, p0)
            if t is not None:
                tied.append(_tied_message(t[0], t[1], len(out), 0, p0, list(criteria(t[0])) if criteria else []))
                raise _LevelsExhausted
        counted[0] += arr.shape[0]
        return out

    g = ot.PythonFunction(dim, 1, func_sample=f)
    vector = ot.RandomVector(ot.JointDistribution(marginals))
    event = ot.ThresholdEvent(ot.CompositeRandomVector(g, vector), ot.Less(), 0.0)
    algo = ot.SubsetSampling(event)
    algo.setBlockSize(n_per_level)  # a level in one call: exactly n_per_level runs a level
    algo.setMaximumOuterSampling(1)
    algo.setConditionalProbability(p0)
    algo.setKeepSample(True)
    try:
        _run_guarded(algo.run, interrupted)
    except Exception as exc:  # OpenTURNS re-raises the limit state's exception as its own
        if interrupted or re.search(r"\bInterruption\b", str(exc)):
            raise KeyboardInterrupt from None
        if tied:
            raise Tied(tied[0]) from None
        if counted[0] < budget:
            raise
        return Estimate(None, None, counted[0], _thresholds(algo), np.zeros((0, dim)), reached=False,
                        below=p0 ** MAX_LEVELS, seed=seed)
    steps = algo.getStepsNumber()
    thresholds = _thresholds(algo)
    for k in range(1, steps):  # the Markov-chain levels' quantiles (level 0's was checked in f)
        t = _tie(np.asarray(algo.getOutputSample(k, ot.SubsetSampling.BOTH))[:, 0],
                 np.asarray(algo.getInputSample(k, ot.SubsetSampling.BOTH)), p0)
        if t is not None:
            raise Tied(_tied_message(t[0], t[1], n_per_level, k, p0, list(criteria(t[0])) if criteria else []))
    if not thresholds or thresholds[-1] > 0.0:  # it stalled above the failure domain: not reached
        return Estimate(None, None, counted[0], thresholds, np.zeros((0, dim)), reached=False,
                        below=p0 ** max(steps, 1), seed=seed)
    fail = np.asarray(algo.getInputSample(steps - 1, ot.SubsetSampling.EVENT1), dtype=np.float64) if steps else \
        np.zeros((0, dim))
    fail_g = np.asarray(algo.getOutputSample(steps - 1, ot.SubsetSampling.EVENT1), dtype=np.float64).ravel()
    cliff = thresholds[-2] if (len(thresholds) >= 2 and thresholds[-2] >= CLIFF and fail_g.size
                               and bool((fail_g <= FLOOR).all())) else None
    res = algo.getResult()
    return Estimate(float(res.getProbabilityEstimate()), _defined(float(res.getCoefficientOfVariation())),
                    counted[0], thresholds, fail.reshape(-1, dim), seed=seed, cliff=cliff)


def check(n_per_level: int, p0: float, repeats: int, names: Mapping[str, str] = validation.FLAGS,
          fixed_noise: object = False) -> None:
    """The algorithm's settings, each refused by name: ``names`` maps a setting to the caller's name
    for it (:data:`runtime.validation.FLAGS`, the command line's, or ``ARGUMENTS``, the API's)."""
    n = names
    if not isinstance(fixed_noise, (bool, np.bool_)):
        raise InputError(f"{n['fixed_noise']} must be True or False (hold the random streams at run 0's), "
                         f"got {fixed_noise!r}")
    per, pp, rep = n["per_level"], n["p0"], n["repeats"]
    if isinstance(n_per_level, bool) or not isinstance(n_per_level, int) or not 100 <= n_per_level <= 1_000_000:
        raise InputError(f"{per} must satisfy 100 <= {per} <= 1000000 (an integer), got {n_per_level!r}")
    if isinstance(p0, bool) or not isinstance(p0, (int, float)) or not 0.0 < p0 <= 0.5:
        raise InputError(f"{pp} must satisfy 0 < {pp} <= 0.5 (the conditional probability of a level), got {p0!r}")
    if p0 * n_per_level < 1.0:
        raise InputError(f"{pp} × {per} must be >= 1 (a level keeps that many samples as its Markov chains' "
                         f"seeds), got {p0!r} × {n_per_level} = {p0 * n_per_level:.3g}")
    if isinstance(repeats, bool) or not isinstance(repeats, int) or not 1 <= repeats <= 100:
        raise InputError(f"{rep} must satisfy 1 <= {rep} <= 100 (an integer), got {repeats!r}")


def monte_carlo_runs(p: float | None, cov: float | None) -> float | None:
    """Plain Monte Carlo runs for the same coefficient of variation: (1 − p)/(p·cov²); None where
    undefined (no estimate, no spread)."""
    if p is None or cov is None or not math.isfinite(p) or not math.isfinite(cov) or p <= 0 or cov <= 0:
        return None
    return (1.0 - p) / (p * cov * cov)


def spread(probs: list[float]) -> float | None:
    """The coefficient of variation over repeats: their standard deviation (ddof 1) over their mean;
    None for fewer than two or a zero mean (:func:`no_spread` says which)."""
    if len(probs) < 2 or float(np.mean(probs)) <= 0.0:
        return None
    return float(np.std(probs, ddof=1) / np.mean(probs))


def no_spread(probs: list[float]) -> str:
    """Why :func:`spread` of the reached repeats' estimates ``probs`` is undefined."""
    if not probs:
        return "no repeat reached the failure domain"
    if len(probs) == 1:
        return "only one repeat reached the failure domain, and a spread needs two"
    return "the reached repeats' mean estimate is 0"


def distinct(samples: np.ndarray) -> np.ndarray:
    """The distinct rows of ``samples`` in their first order (a Markov chain repeats a sample it
    does not leave)."""
    if samples.shape[0] == 0:
        return samples
    _, first = np.unique(samples, axis=0, return_index=True)
    return samples[np.sort(first)]


def rare_event(spec: CampaignSpec, out: Path | None, controller: str = "neso", n_per_level: int = 1000,
               p0: float = 0.1, repeats: int = 3, workers: int | None = None, scheduler: str | None = None,
               names: Mapping[str, str] = validation.FLAGS, fixed_noise: bool = False) -> dict[str, Any]:
    """``repeats`` independent subset simulations of the spec's failure probability (repeat k seeded
    :func:`repeat_seed` (spec seed, k)); on a spec with random streams the noise input is sampled
    unless ``fixed_noise`` (see the module docstring: the result's ``noise`` and ``question`` say
    which). With ``out``, writes ``rare_event.json``, ``rare_event.md`` and ``failures/*.toml``
    (distinct failure samples as scenarios, each with its random streams' seeds); the result holds
    the scenario documents too (``failure_documents``), and their file names only when written."""
    from runtime.campaign.engine import Evaluator

    check(n_per_level, p0, repeats, names, fixed_noise)
    n = names
    if controller not in spec.controllers:
        raise InputError(f"{n['controller']} must be one of the spec's controllers {list(spec.controllers)}, "
                         f"got {controller!r}")
    marginals = [distribution(d) for d in spec.dispersions if d.dist != "fixed"]
    if not marginals:
        raise InputError(f"{spec.source}: no dispersion is continuous (every one is fixed): nothing to simulate")
    streams = random_streams(spec)
    if fixed_noise and not streams:
        raise InputError(f"{n['fixed_noise']} holds the runs' random streams, but {spec.source}'s runs draw none "
                         "(no sensor noise, no random disturbance): leave it out")
    noise = "none" if not streams else ("fixed" if fixed_noise else "sampled")
    if noise == "sampled":
        import openturns as ot

        marginals.append(ot.Uniform(0.0, 1.0))  # the noise input U, the last column (noise_index)
    runs: list[Estimate] = []
    with Evaluator(spec, workers, scheduler) as ev:
        limit = LimitState(spec, controller, ev, noise == "sampled")
        for k in range(repeats):
            runs.append(estimate(limit, marginals, n_per_level, p0, repeat_seed(spec.seed, k), limit.criteria))
        failures = distinct(np.vstack([r.failures for r in runs]))
    res = summarise(spec, controller, n_per_level, p0, runs)
    res["random_streams"] = list(streams)
    res["noise"] = noise
    res["question"] = QUESTIONS[noise].format(streams=", ".join(streams))
    res["inputs"] = [d.key for d in spec.dispersions if d.dist != "fixed"] + ([NOISE_INPUT] if noise == "sampled"
                                                                            else [])
    res["raised_evaluations"] = len(limit.raised)
    if limit.raised:
        res["raised_warning"] = (f"{len(limit.raised)} evaluation(s) raised (the first: {limit.raised[0]}); each "
                                 "was taken as no failure, so the estimate may be low")
    docs = _documents(spec, limit.full(failures), limit.seed_indices(failures), controller)
    res["failures_distinct"] = int(failures.shape[0])
    res["failures_exported"] = len(docs)
    res["failure_documents"] = docs
    if out is not None:
        try:
            _write(out, res)
        except NotWritten as exc:
            raise RareEventWriteError(exc.path, exc, res) from None
    return res


class RareEventWriteError(OutputWriteError):
    """A file of a rare-event estimate could not be written (a full disk, an unwritable file): the
    estimate is in ``result`` (the command prints it), the files written before it are kept."""

    def __init__(self, path: Path, exc: OSError, result: dict[str, Any]) -> None:
        super().__init__(path, exc, "the estimate is not lost: it is printed on standard output (in Python: the "
                                    "error's result); make room (or make the file writable) and run the same "
                                    "command again to write its files (the same seeds give the same estimate)")
        self.result = result


def _write(out: Path, res: dict[str, Any]) -> None:
    """``failures/*.toml``, ``rare_event.json`` and ``rare_event.md`` into ``out``, each file whole or
    not at all; a file that cannot be written raises :class:`runtime.atomic_files.NotWritten`."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise NotWritten(out, exc) from None
    res["failure_scenarios"] = [p.name for p in _export(res["failure_documents"], out / "failures")]
    strict_json.write(out / "rare_event.json", res)  # whole or not at all
    atomic_files.write_text(out / "rare_event.md", markdown(res))


def summarise(spec: CampaignSpec, controller: str, n_per_level: int, p0: float, runs: list[Estimate]
              ) -> dict[str, Any]:
    """The result of ``runs``: the reached repeats and the not reached ones apart. ``probability``
    (the mean) only when every repeat reached the failure domain; ``probability_reached`` (the mean
    of those that did) when some did not; ``below`` (the largest bound) only when none did."""
    reached = [r for r in runs if r.reached]
    probs = [float(r.probability) for r in reached if r.probability is not None]
    res: dict[str, Any] = {
        "spec": spec.source, "scenario": spec.scenario, "set": dict(spec.overrides), "controller": controller,
        "n_per_level": n_per_level, "p0": p0, "repeats": len(runs), "reached": len(reached),
        "not_reached": len(runs) - len(reached)}
    cov = spread(probs)
    undefined: dict[str, str] = {}
    if len(reached) == len(runs):
        res["probability"] = float(np.mean(probs))
        res["cov_over_repeats"] = cov
        res["monte_carlo_runs_for_the_same_cov"] = monte_carlo_runs(res["probability"], cov)
        if cov is None:
            undefined["cov_over_repeats"] = no_spread(probs)
        if res["monte_carlo_runs_for_the_same_cov"] is None:
            undefined["monte_carlo_runs_for_the_same_cov"] = (
                "the coefficient of variation over the repeats is undefined" if cov is None else
                "the repeats' estimates are all equal (a spread of 0)")
    elif reached:
        res["probability_reached"] = float(np.mean(probs))
        res["cov_over_reached"] = cov
        if cov is None:
            undefined["cov_over_reached"] = no_spread(probs)
    else:
        res["below"] = max(float(r.below) for r in runs if r.below is not None)
    res["undefined"] = undefined
    cliffs = [r.cliff for r in reached if r.cliff is not None]
    res["graded"] = not cliffs
    if cliffs:
        res["warning"] = (f"{len(cliffs)} of {len(reached)} reached repeat(s) fell from a level at robustness >= "
                          f"{min(cliffs):.3g} straight to departures: the limit state has a cliff there, so one "
                          "repeat's estimate scatters widely (OpenTURNS' coefficient of variation understates it); "
                          "judge the mean by the spread of many repeats, and compare with plain Monte Carlo, which "
                          "can reach the same spread in fewer runs there (the results page's validation)")
    res["runs"] = [{"seed": r.seed, "reached": r.reached, "probability": r.probability, "below": r.below,
                    "cov": r.cov, "evaluations": r.evaluations, "thresholds": r.thresholds,
                    "failures_found": int(r.failures.shape[0]), "cliff_from": r.cliff,
                    "undefined": {} if r.cov is not None else {"cov": _no_cov(r)}} for r in runs]
    res["evaluations"] = int(sum(r.evaluations for r in runs))
    res["note"] = "an estimate, not a bound: the requirement's evidence is plain Monte Carlo's Clopper-Pearson bound"
    return res


def _no_cov(r: Estimate) -> str:
    """Why a repeat's OpenTURNS coefficient of variation is undefined."""
    return ("the repeat did not reach the failure domain: no estimate" if not r.reached else
            "OpenTURNS gives none for this repeat")


def _documents(spec: CampaignSpec, failures: np.ndarray, seed_indices: list[int], controller: str
               ) -> list[dict[str, Any]]:
    """The first :data:`MAX_EXPORTED` distinct failure samples (``failures``: their dispersions in the
    spec's order; ``seed_indices``: the stream index each flew) as scenario documents, each with the
    seeds of the random streams it failed with."""
    base = base_document(spec)
    docs = []
    for i, (v, k) in enumerate(zip(failures[:MAX_EXPORTED], seed_indices)):
        doc = document_for(spec, base, v, k, controller)
        doc["name"] = f"{spec.name}-rare-failure-{i:02d}"
        docs.append(doc)
    return docs


def _export(docs: list[dict[str, Any]], folder: Path) -> list[Path]:
    return scn.write_files(folder, {f"failure-{i:02d}": doc for i, doc in enumerate(docs)})


#: The printout's words for each noise setting (the result's ``noise``).
_NOISE_SHOWN = {"sampled": "a sampled input (the noise input U selects each run's realisation)",
                "fixed": "held at run 0's for every run (fixed noise: `--fixed-noise`, `fixed_noise=True`)",
                "none": "none (the spec's runs draw none)"}


def fmt(v: float | None, spec: str = ".3g") -> str:
    """A number as the printout shows it: ``null`` when undefined (:func:`runtime.strict_json.shown`)."""
    return strict_json.shown(v, spec)


def markdown(res: dict[str, Any]) -> str:
    """``rare_event.md`` (and the command's printout) of the result ``res``: an undefined value is
    said so with its reason (``res["undefined"]``), and an export cut at :data:`MAX_EXPORTED` says
    how many of the distinct failure samples it holds."""
    n, k = res["repeats"], res["reached"]
    undefined = res.get("undefined", {})
    if k == n:
        verdict = f"**Failure probability ≈ {fmt(res['probability'])}** (the mean over the {n} repeats)."
    elif k:
        verdict = (f"**The failure domain was reached in {k} of {n} repeats** (mean of those: "
                   f"{fmt(res['probability_reached'])}); the others did not reach it, so there is no estimate "
                   "over the repeats.")
    else:
        verdict = (f"**The failure domain was not reached in any of the {n} repeats**: the failure probability is "
                   f"below about {fmt(res['below'], '.0e')} as far as the samples tell.")
    lines = [f"# Rare-event estimate ({res['controller']}, spec `{res['spec']}`, scenario `{res['scenario']}`)", "",
             f"Subset simulation (OpenTURNS SubsetSampling), {res['n_per_level']} samples per level, p0 = "
             f"{res['p0']:g}, {n} independent repeat(s), {res['evaluations']} runs flown.", "",
             *([f"Random streams: {_NOISE_SHOWN[res['noise']]}. It estimates {res['question']}.", ""]
               if "noise" in res else []),
             verdict + " This is an estimate, not a bound; the requirement's evidence is plain Monte Carlo's "
             "Clopper-Pearson bound.", ""]
    if not res["graded"]:
        lines += [f"**Graded: no.** {res['warning']}.", ""]
    key = "cov_over_repeats" if k == n else "cov_over_reached"
    if key in res:  # not when no repeat reached the failure domain: there is nothing to spread
        cov = res[key]
        lines += [f"Coefficient of variation over the {k} reached repeat(s): {fmt(cov)}." if cov is not None else
                  f"Coefficient of variation over the reached repeats: undefined (null): {undefined.get(key)}.", ""]
    if "monte_carlo_runs_for_the_same_cov" in res:
        mc = res["monte_carlo_runs_for_the_same_cov"]
        lines += [f"Plain Monte Carlo would need about {fmt(mc)} runs for the same coefficient of variation."
                  if mc is not None else "Plain Monte Carlo runs for the same coefficient of variation: undefined "
                  f"(null): {undefined.get('monte_carlo_runs_for_the_same_cov')}.", ""]
    lines += ["| repeat | seed | reached | estimate | CoV (OpenTURNS, ignores the chains' correlation) | runs | "
              "thresholds per level |", "|---|---|---|---|---|---|---|"]
    for i, r in enumerate(res["runs"]):
        est = fmt(r["probability"]) if r["reached"] else f"below about {fmt(r['below'], '.0e')}"
        lines.append(f"| {i} | {r['seed']} | {'yes' if r['reached'] else 'no'} | {est} | {fmt(r['cov'])} | "
                     f"{r['evaluations']} | " + ", ".join(fmt(t) for t in r["thresholds"]) + " |")
    nulls = [f"repeat {i}: {r['undefined']['cov']}" for i, r in enumerate(res["runs"])
             if "cov" in r.get("undefined", {})]
    if nulls:
        lines += ["", "A null CoV is undefined: " + "; ".join(nulls) + "."]
    found, shown = res.get("failures_distinct", 0), res.get("failure_scenarios", [])
    if shown:
        cut = (f"{len(shown)} of {found} distinct failure samples exported (at most {MAX_EXPORTED})"
               if found > len(shown) else f"The {len(shown)} distinct failure sample(s) found")
        lines += ["", f"{cut}, as scenario files flown again by `python -m runtime run --scenario`: " +
                  ", ".join(f"`failures/{f}`" for f in shown) + "."]
    return "\n".join(lines) + "\n"
