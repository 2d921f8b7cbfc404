"""Campaigns: the zero-dispersion case is the nominal run, results do not depend on the engine or
the workers, a resumed campaign equals an uninterrupted one, the statistics are exact, and an
exported run flies its row again."""

from __future__ import annotations

import dataclasses
import json
import math
import re
import shutil
import tomllib
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from scipy import stats

from model.layout import PLANT_PARAM
from runtime.backend.binding import Library
from runtime.campaign import engine, report, runner, sampling
from runtime.campaign import spec as cs
from runtime.campaign.runner import base_document, document_for
from runtime.cli.main import main
from runtime.errors import InputError
from runtime.sim.closed_loop_run import simulate
from runtime.sim.metrics import compute
from runtime.sim.scenario import load, parse
from runtime.stability import in_flight

SMALL = """
name = "small"
scenario = "nominal"
runs = 6
seed = 11
sampler = "{sampler}"
controllers = ["neso", "backstepping"]
batch_size = 2

[criteria]
no_departure = true
steady_state_error_deg = 0.05

[[dispersion]]
key = "plant.control_scale_z"
dist = "uniform"
lo = 0.7
hi = 1.3

[[dispersion]]
key = "disturbance.moment_N_m"
op = "scale"
dist = "loguniform"
lo = 0.5
hi = 2.0

[[dispersion]]
key = "actuator.tau_s[2]"
dist = "choice"
values = [0.0, 0.02]

[[dispersion]]
key = "sensor.rate_noise_rad_s[1]"
dist = "truncnormal"
mean = 0.001
sd = 0.001
lo = 0.0
hi = 0.003
"""


def _spec(tmp_path: Path, sampler: str = "lhs", text: str = SMALL) -> cs.CampaignSpec:
    p = tmp_path / f"spec_{sampler}.toml"
    p.write_text(text.replace("{sampler}", sampler))
    return runner.load(p)


def _table(out: Path) -> dict[str, list[object]]:
    return pq.read_table(out / engine.TABLE).to_pydict()


def test_a_zero_dispersion_campaign_reproduces_the_nominal_run(tmp_path: Path, lib: Library) -> None:
    text = SMALL.split("[[dispersion]]")[0].replace("runs = 6", "runs = 2").replace(
        'controllers = ["neso", "backstepping"]', 'controllers = ["neso"]')
    spec = _spec(tmp_path, "random", text)
    t = _table_of(engine.run_campaign(spec, tmp_path / "c", workers=1))
    m = compute(simulate(load("nominal"), lib, "run"))
    for k in range(2):
        assert t["steady_state_error_deg_alpha"][k] == m["steady_state_error_deg"][2]
        assert t["sideslip_peak_deg"][k] == m["sideslip_peak_deg"]
        assert t["max_deflection_deg_y"][k] == m["max_deflection_deg"][1]
        assert t["status"][k] == "ok" and t["passed"][k] is True


def _table_of(table: object) -> dict[str, list[object]]:
    return table.to_pydict()  # type: ignore[attr-defined]


def _same(a: dict[str, list[object]], b: dict[str, list[object]]) -> bool:
    """Equal tables, NaN equal to NaN (an undefined metric of a run that stopped early)."""
    if a.keys() != b.keys():
        return False
    for k in a:
        x, y = a[k], b[k]
        if len(x) != len(y):
            return False
        for u, v in zip(x, y):
            if u != v and not (isinstance(u, float) and isinstance(v, float) and math.isnan(u) and math.isnan(v)):
                return False
    return True


