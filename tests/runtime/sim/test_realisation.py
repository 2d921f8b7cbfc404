"""The default (delay-free) realisation against the continuous-time reference and the predictor
form, and the single changes of the nominal scenario it must fly."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from runtime.backend.binding import Library
from runtime.cli.main import main
from runtime.sim import metrics
from runtime.sim.closed_loop_run import simulate
from runtime.sim.scenario import load
from runtime.sim.substep_study import CHANGES, single_change, study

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


@pytest.mark.parametrize("change", CHANGES)
def test_the_nominal_scenario_with_one_change_flies_to_the_papers_accuracy(lib: Library, change: str) -> None:
    """No departure, and steady-state error below the paper's 0.05 deg on every channel."""
    sc = single_change(change)
    r = simulate(sc, lib, "run")
    m = metrics.compute(r)
    assert not r.diverged, r.status
    assert np.all(np.array(m["steady_state_error_deg"]) < STEADY_STATE_BOUND_DEG), m["steady_state_error_deg"]


def test_the_predictor_form_is_selectable_only_in_casadi(lib: Library) -> None:
    from runtime.errors import InputError

    with pytest.raises(InputError, match="predictor.*casadi"):
        simulate(load("nominal"), lib, "run", "predictor")


def test_one_plant_step_per_period_stays_within_its_stated_distance_of_four() -> None:
    """The generated loop's single plant RK4 step per period (model.interface.PLANT_SUBSTEPS): on the
    nominal case and with moments x 1.2, within 2e-4 deg in attitude and 0.01 deg in deflection of
    the loop with four steps, and about as far from the continuous-time reference."""
    from model.interface import PLANT_SUBSTEPS

    res = study(("none", "moments x1.2"), (1, 4))
    assert res["generated"] == PLANT_SUBSTEPS == 1
    for row in res["rows"]:
        one, four = row["1"], row["4"]
        assert one["status"] == four["status"] == "ok"
        assert one["attitude_to_finest_deg"] <= 2e-4 and one["deflection_to_finest_deg"] <= 0.01, row
        assert one["attitude_deg"] <= 1.1 * four["attitude_deg"]
        assert one["deflection_deg"] <= 1.25 * four["deflection_deg"]


def test_plant_substeps_other_than_the_generated_need_casadi(lib: Library) -> None:
    from runtime.errors import InputError

    with pytest.raises(InputError, match="plant_substeps = 2 is not generated"):
        simulate(load("nominal"), lib, "run", plant_substeps=2)
    with pytest.raises(InputError, match="1 <= plant_substeps <= 64"):
        simulate(load("nominal"), None, "casadi", plant_substeps=0)
