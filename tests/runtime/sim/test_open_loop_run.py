"""Open-loop runs: C and CasADi agree bit for bit; leaving the model stops the run, keeping the data."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from model.layout import PLANT_PARAM_DEFAULT
from model.vehicle import Vehicle
from runtime.backend.binding import Library
from runtime.backend.evaluators import CasadiPlant, CPlant
from runtime.cli.main import main
from runtime.errors import InputError
from runtime.paper.reference import table2_state
from runtime.sim.open_loop_run import Schedule, simulate
from runtime.sim.timeseries_csv import read_csv

DEG = math.pi / 180.0


def _table2() -> np.ndarray:
    return table2_state()


def test_c_and_casadi_backends_agree_bit_for_bit(lib: Library, b1: Vehicle) -> None:
    sched = Schedule.build([(0.5, [2 * DEG, -3 * DEG, -5 * DEG]), (1.5, [0.0, 25 * DEG, 0.0])])
    args = (_table2(), sched, [50.0, 10.0, 100.0], PLANT_PARAM_DEFAULT, 3.0, 0.02, 2)
    rc, rv = simulate(CPlant(lib), *args), simulate(CasadiPlant(b1), *args)
    assert rc.ok and rv.ok
    np.testing.assert_array_equal(rc.x, rv.x)
    for k in rc.out:
        np.testing.assert_array_equal(rc.out[k], rv.out[k], err_msg=k)
    assert np.max(np.abs(rc.x[:, 9:12])) > 0.01  # the deflections did act


def test_leaving_the_atmosphere_stops_the_run_and_keeps_the_samples(lib: Library) -> None:
    x0 = _table2()
    x0[0], x0[2] = 85_000.0, 30 * DEG
    r = simulate(CPlant(lib), x0, Schedule.build([]), [0, 0, 0], PLANT_PARAM_DEFAULT, 10.0, 0.02)
    assert not r.ok and "altitude left the atmosphere model" in r.status
    assert r.stopped_at is not None and 0.0 < r.stopped_at < 10.0
    assert len(r.t) == len(r.x) > 10 and np.isfinite(r.x).all()


@pytest.mark.parametrize(
    "kwargs,needle",
    [
        ({"duration": -1.0}, "duration must be > 0"),
        ({"dt": 0.0}, "dt must be > 0"),
        ({"duration": 1.0, "dt": 0.3}, "whole multiple of dt"),
        ({"substeps": 0}, "substeps must be an integer with 1 <= substeps <= 1000"),
        ({"substeps": 10**8}, "substeps must be an integer with 1 <= substeps <= 1000"),
        ({"substeps": 2.0}, "substeps must be an integer"),
        ({"duration": 1e9}, "at most 200000 samples per run"),
        ({"dt": 1e-300}, "at most 200000 samples per run"),
        ({"duration": 1e308, "dt": 1e-308}, "at most 200000 samples per run"),
        ({"md": [0.0, float("nan"), 0.0]}, "disturbance Md[1] must be finite"),
        ({"p": [1.0] * 9 + [0.01] + [1.0] * 13}, "earth_rate = 0.01 must satisfy"),
        ({"p": [0.0] + [1.0] * 8 + [0.0] + [1.0] * 13}, "inertia_scale_x = 0.0 must satisfy"),
        ({"p": [1.0] * 9 + [0.0] + [1.0] * 9 + [11.0] + [1.0] * 3}, "cross_coupling_scale = 11.0 must satisfy"),
        ({"p": [1.0] * 9 + [0.0] + [1.0] * 11 + [-11.0, 1.0]}, "rudder_scale = -11.0 must satisfy"),
    ],
)
def test_bad_run_inputs_are_named(lib: Library, kwargs: dict[str, object], needle: str) -> None:
    args: dict[str, object] = {"md": [0.0] * 3, "p": PLANT_PARAM_DEFAULT, "duration": 1.0, "dt": 0.02}
    args.update(kwargs)
    with pytest.raises(InputError, match=needle.replace("[", r"\[").replace("]", r"\]")):
        simulate(CPlant(lib), _table2(), Schedule.build([]), **args)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "index,value,needle",
    [(1, 0.0, "speed V > 0 m/s does not hold: V = 0 m/s"),
     (0, -5.0, "altitude H inside the atmosphere model (0 <= H <= 86000 m) does not hold: H = -5 m"),
     (7, 95 * DEG, "|beta| < 90 deg (sideslip) does not hold: beta = 95 deg"),
     (2, -95 * DEG, "|theta| < 90 deg (flight-path angle) does not hold"),
     (5, 95 * DEG, "|phi| < 90 deg (latitude) does not hold"),
     (8, float("inf"), "state alpha is not finite")],
)
def test_bad_initial_state_is_named(lib: Library, index: int, value: float, needle: str) -> None:
    x0 = _table2()
    x0[index] = value
    with pytest.raises(InputError, match=needle.replace("|", r"\|").replace("(", r"\(").replace(")", r"\)")):
        simulate(CPlant(lib), x0, Schedule.build([]), [0, 0, 0], PLANT_PARAM_DEFAULT, 1.0)


def test_schedule_rejects_non_finite_deflection() -> None:
    with pytest.raises(InputError, match=r"deflection at t=1.0\[2\] must be finite"):
        Schedule.build([(1.0, [0.0, 0.0, float("nan")])])


def test_schedule_is_piecewise_constant() -> None:
    s = Schedule.build([(2.0, [0.0, 0.0, 0.2]), (1.0, [0.1, 0.0, 0.0])], initial=[0.0, 0.0, -0.05])
    assert s.at(0.5).tolist() == [0.0, 0.0, -0.05]
    assert s.at(1.0).tolist() == [0.1, 0.0, 0.0] and s.at(1.99).tolist() == [0.1, 0.0, 0.0]
    assert s.at(7.0).tolist() == [0.0, 0.0, 0.2]


def test_cli_plant_writes_csv_figure_and_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    rc = main(["plant", "--out", str(out), "--duration", "2", "--about-trim", "--deflection", "0.5:0,0,-1"])
    assert rc == 0, capsys.readouterr().err
    cols = read_csv(out / "timeseries.csv")
    assert len(cols["t_s"]) == 101 and cols["t_s"][-1] == pytest.approx(2.0)
    assert cols["delta_z_cmd_rad"][0] == pytest.approx(-2.9285 * DEG, abs=1e-4 * DEG)
    assert cols["delta_z_cmd_rad"][-1] == pytest.approx(-3.9285 * DEG, abs=1e-4 * DEG)
    assert cols["wz1_rad_s"][-1] > 0.0  # elevator up (negative) pitches the nose up
    assert (out / "open_loop.png").stat().st_size > 10_000
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok" and summary["backend"] == "c"


def test_cli_plant_with_a_user_vehicle_flies_its_own_c_and_equals_casadi(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], own_vehicle: Path) -> None:
    runs = {}
    for backend in ("auto", "casadi"):
        rc = main(["plant", "--out", str(tmp_path / backend), "--vehicle", str(own_vehicle), "--backend", backend,
                   "--duration", "0.2", "--json"])
        assert rc == 0
        runs[backend] = json.loads(capsys.readouterr().out)
    assert runs["auto"]["backend"] == "c" and runs["casadi"]["backend"] == "casadi"
    assert runs["auto"]["vehicle"] == "B1-own"
    c, vm = (read_csv(tmp_path / b / "timeseries.csv") for b in ("auto", "casadi"))
    assert set(c) == set(vm) and all(np.array_equal(c[k], vm[k]) for k in c)  # the same model, the same numbers


def test_cli_plant_stopping_early_exits_1_and_keeps_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "up"
    rc = main(["plant", "--out", str(out), "--start", "table2", "--set", "H=85500,theta_deg=30", "--duration", "5"])
    assert rc == 1
    assert "altitude left the atmosphere model" in capsys.readouterr().err
    assert len(read_csv(out / "timeseries.csv")["t_s"]) > 1


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--set", "V=-5"], "speed V > 0 m/s does not hold: V = -5 m/s"),
        (["--set", "Q=1"], "unknown state 'Q'"),
        (["--param", "density_scale=-1"], "density_scale = -1.0 must satisfy"),
        (["--param", "warp=2"], "unknown plant parameter 'warp'"),
        (["--deflection", "1:0,0"], "must give 3 deflections"),
        (["--deflection", "x"], "must be T:DX,DY,DZ"),
        (["--disturbance", "50,ten,100"], "--disturbance '50,ten,100' must be 3 comma-separated numbers"),
        (["--disturbance", "50,10"], "must be 3 comma-separated numbers, got 2"),
        (["--dt", "0"], "dt must be > 0"),
        (["--start", "table2", "--about-trim"], "--about-trim needs --start trim"),
    ],
)
def test_cli_plant_bad_input_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str],
                                     needle: str) -> None:
    assert main(["plant", "--out", str(tmp_path / "x"), "--duration", "0.2", *args]) == 2
    assert needle in capsys.readouterr().err