def test_tables_do_not_depend_on_workers_or_engine_and_a_resume_completes_them(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec = _spec(tmp_path)
    one = _table_of(engine.run_campaign(spec, tmp_path / "one", workers=1))
    two = _table_of(engine.run_campaign(spec, tmp_path / "two", workers=2))
    assert _same(one, two)
    # interrupted: drop two of the parts and the table, then resume
    parts = sorted((tmp_path / "two" / engine.PARTS).glob("*.parquet"))
    for p in parts[1:3]:
        p.unlink()
    (tmp_path / "two" / engine.TABLE).unlink()
    flown: list[int] = []
    lines: list[str] = []

    def progress(done: int, total: int, tally: str) -> None:
        flown.append(done)
        lines.append(tally)

    resumed = _table_of(engine.run_campaign(spec, tmp_path / "two", workers=1, progress=progress))
    assert _same(resumed, one)
    assert flown[0] > spec.batch_size  # it started from the runs already there
    # the running count a user reads: the last one is the table's
    state = json.loads((tmp_path / "two" / engine.PROGRESS).read_text())
    assert state["runs_done"] == state["runs_total"] == spec.runs * len(spec.controllers)
    for ctrl in spec.controllers:
        sel = [c == ctrl for c in resumed["controller"]]
        passed = sum(p for p, s in zip(resumed["passed"], sel) if s)
        assert state["controllers"][ctrl]["passed"] == passed and state["controllers"][ctrl]["runs"] == spec.runs
        assert f"{ctrl} {passed}/{spec.runs}" in lines[-1]
    from distributed import LocalCluster

    monkeypatch.setattr(engine, "TASKS_PER_WORKER", 1)  # tasks of several batches on these few runs
    # one worker of two threads (`dask worker` starts one per core): its tasks fly at once in one
    # process, each thread through its own library
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=True, dashboard_address=":0") as cluster:
        dask = _table_of(engine.run_campaign(spec, tmp_path / "dask", scheduler=cluster.scheduler_address))
    assert _same(dask, one)
    # a part per task, of several batches here: consecutive runs of one controller
    parts = [pq.read_table(p, columns=["controller", "run"]).to_pydict()
             for p in sorted((tmp_path / "dask" / engine.PARTS).glob("*.parquet"))]
    assert max(len(p["run"]) for p in parts) > spec.batch_size
    for p in parts:
        assert len(set(p["controller"])) == 1 and p["run"] == list(range(p["run"][0], p["run"][0] + len(p["run"])))


@pytest.mark.slow  # the worker compiles the library: `make test-slow`
def test_a_dask_worker_without_a_library_builds_its_own_and_its_results_come_back(tmp_path: Path) -> None:
    """The cluster how-to on a LocalCluster stand-in: a worker whose library file is missing (its
    own HGV_LIBRARY, as on a machine of its own) builds it from generated/ on its first task, and
    the client writes the table, equal to one process's; the worker writes nothing into --out."""
    from distributed import LocalCluster

    from codegen.build import sidecar

    spec = dataclasses.replace(_spec(tmp_path), controllers=("neso",))
    one = _table_of(engine.run_campaign(spec, tmp_path / "one", workers=1))
    worker_lib = tmp_path / "worker" / "libhgv.so"
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0",
                      env={"HGV_LIBRARY": str(worker_lib)}) as cluster:
        dask = _table_of(engine.run_campaign(spec, tmp_path / "dask", scheduler=cluster.scheduler_address))
    assert _same(dask, one)
    assert worker_lib.is_file() and sidecar(worker_lib).is_file()
    assert not [p for p in (tmp_path / "dask").rglob("*") if p.suffix in (".so", ".o")]


def test_a_folder_of_another_campaign_is_refused(tmp_path: Path) -> None:
    spec = _spec(tmp_path)
    small = dataclasses.replace(spec, runs=2, controllers=("neso",))
    engine.run_campaign(small, tmp_path / "c", workers=1)
    with pytest.raises(InputError, match="holds another campaign"):
        engine.run_campaign(dataclasses.replace(small, seed=12), tmp_path / "c", workers=1)


@pytest.mark.parametrize("k,n", [(0, 10), (3, 10), (46, 100), (999, 1000), (1000, 1000)])
def test_clopper_pearson_matches_scipy(k: int, n: int) -> None:
    for conf in (0.90, 0.95):
        ci = stats.binomtest(k, n).proportion_ci(confidence_level=conf, method="exact")
        lo, hi = report.clopper_pearson(k, n, conf)
        assert lo == pytest.approx(ci.low, abs=1e-12) and hi == pytest.approx(ci.high, abs=1e-12)
    assert report.runs_needed(0.9973, 0.90) == 852


