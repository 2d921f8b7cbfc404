"""The Python API: a function for every command of ``python -m runtime``, the same code the command
line runs, each returning a typed result (a dataclass whose fields say their units).

>>> import runtime
>>> f = runtime.fly("nominal", overrides={"duration_s": 2.0})
>>> f.metrics["status"], len(f.to_pandas())        # a column per signal, its unit in its name
('ok', 100)

The commands and their functions: ``atmosphere`` :func:`atmosphere`, ``trim`` :func:`trim`,
``plant`` :func:`plant`, ``run`` :func:`fly`, ``compare`` :func:`compare`, ``realisation``
:func:`realisation`, ``design-neso`` :func:`design_neso`, ``verify`` :func:`verify`, ``campaign``
:func:`run_campaign`, ``rate-sweep`` :func:`rate_sweep`, ``worst-case`` :func:`worst_case`,
``envelope`` :func:`envelope`, ``margins`` :func:`margins`, ``tune`` :func:`tune`, ``variants``
:func:`variants`, ``rare-event`` :func:`rare_event`. A function takes its command's options under
their Python names (``--per-level`` is ``per_level``, ``--set KEY=VALUE`` is
``overrides={KEY: VALUE}``), and its messages name those.

Overrides address a scenario's keys as in :mod:`runtime.sim.document` (``duration_s``,
``plant.moment_scale``, ``controller_params.cmd_accel_rad_s2[0]``), in the units the scenario file uses;
the result is checked like any scenario file. Every function refuses bad input with
:class:`runtime.errors.InputError`, whose message names the argument and the condition.

A requirement on a campaign's success rate is judged by the one-sided Clopper-Pearson lower bound
at a confidence: ``requirement`` (default 0.9973) and ``confidence`` (default 0.90) are arguments of
every function that judges one, and each result states both beside its verdict
(``meets_requirement``).

Campaign workers are separate processes that import the calling script again (Python's
``forkserver`` start method, ``spawn`` where there is none):
in a script, call :func:`run_campaign` and the clearance functions under ``if __name__ == "__main__":``
(a notebook needs nothing). Without the guard the call stops with a :class:`WorkerStartError`
that says so, or use ``workers=1``, which runs in this process. A script read from standard input
(``python - < script``) cannot be imported again: the call stops with a :class:`WorkerStartError`
that says to save it to a file (or to use ``workers=1``).
"""

from __future__ import annotations

import dataclasses
import shutil
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from model.vehicle import VehicleError
from runtime import validation
from runtime.analysis_files import Atmosphere
from runtime.campaign.engine import WorkerStartError, check_engine  # noqa: F401 (WorkerStartError: part of the API)
from runtime.campaign.spec import CampaignSpec
from runtime.campaign.statistics import CONFIDENCE, REQUIREMENT, check_level
from runtime.errors import InputError, RunsRaisedWarning
from runtime.sim import document
from runtime.sim import scenario as scn
from runtime.sim.closed_loop_run import ClosedLoopResult
from runtime.sim.open_loop_run import Result as OpenLoopResult
from runtime.sim.timeseries_csv import closed_loop_columns
from runtime.sim.trim import Trim
from runtime.stability.design import Design

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

#: The names ``runtime`` exposes (``runtime.API``, the same list; a test keeps them equal).
__all__ = ["Flight", "CampaignResult", "ControllerRate", "WorstCase", "Envelope", "EnvelopeCell", "Margins",
           "MarginPoint", "ChannelMargins", "Tuning", "TuningScore", "Variants", "Variant", "RareEvent",
           "RareEventRepeat", "RateSweep", "RateSweepRow", "OpenLoop", "Comparison", "Realisation", "Verification",
           "VerifiedGroup", "Atmosphere", "Trim", "Design", "WorkerStartError", "load_scenario", "fly",
           "run_campaign", "worst_case", "envelope", "margins", "tune", "variants", "rare_event", "rate_sweep",
           "atmosphere", "trim", "plant", "compare", "realisation", "design_neso", "verify"]

#: A campaign spec: a shipped spec's name, a spec file, or a :class:`runtime.campaign.spec.CampaignSpec`.
SpecLike = str | Path | CampaignSpec
#: A scenario: a shipped scenario's name or a scenario file.
ScenarioName = str | Path

T = TypeVar("T")


def _typed(cls: type[T], d: Mapping[str, Any], **given: Any) -> T:
    """A ``cls`` (a dataclass) from the JSON document ``d``: each field from ``given`` or from the key
    of its name (a field with a default may be missing from ``d``)."""
    kw: dict[str, Any] = {}
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        if f.name in given:
            kw[f.name] = given[f.name]
        elif f.name in d:
            kw[f.name] = d[f.name]
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise KeyError(f"{cls.__name__}: the result has no {f.name!r}")
    return cls(**kw)


@dataclass
class Flight:
    """One closed-loop run (``python -m runtime run``): its scenario, its samples and its metrics.

    Attributes
    ----------
    scenario : runtime.sim.scenario.Scenario
        The scenario flown (with its overrides, checked).
    result : runtime.sim.closed_loop_run.ClosedLoopResult
        The samples: time [s], state (SI and rad), deflections [rad], telemetry.
    metrics : dict
        The ``metrics.json`` content (:doc:`/reference/metrics`): each key's unit in its name.

    Examples
    --------
    >>> f = runtime.fly("nominal", overrides={"duration_s": 2.0})
    >>> f.metrics["controller"], bool(f.result.t[-1] < 2.0)
    ('neso', True)
    """

    scenario: scn.Scenario
    result: ClosedLoopResult
    metrics: dict[str, Any]

    def to_pandas(self) -> pd.DataFrame:
        """The time series as a table: a row per sample, the ``timeseries.csv`` columns (units in
        the names: ``t_s``, ``alpha_rad``, ``delta_x_rad``, ``x1r_gammaV_rad``, ...)."""
        import pandas as pd

        return pd.DataFrame(closed_loop_columns(self.result))

    def plot(self) -> Figure:
        """One figure of the run: the attitude against the command and the filtered reference, and
        the deflections against their limits (degrees over seconds)."""
        from runtime.plots.closed_loop_figures import overview

        return overview(self.result)

    def save(self, out: str | Path) -> Path:
        """Write ``timeseries.csv``, ``metrics.json`` and the paper's figures into ``out``; returns it."""
        from runtime.run_files import write_files

        return write_files(self.result, self.metrics, validation.output_dir("out", out))


def load_scenario(name_or_path: str | Path = "nominal", overrides: Mapping[str, Any] | None = None
                  ) -> scn.Scenario:
    """A shipped scenario by name or a scenario file, with ``overrides`` set and checked.

    Parameters
    ----------
    name_or_path : str or Path
        A shipped scenario (``nominal``, ``backstepping``, ``low-fast``, ``cleared``, ``governed``)
        or a scenario file.
    overrides : mapping, optional
        Scenario keys and their values, in the file's units.

    Returns
    -------
    runtime.sim.scenario.Scenario

    Examples
    --------
    >>> runtime.load_scenario("nominal", {"duration_s": 5.0}).duration
    5.0
    """
    ov = _overrides(overrides)
    if not ov:
        return scn.load(name_or_path)
    return document.overridden(name_or_path, ov)


def _overrides(overrides: object) -> dict[str, Any]:
    """``overrides`` as a dict of scenario keys to values; InputError naming it when it is not a mapping."""
    if overrides is None:
        return {}
    if not isinstance(overrides, Mapping):
        raise InputError(f"overrides must be a mapping of scenario keys to values, e.g. {{\"duration_s\": 10.0}}, "
                         f"got {overrides!r}")
    return dict(overrides)


