"""A closed-loop scenario flown and its files written: timeseries.csv, metrics.json and the figures."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from runtime import strict_json
from runtime.backend import binding
from runtime.plots.closed_loop_figures import figures
from runtime.sim import scenario as scn
from runtime.sim.closed_loop_run import simulate
from runtime.sim.metrics import compute
from runtime.sim.timeseries_csv import closed_loop_columns, write_csv


def run_scenario(scenario: str, out: Path, controller: str | None = None, backend: str = "run") -> dict[str, Any]:
    """Fly ``scenario`` (name or path) and write its files into ``out``; returns the metrics and the result."""
    sc = scn.load(scenario)
    if controller is not None:
        sc = sc.with_controller(controller)
    lib = binding.load(auto_build=True) if backend != "casadi" else None
    res = simulate(sc, lib, backend)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "timeseries.csv", closed_loop_columns(res))
    metrics = compute(res)
    strict_json.write(out / "metrics.json", metrics)
    figures(res, out)
    return {"metrics": metrics, "result": res}
