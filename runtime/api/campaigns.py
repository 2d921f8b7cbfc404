"""Monte Carlo campaigns: :func:`run_campaign` (:class:`CampaignResult`, :class:`ControllerRate`,
:class:`Theorem1Bound`) and
:func:`rate_sweep` (:class:`RateSweep`, :class:`RateSweepRow`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from runtime import validation
from runtime.api._common import ScenarioName, SpecLike, _figures, _folder, _numbers, _say_errors, _spec, _typed
from runtime.campaign.engine import check_engine
from runtime.campaign.statistics import CONFIDENCE, REQUIREMENT, check_level
from runtime.display import Shown, percent
from runtime.figure_format import writing_as
from runtime.sim.values import fields_equal

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure


def column_label(name: str) -> str:
    """A campaign column as an axis label: the metric and its unit (``max_deflection_deg_y`` →
    "max_deflection_deg, channel y [deg]"), or the column's name."""
    from runtime.campaign import runner
    from runtime.sim.metrics import METRICS

    for metric, cols in runner.LIST_COLUMNS:
        if name in cols:
            unit = METRICS[metric][0]
            return f"{metric}, channel {name[len(metric) + 1:]}" + (f" [{unit}]" if unit else "")
    if name in METRICS:
        return name + (f" [{METRICS[name][0]}]" if METRICS[name][0] else "")
    return "robustness: the criteria's smallest margin [-]" if name == "robustness" else name


def column_values(table: pd.DataFrame, name: str, argument: str = "metric") -> Any:
    """The numeric column ``name`` of a campaign table, or :class:`InputError` naming ``argument``."""
    from pandas.api.types import is_bool_dtype, is_numeric_dtype

    from runtime.errors import InputError

    if not isinstance(name, str) or name not in table.columns:
        raise InputError(f"{argument} must be a column of the campaign table (e.g. 'robustness', "
                         f"'sideslip_peak_deg', 'max_deflection_deg_y'), got {name!r}")
    values = table[name]
    if not is_numeric_dtype(values) or is_bool_dtype(values):
        raise InputError(f"{argument} must be a numeric column of the campaign table, got {name!r} ({values.dtype})")
    return values


@dataclass
class ControllerRate:
    """One controller's success in a campaign, as the summary counts it.

    Attributes
    ----------
    runs : int
        The runs flown to their end (those that raised are apart, in ``errors``).
    passed : int
        The runs that met every criterion.
    rate : float
        passed / runs (NaN when no run was flown to its end).
    errors : int
        The runs that raised, counted in no rate.
    clopper_pearson : tuple of float
        The two-sided Clopper-Pearson interval of the rate at the campaign's confidence (fractions).
    lower_bound : float
        The one-sided Clopper-Pearson lower bound at the confidence (a fraction).
    meets_requirement : bool
        Whether ``lower_bound`` reaches the requirement.
    failures_by_criterion : dict
        Criterion name → the runs that failed it.
    verdict : str or None
        With ``until_bound``: "met", "cannot be met" or "undecided at the spec's runs"; else None.
    """

    runs: int
    passed: int
    rate: float
    errors: int
    clopper_pearson: tuple[float, float]
    lower_bound: float
    meets_requirement: bool
    failures_by_criterion: dict[str, int]
    verdict: str | None = None


