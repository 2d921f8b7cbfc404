"""The Python API: a flight, a campaign and the clearance analyses, the same code the command line runs.

>>> import runtime
>>> f = runtime.fly("nominal", overrides={"controller_params.cmd_accel_rad_s2[0]": 0.07})
>>> f.metrics["steady_state_error_deg"]          # doctest: +SKIP
>>> df = f.to_pandas()                           # a column per signal, its unit in its name
>>> c = runtime.run_campaign("standard", runs=50)    # the table as pandas, the summary as a dict

Overrides address a scenario's keys as in :mod:`runtime.sim.document` (``duration_s``,
``plant.moment_scale``, ``controller_params.cmd_accel_rad_s2[0]``), in the units the scenario file uses;
the result is checked like any scenario file. Every function refuses bad input with
:class:`runtime.errors.InputError`, whose message names the parameter and the condition.

Campaign workers are separate processes that import the calling script again (Python's
``forkserver`` start method, ``spawn`` where there is none):
in a script, call :func:`run_campaign` and the clearance functions under ``if __name__ == "__main__":``
(a notebook needs nothing). Without the guard the call stops with a :class:`WorkerStartError`
that says so, or use ``workers=1``, which runs in this process. A script read from standard input
(``python - < script``) cannot be imported again: the call stops with a :class:`WorkerStartError`
that says to save it to a file (or to use ``workers=1``).
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from model.vehicle import VehicleError
from runtime import validation
from runtime.campaign.engine import WorkerStartError, check_engine  # noqa: F401 (WorkerStartError: part of the API)
from runtime.errors import InputError, RunsRaisedWarning
from runtime.sim import document
from runtime.sim import scenario as scn
from runtime.sim.closed_loop_run import ClosedLoopResult
from runtime.sim.timeseries_csv import closed_loop_columns

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

#: The names ``runtime`` exposes (``runtime.API``, the same list; a test keeps them equal).
__all__ = ["Flight", "CampaignResult", "WorkerStartError", "load_scenario", "fly", "run_campaign", "worst_case",
           "envelope", "margins", "tune", "variants", "rare_event"]


@dataclass
class Flight:
    """One closed-loop run: its scenario, its samples and its metrics (the ``metrics.json`` content)."""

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
    """A shipped scenario by name or a scenario file, with ``overrides`` (key: value) set and checked."""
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
    """Fly a scenario (a shipped name, a file, or a :class:`runtime.sim.scenario.Scenario`, which
    is checked by its file's rules first: :func:`runtime.sim.scenario.check`).

    ``controller``: "neso" or "backstepping" (default: the scenario's); ``backend``: "run" (the
    generated whole-run C call), "step" (the C step per period) or "casadi" (CasADi's own
    evaluation); ``overrides``: scenario keys and their values (see the module docstring).
    """
    from runtime.run_files import fly_scenario

    return Flight(*fly_scenario(scenario, controller, backend, _overrides(overrides) or None))


@dataclass
class CampaignResult:
    """A campaign's table (a row per run, as ``campaign.parquet``), its summary (rates,
    Clopper-Pearson intervals, failure drivers, worst runs) and its folder (None when temporary)."""

    table: pd.DataFrame
    summary: dict[str, Any]
    out: Path | None


def _spec(spec: Any, runs: int | None, scenario: str | Path | None = None, overrides: object = None,
          seed: int | None = None) -> Any:
    """The spec (a name, a file or a checked :class:`CampaignSpec`) on another base ``scenario``, with
    ``overrides`` changing it and another root ``seed``, each refused by its argument's name."""
    import dataclasses

    from runtime.campaign import runner
    from runtime.campaign import spec as cs

    if isinstance(spec, cs.CampaignSpec):  # a dataclass: what the caller changed in it meets a file's rules
        spec = cs.check(spec)
        runner.check_spec(spec)
    else:
        spec = runner.load(spec)
    if scenario is not None:
        if not isinstance(scenario, (str, Path)):
            raise InputError(f"scenario must be a shipped scenario's name or a file's path, got {scenario!r}")
        scn.load(scenario)  # refused by name when it cannot be loaded
        spec = dataclasses.replace(spec, scenario=str(scenario))
    if overrides is not None:
        spec = cs.with_overrides(spec, _overrides(overrides), "overrides")
    spec = cs.with_seed(spec, seed, "seed")
    if scenario is not None or overrides is not None or seed is not None:
        runner.check_spec(spec)
    return cs.with_runs(spec, runs, "runs")