def fly(scenario: str | Path | scn.Scenario = "nominal", controller: str | None = None, backend: str = "run",
        overrides: Mapping[str, Any] | None = None) -> Flight:
    """Fly a scenario (``python -m runtime run``; its ``--out`` is :meth:`Flight.save`).

    Parameters
    ----------
    scenario : str, Path or runtime.sim.scenario.Scenario
        A shipped name, a file, or a Scenario, which is checked by its file's rules first
        (:func:`runtime.sim.scenario.check`).
    controller : str, optional
        "neso" or "backstepping" (default: the scenario's).
    backend : str
        "run" (the generated whole-run C call), "step" (the C step per period) or "casadi"
        (CasADi's own evaluation).
    overrides : mapping, optional
        Scenario keys and their values (see the module docstring); a name or a file only.

    Returns
    -------
    Flight

    Examples
    --------
    >>> f = runtime.fly("nominal", controller="backstepping", overrides={"duration_s": 2.0})
    >>> f.metrics["controller"], f.metrics["status"]
    ('backstepping', 'ok')
    """
    from runtime.run_files import fly_scenario

    return Flight(*fly_scenario(scenario, controller, backend, _overrides(overrides) or None))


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
class CampaignResult:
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

    Examples
    --------
    >>> c = runtime.run_campaign("standard", runs=2, workers=1, overrides={"duration_s": 2.0})
    >>> c.controllers["neso"].runs, len(c.table), c.requirement, c.confidence
    (2, 4, 0.9973, 0.9)
    """

    table: pd.DataFrame
    summary: dict[str, Any]
    out: Path | None
    requirement: float = REQUIREMENT
    confidence: float = CONFIDENCE
    controllers: dict[str, ControllerRate] = field(default_factory=dict)


def _spec(spec: object, runs: int | None, scenario: str | Path | None = None, overrides: object = None,
          seed: int | None = None) -> CampaignSpec:
    """The spec (a name, a file or a checked :class:`CampaignSpec`) on another base ``scenario``, with
    ``overrides`` changing it and another root ``seed``, each refused by its argument's name."""
    from runtime.campaign import runner
    from runtime.campaign import spec as cs

    if isinstance(spec, cs.CampaignSpec):  # a dataclass: what the caller changed in it meets a file's rules
        spec = cs.check(spec)
        runner.check_spec(spec)
    else:
        spec = runner.load(spec)  # type: ignore[arg-type]  # refused by name when it is no name or path
    if scenario is not None:
        if not isinstance(scenario, (str, Path)):
            raise InputError(f"scenario must be a shipped scenario's name or a file's path, got {scenario!r}")
        scn.load(scenario)  # refused by name when it cannot be loaded
        spec = dataclasses.replace(spec, scenario=str(scenario))
    if overrides is not None:
        spec = cs.with_overrides(spec, _overrides(overrides), "overrides")
    spec = cs.with_seed(spec, seed, "seed")
    given = [n for n, v in (("scenario", scenario), ("overrides", overrides), ("seed", seed)) if v is not None]
    if given:
        try:
            runner.check_spec(spec)
        except InputError as exc:  # the spec's own check says "the spec's [set]": say what the caller gave
            raise type(exc)(f"{' and '.join(given)} refused: {exc}") from None
    out = cs.with_runs(spec, runs, "runs")
    assert isinstance(out, cs.CampaignSpec)
    return out


def run_campaign(spec: SpecLike, runs: int | None = None, workers: int | None = None, scheduler: str | None = None,
                 out: str | Path | None = None, *, scenario: ScenarioName | None = None,
                 overrides: Mapping[str, Any] | None = None, seed: int | None = None,
                 until_bound: float | None = None, requirement: float | None = None,
                 confidence: float = CONFIDENCE) -> CampaignResult:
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
    check_engine(workers, scheduler)
    from runtime.campaign import engine, report, statistics

    s = _spec(spec, runs, scenario, overrides, seed)
    if until_bound is not None:
        check_level("until_bound", until_bound)
    req = check_level("requirement", (until_bound if until_bound is not None else REQUIREMENT)
                 if requirement is None else requirement)
    conf = check_level("confidence", confidence)
    with _folder(out) as folder, engine.folder_lock(folder):  # held from the first run to the report
        table = engine.run_campaign(s, folder, workers, scheduler, None,
                                    None if until_bound is None else float(until_bound), conf)
        summary = report.summary(s, table, req, conf)
        if out is not None:
            report.write_report(s, table, folder, req, conf)
        _say_errors(summary)
        rates = {}
        for ctrl, r in summary["controllers"].items():
            verdict = None
            if until_bound is not None:
                verdict = statistics.sequential_verdict(r["passed"], r["runs"], float(until_bound), conf) or \
                    "undecided at the spec's runs"
            rates[ctrl] = _typed(ControllerRate, r, clopper_pearson=tuple(r["clopper_pearson"]), verdict=verdict)
        return CampaignResult(table.to_pandas(), summary, folder if out is not None else None, req, conf, rates)


def _say_errors(summary: dict[str, Any]) -> None:
    """A :class:`runtime.errors.RunsRaisedWarning` per controller whose runs raised (the command
    line's exit status 1)."""
    import warnings

    from runtime.campaign import report

    for line in report.raised_lines(summary, "summary['controllers'][{ctrl!r}]['error_runs'] lists them"):
        warnings.warn(line, RunsRaisedWarning, stacklevel=3)


@contextmanager
def _folder(out: str | Path | None) -> Iterator[Path]:
    """``out`` checked (:func:`runtime.validation.output_dir`: created where missing, and removed
    again while empty if the call is refused), or a temporary folder removed after the call."""
    if out is not None:
        created = validation.missing_folders(out)
        path = validation.output_dir("out", out)
        try:
            yield path
        except (InputError, VehicleError, WorkerStartError, KeyboardInterrupt):  # as the command line's refusals
            validation.remove_if_empty(created)
            raise
        return
    tmp = Path(tempfile.mkdtemp(prefix="hgv-"))
    try:
        yield tmp
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _kept(path: str | None, out: str | Path | None) -> Path | None:
    """A file of the result: its path when ``out`` was given, None when it was in a temporary folder."""
    return Path(path) if out is not None and path is not None else None


@dataclass
class WorstCase:
    """The worst point of a spec's dispersion box (``python -m runtime worst-case``).

    Robustness is a run's smallest normalised criterion margin: negative fails, positive passes.

    Attributes
    ----------
    controller : str
        The controller searched.
    budget, trials : int
        Evaluations per trial, and the trials (seeds).
    worst_robustness : float
        The worst robustness found over the trials.
    replayed_robustness : float
        The robustness of the worst scenario flown again; ``replay_exact`` says if it is the same.
    replay_exact : bool
        Whether the replay gave ``worst_robustness`` bit for bit.
    worst_status : str
        The replayed run's status ("ok" or why it stopped).
    worst_values : dict
        Each dispersed quantity's value at the worst point, as flown (campaign column → value, in
        the column's unit).
    trial_worst_robustness : list of float
        Each trial's worst robustness.
    spread : dict
        ``min``, ``median``, ``max`` of the trials' worst, and ``finite``.
    evaluations_to_first_failure : list of int or None
        Per trial, the evaluations up to the first failing one (None: none failed).
    campaign_worst_robustness : float or None
        The worst run of the campaign that seeded the search (``campaign_dir``), if any.
    scenario : runtime.sim.scenario.Scenario
        The worst point as a scenario (:meth:`fly` flies it again).
    scenario_file : Path or None
        ``worst_case.toml`` in ``out`` (None without ``out``).
    out : Path or None
        The folder of ``worst_case.json``, ``evaluations.csv``, the trials' scenarios and the replay.
    raw : dict
        The ``worst_case.json`` content.

    Examples
    --------
    >>> w = runtime.worst_case("standard", budget=10, workers=1, overrides={"duration_s": 2.0})
    >>> w.scenario.duration, w.fly().metrics["status"] == w.worst_status
    (2.0, True)
    """

    controller: str
    budget: int
    trials: int
    worst_robustness: float
    replayed_robustness: float
    replay_exact: bool
    worst_status: str
    worst_values: dict[str, float]
    trial_worst_robustness: list[float]
    spread: dict[str, Any]
    evaluations_to_first_failure: list[int | None]
    campaign_worst_robustness: float | None
    scenario: scn.Scenario
    scenario_file: Path | None
    out: Path | None
    raw: dict[str, Any] = field(repr=False, default_factory=dict)

    def fly(self, backend: str = "run") -> Flight:
        """Fly the worst scenario again (:func:`fly`)."""
        return fly(self.scenario, backend=backend)