@dataclass
class Theorem1Bound:
    """One controller's NESO group judged against the campaign's certified noisy sampled bound
    (``run_campaign(..., theorem1_bound=True)``, :mod:`runtime.campaign.theorem1_bound`).

    Attributes
    ----------
    verdict : str
        The certificate's: "holds", "fails", "unknown" or "not applicable"; every count and share
        below is None unless "holds".
    detail : str or None
        What the prover said (why it is not "holds").
    dv : float or None
        The rate bound ``|ḋ| ≤ dv`` certified: the dv the flown exponent a is optimal for (eq. 28)
        [rad/s² for d1, rad/s³ for d2]; None where the flown gains meet no design (condition 9 fails).
    noise : float
        n̄ of the campaign's sensors, ``3σ + |bias|`` [rad for d1, rad/s for d2].
    x1_bound : float or None
        X1, the bound of the true ``|x̃1| = |z1 − x|`` [rad, rad/s].
    measured_x1_bound : float or None
        X1 + n̄, the bound of the telemetry's ``|z1 − y|`` the runs are judged against.
    runs_judged : int
        The runs with a finite observer error peak on the three channels.
    fraction_inside : float or None
        The share of those whose every channel stayed within ``measured_x1_bound``.
    fraction_hypotheses_met : float or None
        The share that flew the certified observer with every channel's ḋ peak ≤ dv.
    fraction_inside_given_hypotheses : float or None
        The share inside among those meeting the hypotheses (None when none met them).
    fraction_runs_within_r0 : float or None
        The share of the runs judged whose every channel stayed within Theorem 1's r0 at its own ḋ peak.
    """

    verdict: str
    detail: str | None
    dv: float | None
    noise: float
    x1_bound: float | None
    measured_x1_bound: float | None
    runs_judged: int
    fraction_inside: float | None
    fraction_hypotheses_met: float | None
    fraction_inside_given_hypotheses: float | None
    fraction_runs_within_r0: float | None


@dataclass(repr=False)
class CampaignResult(Shown):
    """A campaign (``python -m runtime campaign``): its table, its summary and its folder.

    Attributes
    ----------
    table : pandas.DataFrame
        A row per run, as ``campaign.parquet`` (:doc:`/howto/campaign`).
    summary : dict
        The ``summary.json`` content: rates, intervals, failure drivers, worst runs, the dispersions
        as flown, ``requirement`` (``p``, ``confidence``, the failure-free runs needed).
    out : Path or None
        The campaign's folder (None when temporary).
    requirement : float
        The success rate judged (a fraction).
    confidence : float
        The confidence of the bounds (a fraction).
    controllers : dict of str to ControllerRate
        Each controller's success.
    theorem1_bound : dict of str to dict of str to Theorem1Bound
        With ``theorem1_bound=True``: per controller and NESO group ("d1", "d2") its runs judged
        against the certified noisy sampled bound (else empty).

    Examples
    --------
    >>> c = runtime.run_campaign("standard", runs=2, workers=1, overrides={"duration_s": 2.0})
    >>> c.controllers["neso"].runs, len(c.table), c.requirement, c.confidence
    (2, 4, 0.9973, 0.9)
    """

    __eq__ = fields_equal  # its table compared by its cells (a DataFrame's == has no truth value)

    table: pd.DataFrame = field(repr=False)  # a row per run
    summary: dict[str, Any] = field(repr=False)  # ``controllers`` holds its rates
    out: Path | None
    requirement: float = REQUIREMENT
    confidence: float = CONFIDENCE
    controllers: dict[str, ControllerRate] = field(default_factory=dict)
    theorem1_bound: dict[str, dict[str, Theorem1Bound]] = field(default_factory=dict)

    def _summary(self) -> tuple[str, list[tuple[str, str]]]:
        rows = [(name, f"{r.passed}/{r.runs} passed, lower bound {percent(r.lower_bound)}, "
                       f"{'meets' if r.meets_requirement else 'misses'} {percent(self.requirement)}"
                 + (f", {r.errors} raised" if r.errors else "") + (f" ({r.verdict})" if r.verdict else ""))
                for name, r in self.controllers.items()]
        out = "none kept" if self.out is None else repr(str(self.out))
        return f"{len(self.table)} rows, one-sided {self.confidence:.0%} Clopper-Pearson bounds; out {out}", rows

    def plot(self, metric: str = "robustness", ax: Any = None) -> Figure:
        """Two panels: each controller's success rate with its one-sided lower bound against the
        requirement, and ``metric`` (a numeric column of :attr:`table`) per controller, every run a dot.

        ``ax``: two matplotlib axes of one figure to draw on (default: a new figure).

        >>> c = runtime.run_campaign("standard", runs=2, workers=1, overrides={"duration_s": 2.0})
        >>> fig = c.plot("sideslip_peak_deg")
        >>> fig.axes[1].get_ylabel()
        'sideslip_peak_deg [deg]'
        """
        from runtime.plots import result_figures as rf

        values = column_values(self.table, metric)
        names = list(self.controllers)
        if not names:
            from runtime.errors import InputError

            raise InputError("this CampaignResult has no controllers' rates to plot")
        fig, (left, right) = rf.axes_for(ax, 2, (11, 4.5))
        rf.rates(left, names, [r.passed for r in self.controllers.values()],
                 [r.runs for r in self.controllers.values()], [r.lower_bound for r in self.controllers.values()],
                 self.requirement, self.confidence, f"campaign: {len(self.table)} runs", "controller")
        rf.distributions(right, {n: values[self.table["controller"] == n].tolist() for n in names},
                         column_label(metric), f"{metric} per run", "controller",
                         0.0 if metric == "robustness" else None, "robustness 0: a criterion at its limit")
        return fig