@pytest.mark.slow  # a campaign and its exports flown again: `make test-slow`
def test_an_exported_run_flies_its_row_again(tmp_path: Path, lib: Library) -> None:
    spec = _spec(tmp_path)
    out = tmp_path / "c"
    table = engine.run_campaign(spec, out, workers=1)
    paths = report.export_worst(spec, table, out, k=2)
    rows = table.to_pydict()
    for path in paths:
        ctrl, idx = path.stem.split("-")
        j = next(i for i in range(len(rows["run"])) if rows["run"][i] == int(idx) and rows["controller"][i] == ctrl)
        r = simulate(load(path), lib, "run")
        m = compute(r)
        # every metric and Theorem 1 column of the row, bit for bit (a null in the table is NaN)
        flown = {c: v for k, cols in runner.LIST_COLUMNS for c, v in zip(cols, m[k])}
        flown.update({k: m[k] for k in runner.SCALAR_COLUMNS})
        flown.update(in_flight.certificate(r))
        assert len(flown) > 60
        for col, v in flown.items():
            row = rows[col][j]
            assert (row is None and math.isnan(v)) or row == v, (path.name, col, row, v)
        assert m["status"] == rows["status"][j]
        assert main(["run", "--scenario", str(path), "--out", str(tmp_path / "r"), "--json",
                     "--allow-divergence"]) == 0


def test_each_run_gets_its_own_noise_seed_and_the_sample_values(tmp_path: Path) -> None:
    spec = _spec(tmp_path)
    vals = sampling.samples(spec)
    base = base_document(spec)
    docs = [document_for(spec, base, vals[i], i, "neso") for i in range(spec.runs)]
    seeds = {d["sensor"]["seed"] for d in docs}
    assert len(seeds) == spec.runs
    sc = parse(docs[3], "t")
    assert sc.plant_params[PLANT_PARAM.index("control_scale_z")] == vals[3, 0]  # the sample reaches the plant
    assert sc.noise_seed == docs[3]["sensor"]["seed"] and sc.noise_sigma[4] == vals[3, 3]
    assert docs[3]["disturbance"]["moment_N_m"] == [50.0 * vals[3, 1], 10.0 * vals[3, 1], 100.0 * vals[3, 1]]
    assert docs[3]["actuator"]["tau_s"][2] in (0.0, 0.02)


@pytest.mark.parametrize("sampler", cs.SAMPLERS)
def test_samplers_stay_in_their_boxes_and_depend_on_the_seed_only(tmp_path: Path, sampler: str) -> None:
    spec = dataclasses.replace(_spec(tmp_path, sampler), runs=64)
    a, b = sampling.samples(spec), sampling.samples(spec)
    np.testing.assert_array_equal(a, b)
    for j, d in enumerate(spec.dispersions):
        lo, hi = d.bounds()
        assert (a[:, j] >= lo).all() and (a[:, j] <= hi).all(), d.key
    assert not np.array_equal(a, sampling.samples(dataclasses.replace(spec, seed=12)))
    if sampler == "lhs":  # one point per stratum in every coordinate
        u = sampling.unit_design("lhs", 64, 3, 5)
        for j in range(3):
            assert sorted((u[:, j] * 64).astype(int)) == list(range(64))


