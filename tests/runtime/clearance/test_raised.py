"""The clearance tools count a run that raised apart, as a campaign does: the envelope's cells, the
tuning's scores, the variants' rows; the worst-case search is never drawn to one, writes its
undefined margins as empty cells and searches a ``choice`` over its values only."""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from runtime.campaign import runner
from runtime.campaign import spec as cs
from runtime.clearance import envelope, tune, variants
from runtime.clearance import worst_case as wc
from runtime.errors import InputError
from runtime.sim import scenario as scn


def _row(run: int, passed: bool | None, robustness: float = 0.5) -> dict[str, Any]:
    """A row as the runner makes it: ``passed`` None for a run that raised."""
    if passed is None:
        return {"run": run, "status": "error: RuntimeError: x", "error": True, "passed": False,
                "robustness": -math.inf, "steady_state_error_deg_alpha": None, "sideslip_peak_deg": None,
                "saturated_fraction_x": None, "margin_no_departure": None, "pass_no_departure": None}
    return {"run": run, "status": "ok", "error": False, "passed": passed, "robustness": robustness,
            "steady_state_error_deg_alpha": 0.01, "sideslip_peak_deg": 0.5, "saturated_fraction_x": 0.0,
            "margin_no_departure": 1.0, "pass_no_departure": passed}


def test_an_envelope_cell_counts_runs_that_raised_apart() -> None:
    p = envelope.Point(40000.0, 5000.0, 5.0, "")
    cell = envelope._cell("neso", p, [_row(0, True), _row(1, None), _row(2, False, -0.2)], campaign=True)
    assert cell["runs"] == 2 and cell["passed_runs"] == 1 and cell["raised_runs"] == 1
    assert cell["success_rate"] == 0.5 and cell["robustness"] == -0.2
    assert cell["status"] == "1/2 passed, 1 raised (counted in no rate)"
    one = envelope._cell("neso", p, [_row(0, None)], campaign=False)
    assert one["passed"] is None and one["status"].startswith("error: ") and one["raised_runs"] == 1


def test_a_tuning_score_counts_runs_that_raised_apart() -> None:
    s = tune._score([_row(0, True), _row(1, None), _row(2, True)])
    assert (s["passed"], s["runs"], s["raised"], s["rate"]) == (2, 2, 1, 1.0)
    none = tune._score([_row(0, None)])
    assert none["runs"] == 0 and none["rate"] is None and none["median_robustness"] is None


def test_variants_are_all_checked_before_any_flies(tmp_path: Path) -> None:
    base = tmp_path / "lagged.toml"
    base.write_text((scn.SCENARIO_DIR / "nominal.toml").read_text() + "\n[actuator]\ntau_s = [0.02, 0.02, 0.02]\n")
    spec = runner.load("realism")
    out = tmp_path / "v"
    with pytest.raises(InputError, match=rf"--scenario {base}: .*'actuator.tau_s\[0\]' .* would replace the base"):
        variants.compare(spec, ["nominal", str(base)], out, workers=1)
    assert not out.exists()  # nothing flown: the first variant's folder was never made


class _Flights:
    """An evaluator whose runs at the even evaluations raise, the others pass with a margin."""

    def rows(self, values: np.ndarray, controller: str, first: int = 0, seed_index: int | None = None
             ) -> list[dict[str, Any]]:
        rows = [_row(first + j, None) if (first + j) % 2 == 0 else _row(first + j, True, float(v[0]))
                for j, v in enumerate(values)]
        for r, v in zip(rows, values):  # the sampled columns, as the runner writes them before flying
            r.update({"plant.static_scale_x": float(v[0]), "controller_params.window_samples": float(v[-1])})
        return rows


def _choice_spec(tmp_path: Path) -> cs.CampaignSpec:
    p = tmp_path / "spec.toml"
    p.write_text('name = "c"\nruns = 4\n[criteria]\nno_departure = true\n'
                 '[[dispersion]]\nkey = "plant.static_scale_x"\ndist = "uniform"\nlo = 0.7\nhi = 1.3\n'
                 '[[dispersion]]\nkey = "controller_params.window_samples"\ndist = "choice"\nvalues = [10, 20, 40]\n')
    return runner.load(p)


def test_the_worst_case_search_is_not_drawn_to_runs_that_raised_and_writes_them_as_empty_cells(tmp_path: Path) -> None:
    spec = _choice_spec(tmp_path)
    box = wc.Box(spec)
    obj = wc._Objective(box, _Flights(), "neso", 20)  # type: ignore[arg-type]
    f = obj(np.random.default_rng(1).random((6, box.dims)))
    assert (f[0::2] == wc.RAISED).all()  # never the worst
    w, vals = obj.worst()
    assert not w["error"] and w["robustness"] == min(r["robustness"] for r in obj.evaluations if not r["error"])
    trial = wc.Trial(1, vals, float(w["robustness"]), obj.evaluations)
    wc.write_evaluations(tmp_path / "e.csv", spec, [trial])
    with (tmp_path / "e.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert rows[0]["margin_no_departure"] == "" and rows[0]["status"].startswith("error: ")
    assert float(rows[1]["margin_no_departure"]) == 1.0
    only = wc._Objective(box, _Flights(), "neso", 20)  # type: ignore[arg-type]
    only(np.zeros((1, box.dims)))
    with pytest.raises(InputError, match="every evaluation of the worst-case search raised"):
        only.worst()


def test_the_worst_case_box_searches_a_choice_over_its_values(tmp_path: Path) -> None:
    box = wc.Box(_choice_spec(tmp_path))
    v = box.values(np.random.default_rng(2).random((200, box.dims)))
    assert set(v[:, 1]) == {10.0, 20.0, 40.0} and 0.7 <= v[:, 0].min() and v[:, 0].max() <= 1.3
    np.testing.assert_array_equal(box.values(box.unit(v)), v)  # a choice value maps back to itself


def test_a_rare_event_evaluation_that_raised_is_no_failure_and_is_counted(tmp_path: Path) -> None:
    from runtime.clearance import rare_event

    spec = _choice_spec(tmp_path)
    spec = cs.check(cs.parse({**cs.to_document(spec), "dispersion": cs.to_document(spec)["dispersion"][:1]}, "x"))
    limit = rare_event.LimitState(spec, "neso", _Flights())
    g = limit(np.array([[0.8], [0.9], [1.0]]))
    assert g[0, 0] == rare_event.RAISED and g[2, 0] == rare_event.RAISED and g[1, 0] == 0.9
    assert limit.raised == ["error: RuntimeError: x"] * 2 and limit.evaluations == 3