def worst_case(spec: SpecLike, budget: int, trials: int = 1, controller: str = "neso",
               campaign_dir: str | Path | None = None, out: str | Path | None = None, workers: int | None = None,
               scheduler: str | None = None, *, scenario: ScenarioName | None = None,
               overrides: Mapping[str, Any] | None = None) -> WorstCase:
    """The worst point of the spec's dispersion box by optimisation (``python -m runtime worst-case``).

    Parameters
    ----------
    spec : str, Path or CampaignSpec
        The campaign spec whose box, criteria and base scenario are searched.
    budget : int
        Evaluations (runs) per trial, at least 10.
    trials : int
        Trials with different seeds (1 to 100).
    controller : str
        The controller searched (one of the spec's).
    campaign_dir : str or Path, optional
        A campaign folder of this spec whose worst runs start the search (``--campaign``).
    out : str or Path, optional
        A folder for the evaluations, the scenarios and the replay (default: temporary).
    workers, scheduler
        Where the runs fly, as :func:`run_campaign` takes them.
    scenario, overrides
        Another base scenario and changes to it, as :func:`run_campaign` takes them.

    Returns
    -------
    WorstCase
    """
    check_engine(workers, scheduler)
    from runtime.clearance import worst_case as wc

    s = _spec(spec, None, scenario, overrides)
    wc.check_budget(budget, "budget")
    with _folder(out) as folder:
        res = wc.search(s, folder, budget, trials, controller, Path(campaign_dir) if campaign_dir else None,
                        workers, scheduler, validation.ARGUMENTS)
        sc = scn.load(res["scenario"])  # read while the file is there
    return _typed(WorstCase, res, scenario=sc, scenario_file=_kept(res["scenario"], out),
                  out=Path(out) if out is not None else None, raw=res)


@dataclass
class EnvelopeCell:
    """One grid point of the envelope for one controller (a row of ``envelope.csv``).

    Attributes
    ----------
    controller : str
    altitude_m, speed_m_s : float
        The flight condition [m, m/s].
    trim : bool
        Whether a level-glide trim exists there; ``trim_alpha_deg`` its α [deg] (None without).
    trim_alpha_deg : float or None
    no_trim_reason : str or None
        Why there is no trim.
    runs, passed_runs : int
        The runs flown to their end at the point, and those that passed.
    passed : bool or None
        Every run passed (None: none was flown).
    success_rate : float or None
        passed_runs / runs.
    robustness : float or None
        The worst robustness over the point's runs.
    steady_state_error_deg : float or None
        The worst channel's steady-state error [deg], worst over the runs.
    sideslip_peak_deg : float or None
        The sideslip peak [deg], worst over the runs.
    saturated_fraction : float or None
        The worst surface's saturated fraction of the run, worst over the runs.
    raised_runs : int
        Runs that raised, counted in no rate.
    status : str
        The flight's status, or "k/n passed" for a campaign per point.
    clopper_pearson : list of float or None
        With a campaign per point: the two-sided interval of the rate at the envelope's confidence.
    """

    controller: str
    altitude_m: float
    speed_m_s: float
    trim: bool
    trim_alpha_deg: float | None
    no_trim_reason: str | None
    runs: int
    passed_runs: int
    passed: bool | None
    success_rate: float | None
    robustness: float | None
    steady_state_error_deg: float | None
    sideslip_peak_deg: float | None
    saturated_fraction: float | None
    raised_runs: int
    status: str
    clopper_pearson: list[float] | None = None


@dataclass
class Envelope:
    """The maneuver from trim over an altitude × speed grid (``python -m runtime envelope``).

    Attributes
    ----------
    vehicle : str
        The base scenario's vehicle.
    scenario : str
        The base scenario flown at each point.
    overrides : dict
        The changes to it (``set``).
    altitudes_m, speeds_m_s : list of float
        The grid's axes [m, m/s].
    runs_per_point : int
        Runs per point and controller.
    confidence : float
        The confidence of the cells' intervals.
    controllers : list of str
    points, points_with_trim : int
        The grid's points, and those with a level-glide trim.
    pass_region : dict
        Controller → the points where every run passed.
    cells : list of EnvelopeCell
        A cell per point and controller.
    out : Path or None
        The folder of ``envelope.csv``, ``envelope.json``, ``envelope.md`` and the maps.
    raw : dict
        The ``envelope.json`` content.

    Examples
    --------
    >>> e = runtime.envelope(altitude="50000:50000:1", speed="4000:5000:2", workers=1,
    ...                      overrides={"duration_s": 2.0})
    >>> e.points, [c.speed_m_s for c in e.cells if c.controller == "neso"]
    (2, [4000.0, 5000.0])
    """

    vehicle: str
    scenario: str
    overrides: dict[str, Any]
    altitudes_m: list[float]
    speeds_m_s: list[float]
    runs_per_point: int
    confidence: float
    controllers: list[str]
    points: int
    points_with_trim: int
    pass_region: dict[str, int]
    cells: list[EnvelopeCell]
    out: Path | None
    raw: dict[str, Any] = field(repr=False, default_factory=dict)

    def to_pandas(self) -> pd.DataFrame:
        """The cells as a table, a row per cell (the :class:`EnvelopeCell` fields as columns)."""
        import pandas as pd

        return pd.DataFrame([dataclasses.asdict(c) for c in self.cells])


def envelope(spec: SpecLike | None = None, altitude: str = "30000:55000:6", speed: str = "3000:7000:6",
             runs: int = 0, out: str | Path | None = None, workers: int | None = None, scheduler: str | None = None,
             *, scenario: ScenarioName | None = None, overrides: Mapping[str, Any] | None = None,
             confidence: float = CONFIDENCE) -> Envelope:
    """The base scenario's maneuver from the level-glide trim over an altitude × speed grid
    (``python -m runtime envelope``).

    Parameters
    ----------
    spec : str, Path or CampaignSpec, optional
        A campaign spec: its base scenario, criteria and controllers (default: ``standard``'s, no
        dispersions).
    altitude, speed : str
        The grid's axes, ``LO:HI:N`` each [m, m/s].
    runs : int
        A campaign of the spec's first ``runs`` samples per point (0: one flight per point).
    out : str or Path, optional
        A folder for the table, the maps and the report (default: temporary).
    workers, scheduler
        Where the runs fly, as :func:`run_campaign` takes them.
    scenario, overrides
        Another base scenario and changes to it, as :func:`run_campaign` takes them.
    confidence : float
        The confidence of a campaign cell's two-sided interval, 0 < confidence < 1.

    Returns
    -------
    Envelope
    """
    check_engine(workers, scheduler)
    from runtime.clearance import envelope as env

    alt, spd = env.grid(altitude, speed, validation.ARGUMENTS)
    conf = check_level("confidence", confidence)
    s = _spec(spec, None) if spec is not None else None
    if scenario is not None or overrides is not None:
        s = _spec(s if s is not None else env.default_spec(), None, scenario, overrides)
    with _folder(out) as folder:
        res = env.envelope(s, alt, spd, folder, runs, workers, scheduler, validation.ARGUMENTS, conf)
    cells = [_typed(EnvelopeCell, c) for c in res["cells"]]
    return _typed(Envelope, res, overrides=res["set"], cells=cells, out=Path(out) if out is not None else None,
                  raw=res)