@pytest.mark.parametrize("old,new,needle", [
    ('runs = 6', 'runs = 0', "key 'runs' must be an integer"),
    ('sampler = "{sampler}"', 'sampler = "halton"', "key 'sampler' must be one of"),
    ('[criteria]', '[criteria]\nrise_time = 3', "unknown criterion 'rise_time'"),
    ('key = "plant.control_scale_z"', 'key = "plant.control_scale_q"', "dispersion key 'plant.control_scale_q'"),
    ('dist = "uniform"', 'dist = "beta"', "dist must be one of"),
    ('lo = 0.7\nhi = 1.3', 'lo = 1.3\nhi = 0.7', "needs lo < hi"),
    ('lo = 0.7\nhi = 1.3', 'lo = 0.7\nhi = 0.7', "(uniform) needs lo < hi (a single value is dist = \"fixed\")"),
    ('lo = 0.0\nhi = 0.003', 'lo = 0.002\nhi = 0.002', "(truncnormal) needs lo < hi"),
    ('mean = 0.001\nsd = 0.001\nlo = 0.0', 'mean = 0.01\nsd = 0.001\nlo = 0.0', "needs lo <= mean <= hi"),
    ('key = "disturbance.moment_N_m"\nop = "scale"', 'key = "disturbance.form"\nop = "scale"',
     "'disturbance.form': [disturbance] form is not a number"),
    ('key = "plant.control_scale_z"\ndist = "uniform"\nlo = 0.7\nhi = 1.3',
     'key = "controller_params.use_neso"\ndist = "choice"\nvalues = [0, 1]', "the spec's 'controllers' sets it"),
    ('key = "plant.control_scale_z"\ndist = "uniform"\nlo = 0.7\nhi = 1.3',
     'key = "controller_params.period_s"\ndist = "uniform"\nlo = 0.01\nhi = 0.03', "its valid values are not an "
                                                                                   "interval"),
    ('key = "plant.control_scale_z"\ndist = "uniform"\nlo = 0.7\nhi = 1.3',
     'key = "controller_params.window_samples"\ndist = "uniform"\nlo = 10\nhi = 21', "takes integer values"),
    ('key = "plant.control_scale_z"\ndist = "uniform"\nlo = 0.7\nhi = 1.3',
     'key = "sensor.delay"\ndist = "choice"\nvalues = [0, 0.5]', "takes integer values"),
    ('key = "plant.control_scale_z"\ndist = "uniform"\nlo = 0.7\nhi = 1.3',
     'key = "sensor.seed"\ndist = "choice"\nvalues = [1, 2]', "every run draws its own noise seed"),
    ('key = "actuator.tau_s[2]"\ndist = "choice"\nvalues = [0.0, 0.02]',
     'key = "actuator.tau_s[2]"\ndist = "choice"\nvalues = [0.0, 0.02, 2.0]', "act_tau_z"),
    ('lo = 0.7\nhi = 1.3', 'lo = 0.7\nhi = 1.3\nmean = 1', "(uniform) takes ['lo', 'hi'], not ['mean']"),
    ('batch_size = 2', 'batch_size = 2\nworkers = 3', "unknown key(s) ['workers']"),
    ('key = "actuator.tau_s[2]"', 'key = "actuator.tau_s[7]"', "has no element 7"),
    ('lo = 0.7\nhi = 1.3', 'lo = 0.7\nhi = 13.0', "control_scale_z = 13"),
])
def test_a_bad_spec_is_refused_by_name(tmp_path: Path, old: str, new: str, needle: str) -> None:
    assert old in SMALL, old
    with pytest.raises(cs.SpecError, match=re_escape(needle)):
        _spec(tmp_path, "lhs", SMALL.replace(old, new, 1))


@pytest.mark.parametrize("key,values", [("controller_params.window_samples", "[10, 21]"), ("sensor.delay", "[0, 1]")])
def test_a_choice_over_valid_integers_is_accepted_and_flies_each_value(tmp_path: Path, key: str, values: str
                                                                       ) -> None:
    text = SMALL.replace('key = "plant.control_scale_z"\ndist = "uniform"\nlo = 0.7\nhi = 1.3',
                         f'key = "{key}"\ndist = "choice"\nvalues = {values}')
    spec = _spec(tmp_path, "random", text)
    rows = runner.run_batch(spec, sampling.samples(spec)[:4], list(range(4)), "neso")
    assert {r[key] for r in rows} <= set(json.loads(values)) and all(r["status"] == "ok" for r in rows)


def re_escape(s: str) -> str:
    return re.escape(s)


def test_the_shipped_specs_parse_and_name_their_quantities() -> None:
    for name in cs.shipped():
        spec = cs.load(name)
        assert spec.runs >= 1000 and set(spec.controllers) == {"neso", "backstepping"}
        doc = tomllib.loads((cs.SPEC_DIR / f"{name}.toml").read_text())
        assert len(doc["dispersion"]) == len(spec.dispersions)


