"""The plant checked against JSBSim, an engine written by others: the open-loop agreement
(:func:`jsbsim_agreement`, :class:`JSBSimAgreement`), a scenario flown by the wrapper's C on both
plants (:func:`jsbsim_flight`, :class:`JSBSimFlight`) and a campaign's samples on both
(:func:`jsbsim_campaign`, :class:`JSBSimCampaign`). JSBSim is an optional extra
(``pip install .[jsbsim]``)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from runtime import atomic_files, strict_json
from runtime.api._common import _given_folder, _numbers
from runtime.api.flights import Flight
from runtime.display import Shown
from runtime.errors import InputError
from runtime.sim import values

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

#: The attitude's key in a case's differences.
ATTITUDE = "attitude (γV, β, α)"


@dataclass(repr=False)
class JSBSimAgreement(Shown):
    """The same open-loop runs in the model's plant and in JSBSim (``python -m runtime jsbsim-agreement``).

    Attributes
    ----------
    vehicle : str
        The vehicle flown in both.
    jsbsim_dt_s : float
        JSBSim's step [s].
    cases : list of dict
        Per case: ``case``, ``description``, ``duration_s``, and for ``first_10_s`` and ``whole`` the
        largest ``difference`` of each quantity (attitude [deg], body rates [deg/s], altitude [m],
        speed [m/s]) and the terms ``jsbsim_half_step``, ``model_quarter_substeps``,
        ``density_matched`` (:mod:`runtime.jsbsim.agreement`); ``verdict`` against the aim.
    out : Path or None
        The folder of ``agreement.json`` and ``agreement.md``.
    raw : dict
        The ``agreement.json`` content.
    """

    __eq__ = values.fields_equal  # its arrays, tables and undefined (NaN) metrics compared by value

    vehicle: str
    jsbsim_dt_s: float
    cases: list[dict[str, Any]]
    out: Path | None
    raw: dict[str, Any] = field(repr=False, default_factory=dict)

    def _summary(self) -> tuple[str, list[tuple[str, str]]]:
        rows = [(c["case"], f"attitude {c['first_10_s']['difference'][ATTITUDE]:.3g} deg over 10 s, "
                            f"{c['whole']['difference'][ATTITUDE]:.3g} deg over {c['duration_s']:g} s: {c['verdict']}")
                for c in self.cases]
        return f"{self.vehicle} in the model's plant and in JSBSim (step {self.jsbsim_dt_s * 1000:.4g} ms)", rows

    def plot(self, ax: Any = None) -> Figure:
        """Per case the largest attitude difference over the first 10 s (bars, log scale) beside its
        terms (JSBSim at half its step, the model at a quarter of its sub-steps, the density
        matched), against the aim of 0.05°; ``ax``: a matplotlib axes (default: a new figure)."""
        import numpy as np

        from runtime.plots import result_figures as rf

        fig, (axes,) = rf.axes_for(ax, 1, (10, 4.8))
        names = [c["case"] for c in self.cases]
        x = np.arange(len(names))
        floor = 1e-7  # a difference of zero drawn at the axis' floor
        for k, (key, label) in enumerate((("difference", "the difference (model against JSBSim)"),
                                          ("jsbsim_half_step", "JSBSim against itself at half its step"),
                                          ("model_quarter_substeps", "the model against itself at ¼ sub-steps"),
                                          ("density_matched", "the difference, the density matched"))):
            values = [max(c["first_10_s"][key][ATTITUDE], floor) for c in self.cases]
            axes.bar(x + (k - 1.5) * 0.2, values, width=0.2, label=label)
        axes.axhline(0.05, color="tab:red", ls="--", lw=0.9, label="the aim: 0.05° over 10 s")
        axes.set_yscale("log")
        axes.set_xticks(x, names, rotation=20, ha="right", fontsize=8)
        axes.set_xlabel("case")
        axes.set_ylabel("largest attitude difference over 10 s [deg]")
        axes.set_title(f"{self.vehicle}: the model's plant against JSBSim", fontsize=10)
        axes.grid(True, axis="y", which="both", alpha=0.3)
        axes.legend(loc="upper left", fontsize=7)
        return fig


def jsbsim_agreement(out: str | Path | None = None, cases: Sequence[str] | None = None,
                     dt: float | None = None) -> JSBSimAgreement:
    """The open-loop agreement of the model's plant with JSBSim (``python -m runtime jsbsim-agreement``).

    Parameters
    ----------
    out : str or Path, optional
        A folder for ``agreement.json`` and ``agreement.md`` (default: none written).
    cases : sequence of str, optional
        The cases flown (default: all: ``held``, ``step-<surface>``, ``doublet-<surface>``,
        ``replay-nominal``).
    dt : float, optional
        JSBSim's step [s], 1e-5 <= dt <= 0.02, a whole number of them in the 20 ms sample (default
        1/4800 s).

    Returns
    -------
    JSBSimAgreement

    Examples
    --------
    >>> a = runtime.jsbsim_agreement(cases=["doublet-elevator"])  # doctest: +SKIP
    >>> a.cases[0]["verdict"]  # doctest: +SKIP
    'within the aim'
    """
    return _agreement(out, cases, dt, {"out": "out", "cases": "cases", "dt": "dt"})


def _agreement(out: str | Path | None, cases: Sequence[str] | None, dt: float | None,
               names: dict[str, str]) -> JSBSimAgreement:
    """:func:`jsbsim_agreement`, its messages naming the arguments by ``names`` (the command line's flags)."""
    from runtime.jsbsim import agreement as ag

    dt = ag.JSBSIM_DT if dt is None else _numbers(dt)
    if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not 1e-5 <= dt <= 0.02:
        raise InputError(f"{names['dt']} must be a number of seconds, 1e-5 <= {names['dt']} <= 0.02 (100 kHz to "
                         f"50 Hz), got {dt!r}")
    steps = ag.SAMPLE_S / float(dt)  # JSBSim is read at the model's samples: a whole number of its steps each
    if abs(steps - round(steps)) > 1e-6 * steps:
        raise InputError(f"{names['dt']} must divide the {ag.SAMPLE_S * 1000:g} ms sample into whole steps (1/4800, "
                         f"1/1200 s, ...), got {dt!r}: {steps:.6g} steps")
    known = list(ag.CASE_NAMES)
    if cases is not None:
        if isinstance(cases, str) or not isinstance(cases, (list, tuple)) or not cases \
                or not all(isinstance(c, str) for c in cases):
            raise InputError(f"{names['cases']} must be a list of case names from {known}, got {cases!r}")
        unknown = [c for c in cases if c not in known]
        if unknown:
            raise InputError(f"{names['cases']}: unknown case {unknown[0]!r}; use one of {known}")
    with _given_folder(out, names["out"], "jsbsim-agreement") as folder:
        res = ag.agreement(dt=float(dt), only=None if cases is None else tuple(cases))
        for row in res["cases"]:
            row["verdict"] = ag.verdict(row)
        if folder is not None:
            strict_json.write(folder / "agreement.json", res)
            atomic_files.write_text(folder / "agreement.md", ag.markdown(res))
    return JSBSimAgreement(res["vehicle"], res["jsbsim"]["dt_s"], res["cases"], folder, res)


@dataclass(repr=False)
class JSBSimFlight(Shown):
    """A scenario flown by the flight-software wrapper's C on JSBSim and on the model's plant
    (``python -m runtime jsbsim-fly``).

    Attributes
    ----------
    model : Flight
        The scenario on the model's plant (the generated closed loop).
    jsbsim : Flight
        The same scenario on JSBSim's vehicle (backend ``"jsbsim"``; its metrics by the same
        definitions, the NESO's estimate errors undefined: JSBSim gives no lumped uncertainty).
    attitude_difference_deg : list of float
        Per channel (γV, β, α) the largest difference between the two flights [deg].
    out : Path or None
        The folder of ``flight.json``, ``flight.md``, ``timeseries_jsbsim.csv`` and the figure.
    """

    __eq__ = values.fields_equal  # its arrays, tables and undefined (NaN) metrics compared by value

    model: Flight
    jsbsim: Flight
    attitude_difference_deg: list[float]
    out: Path | None = None

    def _summary(self) -> tuple[str, list[tuple[str, str]]]:
        rows = [("largest attitude difference", " / ".join(f"{v:.3g}" for v in self.attitude_difference_deg)
                 + " deg (γV / β / α)")]
        for name, f in (("model's plant", self.model), ("JSBSim", self.jsbsim)):
            ss = f.metrics["steady_state_error_deg"]
            rows.append((name, f"{f.metrics['status']}, steady-state error "
                         + " / ".join("–" if v is None or v != v else f"{v:.3g}" for v in ss) + " deg"))
        return f"{self.model.scenario.name!r} on the model's plant and on JSBSim", rows

    def plot(self, ax: Any = None) -> Figure:
        """The two flights overlaid (:meth:`Flight.plot`): the attitude against the command, the
        deflections against their limits; ``ax``: six axes of one figure to draw on."""
        fig = self.model.plot(label="the model's plant", ax=ax)
        return self.jsbsim.plot(on=fig, label="JSBSim")


def jsbsim_flight(scenario: str | Path = "nominal", overrides: Mapping[str, Any] | None = None,
                  out: str | Path | None = None) -> JSBSimFlight:
    """A scenario flown by the flight-software wrapper's C on JSBSim's vehicle and on the model's
    plant (``python -m runtime jsbsim-fly``).

    Parameters
    ----------
    scenario : str or Path
        A shipped scenario or a file whose loop is ideal: no sensor noise, actuators or ramps
        (``nominal``, ``low-fast``, ``cleared``); others are refused by name.
    overrides : mapping, optional
        Scenario keys and their values (:func:`fly`'s), ``plant.*`` among them: JSBSim flies them
        as its aircraft's properties (the mass and inertia in its file).
    out : str or Path, optional
        A folder for ``flight.json``, ``flight.md``, ``timeseries_jsbsim.csv`` and
        ``jsbsim_flight.png`` (default: none written).

    Returns
    -------
    JSBSimFlight

    Examples
    --------
    >>> f = runtime.jsbsim_flight("low-fast")  # doctest: +SKIP
    >>> max(abs(e) for e in f.jsbsim.metrics["steady_state_error_deg"]) < 0.05  # doctest: +SKIP
    True
    """
    return _flight(scenario, overrides, out, {"scenario": "scenario", "overrides": "overrides", "out": "out"})


def _flight(scenario: str | Path, overrides: Mapping[str, Any] | None, out: str | Path | None,
            names: dict[str, str]) -> JSBSimFlight:
    """:func:`jsbsim_flight`, its messages naming the arguments by ``names``."""
    from runtime.api._common import _overrides
    from runtime.jsbsim.closed_loop import compare
    from runtime.sim import document
    from runtime.sim import scenario as scn

    if isinstance(scenario, scn.Scenario) or not isinstance(scenario, (str, Path)):
        raise InputError(f"{names['scenario']} must be a shipped scenario's name or a file's path, got "
                         f"{type(scenario).__name__}")
    ov = _overrides(_numbers(overrides))
    sc = document.overridden(scenario, ov) if ov else scn.load(scenario)
    with _given_folder(out, names["out"], "jsbsim-fly") as folder:
        r = compare(sc)
        got = JSBSimFlight(Flight(sc, r["model"], r["metrics_model"], ov),
                           Flight(sc, r["jsbsim"], r["metrics_jsbsim"], ov), r["attitude_difference_deg"], folder)
        if folder is not None:
            _write_flight(got, folder)
    return got


def _write_flight(f: JSBSimFlight, folder: Path) -> None:
    from runtime.sim.timeseries_csv import closed_loop_columns, write_csv

    doc = {"scenario": f.model.scenario.name, "attitude_difference_deg": f.attitude_difference_deg,
           "model": f.model.metrics, "jsbsim": f.jsbsim.metrics}
    strict_json.write(folder / "flight.json", doc)
    atomic_files.write_text(folder / "flight.md", flight_markdown([f]))
    write_csv(folder / "timeseries_jsbsim.csv", closed_loop_columns(f.jsbsim.result))
    f.plot().savefig(folder / "jsbsim_flight.png", dpi=100)


def flight_markdown(flights: Sequence[JSBSimFlight]) -> str:
    """The flights' comparison as a Markdown table (the results page's and ``flight.md``)."""
    def three(v: Sequence[Any]) -> str:
        return " / ".join("–" if x is None or x != x else f"{x:.3g}" for x in v)

    def settling(x: Any) -> str:  # undefined: the bank angle never settled in the run
        return "never" if x is None or x != x else f"{x:.3g}"

    rows = [f"| {f.model.scenario.name} | {three(f.attitude_difference_deg)} | "
            f"{three(f.jsbsim.metrics['steady_state_error_deg'])} | "
            f"{three(f.model.metrics['steady_state_error_deg'])} | "
            f"{settling(f.jsbsim.metrics['bank_settling_time_s'])} / "
            f"{settling(f.model.metrics['bank_settling_time_s'])} | "
            f"{three(f.jsbsim.metrics['max_deflection_deg'])} | {three(f.model.metrics['max_deflection_deg'])} |"
            for f in flights]
    return "\n".join(["| scenario | attitude difference, largest [deg] | steady-state error on JSBSim [deg] | "
                      "steady-state error on the model [deg] | bank settling JSBSim / model [s] | peak deflections "
                      "on JSBSim [deg] | peak deflections on the model [deg] |",
                      "|---|---|---|---|---|---|---|", *rows]) + "\n"


@dataclass(repr=False)
class JSBSimCampaign(Shown):
    """A campaign's samples flown on JSBSim and on the model's plant, the same criteria
    (``python -m runtime jsbsim-campaign``).

    Attributes
    ----------
    spec : str
        The campaign spec's name.
    runs : int
        Runs flown on each plant.
    controller : str
        The controller flown.
    summary : dict
        Per plant (``model``, ``jsbsim``): ``passed``, ``judged``, ``raised``, ``rate``, ``interval``
        (two-sided Clopper-Pearson at ``confidence``); ``agree`` (runs judged alike), ``model_only``
        and ``jsbsim_only`` (the runs passed on one plant only), ``steady_state_error_difference_deg``.
    table : pandas.DataFrame
        A row per run: its sampled values, and per plant ``passed``, ``robustness``, ``status``,
        the steady-state error, sideslip peak and bank settling time.
    out : Path or None
        The folder of ``runs.csv``, ``summary.json``, ``summary.md`` and ``robustness.png``.
    seed : int or None
        The root seed of the samples (the spec's, or the one given).
    scenario : str
        The base scenario the runs flew, with the changes given to it.
    """

    __eq__ = values.fields_equal  # its arrays, tables and undefined (NaN) metrics compared by value

    spec: str
    runs: int
    controller: str
    summary: dict[str, Any]
    table: pd.DataFrame = field(repr=False)
    out: Path | None = None
    seed: int | None = None
    scenario: str = ""

    def _summary(self) -> tuple[str, list[tuple[str, str]]]:
        rows = []
        for plant, name in (("model", "model's plant"), ("jsbsim", "JSBSim")):
            p = self.summary[plant]
            raised = f", {p['raised']} raised" if p["raised"] else ""
            rows.append((name, f"{p['passed']}/{p['judged']} passed{raised}"))
        rows.append(("judged alike", f"{self.summary['agree']} runs"))
        return f"{self.spec}: {self.runs} runs ({self.controller}) on the model's plant and on JSBSim", rows

    def plot(self, ax: Any = None) -> Figure:
        """Each run's robustness (its smallest criterion margin) on JSBSim against the model's, with
        the pass lines at 0 and the diagonal; ``ax``: a matplotlib axes (default: a new figure)."""
        import numpy as np

        from runtime.plots import result_figures as rf

        fig, (axes,) = rf.axes_for(ax, 1, (6.4, 6.0))
        t = self.table
        x, y = t["model_robustness"].to_numpy(float), t["jsbsim_robustness"].to_numpy(float)
        ok = np.isfinite(x) & np.isfinite(y)
        axes.scatter(x[ok], y[ok], s=12, label=f"a run ({int(ok.sum())})")
        if ok.any():
            lo, hi = float(min(x[ok].min(), y[ok].min(), 0.0)), float(max(x[ok].max(), y[ok].max()))
            axes.plot([lo, hi], [lo, hi], color="0.5", lw=0.8, label="the same on both")
        axes.axhline(0.0, color="tab:red", ls="--", lw=0.8, label="a criterion's limit")
        axes.axvline(0.0, color="tab:red", ls="--", lw=0.8, label="_nolegend_")
        axes.set_xlabel("robustness on the model's plant [-]")
        axes.set_ylabel("robustness on JSBSim [-]")
        axes.set_title(f"{self.spec}: {self.runs} runs on both plants", fontsize=10)
        axes.grid(True, alpha=0.3)
        axes.legend(loc="lower right", fontsize=8)
        return fig


def jsbsim_campaign(spec: str | Path = "standard", runs: int = 200, controller: str = "neso",
                    seed: int | None = None, workers: int | None = None,
                    out: str | Path | None = None, overrides: Mapping[str, Any] | None = None) -> JSBSimCampaign:
    """A campaign's first ``runs`` samples flown on JSBSim's vehicle and on the model's plant,
    judged by the spec's criteria (``python -m runtime jsbsim-campaign``).

    Parameters
    ----------
    spec : str or Path
        A shipped campaign spec or a file, whose base scenario's loop is ideal (``standard``).
    runs : int
        Runs on each plant, 1 to the spec's limit (default 200).
    controller : str
        One of the spec's controllers (default ``"neso"``).
    seed : int, optional
        Another root seed for the samples (default: the spec's).
    workers : int, optional
        Local worker processes (default: every core).
    out : str or Path, optional
        A folder for ``runs.csv``, ``summary.json``, ``summary.md`` and ``robustness.png``.
    overrides : mapping, optional
        Changes to the spec's base scenario (:func:`run_campaign`'s), which every run flies.

    Returns
    -------
    JSBSimCampaign

    Warns
    -----
    RunsRaisedWarning
        Per plant on which runs raised (their ``status`` in ``table``; counted in no rate).

    Examples
    --------
    >>> c = runtime.jsbsim_campaign("standard", runs=4)  # doctest: +SKIP
    >>> c.summary["agree"]  # doctest: +SKIP
    4
    """
    return _campaign(spec, runs, controller, seed, workers, out, overrides, None,
                     {n: n for n in ("spec", "runs", "controller", "seed", "workers", "out", "overrides")})


def _campaign(spec: str | Path, runs: int, controller: str, seed: int | None, workers: int | None,
              out: str | Path | None, overrides: Mapping[str, Any] | None, progress: Any,
              names: dict[str, str], warn_raised: bool = True) -> JSBSimCampaign:
    """:func:`jsbsim_campaign`, its messages naming the arguments by ``names``; runs that raised
    said by a :class:`runtime.errors.RunsRaisedWarning` per plant (``warn_raised``: the command
    line says them on stderr and in its exit status instead)."""
    import warnings
    from contextlib import nullcontext

    import pandas as pd

    from runtime.api._common import _spec
    from runtime.campaign.engine import check_engine, folder_lock
    from runtime.errors import RunsRaisedWarning
    from runtime.jsbsim import campaign as jc

    if isinstance(spec, bool) or not isinstance(spec, (str, Path)):
        raise InputError(f"{names['spec']} must be a shipped campaign spec's name or a file's path, got "
                         f"{type(spec).__name__}")
    from runtime.campaign import spec as cs

    runs, seed, workers = _numbers(runs, seed, workers)  # numpy's integers taken as integers, as run_campaign's
    check_engine(workers, None, "" if names["workers"] == "workers" else "--")
    if not isinstance(controller, str):
        raise InputError(f"{names['controller']} must be a controller's name, got {type(controller).__name__}")
    ov = _numbers(overrides)
    s = _spec(spec, None, overrides=ov) if ov is not None else _spec(spec, None)
    s = cs.with_runs(cs.with_seed(s, seed, names["seed"]), runs, names["runs"])
    if controller not in s.controllers:
        raise InputError(f"{names['controller']} must be one of the spec's {list(s.controllers)}, got {controller!r}")
    # the folder held from the first run to the last file, as a campaign's (another writer refused by name)
    with _given_folder(out, names["out"], "jsbsim-campaign") as folder, \
            (nullcontext() if folder is None else folder_lock(folder, "jsbsim-campaign")):
        res = jc.campaign(s, controller, workers, progress)
        table = pd.DataFrame(res["rows"])
        if folder is not None:
            atomic_files.write_text(folder / "runs.csv", table.to_csv(index=False))
            strict_json.write(folder / "summary.json", {k: v for k, v in res.items() if k != "rows"})
            atomic_files.write_text(folder / "summary.md", jc.markdown(res))
        got = JSBSimCampaign(res["spec"], res["runs"], controller, res["summary"], table, folder, res["seed"],
                             res["scenario"])
        if folder is not None:
            got.plot().savefig(folder / "robustness.png", dpi=100)
    if warn_raised:
        for plant, name in (("model", "the model's plant"), ("jsbsim", "JSBSim")):
            p = res["summary"][plant]
            if p["raised"]:
                warnings.warn(f"{p['raised']} of {res['runs']} runs raised on {name} (their {plant}_status in table); "
                              "counted in no rate", RunsRaisedWarning, stacklevel=3)
    return got