@dataclass
class ChannelMargins:
    """The margins of one channel, the loop broken at its actuator (a row of ``margins.csv``).

    Gain margins are factors on the loop gain at the broken actuator and the same in dB (20 log10).

    Attributes
    ----------
    channel : str
        "aileron (x)", "rudder (y)" or "elevator (z)".
    gain_margin, gain_margin_dB : float
        The gain margin closest to 1 (factor, dB; inf: none).
    gain_margin_up, gain_margin_up_dB : float or None
        The smallest destabilising increase (> 1, positive dB).
    gain_margin_down, gain_margin_down_dB : float or None
        The largest destabilising reduction (< 1, negative dB; None: stable down to zero gain).
    phase_margin_deg : float
        The smallest phase margin [deg] (inf: no gain crossover).
    phase_crossover_rad_s, gain_crossover_rad_s : float or None
        Their frequencies [rad/s].
    disk_margin : float
        The balanced disk margin (skew 0).
    disk_gain_margin_dB, disk_phase_margin_deg : float
        Its gain range [dB] and phase [deg].
    enters_exclusion_region : bool
        Whether the Nichols locus enters the ±6 dB / ±45° diamond around (−180°, 0 dB).
    spectral_radius_at_gain_margin : float or None
        The time-domain check: the loop's spectral radius with the gain margin inserted (1 at the margin).
    """

    channel: str
    gain_margin: float
    gain_margin_dB: float
    gain_margin_up: float | None
    gain_margin_up_dB: float | None
    gain_margin_down: float | None
    gain_margin_down_dB: float | None
    phase_margin_deg: float
    phase_crossover_rad_s: float | None
    gain_crossover_rad_s: float | None
    disk_margin: float
    disk_gain_margin_dB: float
    disk_phase_margin_deg: float
    enters_exclusion_region: bool
    spectral_radius_at_gain_margin: float | None


@dataclass
class MarginPoint:
    """The linear margins at one trim point.

    Attributes
    ----------
    point : str
        The point's name.
    altitude_m, speed_m_s : float
        The flight condition [m, m/s].
    trim : bool
        Whether a level-glide trim exists there.
    linearised : bool
        Whether the loop was linearised (False: no trim, or the loop left its model; ``reason``).
    reason : str or None
        Why the point was not linearised.
    trim_alpha_deg : float or None
        The trim α [deg].
    period_s : float or None
        The controller period [s] of the discrete loop.
    states : int or None
        The linearised loop's states.
    spectral_radius : float or None
        The closed loop's spectral radius (< 1: stable).
    stable : bool or None
    residual : float or None
        The largest change of a linearised state over the last period (the quasi-equilibrium's).
    settled : bool or None
        Whether ``residual`` is within the tolerance (else the margins are a moving trajectory's).
    saturated_at_point : bool or None
        Whether a commanded deflection sits at its limit.
    delta_cmd_deg : list of float or None
        The commanded deflections at the point [deg].
    channels : list of ChannelMargins
        The margins per channel (empty when not linearised).
    """

    point: str
    altitude_m: float
    speed_m_s: float
    trim: bool
    linearised: bool
    reason: str | None = None
    trim_alpha_deg: float | None = None
    period_s: float | None = None
    states: int | None = None
    spectral_radius: float | None = None
    stable: bool | None = None
    residual: float | None = None
    settled: bool | None = None
    saturated_at_point: bool | None = None
    delta_cmd_deg: list[float] | None = None
    channels: list[ChannelMargins] = field(default_factory=list)


@dataclass
class Margins:
    """Linear margins, the loop broken at each actuator (``python -m runtime margins``).

    Attributes
    ----------
    controller : str
    base_scenario : str
        The scenario whose loop, gains, vehicle and disturbance are used.
    overrides : dict
        The changes to it (``set``).
    settle_s : float
        How long the trim was held before the linearisation [s].
    exclusion_gain_dB, exclusion_phase_deg : float
        The Nichols exclusion region's half-widths [dB, deg].
    points : list of MarginPoint
    out : Path or None
        The folder of ``margins.csv``, ``margins.json``, ``margins.md`` and the Nichols plots.
    raw : dict
        The ``margins.json`` content.

    Examples
    --------
    >>> m = runtime.margins(altitude="50000:50000:1", speed="5000:5000:1")
    >>> p = m.points[0]
    >>> p.stable, [c.channel for c in p.channels]
    (True, ['aileron (x)', 'rudder (y)', 'elevator (z)'])
    """

    controller: str
    base_scenario: str
    overrides: dict[str, Any]
    settle_s: float
    exclusion_gain_dB: float
    exclusion_phase_deg: float
    points: list[MarginPoint]
    out: Path | None
    raw: dict[str, Any] = field(repr=False, default_factory=dict)


def margins(altitude: str | None = None, speed: str | None = None, scenario: ScenarioName = "nominal",
            controller: str = "neso", out: str | Path | None = None, nichols: bool = False, *,
            overrides: Mapping[str, Any] | None = None) -> Margins:
    """Linear margins with the loop broken at each actuator (``python -m runtime margins``), at the
    paper's two flight conditions or over an altitude × speed grid.

    Parameters
    ----------
    altitude, speed : str, optional
        A grid's axes, ``LO:HI:N`` each [m, m/s]; both or neither (the paper's two points).
    scenario : str or Path
        The scenario whose loop, gains, vehicle and disturbance are used.
    controller : str
        "neso" or "backstepping".
    out : str or Path, optional
        A folder for the table, the report and the Nichols plots (default: temporary, no plots).
    nichols : bool
        Nichols plots for every grid point too (the paper's two points always get them, with ``out``).
    overrides : mapping, optional
        Changes to the scenario (a changed vehicle: ``{"plant.control_scale_x": 0.6}``, in the
        scenario file's units): the loop is linearised as changed.

    Returns
    -------
    Margins
    """
    from runtime.clearance import margins as mg

    if controller not in scn.CONTROLLERS:
        raise InputError(f"controller must be one of {list(scn.CONTROLLERS)}, got {controller!r}")
    if not isinstance(nichols, bool):
        raise InputError(f"nichols must be True or False, got {nichols!r}")
    validation.name_or_path("scenario", scenario)
    points = mg.points_of(altitude, speed, flag="")
    with _folder(out) as folder:
        res = mg.margins_table(points, folder, scenario, controller, nichols=out is not None and (
            altitude is None or nichols), overrides=_overrides(overrides) or None, overrides_name="overrides")
    pts = [_typed(MarginPoint, p, reason=p.get("reason"),
                  channels=[_typed(ChannelMargins, c) for c in p.get("channels", [])]) for p in res["points"]]
    ex = res["exclusion_region"]
    return _typed(Margins, res, overrides=res["set"], exclusion_gain_dB=ex["gain_dB"],
                  exclusion_phase_deg=ex["phase_deg"], points=pts, out=Path(out) if out is not None else None,
                  raw=res)