def test_cli_campaign_writes_table_report_and_worst_runs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec_path = tmp_path / "s.toml"
    spec_path.write_text(SMALL.replace("{sampler}", "sobol"))
    assert main(["campaign", str(spec_path), "--out", str(tmp_path / "c"), "--workers", "1", "--runs", "4"]) == 0
    out = tmp_path / "c"
    for f in ("campaign.parquet", "manifest.json", "report.md", "summary.json", "campaign_histograms.png",
              "campaign_theorem1.png"):
        assert (out / f).exists(), f
    assert len(list((out / "worst").glob("*.toml"))) == 8
    # Theorem 1 in flight: its columns per channel, its share of runs inside the design's dv
    table = pq.read_table(out / engine.TABLE)
    for d in ("d1", "d2"):
        for q in ("ddot_peak", "r0", "obs_error_peak", "certificate_ratio", "estimate_ratio"):
            assert f"{q}_{d}_z" in table.column_names
    s = json.loads((out / "summary.json").read_text())
    inside = np.asarray(table.column("inside_design_d2").to_pylist())[np.asarray(table.column("controller")) == "neso"]
    assert s["controllers"]["neso"]["theorem1_in_flight"]["d2"]["fraction_inside_design_dv"] == inside.mean()
    assert "Theorem 1 in flight" in (out / "report.md").read_text()
    assert "neso:" in capsys.readouterr().out
    shutil.rmtree(out)