def run_campaign(spec: SpecLike, runs: int | None = None, workers: int | None = None, scheduler: str | None = None,
                 out: str | Path | None = None, *, scenario: ScenarioName | None = None,
                 overrides: Mapping[str, Any] | None = None, seed: int | None = None,
                 until_bound: float | None = None, requirement: float | None = None,
                 confidence: float = CONFIDENCE, figure_format: str = "png", dpi: int | None = None,
                 theorem1_bound: bool = False) -> CampaignResult:
    """Fly a campaign spec (``python -m runtime campaign``).

    Parameters
    ----------
    spec : str, Path or CampaignSpec
        A shipped spec (``standard``, ``realism``), a file, or a
        :class:`runtime.campaign.spec.CampaignSpec`, checked by its file's rules first
        (:func:`runtime.campaign.spec.check`).
    runs : int, optional
        Runs per controller (default: the spec's; with ``until_bound`` the most).
    workers : int, optional
        Local processes (default: every core; 1 runs in this process).
    scheduler : str, optional
        A Dask scheduler address (``tcp://HOST:PORT``) instead.
    out : str or Path, optional
        A folder for the table, the report and the worst runs (resumable; default: a temporary
        folder, removed after the table is read).
    scenario : str or Path, optional
        Another base scenario (a name or a file).
    overrides : mapping, optional
        Changes to the base scenario (``{"plant.control_scale_y": 0.7}``, in the scenario file's
        units), which every run flies and the dispersions compose with.
    seed : int, optional
        Another root seed (samples the spec was not chosen on).
    until_bound : float, optional
        P: stop once every controller's one-sided Clopper-Pearson bounds at ``confidence`` decide
        the requirement P (met, or cannot be met); 0 < P < 1.
    requirement : float, optional
        The success rate judged (``meets_requirement``), 0 < requirement < 1 (default:
        ``until_bound`` when given, else 0.9973).
    confidence : float
        The confidence of the Clopper-Pearson bounds, 0 < confidence < 1 (default 0.90).
    figure_format : str
        The figures' format with ``out``: "png", "svg" or "pdf" (``--format``; the files' suffix).
    dpi : int, optional
        Their resolution in dots per inch, 1 to 1200 (``--dpi``; default: each figure's own, 80 or 90).
    theorem1_bound : bool
        Also certify, per controller and NESO group, the invariant set of the sampled observer that
        flew (its period and sub-steps, the design dv, the sensors' ``3σ + |bias|``) and judge every run
        against it (``--theorem1-bound``; :attr:`CampaignResult.theorem1_bound`): seconds to minutes
        per group, on this process, kept in ``out`` for the next call.

    Returns
    -------
    CampaignResult

    Examples
    --------
    >>> c = runtime.run_campaign("standard", runs=3, workers=1, overrides={"duration_s": 2.0},
    ...                          requirement=0.5, confidence=0.8)
    >>> r = c.controllers["backstepping"]
    >>> r.runs, r.lower_bound <= r.rate, c.summary["requirement"]["p"]
    (3, True, 0.5)
    """
    runs, workers, overrides, seed, until_bound, requirement, confidence = _numbers(
        runs, workers, overrides, seed, until_bound, requirement, confidence)
    check_engine(workers, scheduler)
    from runtime.campaign import engine, report, statistics
    from runtime.campaign import theorem1_bound as tb

    certify = tb.check_flag(theorem1_bound)
    s = _spec(spec, runs, scenario, overrides, seed)
    if until_bound is not None:
        check_level("until_bound", until_bound)
    req = check_level("requirement", (until_bound if until_bound is not None else REQUIREMENT)
                 if requirement is None else requirement)
    conf = check_level("confidence", confidence)
    choice = _figures(figure_format, dpi)
    # the folder held from the first run to the report
    with _folder(out, "campaign") as folder, engine.folder_lock(folder, "campaign"), writing_as(choice):
        table = engine.run_campaign(s, folder, workers, scheduler, None,
                                    None if until_bound is None else float(until_bound), conf, ("out", "runs"))
        bound = tb.certificate(s, folder if out is not None else None) if certify else None
        summary = report.summary(s, table, req, conf, bound)
        if out is not None:
            report.write_report(s, table, folder, req, conf, bound)
        _say_errors(summary)
        rates = {}
        for ctrl, r in summary["controllers"].items():
            verdict = None
            if until_bound is not None:
                verdict = statistics.sequential_verdict(r["passed"], r["runs"], float(until_bound), conf) or \
                    "undecided at the spec's runs"
            rates[ctrl] = _typed(ControllerRate, r, clopper_pearson=tuple(r["clopper_pearson"]), verdict=verdict)
        bounds = {ctrl: {g: _typed(Theorem1Bound, t["noisy_sampled_bound"])
                         for g, t in r["theorem1_in_flight"].items() if "noisy_sampled_bound" in t}
                  for ctrl, r in summary["controllers"].items()} if certify else {}
        return CampaignResult(table.to_pandas(), summary, folder if out is not None else None, req, conf, rates,
                              bounds)