@dataclass
class TuningScore:
    """A candidate's runs as a campaign counts them.

    Attributes
    ----------
    passed, runs : int
        The passes and the runs flown to their end.
    raised : int
        The runs that raised, counted in no rate.
    rate : float or None
        passed / runs.
    lower_bound : float
        The one-sided Clopper-Pearson lower bound at the confidence (the score).
    meets_requirement : bool
        Whether ``lower_bound`` reaches the requirement.
    median_robustness : float or None
        The tie-break: the median robustness.
    """

    passed: int
    runs: int
    raised: int
    rate: float | None
    lower_bound: float
    meets_requirement: bool
    median_robustness: float | None


@dataclass
class Tuning:
    """A tuning of controller parameters for a campaign's success (``python -m runtime tune``).

    Attributes
    ----------
    controller : str
    runs : int
        Runs per candidate.
    candidates : int
        The candidates tried, the parameters in use (0) included.
    requirement, confidence : float
        The requirement the scores are judged against and the bounds' confidence.
    tunables : list of dict
        Each tuned key with its box (``key``, ``lo``, ``hi``, ``integer``), in the key's unit.
    in_use, tuned : dict
        Key → the value in use, and the tuned value (in the key's unit).
    best_candidate : int
        The training's best candidate.
    training_in_use, training_tuned : TuningScore
        The scores on the training samples.
    held_out_seed : int
        The held-out samples' root seed.
    held_out_in_use, held_out_tuned : TuningScore
        The scores on the held-out samples.
    improved_held_out : bool
        Whether the held-out lower bound improved.
    scenario : runtime.sim.scenario.Scenario
        The tuned configuration (``tuned.toml``).
    scenario_file : Path or None
        ``tuned.toml`` in ``out``.
    out : Path or None
    raw : dict
        The ``tune.json`` content.

    Examples
    --------
    >>> t = runtime.tune("standard", candidates=2, runs=2, workers=1, overrides={"duration_s": 2.0})
    >>> t.candidates, t.training_in_use.runs, t.requirement
    (2, 2, 0.9973)
    """

    controller: str
    runs: int
    candidates: int
    requirement: float
    confidence: float
    tunables: list[dict[str, Any]]
    in_use: dict[str, float]
    tuned: dict[str, float]
    best_candidate: int
    training_in_use: TuningScore
    training_tuned: TuningScore
    held_out_seed: int
    held_out_in_use: TuningScore
    held_out_tuned: TuningScore
    improved_held_out: bool
    scenario: scn.Scenario
    scenario_file: Path | None
    out: Path | None
    raw: dict[str, Any] = field(repr=False, default_factory=dict)


def tune(spec: SpecLike, candidates: int = 12, runs: int | None = None, controller: str = "neso",
         out: str | Path | None = None, workers: int | None = None, scheduler: str | None = None,
         parameters: str = "open", *, scenario: ScenarioName | None = None,
         overrides: Mapping[str, Any] | None = None, requirement: float = REQUIREMENT,
         confidence: float = CONFIDENCE) -> Tuning:
    """Tune a set of controller parameters on the spec's campaign and check them on held-out
    samples (``python -m runtime tune``).

    Parameters
    ----------
    spec : str, Path or CampaignSpec
        The campaign the candidates fly.
    candidates : int
        Parameter sets tried, the one in use included (2 to 10,000).
    runs : int, optional
        Runs per candidate (default: the spec's).
    controller : str
        The controller tuned (one of the spec's).
    out : str or Path, optional
        A folder for ``tuned.toml``, ``tune.json``, ``tune.md`` and ``candidates.csv``.
    workers, scheduler
        Where the runs fly, as :func:`run_campaign` takes them.
    parameters : str
        "open" (N, h0, r_β), "shaping" (every command-shaping parameter), "governor" (the
        authority-aware command filter's) or "governed" (both).
    scenario, overrides
        Another base scenario and changes to it, as :func:`run_campaign` takes them.
    requirement, confidence : float
        The success rate judged and the confidence of the scores' bounds (0 < each < 1).

    Returns
    -------
    Tuning
    """
    check_engine(workers, scheduler)
    from runtime.clearance import tune as tn

    s = _spec(spec, None, scenario, overrides)
    tn.check_candidates(candidates, "candidates")
    tunables = tn.tunable_set(parameters, "parameters")
    req, conf = check_level("requirement", requirement), check_level("confidence", confidence)
    with _folder(out) as folder:
        res = tn.tune(s, folder, candidates, runs, controller, workers, scheduler, tunables, validation.ARGUMENTS,
                      req, conf)
        sc = scn.load(res["scenario"])
    tr, ho = res["training"], res["held_out"]
    return _typed(Tuning, res, requirement=req, confidence=conf, training_in_use=_typed(TuningScore, tr["in_use"]),
                  training_tuned=_typed(TuningScore, tr["tuned"]), held_out_seed=ho["seed"],
                  held_out_in_use=_typed(TuningScore, ho["in_use"]), held_out_tuned=_typed(TuningScore, ho["tuned"]),
                  scenario=sc, scenario_file=_kept(res["scenario"], out), out=Path(out) if out is not None else None,
                  raw=res)


@dataclass
class Variant:
    """One configuration's campaign on the shared samples, and its tracking cost.

    Attributes
    ----------
    variant : str
        Its name (the scenario file's stem; its campaign folder under ``out``).
    scenario : str
        The scenario (a name or a file).
    passed, runs, raised : int
        Passes, runs flown to their end, runs that raised (in no rate).
    rate : float
        passed / runs.
    lower_bound : float
        The one-sided Clopper-Pearson lower bound at the confidence.
    meets_requirement : bool
        Whether ``lower_bound`` reaches the requirement.
    failures_by_criterion : dict
        Criterion → failed runs.
    nominal : dict
        The tracking cost in the variant's undispersed manoeuvre: ``status`` and the metrics
        ``bank_rise_time_s``, ``bank_settling_time_s``, ``alpha_rise_time_s``,
        ``alpha_settling_time_s`` [s], ``sideslip_peak_deg``, ``max_deflection_deg`` (per surface) [deg].
    """

    variant: str
    scenario: str
    passed: int
    runs: int
    raised: int
    rate: float
    lower_bound: float
    meets_requirement: bool
    failures_by_criterion: dict[str, int]
    nominal: dict[str, Any]


@dataclass
class Variants:
    """Controller configurations side by side on the same samples (``python -m runtime variants``).

    Attributes
    ----------
    controller : str
    runs : int
        Runs per variant.
    seed : int
        The root seed of the shared samples.
    overrides : dict
        The changes every variant flies (``set``).
    requirement, confidence : float
        The success rate judged and the bounds' confidence.
    variants : list of Variant
    out : Path or None
        The folder of ``variants.json``, ``variants.md`` and a campaign folder per variant.
    raw : dict
        The ``variants.json`` content.

    Examples
    --------
    >>> v = runtime.variants(["nominal", "cleared"], runs=2, workers=1, overrides={"duration_s": 2.0})
    >>> [(x.variant, x.runs) for x in v.variants], v.confidence
    ([('nominal', 2), ('cleared', 2)], 0.9)
    """

    controller: str
    runs: int
    seed: int
    overrides: dict[str, Any]
    requirement: float
    confidence: float
    variants: list[Variant]
    out: Path | None
    raw: dict[str, Any] = field(repr=False, default_factory=dict)


