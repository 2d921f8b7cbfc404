"""Where the cleared region ends: the largest scale of a spec's dispersion box at which a
configuration still meets the requirement, whole and per key (:func:`clearance_region`,
:class:`ClearanceRegion`; ``python -m runtime clearance-region``)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from runtime.api._common import ScenarioName, SpecLike, _figures, _folder, _numbers, _spec
from runtime.campaign.engine import check_engine
from runtime.campaign.statistics import CONFIDENCE, REQUIREMENT, check_level
from runtime.display import Shown

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: How the API's messages name the search's settings.
NAMES = {"controller": "controller", "seed": "seed", "runs": "runs", "tolerance": "tolerance", "k_max": "k_max"}


@dataclass(repr=False)
class RegionLine:
    """One line of the search (:mod:`runtime.clearance.region`): the whole box or one key alone.

    Attributes
    ----------
    line : str
        ``"box"`` (every continuous dispersion scaled together) or a dispersion's key.
    k_met : float or None
        The largest k flown whose verdict was "met" below the smallest not met [-] (None: not met
        at any k flown).
    k_not_met : float or None
        The smallest k flown above ``k_met`` whose verdict was not "met" [-] (None: met up to the
        upper limit).
    verdict_at_k_not_met : str or None
        "cannot be met" or "unknown" (undecided at the run cap) at ``k_not_met``.
    capped : bool
        Met at the upper limit ``k_cap``: the boundary lies at or beyond it.
    below_tolerance : bool
        Not met even at the smallest k flown, the tolerance.
    k_cap : float
        The line's upper limit: ``k_max``, or the largest valid k below it [-].
    cap_reason : str or None
        Why the upper limit is below ``k_max`` (the refusal of the smallest invalid k found).
    monotone : bool
        No k flown below ``k_met`` was not met.
    points : list of dict
        Every k flown, in increasing k: ``k``, ``runs`` (counted), ``passed``, ``raised``, ``rate``,
        ``clopper_pearson`` (two-sided), ``lower_bound`` and ``upper_bound`` (one-sided), ``verdict``
        and the ``box`` flown.
    """

    line: str
    k_met: float | None
    k_not_met: float | None
    verdict_at_k_not_met: str | None
    capped: bool
    below_tolerance: bool
    k_cap: float
    cap_reason: str | None
    monotone: bool
    points: list[dict[str, Any]]


@dataclass(repr=False)
class ClearanceRegion(Shown):
    """The boundary of the cleared region (``python -m runtime clearance-region``).

    Attributes
    ----------
    spec : str
        The campaign spec's name.
    scenario : str
        The base scenario (the configuration judged).
    controller : str
        The controller flown.
    seed : int
        The held-out root seed of every k's samples.
    requirement, confidence : float
        The success rate required and the one-sided confidence of its bounds.
    runs_per_k : int
        The run cap per k (undecided there: "unknown").
    tolerance : float
        The bisection's tolerance on k [-].
    lines : list of RegionLine
        ``box`` first, then each continuous dispersion's key alone.
    out : Path or None
        The folder of ``region.json``, ``region.md`` and the figure.
    raw : dict
        The ``region.json`` content.
    """

    spec: str
    scenario: str
    controller: str
    seed: int
    requirement: float
    confidence: float
    runs_per_k: int
    tolerance: float
    lines: list[RegionLine]
    out: Path | None = None
    raw: dict[str, Any] = field(repr=False, default_factory=dict)

    def line(self, name: str = "box") -> RegionLine:
        """The line ``name`` (``"box"`` or a key); InputError naming it when the search has none."""
        from runtime.errors import InputError

        for r in self.lines:
            if r.line == name:
                return r
        raise InputError(f"name must be one of {[r.line for r in self.lines]}, got {name!r}")

    def _summary(self) -> tuple[str, list[tuple[str, str]]]:
        from runtime.clearance.region import boundary_text

        head = (f"{self.spec} on {Path(self.scenario).stem} ({self.controller}), {self.requirement * 100:g} % at "
                f"{self.confidence * 100:g} %, seed {self.seed}")
        return head, [(r.line, boundary_text(r.__dict__)) for r in self.lines]

    def plot(self) -> Figure:
        """Pass rate and lower bound against k: the whole box, and each key's lower bound."""
        from runtime.clearance.region import figure

        return figure(self.raw)


