"""Where and how often a spec's dispersions fail: the worst point by optimisation (:func:`worst_case`,
:class:`WorstCase`) and the failure probability by subset simulation (:func:`rare_event`,
:class:`RareEvent`, :class:`RareEventRepeat`)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from runtime import validation
from runtime.api._common import ScenarioName, SpecLike, _figures, _folder, _kept, _numbers, _spec, _typed
from runtime.api.flights import Flight, fly
from runtime.campaign.engine import check_engine
from runtime.display import Shown, number
from runtime.figure_format import writing_as
from runtime.sim import scenario as scn

if TYPE_CHECKING:
    from matplotlib.figure import Figure


@dataclass(repr=False)
class WorstCase(Shown):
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
    nominal : runtime.sim.scenario.Scenario or None
        The spec's undispersed flight (its base scenario with its changes and fixed dispersions),
        which :meth:`plot` flies beside the worst.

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
    nominal: scn.Scenario | None = field(repr=False, default=None)

    def fly(self, backend: str = "run") -> Flight:
        """Fly the worst scenario again (:func:`fly`)."""
        return fly(self.scenario, backend=backend)

    def _summary(self) -> tuple[str, list[tuple[str, str]]]:
        spread = self.spread
        rows = [("replayed", f"robustness {number(self.replayed_robustness)} "
                             f"({'bit for bit' if self.replay_exact else 'NOT the same'}), status {self.worst_status}"),
                ("trials' worst", f"min {number(spread.get('min'))}, median {number(spread.get('median'))}, "
                                  f"max {number(spread.get('max'))}")]
        rows += [(k, number(v)) for k, v in self.worst_values.items()]
        return (f"{self.controller}: worst robustness {number(self.worst_robustness)} in {self.trials} trial(s) "
                f"of {self.budget} evaluations", rows)

    def plot(self) -> Figure:
        """The worst point flown beside the spec's undispersed flight (:meth:`Flight.plot` of both,
        overlaid): attitude against command and reference, deflections against their limits."""
        from runtime.errors import InputError

        if self.nominal is None:
            raise InputError("this WorstCase has no nominal scenario to fly beside the worst (runtime.worst_case "
                             "gives it one)")
        nominal = fly(self.nominal, controller=self.controller)
        worst = self.fly()
        return worst.plot(on=nominal.plot(label=f"undispersed: {nominal.label()}"),
                          label=f"worst case: robustness {number(self.replayed_robustness)}")


def worst_case(spec: SpecLike, budget: int, trials: int = 1, controller: str = "neso",
               campaign_dir: str | Path | None = None, out: str | Path | None = None, workers: int | None = None,
               scheduler: str | None = None, *, scenario: ScenarioName | None = None,
               overrides: Mapping[str, Any] | None = None, figure_format: str = "png",
               dpi: int | None = None) -> WorstCase:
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
    figure_format : str
        The worst run's figures' format (``worst_case_run/``): "png", "svg" or "pdf" (``--format``; the files' suffix).
    dpi : int, optional
        Their resolution in dots per inch, 1 to 1200 (``--dpi``; default: each figure's own, 100).

    Returns
    -------
    WorstCase
    """
    budget, trials, workers, overrides = _numbers(budget, trials, workers, overrides)
    check_engine(workers, scheduler)
    from runtime.clearance import worst_case as wc

    s = _spec(spec, None, scenario, overrides)
    wc.check_budget(budget, "budget")
    seeds = None if campaign_dir is None else validation.given_path("campaign_dir", campaign_dir, "a campaign folder")
    choice = _figures(figure_format, dpi)
    with _folder(out, "worst-case") as folder, writing_as(choice):
        res = wc.search(s, folder, budget, trials, controller, seeds, workers, scheduler, validation.ARGUMENTS,
                        replay_files=out is not None)  # a temporary folder's replay: no figures to draw
        sc = scn.load(res["scenario"])  # read while the file is there
    from runtime.campaign.runner import nominal_scenario

    return _typed(WorstCase, res, scenario=sc, scenario_file=_kept(res["scenario"], out),
                  out=Path(out) if out is not None else None, raw=res, nominal=nominal_scenario(s))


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