def variants(scenarios: list[str], spec: SpecLike = "standard", runs: int | None = None, seed: int | None = None,
             controller: str = "neso", out: str | Path | None = None, workers: int | None = None,
             scheduler: str | None = None, *, overrides: Mapping[str, Any] | None = None,
             requirement: float = REQUIREMENT, confidence: float = CONFIDENCE) -> Variants:
    """Controller configurations (scenarios) side by side on the same samples of the spec's campaign,
    with their tracking cost (``python -m runtime variants``).

    Parameters
    ----------
    scenarios : list of str
        At least two variants: shipped scenarios (``nominal``, ``cleared``, ``governed``) or files
        with distinct names (``--scenario``, repeated).
    spec : str, Path or CampaignSpec
        The campaign every variant flies.
    runs : int, optional
        Runs per variant (default: the spec's).
    seed : int, optional
        Another root seed: samples no variant was chosen on.
    controller : str
        The controller flown (one of the spec's).
    out : str or Path, optional
        A folder for the comparison and each variant's campaign (default: temporary).
    workers, scheduler
        Where the runs fly, as :func:`run_campaign` takes them.
    overrides : mapping, optional
        Changes every variant flies (a vehicle that differs from theirs).
    requirement, confidence : float
        The success rate judged and the confidence of the bounds (0 < each < 1).

    Returns
    -------
    Variants
    """
    check_engine(workers, scheduler)
    from runtime.clearance import variants as vr

    s = _spec(spec, runs, None, overrides, seed)
    vr.check_variants(scenarios, "scenarios")
    req, conf = check_level("requirement", requirement), check_level("confidence", confidence)
    with _folder(out) as folder:
        res = vr.compare(s, list(scenarios), folder, controller, workers, scheduler, validation.ARGUMENTS, req, conf)
    return _typed(Variants, res, overrides=res["set"], requirement=req, confidence=conf,
                  variants=[_typed(Variant, r) for r in res["variants"]], out=Path(out) if out is not None else None,
                  raw=res)


@dataclass
class RareEventRepeat:
    """One repeat of the subset simulation.

    Attributes
    ----------
    seed : int
        Its OpenTURNS seed.
    reached : bool
        Whether it reached the failure domain.
    probability : float or None
        Its estimate of the failure probability (None: not reached).
    below : float or None
        Not reached: the probability is below this.
    cov : float or None
        OpenTURNS' coefficient of variation of the estimate (None: undefined).
    evaluations : int
        Runs flown.
    thresholds : list of float
        The levels' robustness thresholds.
    failures_found : int
        Failure samples found.
    cliff_from : float or None
        The robustness of the last level before a fall straight to departures (a cliff), if any.
    """

    seed: int
    reached: bool
    probability: float | None
    below: float | None
    cov: float | None
    evaluations: int
    thresholds: list[float]
    failures_found: int
    cliff_from: float | None


@dataclass
class RareEvent:
    """A controller's failure probability by subset simulation (``python -m runtime rare-event``):
    an estimate with its spread over the repeats, not a bound (the requirement's evidence is a
    campaign's Clopper-Pearson bound, :func:`run_campaign`).

    Attributes
    ----------
    controller : str
    n_per_level : int
        Samples per level.
    p0 : float
        The conditional probability of a level.
    repeats, reached, not_reached : int
        The repeats, and those that reached the failure domain or did not.
    probability : float or None
        The mean estimate when every repeat reached it (else None).
    cov_over_repeats : float or None
        The estimates' coefficient of variation over the repeats.
    probability_reached : float or None
        The mean of the repeats that reached it, when some did not.
    below : float or None
        When none reached it: the probability is below this.
    monte_carlo_runs_for_the_same_cov : float or None
        Plain Monte Carlo's runs for the same coefficient of variation.
    graded : bool
        False when a repeat fell from a level straight to departures (``warning`` says so).
    warning : str or None
    undefined : dict
        Each undefined value's name → why.
    evaluations : int
        Runs flown over all repeats.
    raised_evaluations : int
        Evaluations that raised (taken as no failure: the estimate may be low).
    runs : list of RareEventRepeat
    failures : list of runtime.sim.scenario.Scenario
        The distinct failure samples exported (at most 10), as scenarios to fly.
    failures_distinct : int
        Distinct failure samples found.
    failure_files : list of Path
        Their files under ``out/failures`` (empty without ``out``).
    out : Path or None
    raw : dict
        The ``rare_event.json`` content (with the failure samples' scenario documents).

    Examples
    --------
    >>> r = runtime.rare_event("standard", per_level=100, repeats=1, workers=1)
    >>> r.reached, r.runs[0].evaluations, 0.0 < r.probability < 0.5, r.probability_reached is None
    (1, 200, True, True)
    """

    controller: str
    n_per_level: int
    p0: float
    repeats: int
    reached: int
    not_reached: int
    graded: bool
    undefined: dict[str, str]
    evaluations: int
    raised_evaluations: int
    runs: list[RareEventRepeat]
    failures: list[scn.Scenario]
    failures_distinct: int
    failure_files: list[Path]
    out: Path | None
    probability: float | None = None
    cov_over_repeats: float | None = None
    probability_reached: float | None = None
    below: float | None = None
    monte_carlo_runs_for_the_same_cov: float | None = None
    warning: str | None = None
    raw: dict[str, Any] = field(repr=False, default_factory=dict)


def rare_event(spec: SpecLike, controller: str = "neso", per_level: int = 1000, p0: float = 0.1, repeats: int = 3,
               out: str | Path | None = None, workers: int | None = None, scheduler: str | None = None, *,
               scenario: ScenarioName | None = None, overrides: Mapping[str, Any] | None = None) -> RareEvent:
    """The controller's failure probability under the spec's dispersions by subset simulation
    (``python -m runtime rare-event``): an estimate with its spread over ``repeats``, not a bound,
    so it takes no requirement.

    Parameters
    ----------
    spec : str, Path or CampaignSpec
        The campaign spec whose dispersions are the inputs.
    controller : str
        The controller (one of the spec's).
    per_level : int
        Samples per level (100 to 1,000,000).
    p0 : float
        The conditional probability of a level, 0 < p0 <= 0.5.
    repeats : int
        Independent repeats, for the spread (1 to 100).
    out : str or Path, optional
        A folder for ``rare_event.json``, ``rare_event.md`` and ``failures/`` (default: nothing written).
    workers, scheduler
        Where the runs fly, as :func:`run_campaign` takes them.
    scenario, overrides
        Another base scenario and changes to it, as :func:`run_campaign` takes them.

    Returns
    -------
    RareEvent
    """
    check_engine(workers, scheduler)
    from runtime.clearance import rare_event as re_

    s = _spec(spec, None, scenario, overrides)
    re_.check(per_level, p0, repeats, validation.ARGUMENTS)
    if out is None:  # nothing written: the failure samples are in the result as scenario documents
        res = re_.rare_event(s, None, controller, per_level, p0, repeats, workers, scheduler, validation.ARGUMENTS)
    else:
        with _folder(out) as folder:
            res = re_.rare_event(s, folder, controller, per_level, p0, repeats, workers, scheduler,
                                 validation.ARGUMENTS)
    failures = [scn.parse(d, f"failure sample {k}") for k, d in enumerate(res["failure_documents"])]
    files = [Path(out) / "failures" / n for n in res.get("failure_scenarios", [])] if out is not None else []
    return _typed(RareEvent, res, runs=[_typed(RareEventRepeat, r) for r in res["runs"]], failures=failures,
                  failure_files=files, out=Path(out) if out is not None else None, raw=res)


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


@dataclass
class RateSweep:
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
        The folder of ``rate_sweep.json``, ``rate_sweep.md``, ``rate_sweep.png`` and a campaign per duration.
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


