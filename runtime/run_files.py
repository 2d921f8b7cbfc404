"""A closed-loop scenario flown and its files written: timeseries.csv, metrics.json and the figures."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from model.vehicle import load_vehicle
from runtime import strict_json
from runtime.backend.selection import library_for
from runtime.errors import InputError
from runtime.plots.closed_loop_figures import figures
from runtime.sim import document
from runtime.sim import scenario as scn
from runtime.sim.closed_loop_run import BACKENDS, ClosedLoopResult, simulate
from runtime.sim.metrics import compute
from runtime.sim.timeseries_csv import closed_loop_columns, write_csv


def write_files(res: ClosedLoopResult, metrics: dict[str, Any], out: Path) -> Path:
    """``timeseries.csv``, ``metrics.json`` and the paper's figures of a run, into ``out``; returns it."""
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "timeseries.csv", closed_loop_columns(res))
    strict_json.write(out / "metrics.json", metrics)
    figures(res, out)
    return out


def fly_scenario(scenario: str | Path | scn.Scenario, controller: str | None = None, backend: str = "run",
                 overrides: dict[str, Any] | None = None) -> tuple[scn.Scenario, ClosedLoopResult, dict[str, Any]]:
    """Fly ``scenario`` (a name, a file, or a Scenario) with ``overrides`` set
    (:func:`runtime.sim.document.overridden`; names and files only): the scenario flown, the result
    and its metrics."""
    if backend not in BACKENDS:
        raise InputError(f"backend must be one of {list(BACKENDS)}, got {backend!r}")
    if isinstance(scenario, scn.Scenario):
        if overrides:
            raise InputError("overrides apply to a scenario name or file, not to a Scenario object")
        sc = scn.check(scenario)  # a dataclass: what the caller changed in it meets a file's rules
    else:
        sc = document.overridden(scenario, overrides) if overrides else scn.load(scenario)
    if controller is not None:
        sc = sc.with_controller(controller)
    lib = library_for(load_vehicle(sc.vehicle)) if backend != "casadi" else None
    res = simulate(sc, lib, backend)
    return sc, res, compute(res)


def run_scenario(scenario: str, out: Path, controller: str | None = None, backend: str = "run",
                 overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    """Fly ``scenario`` (:func:`fly_scenario`) and write its files into ``out``; returns the metrics and the result."""
    _, res, metrics = fly_scenario(scenario, controller, backend, overrides)
    write_files(res, metrics, out)
    return {"metrics": metrics, "result": res}