@dataclass
class RateSweepRow:
    """One ramp duration and controller of a rate sweep.

    Attributes
    ----------
    duration_s : float
        The ramp's duration [s].
    controller : str
    rate_per_s : dict
        Each ramped parameter's rate of change [1/s: the parameter's unit per second].
    runs, passed : int
    rate : float
        passed / runs.
    clopper_pearson : list of float
        The two-sided interval at the confidence.
    lower_bound : float
        The one-sided lower bound at the confidence.
    meets_requirement : bool
    inside_design_dv : dict
        NESO group ("d1", "d2") → the share of runs whose true ḋ stayed within Theorem 1's dv.
    """

    duration_s: float
    controller: str
    rate_per_s: dict[str, float]
    runs: int
    passed: int
    rate: float
    clopper_pearson: list[float]
    lower_bound: float
    meets_requirement: bool
    inside_design_dv: dict[str, float]


@dataclass(repr=False)
class RateSweep(Shown):
    """A campaign with plant parameters ramped at increasing rates (``python -m runtime rate-sweep``).

    Attributes
    ----------
    targets : dict
        Each ramped plant parameter → its target.
    start_s : float
        When the ramps start [s].
    overrides : dict
        The changes to the base scenario (``set``).
    requirement, confidence : float
        The success rate judged and the bounds' confidence.
    rows : list of RateSweepRow
        A row per duration and controller.
    out : Path or None
        The folder of ``rate_sweep.json``, ``rate_sweep.md``, ``rate_sweep.png`` (``.svg``, ``.pdf``: the
        ``figure_format``) and a campaign per duration.
    raw : dict
        The ``rate_sweep.json`` content.

    Examples
    --------
    >>> r = runtime.rate_sweep("standard", {"moment_scale": 0.8}, durations=[1.0], start=0.5, runs=2, workers=1,
    ...                        overrides={"duration_s": 2.0})
    >>> [(x.duration_s, x.controller, x.runs) for x in r.rows]
    [(1.0, 'neso', 2), (1.0, 'backstepping', 2)]
    """

    targets: dict[str, float]
    start_s: float
    overrides: dict[str, Any]
    requirement: float
    confidence: float
    rows: list[RateSweepRow]
    out: Path | None
    raw: dict[str, Any] = field(repr=False, default_factory=dict)

    def _summary(self) -> tuple[str, list[tuple[str, str]]]:
        rows = [(f"{r.controller}, ramp {r.duration_s:g} s", f"{r.passed}/{r.runs} passed, lower bound "
                 f"{percent(r.lower_bound)}, {'meets' if r.meets_requirement else 'misses'} "
                 f"{percent(self.requirement)}") for r in self.rows]
        targets = ", ".join(f"{k} to {v:g}" for k, v in self.targets.items())
        return f"{targets} from t = {self.start_s:g} s", rows

    def plot(self, ax: Any = None) -> Figure:
        """The success rate (with its two-sided interval) against the ramp duration, a line per
        controller, and the share of runs whose ḋ stayed within Theorem 1's dv; ``ax``: a
        matplotlib axes to draw on (default: a new figure)."""
        from runtime.plots import result_figures as rf
        from runtime.plots.campaign_figures import rate_sweep_panel

        fig, (axes,) = rf.axes_for(ax, 1, (7, 4.5))
        rate_sweep_panel(axes, self.raw)
        return fig