def run_campaign(spec: Any, runs: int | None = None, workers: int | None = None, scheduler: str | None = None,
                 out: str | Path | None = None, *, scenario: str | Path | None = None,
                 overrides: Mapping[str, Any] | None = None, seed: int | None = None,
                 until_bound: float | None = None) -> CampaignResult:
    """Fly a campaign spec (a shipped name, a file, or a :class:`runtime.campaign.spec.CampaignSpec`,
    which is checked by its file's rules first: :func:`runtime.campaign.spec.check`).

    ``runs``: per controller (default: the spec's; with ``until_bound`` the most); ``workers``:
    local processes (default: every core; 1 runs in this process); ``scheduler``: a Dask scheduler
    address instead; ``out``: a folder for the table, the report and the worst runs (resumable;
    default: a temporary folder, removed after the table is read). ``scenario``: another base
    scenario (a name or a file); ``overrides``: changes to it (``{"plant.control_scale_y": 0.7}``, in
    the scenario file's units), which every run flies and the dispersions compose with; ``seed``:
    another root seed (samples the spec was not chosen on); ``until_bound`` = P: stop once every
    controller's one-sided 90 % Clopper-Pearson bound decides the requirement P (``--until-bound``).
    """
    check_engine(workers, scheduler)
    from runtime.campaign import engine, report

    s = _spec(spec, runs, scenario, overrides, seed)
    if until_bound is not None and (isinstance(until_bound, bool) or not isinstance(until_bound, (int, float))
                                    or not 0.0 < until_bound < 1.0):
        raise InputError(f"until_bound must satisfy 0 < until_bound < 1 (a success rate), got {until_bound!r}")
    with _folder(out) as folder, engine.folder_lock(folder):  # held from the first run to the report
        table = engine.run_campaign(s, folder, workers, scheduler, None,
                                    None if until_bound is None else float(until_bound))
        summary = report.summary(s, table)
        if out is not None:
            report.write_report(s, table, folder)
        _say_errors(summary)
        return CampaignResult(table.to_pandas(), summary, folder if out is not None else None)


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


def _scenario_kept(res: dict[str, Any], key: str, out: str | Path | None) -> dict[str, Any]:
    """``res`` with the scenario file it names (``res["scenario"]``) as a :class:`Scenario` under
    ``key``, read while the file is there; without ``out`` the file is in a temporary folder that
    is removed after the call, so ``res["scenario"]`` is None then (never a path to nothing)."""
    res[key] = scn.load(res["scenario"])
    if out is None:
        res["scenario"] = None
    return res