def clearance_region(spec: SpecLike = "standard", out: str | Path | None = None, controller: str = "neso",
                     seed: int | None = None, runs: int | None = None, requirement: float = REQUIREMENT,
                     confidence: float = CONFIDENCE, tolerance: float = 0.02, k_max: float = 4.0,
                     workers: int | None = None, scheduler: str | None = None, *,
                     scenario: ScenarioName | None = None, overrides: Mapping[str, Any] | None = None,
                     keys: Sequence[str] | None = None, figure_format: str = "png",
                     dpi: int | None = None) -> ClearanceRegion:
    """The largest scale k of the spec's box (about its centre; whole, and each key alone) at which
    the configuration still meets ``requirement`` at one-sided ``confidence`` on held-out samples,
    by a sequential verdict per k (``campaign --until-bound``'s) and bracketing then bisection
    (``python -m runtime clearance-region``; :mod:`runtime.clearance.region`).

    Parameters
    ----------
    spec : str, Path or CampaignSpec
        The campaign spec whose box is scaled.
    out : str or Path, optional
        The folder of ``region.json``, ``region.md`` and ``region.png`` (resumable; default: a
        temporary folder, removed).
    controller : str
        One of the spec's controllers (default ``"neso"``).
    seed : int, optional
        The samples' root seed, not the spec's (default: derived from it, stored in the result).
    runs : int, optional
        The run cap per k (default: twice the failure-free runs that meet the requirement).
    requirement, confidence : float
        The success rate required and the confidence of its one-sided bounds.
    tolerance : float
        The bisection's tolerance on k, 0 < tolerance <= 0.5 (default 0.02).
    k_max : float
        The search's upper limit on k, 1 to 100 (default 4; lowered to the largest valid k).
    workers, scheduler
        Where the runs fly, as :func:`run_campaign` takes them.
    scenario, overrides
        Another base scenario (the configuration judged) and changes to it.
    keys : sequence of str, optional
        The lines searched (default: ``"box"`` and every continuous dispersion's key).
    figure_format : str
        The figure's format: "png" (the default), "svg" or "pdf".
    dpi : int, optional
        The figure's resolution (1 to 1200; default: its own, 100 dpi).

    Returns
    -------
    ClearanceRegion

    Examples
    --------
    >>> r = runtime.clearance_region("standard", scenario="cleared", runs=40, requirement=0.9, k_max=1.0,
    ...                              workers=1, keys=["plant.control_scale_y"])
    >>> q = r.line("plant.control_scale_y")
    >>> q.capped, q.k_cap, [(p["k"], p["passed"], p["runs"], p["verdict"]) for p in q.points]
    (True, 1.0, [(1.0, 40, 40, 'met')])
    """
    from runtime.clearance import region as rg
    from runtime.errors import InputError
    from runtime.figure_format import writing_as

    runs, workers, seed, overrides = _numbers(runs, workers, seed, overrides)
    choice = _figures(figure_format, dpi)
    requirement, confidence = check_level("requirement", requirement), check_level("confidence", confidence)
    check_engine(workers, scheduler)
    s = _spec(spec, None, scenario, overrides)
    only = None
    if keys is not None:
        if isinstance(keys, str) or not isinstance(keys, (list, tuple)) or not keys:
            raise InputError(f"keys must be a non-empty list of lines among {rg.lines(s)}, got {keys!r}")
        unknown = [k for k in keys if k not in rg.lines(s)]
        if unknown:
            raise InputError(f"keys must be among {rg.lines(s)}, got {unknown}")
        only = list(keys)
    with _folder(out, "clearance-region") as folder, writing_as(choice):
        res = rg.region(s, folder, controller, seed, runs, requirement, confidence, tolerance, k_max, workers,
                        scheduler, NAMES, only=only)
    lines = [RegionLine(r["line"], r["k_met"], r["k_not_met"], r["verdict_at_k_not_met"], r["capped"],
                        r["below_tolerance"], r["k_cap"],
                        r["cap_reason"], r["monotone"], r["points"]) for r in res["lines"]]
    return ClearanceRegion(res["spec"], str(res["scenario"]), res["controller"], res["seed"], requirement, confidence,
                           res["runs_per_k"], res["tolerance"], lines, Path(out) if out is not None else None, res)