def rate_sweep(spec: SpecLike, params: Mapping[str, float], durations: Sequence[float] = (20.0, 10.0, 5.0, 2.0, 1.0),
               start: float = 5.0, runs: int | None = None, out: str | Path | None = None,
               workers: int | None = None, scheduler: str | None = None, *,
               overrides: Mapping[str, Any] | None = None, requirement: float = REQUIREMENT,
               confidence: float = CONFIDENCE, figure_format: str = "png", dpi: int | None = None) -> RateSweep:
    """The spec's campaign with plant parameters ramped over each duration
    (``python -m runtime rate-sweep``).

    Parameters
    ----------
    spec : str, Path or CampaignSpec
        The campaign flown at each duration.
    params : mapping
        Plant parameters and their targets (``--param NAME=TO``), e.g. ``{"moment_scale": 0.7}``.
    durations : sequence of float
        The ramp durations [s], distinct.
    start : float
        When the ramps start [s], before the base scenario's end.
    runs : int, optional
        Runs per controller and duration (default: the spec's).
    out : str or Path, optional
        A folder for the sweep and its campaigns (resumable; default: temporary).
    workers, scheduler
        Where the runs fly, as :func:`run_campaign` takes them.
    overrides : mapping, optional
        Changes to the base scenario, as :func:`run_campaign` takes them.
    requirement, confidence : float
        The success rate judged and the confidence of the bounds (0 < each < 1).
    figure_format : str
        The figures' format with ``out``: "png", "svg" or "pdf" (``--format``; the files' suffix).
    dpi : int, optional
        Their resolution in dots per inch, 1 to 1200 (``--dpi``; default: each figure's own, 90).

    Returns
    -------
    RateSweep
    """
    params, durations, start, runs, workers, overrides, requirement, confidence = _numbers(
        params, durations, start, runs, workers, overrides, requirement, confidence)
    check_engine(workers, scheduler)
    from runtime.campaign import rate_sweep as rs

    s = _spec(spec, runs, None, overrides)
    targets = rs.check_targets(params, "params")
    req, conf = check_level("requirement", requirement), check_level("confidence", confidence)
    rs.check_sweep(s, list(durations) if isinstance(durations, (list, tuple)) else durations,  # type: ignore[arg-type]
                   start, validation.ARGUMENTS)
    choice = _figures(figure_format, dpi)
    with _folder(out, "rate-sweep") as folder, writing_as(choice):
        res = rs.sweep(s, targets, list(durations), start, folder, workers, scheduler, None, req, conf,
                       validation.ARGUMENTS)
    return _typed(RateSweep, res, overrides=res["set"], requirement=req, confidence=conf,
                  rows=[_typed(RateSweepRow, r) for r in res["rows"]], out=Path(out) if out is not None else None,
                  raw=res)
