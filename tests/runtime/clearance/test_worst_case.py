"""The worst-case search: the robustness value on hand-made runs, the search at least as bad as a
campaign's worst run within the same budget, and its scenario file flying its robustness again."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from runtime.campaign import engine, runner
from runtime.campaign.engine import Evaluator
from runtime.clearance import worst_case as wc
from runtime.cli.main import main
from runtime.sim.closed_loop_run import simulate
from runtime.sim.metrics import compute
from runtime.sim.scenario import load

SPEC = """
name = "edge"
scenario = "nominal"
runs = 16
seed = 5
sampler = "random"
controllers = ["neso"]
batch_size = 4

[criteria]
no_departure = true
steady_state_error_deg = 0.05
sideslip_peak_deg = 5.0

[[dispersion]]
key = "plant.control_scale_y"
dist = "uniform"
lo = 0.5
hi = 1.0

[[dispersion]]
key = "disturbance.moment_N_m"
op = "scale"
dist = "uniform"
lo = 1.0
hi = 3.0

[[dispersion]]
key = "plant.density_scale"
dist = "fixed"
value = 1.0
"""


def _spec(tmp_path: Path) -> object:
    p = tmp_path / "edge.toml"
    p.write_text(SPEC)
    return runner.load(p)


def _metrics(**kw: object) -> dict[str, object]:
    m: dict[str, object] = {"diverged": False, "steady_state_error_deg": [0.01, 0.02, 0.03], "sideslip_peak_deg": 1.0,
                            "max_deflection_deg": [1.0] * 3, "max_body_rate_rad_s": [0.1] * 3}
    m.update(kw)
    return m


def test_the_robustness_is_the_smallest_margin_over_its_limit(tmp_path: Path) -> None:
    spec = _spec(tmp_path)
    at_limit = runner.criteria_margins(spec, _metrics(sideslip_peak_deg=5.0))
    assert at_limit["sideslip_peak_deg"] == 0.0 and wc.replayed_robustness(spec, _metrics(sideslip_peak_deg=5.0)) == 0.0
    # twice the limit is -1 whatever the unit; the steady-state error's 0.04 deg of 0.05 is +0.2
    m = runner.criteria_margins(spec, _metrics(sideslip_peak_deg=10.0, steady_state_error_deg=[0.0, 0.04, 0.0]))
    assert m["sideslip_peak_deg"] == -1.0 and m["steady_state_error_deg"] == pytest.approx(0.2)
    assert wc.replayed_robustness(spec, _metrics(sideslip_peak_deg=10.0)) == -1.0
    assert wc.replayed_robustness(spec, _metrics(diverged=True)) == -math.inf  # a departure: nothing ranks lower
    assert wc.replayed_robustness(spec, _metrics(steady_state_error_deg=[math.nan] * 3)) == -math.inf


def test_the_box_maps_unit_points_to_the_dispersions_and_keeps_fixed_ones(tmp_path: Path) -> None:
    box = wc.Box(_spec(tmp_path))
    assert box.dims == 2  # the fixed density is not searched
    v = box.values(np.array([[0.0, 1.0], [0.5, 0.5], [2.0, -1.0]]))
    assert v.tolist() == [[0.5, 3.0, 1.0], [0.75, 2.0, 1.0], [1.0, 1.0, 1.0]]
    assert np.allclose(box.unit(v), [[0.0, 1.0], [0.5, 0.5], [1.0, 0.0]])


def test_the_search_is_at_least_as_bad_as_the_campaign_and_its_file_flies_it_again(tmp_path: Path, lib: object
                                                                                   ) -> None:
    spec = _spec(tmp_path)
    table = engine.run_campaign(spec, tmp_path / "c", workers=1)
    rows = table.to_pylist()
    campaign_worst = min(r["robustness"] for r in rows)
    assert campaign_worst < 0  # a failure exists in this box
    # the same number of runs as the campaign, not started from it
    with Evaluator(spec, workers=1) as ev:
        trial = wc.run_trial(spec, ev, "neso", spec.runs, 3)
    assert trial.worst_robustness <= campaign_worst
    # the budget is spent unless a run nothing can rank below (a departure, -inf) stopped it early
    assert len(trial.evaluations) == spec.runs or (len(trial.evaluations) < spec.runs
                                                   and trial.worst_robustness == -math.inf)
    # the whole command, started from the campaign: the file flies the same robustness bit for bit
    out = tmp_path / "wc"
    res = wc.search(spec, out, 12, trials=2, campaign=tmp_path / "c", workers=1)
    assert res["worst_robustness"] <= campaign_worst and res["replay_exact"]
    sc = load(res["scenario"])
    m = compute(simulate(sc, lib, "run"))
    assert wc.replayed_robustness(spec, m) == res["worst_robustness"]
    with (out / "evaluations.csv").open() as fh:
        evals = list(csv.DictReader(fh))
    assert len(evals) <= 24 and {e["phase"] for e in evals} <= {"global", "local"}
    for e in evals:  # each row's robustness is its smallest margin
        assert float(e["robustness"]) == min(float(e[f"margin_{c}"]) for c in spec.criteria)
    assert min(float(e["robustness"]) for e in evals) == res["worst_robustness"]
    assert (out / "worst_case_run" / "metrics.json").is_file() and (out / "trial-1.toml").is_file()
    saved = json.loads((out / "worst_case.json").read_text())  # strict JSON: -inf is null
    assert sum(saved["evaluations_per_trial"]) == len(evals) and saved["replay_exact"] is True
    first = saved["evaluations_to_first_failure"]
    assert all(f is None or 1 <= f <= n for f, n in zip(first, saved["evaluations_per_trial"]))


@pytest.mark.parametrize(("argv", "needle"), [(["--budget", "3"], "--budget must satisfy 10 <="),
                                              (["--budget", "20", "--trials", "0"], "--trials must satisfy"),
                                              (["--budget", "20", "--controller", "pid"], "--controller must be one")])
def test_bad_worst_case_input_names_the_flag(tmp_path: Path, argv: list[str], needle: str,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    spec = tmp_path / "edge.toml"
    spec.write_text(SPEC)
    assert main(["worst-case", str(spec), "--out", str(tmp_path / "o"), "--workers", "1", *argv]) == 2
    assert needle in capsys.readouterr().err


def test_the_evaluator_gives_the_same_rows_on_a_dask_cluster(tmp_path: Path) -> None:
    from distributed import LocalCluster

    spec = _spec(tmp_path)
    vals = wc.Box(spec).values(np.array([[0.0, 1.0], [0.3, 0.2], [1.0, 0.5]]))
    with Evaluator(spec, workers=1) as ev:
        local = ev.rows(vals, "neso", 0, wc.SEED_RUN)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster:
        with Evaluator(spec, scheduler=cluster.scheduler_address) as ev:
            assert ev.workers == 2
            dask = ev.rows(vals, "neso", 0, wc.SEED_RUN)
    strip = [{k: v for k, v in r.items() if not (isinstance(v, float) and math.isnan(v))} for r in local]
    assert strip == [{k: v for k, v in r.items() if not (isinstance(v, float) and math.isnan(v))} for r in dask]


def test_without_a_departure_the_search_spends_its_budget_and_keeps_its_worst(tmp_path: Path) -> None:
    p = tmp_path / "mild.toml"
    p.write_text(SPEC.replace("lo = 0.5\nhi = 1.0", "lo = 0.8\nhi = 1.0")
                 .replace("lo = 1.0\nhi = 3.0", "lo = 0.5\nhi = 1.5")
                 .replace("sideslip_peak_deg = 5.0", "sideslip_peak_deg = 2.0"))
    spec = runner.load(p)
    with Evaluator(spec, workers=1) as ev:
        trial = wc.run_trial(spec, ev, "neso", 14, 1)
    robs = [float(r["robustness"]) for r in trial.evaluations]
    assert len(robs) == 14 and all(math.isfinite(r) for r in robs)
    assert {r["phase"] for r in trial.evaluations} == {"global", "local"}
    worst = trial.evaluations[int(np.argmin(robs))]
    assert trial.worst_robustness == worst["robustness"]
    assert trial.worst_values.tolist() == [worst[d.column] for d in spec.dispersions]
    assert min(robs) < 0  # the tight sideslip limit is violated somewhere in this box


def test_a_departing_run_has_robustness_minus_infinity_and_no_steady_state(tmp_path: Path) -> None:
    # the paper's baseline (backstepping) departs in the nominal case at about 7.4 s
    spec = dataclasses.replace(runner.load("standard"), dispersions=[], controllers=("backstepping",))
    row = runner.run_one(spec, runner.base_document(spec), np.zeros(0), 0, "backstepping")
    assert row["diverged"] and row["robustness"] == -math.inf and row["margin_no_departure"] == -math.inf
    # undefined, so null in the table
    assert all(row[f"steady_state_error_deg_{q}"] is None for q in ("gammaV", "beta", "alpha"))
    assert row["alpha_settling_time_s"] is None and row["bank_settling_time_s"] is None
    assert math.isfinite(row["sideslip_peak_deg"])  # a peak up to where it stopped is still defined