@dataclass(repr=False)
class RareEvent(Shown):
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
    noise : str
        ``"sampled"`` (the random streams a sampled input: a Monte Carlo campaign's question),
        ``"fixed"`` (held at run 0's: conditional on that realisation) or ``"none"`` (the spec draws none).
    question : str
        The probability it estimates, in words.
    random_streams : list of str
        The streams the spec's runs draw (``"sensor noise"``, ``"random disturbance"``).
    inputs : list of str
        The sampled inputs: the free dispersions' keys, then ``"noise"`` when sampled.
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
    noise: str
    question: str
    random_streams: list[str]
    inputs: list[str]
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

    def _summary(self) -> tuple[str, list[tuple[str, str]]]:
        if self.probability is not None:
            head = f"P(failure) ≈ {number(self.probability)} (CoV over the repeats {number(self.cov_over_repeats)})"
        elif self.probability_reached is not None:
            head = (f"{self.not_reached} of {self.repeats} repeats did not reach the failure domain; the others' "
                    f"mean {number(self.probability_reached)}")
        else:
            head = f"no repeat reached the failure domain: P(failure) below {number(self.below)}"
        rows = [(f"repeat {k + 1} (seed {r.seed})",
                 (f"P = {number(r.probability)}" if r.reached else f"not reached, below {number(r.below)}")
                 + f", {len(r.thresholds)} levels, {r.evaluations} evaluations") for k, r in enumerate(self.runs)]
        rows.append(("evaluations", f"{self.evaluations} ({self.raised_evaluations} raised)"))
        if self.warning:
            rows.append(("warning", self.warning))
        return f"{self.controller}: {head}; {self.n_per_level} samples per level, p0 = {self.p0:g}", rows

    def plot(self, ax: Any = None) -> Figure:
        """The levels of every repeat: each level's robustness threshold against the probability of a
        robustness below it, down to the failure threshold 0; ``ax``: a matplotlib axes to draw on
        (default: a new figure)."""
        from runtime.plots import result_figures as rf

        fig, (axes,) = rf.axes_for(ax, 1, (7, 4.5))
        rf.levels(axes, [vars(r) for r in self.runs], self.p0,
                  f"subset simulation of {self.controller}: {self.n_per_level} samples per level, p0 = {self.p0:g}")
        return fig


def rare_event(spec: SpecLike, controller: str = "neso", per_level: int = 1000, p0: float = 0.1, repeats: int = 3,
               out: str | Path | None = None, workers: int | None = None, scheduler: str | None = None, *,
               scenario: ScenarioName | None = None, overrides: Mapping[str, Any] | None = None,
               fixed_noise: bool = False) -> RareEvent:
    """The controller's failure probability under the spec's dispersions by subset simulation
    (``python -m runtime rare-event``): an estimate with its spread over ``repeats``, not a bound,
    so it takes no requirement. On a spec whose runs draw random streams (sensor noise, a random
    disturbance) the streams are a sampled input, and the estimate answers a Monte Carlo
    campaign's question; ``fixed_noise`` holds them at run 0's (the conditional estimate).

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
    fixed_noise : bool
        Hold every run's random streams at run 0's (default False: sampled where the spec has any).

    Returns
    -------
    RareEvent
    """
    per_level, p0, repeats, workers, overrides = _numbers(per_level, p0, repeats, workers, overrides)
    check_engine(workers, scheduler)
    from runtime.clearance import rare_event as re_

    s = _spec(spec, None, scenario, overrides)
    re_.check(per_level, p0, repeats, validation.ARGUMENTS, fixed_noise)  # before a folder is taken
    if out is None:  # nothing written: the failure samples are in the result as scenario documents
        res = re_.rare_event(s, None, controller, per_level, p0, repeats, workers, scheduler, validation.ARGUMENTS,
                             fixed_noise)
    else:
        with _folder(out, "rare-event") as folder:
            res = re_.rare_event(s, folder, controller, per_level, p0, repeats, workers, scheduler,
                                 validation.ARGUMENTS, fixed_noise)
    failures = [scn.parse(d, f"failure sample {k}") for k, d in enumerate(res["failure_documents"])]
    files = [Path(out) / "failures" / n for n in res.get("failure_scenarios", [])] if out is not None else []
    return _typed(RareEvent, res, runs=[_typed(RareEventRepeat, r) for r in res["runs"]], failures=failures,
                  failure_files=files, out=Path(out) if out is not None else None, raw=res)
