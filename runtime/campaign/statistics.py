"""The statistics of a campaign's success rate: exact (Clopper-Pearson) bounds and a sequential
campaign's verdict on a requirement."""

from __future__ import annotations

import math
from typing import Any


def _beta() -> Any:
    # imported where it is used: every campaign worker imports this module with the engine, and
    # scipy.stats was a third of a worker's start-up
    from scipy.stats import beta

    return beta


def clopper_pearson(k: int, n: int, confidence: float) -> tuple[float, float]:
    """The exact two-sided interval of a proportion, k successes of n, at ``confidence``."""
    a = 1.0 - confidence
    lo = 0.0 if k == 0 else float(_beta().ppf(a / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(_beta().ppf(1 - a / 2, k + 1, n - k))
    return lo, hi


def lower_bound(k: int, n: int, confidence: float) -> float:
    """The exact one-sided lower confidence bound of a proportion."""
    return 0.0 if k == 0 else float(_beta().ppf(1.0 - confidence, k, n - k + 1))


def upper_bound(k: int, n: int, confidence: float) -> float:
    """The exact one-sided upper confidence bound of a proportion."""
    return 1.0 if k == n else float(_beta().ppf(confidence, k + 1, n - k))


#: The default requirement on a campaign's success rate: 99.73 % (3σ) of the runs pass.
REQUIREMENT = 0.9973
#: The default confidence of the bounds a requirement is judged by (one-sided; the two-sided
#: interval reported beside them at the same level).
CONFIDENCE = 0.90


def check_level(name: str, value: object) -> float:
    """A requirement or a confidence level: a number with 0 < value < 1 (not a bool); InputError
    naming ``name`` (a Python argument or a command-line flag)."""
    from runtime.errors import InputError

    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 < float(value) < 1.0:
        raise InputError(f"{name} must satisfy 0 < {name} < 1 (a probability), got {value!r}")
    return float(value)


def sequential_verdict(k: int, n: int, p: float, confidence: float = CONFIDENCE) -> str | None:
    """A sequential campaign's verdict on a success-rate requirement ``p`` after k successes of n runs:
    "met" once the one-sided lower bound reaches p, "cannot be met" once the one-sided upper bound
    falls below it, None while neither holds."""
    if n == 0:
        return None
    if lower_bound(k, n, confidence) >= p:
        return "met"
    if upper_bound(k, n, confidence) < p:
        return "cannot be met"
    return None


def runs_needed(p: float, confidence: float) -> int:
    """Failure-free runs that show a success rate ≥ p at ``confidence`` (one-sided)."""
    return math.ceil(math.log(1.0 - confidence) / math.log(p))