def test_envelopes_are_the_percentiles_of_the_runs_signals(tmp_path: Path, lib: Library) -> None:
    spec = dataclasses.replace(_spec(tmp_path), runs=4, controllers=("neso",))
    out = tmp_path / "c"
    engine.run_campaign(spec, out, workers=1)
    env = report.envelopes(spec, out)["neso"]
    sc = load("nominal")
    assert env["sideslip_deg"].shape == (5, sc.steps // runner.SERIES_EVERY)
    base, vals = base_document(spec), sampling.samples(spec)
    beta = []
    for i in range(4):
        r = simulate(parse(document_for(spec, base, vals[i], i, "neso"), "t"), lib, "run")
        beta.append(np.degrees(r.x[::runner.SERIES_EVERY, 7]))
    np.testing.assert_allclose(env["sideslip_deg"][2], np.median(np.vstack(beta), axis=0), rtol=0, atol=1e-12)
    np.testing.assert_allclose(env["sideslip_deg"][4], np.max(np.vstack(beta), axis=0), rtol=0, atol=1e-12)


def test_a_rate_sweep_ramps_the_parameters_over_each_duration(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                                              ) -> None:
    from runtime.campaign import rate_sweep

    spec_path = tmp_path / "s.toml"
    spec_path.write_text(SMALL.replace("{sampler}", "lhs").replace('controllers = ["neso", "backstepping"]',
                                                                   'controllers = ["neso"]'))
    out = tmp_path / "rs"
    assert main(["rate-sweep", str(spec_path), "--out", str(out), "--param", "moment_scale=1.2",
                 "--durations", "4,1", "--runs", "2", "--workers", "1", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert [(r["duration_s"], r["runs"]) for r in res["rows"]] == [(4.0, 2), (1.0, 2)]
    assert res["rows"][1]["rate_per_s"]["moment_scale"] == pytest.approx(0.2)
    for dur in ("4", "1"):
        sc = load(out / f"ramp_{dur}s" / "scenario.toml")
        seq = sc.plant_params_sequence()[7]  # moment_scale
        t = np.arange(sc.steps) * sc.period
        np.testing.assert_allclose(seq, np.interp(t, [0, 5, 5 + float(dur), 30], [1, 1, 1.2, 1.2]), atol=1e-15)
    assert (out / "rate_sweep.png").exists() and (out / "rate_sweep.md").exists()
    with pytest.raises(cs.SpecError, match="--param must be NAME=TO"):
        rate_sweep.parse_targets(["moment_scal=1.2"])


def test_evaluator_workers_run_with_numpy_threads_pinned_and_this_process_keeps_its_own(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import os

    monkeypatch.setenv("OMP_NUM_THREADS", "7")
    spec = dataclasses.replace(_spec(tmp_path), controllers=("neso",))
    with engine.Evaluator(spec, workers=2) as ev:
        assert ev._pool is not None  # the workers spawn on demand, after the pool is made
        seen = {ev._pool.submit(os.getenv, v).result() for v in engine.THREAD_VARS}
        assert seen == {"1"} and os.environ["OMP_NUM_THREADS"] == "1"
    assert os.environ["OMP_NUM_THREADS"] == "7"


@pytest.mark.parametrize("stage", ["scenario", "inputs", "flight", "row"])
def test_a_run_that_raises_is_recorded_and_its_batch_flies_on(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                              stage: str) -> None:
    spec = _spec(tmp_path)
    values = sampling.samples(spec)[:3]
    clean = runner.run_batch(spec, values, [0, 1, 2], "neso")
    real = {"scenario": runner.scn.parse, "inputs": runner.flight_inputs, "flight": runner.fly_summary,
            "row": runner.in_flight.from_summary}[stage]
    calls = {"n": 0}

    def second_raises(*args: object, **kw: object) -> object:
        calls["n"] += 1
        if calls["n"] == 2:
            raise RuntimeError(f"injected in the {stage} pass")
        return real(*args, **kw)

    target = {"scenario": (runner.scn, "parse"), "inputs": (runner, "flight_inputs"), "flight": (runner, "fly_summary"),
              "row": (runner.in_flight, "from_summary")}[stage]
    monkeypatch.setattr(*target, second_raises)
    rows = runner.run_batch(spec, values, [0, 1, 2], "neso")
    assert [r["run"] for r in rows] == [0, 1, 2]
    bad = rows[1]
    assert bad["status"] == f"error: RuntimeError: injected in the {stage} pass"
    # neither passed nor failed a criterion: counted apart from the rate (test_trust)
    assert bad["error"] is True and bad["passed"] is False and bad["diverged"] is None
    assert bad["robustness"] == -math.inf
    assert all(bad[f"pass_{n}"] is None and bad[f"margin_{n}"] is None for n in spec.criteria)
    assert rows[0]["error"] is False and rows[2]["error"] is False
    assert runner.SERIES_KEY not in bad and "sideslip_peak_deg" not in bad  # nothing of a half-made row
    for k in (0, 2):
        assert _same({c: [v] for c, v in rows[k].items() if c != runner.SERIES_KEY},
                     {c: [v] for c, v in clean[k].items() if c != runner.SERIES_KEY})
        got, want = rows[k][runner.SERIES_KEY], clean[k][runner.SERIES_KEY]
        assert list(got) == list(want)
        for name in want:
            np.testing.assert_array_equal(got[name], want[name])


def _small(tmp_path: Path) -> cs.CampaignSpec:
    return dataclasses.replace(_spec(tmp_path), runs=4, controllers=("neso",))


def test_a_folder_without_its_manifest_still_refuses_another_campaign(tmp_path: Path) -> None:
    small = _small(tmp_path)
    engine.run_campaign(small, tmp_path / "c", workers=1)
    (tmp_path / "c" / engine.MANIFEST).unlink()
    before = {p.name: p.read_bytes() for p in (tmp_path / "c" / engine.PARTS).iterdir()}
    with pytest.raises(InputError, match=r"holds another campaign: .*neso-0000000-0000001\.parquet belongs to spec"):
        engine.run_campaign(dataclasses.replace(small, seed=12), tmp_path / "c", workers=1)
    assert not (tmp_path / "c" / engine.MANIFEST).exists()  # nothing written
    assert {p.name: p.read_bytes() for p in (tmp_path / "c" / engine.PARTS).iterdir()} == before


@pytest.mark.parametrize("damage", ["truncated part", "empty part", "deleted series", "truncated series",
                                    "truncated manifest", "manifest not an object"])
def test_a_damaged_folder_is_named_and_its_runs_flown_again(tmp_path: Path, damage: str) -> None:
    small = _small(tmp_path)
    want = _table_of(engine.run_campaign(small, tmp_path / "ref", workers=1))
    out = tmp_path / "c"
    engine.run_campaign(small, out, workers=1)
    part = out / engine.PARTS / "neso-0000002-0000003.parquet"
    series = out / engine.SERIES / part.name
    if damage in ("truncated part", "truncated series"):
        target = part if damage == "truncated part" else series
        target.write_bytes(target.read_bytes()[: target.stat().st_size // 2])
    elif damage == "empty part":
        part.write_bytes(b"")
    elif damage == "deleted series":
        series.unlink()
    elif damage == "truncated manifest":
        p = out / engine.MANIFEST
        p.write_text(p.read_text()[:40])
    else:
        (out / engine.MANIFEST).write_text("[1, 2]")
    (out / engine.TABLE).unlink()
    with pytest.warns(engine.RecoveredPartWarning) as rec:
        got = _table_of(engine.run_campaign(small, out, workers=1))
    assert _same(got, want)
    msg = str(rec[0].message)
    if "manifest" in damage:
        assert "manifest.json" in msg and json.loads((out / engine.MANIFEST).read_text())["runs"] == 4
    else:
        assert part.name in msg and (part.with_name(part.name + ".bad").exists()
                                     or series.with_name(series.name + ".bad").exists())
        assert series.exists() and pq.read_table(series).num_rows == 2  # the signals are back


def test_an_unreachable_scheduler_writes_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(engine, "SCHEDULER_TIMEOUT_S", 1.0)  # the same refusal, sooner
    out = tmp_path / "c"
    with pytest.raises(InputError, match="--scheduler tcp://127.0.0.1:9: cannot reach"):
        engine.run_campaign(_small(tmp_path), out, scheduler="tcp://127.0.0.1:9")
    assert not out.exists() or not any(out.iterdir())


def test_a_scaled_quantity_s_column_says_it_is_a_factor(tmp_path: Path) -> None:
    spec = _small(tmp_path)
    row = runner.run_batch(spec, sampling.samples(spec)[:1], [0], "neso")[0]
    assert "disturbance.moment_N_m (factor)" in row and "disturbance.moment_N_m" not in row  # op = "scale"
    assert "plant.control_scale_z" in row  # op = "set": the key, in its own unit


def test_a_sequential_campaign_stops_each_controller_at_its_verdict_and_resumes_there(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "seq.toml"
    p.write_text(SMALL.replace("{sampler}", "random").replace("runs = 6", "runs = 40"))
    out = tmp_path / "s"
    assert main(["campaign", str(p), "--until-bound", "0.5", "--workers", "1", "--out", str(out), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)["controllers"]
    # neso passes these runs and backstepping fails them: with no failure (no success) the one-sided 90 %
    # bound crosses 0.5 after 4 runs, so both stop well before the spec's 40
    assert s["neso"]["until_bound"]["verdict"] == "met" and s["neso"]["lower_bound"] >= 0.5
    assert s["backstepping"]["until_bound"]["verdict"] == "cannot be met"
    assert 4 <= s["neso"]["runs"] < 40 and 4 <= s["backstepping"]["runs"] < 40
    before = pq.read_table(out / engine.TABLE).num_rows
    assert main(["campaign", str(p), "--until-bound", "0.5", "--workers", "1", "--out", str(out), "--json"]) == 0
    assert pq.read_table(out / engine.TABLE).num_rows == before  # decided: nothing more flown
    capsys.readouterr()
    assert main(["campaign", str(p), "--until-bound", "1.5", "--out", str(tmp_path / "bad")]) == 2
    assert "--until-bound must satisfy 0 < --until-bound < 1" in capsys.readouterr().err
    assert not (tmp_path / "bad").exists()


def test_another_base_scenario_and_seed_make_another_campaign(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                                              ) -> None:
    p = tmp_path / "c.toml"
    p.write_text(SMALL.replace("{sampler}", "random").replace('controllers = ["neso", "backstepping"]',
                                                              'controllers = ["neso"]').replace("runs = 6", "runs = 2"))
    assert main(["campaign", str(p), "--workers", "1", "--out", str(tmp_path / "a"), "--json"]) == 0
    assert main(["campaign", str(p), "--workers", "1", "--out", str(tmp_path / "a"), "--seed", "5"]) == 2
    assert "holds another campaign" in capsys.readouterr().err
    assert main(["campaign", str(p), "--workers", "1", "--scenario", "cleared", "--seed", "5", "--out",
                 str(tmp_path / "b"), "--json"]) == 0
    man = json.loads((tmp_path / "b" / engine.MANIFEST).read_text())
    assert man["root_seed"] == 5 and man["scenario"] == "cleared"
    a, b = (pq.read_table(tmp_path / x / engine.TABLE).to_pydict() for x in ("a", "b"))
    assert a["plant.control_scale_z"] != b["plant.control_scale_z"]  # other samples
    assert main(["campaign", str(p), "--scenario", "nosuch", "--out", str(tmp_path / "c")]) == 2
    assert "unknown scenario 'nosuch'" in capsys.readouterr().err