def worst_case(spec: Any, budget: int, trials: int = 1, controller: str = "neso",
               campaign_dir: str | Path | None = None, out: str | Path | None = None, workers: int | None = None,
               scheduler: str | None = None, *, scenario: str | Path | None = None,
               overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The worst point of the spec's dispersion box by optimisation (``python -m runtime worst-case``);
    the result as ``worst_case.json`` holds it, and ``worst_scenario``: the worst point as a
    :class:`Scenario` (``runtime.fly`` flies it again). ``out`` (default: temporary) receives its
    files; without it ``scenario`` (the file's path) is None. ``scenario`` and ``overrides``: another
    base scenario and changes to it, as :func:`run_campaign` takes them."""
    check_engine(workers, scheduler)
    from runtime.clearance import worst_case as wc

    s = _spec(spec, None, scenario, overrides)
    wc.check_budget(budget, "budget")
    with _folder(out) as folder:
        return _scenario_kept(wc.search(s, folder, budget, trials, controller,
                                        Path(campaign_dir) if campaign_dir else None, workers, scheduler,
                                        validation.ARGUMENTS), "worst_scenario", out)


def envelope(spec: Any = None, altitude: str = "30000:55000:6", speed: str = "3000:7000:6", runs: int = 0,
             out: str | Path | None = None, workers: int | None = None, scheduler: str | None = None
             ) -> dict[str, Any]:
    """The base scenario's maneuver from the level-glide trim over an altitude x speed grid
    (``LO:HI:N`` each, metres and m/s), optionally a campaign of ``runs`` per point; the result
    has a ``cells`` list (a row per point and controller)."""
    check_engine(workers, scheduler)
    from runtime.clearance import envelope as env

    alt, spd = env.grid(altitude, speed, validation.ARGUMENTS)
    s = _spec(spec, None) if spec is not None else None
    with _folder(out) as folder:
        return env.envelope(s, alt, spd, folder, runs, workers, scheduler, validation.ARGUMENTS)


def margins(altitude: str | None = None, speed: str | None = None, scenario: str = "nominal",
            controller: str = "neso", out: str | Path | None = None) -> dict[str, Any]:
    """Linear margins with the loop broken at each actuator, at the paper's two flight conditions or
    over an altitude x speed grid (``LO:HI:N`` each)."""
    from runtime.clearance import margins as mg

    if controller not in scn.CONTROLLERS:
        raise InputError(f"controller must be one of {list(scn.CONTROLLERS)}, got {controller!r}")
    points = mg.points_of(altitude, speed, flag="")
    with _folder(out) as folder:
        return mg.margins_table(points, folder, scenario, controller, nichols=out is not None)


def tune(spec: Any, candidates: int = 12, runs: int | None = None, controller: str = "neso",
         out: str | Path | None = None, workers: int | None = None, scheduler: str | None = None,
         parameters: str = "open", *, scenario: str | Path | None = None,
         overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Tune a set of controller parameters on the spec's campaign and check on held-out samples
    (``python -m runtime tune``); ``parameters``: "open" (N, h0, r_β), "shaping" (every parameter
    that shapes the commands), "governor" (the authority-aware command filter's) or "governed" (both);
    ``out`` receives ``tuned.toml`` and the report (without it ``scenario``, the file's path, is
    None); ``tuned_scenario`` is the tuned configuration as a :class:`Scenario`. ``scenario`` and
    ``overrides``: another base scenario and changes to it, as :func:`run_campaign` takes them."""
    check_engine(workers, scheduler)
    from runtime.clearance import tune as tn

    s = _spec(spec, None, scenario, overrides)
    tn.check_candidates(candidates, "candidates")
    tunables = tn.tunable_set(parameters, "parameters")
    with _folder(out) as folder:
        return _scenario_kept(tn.tune(s, folder, candidates, runs, controller, workers, scheduler, tunables,
                                      validation.ARGUMENTS), "tuned_scenario", out)


def variants(scenarios: list[str], spec: Any = "standard", runs: int | None = None, seed: int | None = None,
             controller: str = "neso", out: str | Path | None = None, workers: int | None = None,
             scheduler: str | None = None, *, overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Controller configurations (scenarios) side by side on the same samples of the spec's campaign,
    with their tracking cost (``python -m runtime variants``); ``seed``: another root seed;
    ``overrides``: changes every variant flies (a vehicle that differs from theirs)."""
    check_engine(workers, scheduler)
    from runtime.clearance import variants as vr

    s = _spec(spec, runs, None, overrides, seed)
    vr.check_variants(scenarios, "scenarios")
    with _folder(out) as folder:
        return vr.compare(s, list(scenarios), folder, controller, workers, scheduler, validation.ARGUMENTS)


def rare_event(spec: Any, controller: str = "neso", per_level: int = 1000, p0: float = 0.1, repeats: int = 3,
               out: str | Path | None = None, workers: int | None = None, scheduler: str | None = None, *,
               scenario: str | Path | None = None, overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The controller's failure probability under the spec's dispersions by subset simulation
    (``python -m runtime rare-event``): an estimate with its spread over ``repeats``, not a bound.
    Settings refused by their argument names (``per_level``, ``p0``); the failure samples are in
    ``failure_documents`` (scenario documents, for :func:`runtime.fly` via
    ``runtime.sim.scenario.parse``), and with ``out`` also written there (``failure_scenarios``: their
    file names under ``out/failures``). ``scenario`` and ``overrides``: another base scenario and
    changes to it, as :func:`run_campaign` takes them."""
    check_engine(workers, scheduler)
    from runtime.clearance import rare_event as re_

    s = _spec(spec, None, scenario, overrides)
    re_.check(per_level, p0, repeats, validation.ARGUMENTS)
    if out is None:  # nothing written: the failure samples are in the result as scenario documents
        return re_.rare_event(s, None, controller, per_level, p0, repeats, workers, scheduler, validation.ARGUMENTS)
    with _folder(out) as folder:
        return re_.rare_event(s, folder, controller, per_level, p0, repeats, workers, scheduler,
                              validation.ARGUMENTS)
