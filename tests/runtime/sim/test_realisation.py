"""The default (delay-free) realisation against the continuous-time reference and the predictor
form, and the single changes of the nominal scenario it must fly."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from model import controller_params as cp
from model.layout import PLANT_PARAM
from runtime.backend.binding import Library
from runtime.cli.main import main
from runtime.sim import metrics
from runtime.sim.closed_loop_run import simulate
from runtime.sim.scenario import load

STEADY_STATE_BOUND_DEG = 0.05


def _strict_json(path: Path) -> Any:
    def refuse(token: str) -> None:
        raise AssertionError(f"{path} holds the non-JSON token {token}")

    return json.loads(path.read_text(), parse_constant=refuse)


def test_realisation_study_delay_free_converges_to_the_reference(tmp_path: Path) -> None:
    """``python -m runtime realisation`` at T = 0.02 and 0.01 s: the delay-free realisation stays
    within 0.005 deg / 0.05 deg of the reference and converges faster than first order; the
    predictor form is at least 100 times farther where it flies; the reference's own RK4 error
    is far below both."""
    assert main(["realisation", "--out", str(tmp_path), "--period", "0.02", "--period", "0.01"]) == 0
    res = _strict_json(tmp_path / "realisation.json")
    rows = {r["period_s"]: r for r in res["rows"]}
    for T in (0.02, 0.01):
        d = rows[T]["delay_free"]
        assert d["status"] == "ok"
        assert d["attitude_deg"] < 0.005 and d["deflection_deg"] < 0.05, (T, d)
        assert rows[T]["reference_self"]["attitude_deg"] < 1e-2 * d["attitude_deg"]
    pred = rows[0.01]["predictor"]
    assert pred["status"] == "ok" and pred["attitude_deg"] > 100 * rows[0.01]["delay_free"]["attitude_deg"]
    order = res["orders"]["delay_free"][0]
    assert order["attitude_deg"] > 1.3, order
    assert "delay_free" in (tmp_path / "realisation.txt").read_text()


def _case(change: str) -> Any:
    sc = load("nominal")
    p, pp = sc.params.copy(), sc.plant_params.copy()
    if change == "moments x1.2":
        pp[PLANT_PARAM.index("moment_scale")] = 1.2
    elif change == "control effectiveness x0.8":
        pp[PLANT_PARAM.index("control_scale")] = 0.8
    elif change == "disturbance x2":
        sc = dataclasses.replace(sc, md=2.0 * sc.md)
    elif change == "window N = 10":
        p[cp.OFFSET["window"]] = 10.0
    return dataclasses.replace(sc, params=p, plant_params=pp)


@pytest.mark.parametrize("change", ["none", "moments x1.2", "control effectiveness x0.8", "disturbance x2",
                                    "window N = 10"])
def test_the_nominal_scenario_with_one_change_flies_to_the_papers_accuracy(lib: Library, change: str) -> None:
    """No departure, and steady-state error below the paper's 0.05 deg on every channel."""
    sc = _case(change)
    r = simulate(sc, lib, "run")
    m = metrics.compute(r)
    assert not r.diverged, r.status
    assert np.all(np.array(m["steady_state_error_deg"]) < STEADY_STATE_BOUND_DEG), m["steady_state_error_deg"]


def test_the_predictor_form_is_selectable_only_in_casadi(lib: Library) -> None:
    from runtime.errors import InputError

    with pytest.raises(InputError, match="predictor.*casadi"):
        simulate(load("nominal"), lib, "run", "predictor")