def rate_sweep(spec: SpecLike, params: Mapping[str, float], durations: Sequence[float] = (20.0, 10.0, 5.0, 2.0, 1.0),
               start: float = 5.0, runs: int | None = None, out: str | Path | None = None,
               workers: int | None = None, scheduler: str | None = None, *,
               overrides: Mapping[str, Any] | None = None, requirement: float = REQUIREMENT,
               confidence: float = CONFIDENCE) -> RateSweep:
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

    Returns
    -------
    RateSweep
    """
    check_engine(workers, scheduler)
    from runtime.campaign import rate_sweep as rs

    s = _spec(spec, runs, None, overrides)
    targets = rs.check_targets(params, "params")
    req, conf = check_level("requirement", requirement), check_level("confidence", confidence)
    rs.check_sweep(s, list(durations) if isinstance(durations, (list, tuple)) else durations,  # type: ignore[arg-type]
                   start, validation.ARGUMENTS)
    with _folder(out) as folder:
        res = rs.sweep(s, targets, list(durations), start, folder, workers, scheduler, None, req, conf,
                       validation.ARGUMENTS)
    return _typed(RateSweep, res, overrides=res["set"], requirement=req, confidence=conf,
                  rows=[_typed(RateSweepRow, r) for r in res["rows"]], out=Path(out) if out is not None else None,
                  raw=res)


def atmosphere(altitude: float) -> Atmosphere:
    """US76 at one altitude (``python -m runtime atmosphere``), from the generated C.

    Parameters
    ----------
    altitude : float
        The geometric altitude [m], inside the model (0 to 86 km).

    Returns
    -------
    Atmosphere

    Examples
    --------
    >>> a = runtime.atmosphere(0.0)
    >>> round(a.pressure_Pa), round(a.temperature_K, 2)
    (101325, 288.15)
    """
    from runtime.analysis_files import atmosphere as at

    return at(altitude, "altitude")


def trim(altitude: float, speed: float, vehicle: str = "b1") -> Trim:
    """The level-glide trim at one flight condition (``python -m runtime trim``): θ̇ = 0 at θ = 0,
    zero pitch moment.

    Parameters
    ----------
    altitude : float
        The altitude [m].
    speed : float
        The speed [m/s], > 0.
    vehicle : str
        A shipped vehicle (``b1``) or a vehicle file.

    Returns
    -------
    runtime.sim.trim.Trim
        Its fields in SI and radians; ``as_dict()`` in the command's units (degrees where a key says so).

    Examples
    --------
    >>> t = runtime.trim(50000.0, 5000.0)
    >>> t.altitude, t.speed, 0.0 < t.alpha < 0.5
    (50000.0, 5000.0, True)
    """
    from model.vehicle import load_vehicle
    from runtime.sim.trim import level_glide

    return level_glide(load_vehicle(validation.name_or_path("vehicle", vehicle)),
                       validation.finite("altitude", altitude), validation.finite("speed", speed))


@dataclass
class OpenLoop:
    """An open-loop plant run (``python -m runtime plant``).

    Attributes
    ----------
    result : runtime.sim.open_loop_run.Result
        The samples: time [s], state (SI and rad), deflections [rad], the plant's outputs.
    status : str
        "ok" or why the run stopped.
    stopped_at_s : float or None
        When it stopped [s].
    vehicle, backend : str
        The vehicle and the plant's backend ("c" or "casadi").
    samples : int
    final_time_s : float
        The last sample's time [s].
    final_state : dict
        The last sample's state (the CSV's state columns, units in the names).
    files : list of Path
        ``timeseries.csv`` and ``open_loop.png`` in ``out`` (empty without ``out``).
    out : Path or None
        The folder of those and ``summary.json``.

    Examples
    --------
    >>> ol = runtime.plant(duration=1.0, disturbance=(0.0, 0.0, 100.0))
    >>> ol.status, ol.samples, ol.final_time_s
    ('ok', 51, 1.0)
    """

    result: OpenLoopResult
    status: str
    stopped_at_s: float | None
    vehicle: str
    backend: str
    samples: int
    final_time_s: float
    final_state: dict[str, float]
    files: list[Path]
    out: Path | None

    def to_pandas(self) -> pd.DataFrame:
        """The time series as a table (the ``timeseries.csv`` columns, units in the names)."""
        import pandas as pd

        from runtime.sim.timeseries_csv import result_columns

        return pd.DataFrame(result_columns(self.result))


def plant(out: str | Path | None = None, vehicle: str = "b1", backend: str = "auto", start: str = "trim",
          altitude: float | None = None, speed: float | None = None, initial: Mapping[str, float] | None = None,
          deflections: Sequence[tuple[float, Sequence[float]]] = (), about_trim: bool = False,
          disturbance: Sequence[float] | None = None, params: Mapping[str, float] | None = None,
          duration: float = 20.0, dt: float = 0.02, substeps: int = 1) -> OpenLoop:
    """An open-loop run of the plant (``python -m runtime plant``).

    Parameters
    ----------
    out : str or Path, optional
        A folder for ``timeseries.csv``, ``open_loop.png`` and ``summary.json`` (default: none written).
    vehicle : str
        A shipped vehicle (``b1``) or a vehicle file.
    backend : str
        "auto" (the generated C when it was generated for the vehicle), "c" or "casadi".
    start : str
        "trim" (the level-glide trim at ``altitude``/``speed``) or "table2" (the paper's Table 2 state).
    altitude, speed : float, optional
        The initial H [m] and V [m/s] (default 50,000 m, 5,000 m/s).
    initial : mapping, optional
        Initial states set (``--set``): a state name in SI and radians, or ``NAME_deg`` in degrees
        (``{"gammaV_deg": 10.0, "wx1": 0.1}``).
    deflections : sequence
        (t [s], (dx, dy, dz) [deg]) each (``--deflection T:DX,DY,DZ``): the deflections from t on
        (default: the trim deflection throughout).
    about_trim : bool
        ``deflections`` are added to the trim deflection (needs ``start="trim"``).
    disturbance : sequence of 3 floats, optional
        A constant disturbance moment Md [N·m].
    params : mapping, optional
        Plant parameters (``--param NAME=VALUE``; :data:`model.layout.PLANT_PARAM`).
    duration, dt : float
        The run's length and sample period [s].
    substeps : int
        RK4 steps per sample.

    Returns
    -------
    OpenLoop
    """
    from runtime.analysis_files import open_loop

    if out is not None:
        folder: Path | None = validation.output_dir("out", out)
    else:
        folder = None
    res, summary = open_loop(folder, vehicle, backend, start, altitude, speed, initial, deflections, about_trim,
                             disturbance, params, duration, dt, substeps, validation.ARGUMENTS)
    return _typed(OpenLoop, summary, result=res, files=[Path(p) for p in summary["files"]], out=folder)


@dataclass
class Comparison:
    """The paper's three cases beside this reproduction (``python -m runtime compare``).

    Attributes
    ----------
    metrics : dict
        Scenario ("nominal", "backstepping", "low-fast") → its ``metrics.json`` content.
    report : str
        ``report.md``'s text (the paper's numbers beside ours, with the reasons where they differ).
    report_file : Path or None
        ``report.md`` in ``out`` (None without ``out``).
    out : Path or None
        The folder of the report, the figures and each run's files.
    """

    metrics: dict[str, dict[str, Any]]
    report: str
    report_file: Path | None
    out: Path | None


def compare(out: str | Path | None = None) -> Comparison:
    """Fly the paper's three scenarios and compare them with its numbers (``python -m runtime compare``).

    Parameters
    ----------
    out : str or Path, optional
        A folder for ``report.md``, ``metrics.json``, the figures and each run's files (default: temporary).

    Returns
    -------
    Comparison

    Examples
    --------
    Three 30 s flights and 25 figures, about 13 s on one core (the command line's ``compare`` test
    flies it):

    >>> c = runtime.compare()  # doctest: +SKIP
    >>> sorted(c.metrics), c.report.startswith("# The paper's Section 4")  # doctest: +SKIP
    (['backstepping', 'low-fast', 'nominal'], True)
    """
    import json

    from runtime.paper.compare import METRICS_FILE
    from runtime.paper.compare import compare as cmp

    with _folder(out) as folder:
        path = cmp(folder)
        metrics = json.loads((folder / METRICS_FILE).read_text())
        text = path.read_text()
    return Comparison(metrics, text, path if out is not None else None, Path(out) if out is not None else None)


@dataclass
class Realisation:
    """Each discrete realisation of the controller against the continuous-time reference
    (``python -m runtime realisation``).

    Attributes
    ----------
    scenario : str
        The scenario's name.
    rows : list of dict
        Per period (``period_s`` [s]): the reference's RK4 sub-steps and its own error
        (``reference_self``), and per realisation its ``status`` and largest ``attitude_deg`` and
        ``deflection_deg`` differences to the reference [deg].
    orders : dict
        Realisation → the observed orders of convergence between consecutive periods.
    table : str
        The plain-text table the command prints (``realisation.txt``).
    ok : bool
        Whether the default realisation flew at every period (the command's exit status 0).
    out : Path or None
        The folder of ``realisation.json`` and ``realisation.txt``.

    Examples
    --------
    >>> r = runtime.realisation(runtime.load_scenario("nominal", {"duration_s": 0.4}), periods=[0.02, 0.01])
    >>> [row["period_s"] for row in r.rows], r.ok
    ([0.02, 0.01], True)
    """

    scenario: str
    rows: list[dict[str, Any]]
    orders: dict[str, Any]
    table: str
    ok: bool
    out: Path | None


def realisation(scenario: str | Path | scn.Scenario = "nominal", periods: Sequence[float] | None = None,
                out: str | Path | None = None) -> Realisation:
    """The realisation study (``python -m runtime realisation``).

    Parameters
    ----------
    scenario : str, Path or runtime.sim.scenario.Scenario
        The scenario flown (a name, a file, or a checked Scenario).
    periods : sequence of float, optional
        Controller periods [s] (``--period``, repeated; default 0.02, 0.01, 0.005).
    out : str or Path, optional
        A folder for ``realisation.json`` and ``realisation.txt`` (default: none written).

    Returns
    -------
    Realisation
    """
    from model.interface import FORMS
    from runtime.analysis_files import realisation as study

    folder = validation.output_dir("out", out) if out is not None else None
    res, text = study(scenario, periods, folder, validation.ARGUMENTS)
    ok = all(row[FORMS[0]]["status"] == "ok" for row in res["rows"])
    return Realisation(res["scenario"], res["rows"], res["orders"], text, ok, folder)


def design_neso(beta1: float, beta2: float, dv: float | None = None, a: float | None = None,
                delta: float | None = None) -> Design:
    """Theorem 1's NESO design (Remark 1) or, for an existing design, what the theorem guarantees
    (``python -m runtime design-neso``).

    Parameters
    ----------
    beta1, beta2 : float
        The observer gains β1 [1/s] and β2 [1/s²].
    dv : float, optional
        The bound of abs(ḋ), the disturbance's rate: with it alone, Remark 1's design (the optimal a*, δ).
    a : float, optional
        fal's exponent of an existing design, 0 < a < 1 (with ``delta``; with ``dv`` too, the
        guarantee at that dv, else the dv that makes ``a`` optimal).
    delta : float, optional
        fal's linear-zone width (default in design mode: Remark 1's).

    Returns
    -------
    runtime.stability.design.Design

    Raises
    ------
    runtime.stability.design.Eq9Error
        Condition (9) fails (an :class:`~runtime.errors.InputError` with its ``detail``).

    Examples
    --------
    >>> d = runtime.design_neso(30.0, 50.0, dv=0.0871)
    >>> d.mode, d.eq9, 0.0 < d.a < 1.0, d.r0 == max(d.p1, d.p2, d.p3)
    ('design', True, True, True)
    """
    from runtime.stability.design import from_settings

    return from_settings(beta1, beta2, dv, a, delta, validation.ARGUMENTS)


@dataclass
class VerifiedGroup:
    """One NESO group's Theorem 1 check.

    Attributes
    ----------
    name : str
    beta1, beta2 : float
        The gains.
    dv, a, delta : float or None
        The design's disturbance-rate bound, exponent and linear-zone width.
    r0 : float or None
        The radius checked (the theorem's, just above it, or the claimed one).
    eq9 : bool
        Whether condition (9) holds (False: the regions were not checked).
    eq11 : bool or None
    verdict : str
        "holds", "fails" or "not applicable", over every region.
    regions : dict
        Region ("G1" ... "G4") → its ``verdict``, ``sup`` of dV/dt and its cases.
    errors : list of str
        Disagreements between the two engines (none expected).
    statement : str
        The check in one sentence.
    """

    name: str
    beta1: float
    beta2: float
    dv: float | None
    a: float | None
    delta: float | None
    r0: float | None
    eq9: bool
    eq11: bool | None
    verdict: str
    regions: dict[str, Any]
    errors: list[str]
    statement: str


@dataclass
class Verification:
    """Theorem 1's Lyapunov conditions in the regions G1..G4 (``python -m runtime verify``).

    Attributes
    ----------
    groups : list of VerifiedGroup
    holds : bool
        Every region of every group holds and the engines agree (the command's exit status 0).
    report : Path or None
        The folder of ``verify.json``, ``verify.md`` and the figures.
    raw : dict
        The ``verify.json`` content.

    Examples
    --------
    >>> v = runtime.verify(beta1=30.0, beta2=50.0, a=0.75, delta=1.5e-4, simulate=False)
    >>> v.holds, [g.verdict for g in v.groups]
    (True, ['holds'])
    """

    groups: list[VerifiedGroup]
    holds: bool
    report: Path | None
    raw: dict[str, Any] = field(repr=False, default_factory=dict)


def verify(paper: bool = False, beta1: float | None = None, beta2: float | None = None, dv: float | None = None,
           a: float | None = None, delta: float | None = None, r0: float | None = None, simulate: bool = True,
           report: str | Path | None = None) -> Verification:
    """Check Theorem 1's region conditions (``python -m runtime verify``).

    Parameters
    ----------
    paper : bool
        The paper's two NESO groups (then no ``beta1``/``beta2``).
    beta1, beta2 : float, optional
        A group's gains, with ``dv`` (a design) or ``a`` and ``delta`` (an existing design).
    dv, a, delta : float, optional
        As :func:`design_neso` takes them.
    r0 : float, optional
        A claimed radius, checked instead of the theorem's.
    simulate : bool
        The dynamic cross-check of G0 (``--no-simulate`` is ``simulate=False``).
    report : str or Path, optional
        A folder for ``verify.json``, ``verify.md``, ``regions.png`` and ``design.png``.

    Returns
    -------
    Verification
    """
    from runtime.analysis_files import verify as check
    from runtime.stability import report as vf

    if not isinstance(paper, bool) or not isinstance(simulate, bool):
        raise InputError(f"paper and simulate must be True or False, got {paper!r}, {simulate!r}")
    specs = vf.group_specs(paper, beta1, beta2, dv, a, delta, r0, validation.ARGUMENTS)
    folder = validation.output_dir("report", report) if report is not None else None
    res = check(specs, simulate, folder)
    groups = [_typed(VerifiedGroup, g) for g in res["groups"]]
    return Verification(groups, vf.exit_status(res) == 0, folder, res)
