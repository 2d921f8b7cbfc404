"""The paper's Section 4 in closed loop, the three ways to fly it, and the scenario files."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pytest

from model.layout import IDX
from model.vehicle import load_vehicle
from runtime import validation
from runtime.backend.binding import Library
from runtime.cli.main import main
from runtime.sim.closed_loop_run import ClosedLoopResult, simulate
from runtime.sim.metrics import compute
from runtime.sim.scenario import SCENARIO_DIR, ScenarioError, load, shipped


@pytest.fixture(scope="module")
def runs(lib: Library) -> dict[str, ClosedLoopResult]:
    return {name: simulate(load(name), lib) for name in ("nominal", "backstepping", "low-fast")}


def test_every_shipped_scenario_loads() -> None:
    assert {"nominal", "backstepping", "low-fast"} <= set(shipped())
    for name in shipped():
        sc = load(name)
        assert sc.steps == 1500 and sc.period == 0.02


def test_nominal_tracks_within_the_papers_accuracy(runs: dict[str, ClosedLoopResult]) -> None:
    m = compute(runs["nominal"])
    assert not m["diverged"], m["status"]
    assert max(m["steady_state_error_deg"]) < 0.05, m["steady_state_error_deg"]
    assert max(m["max_deflection_deg"]) <= 20.0 + 1e-12


def test_low_fast_tracks_within_the_papers_accuracy(runs: dict[str, ClosedLoopResult]) -> None:
    m = compute(runs["low-fast"])
    assert not m["diverged"] and max(m["steady_state_error_deg"]) < 0.05


def test_baseline_is_at_least_5x_worse_or_diverges(runs: dict[str, ClosedLoopResult]) -> None:
    nominal, base = compute(runs["nominal"]), compute(runs["backstepping"])
    assert base["diverged"] or max(base["steady_state_error_deg"]) >= 5 * max(nominal["steady_state_error_deg"])


@pytest.mark.parametrize("name", ["nominal", "low-fast"])
def test_neso_estimates_track_the_true_uncertainties(runs: dict[str, ClosedLoopResult], name: str) -> None:
    """After the reversal (t >= 12 s): |d̂2 − d2| < 1e-3 rad/s², |d̂1 − d1| < 1e-4 rad/s."""
    r = runs[name]
    tel, late = r.telemetry, r.t >= 12.0
    assert np.max(np.abs(tel["d2_hat"][late] - tel["d2_true"][late])) < 1e-3
    assert np.max(np.abs(tel["d1_hat"][late] - tel["d1_true"][late])) < 1e-4
    assert np.max(np.abs(tel["d2_true"][late])) > 0.1  # there is something to estimate


def test_whole_run_equals_stepping_and_casadi(lib: Library, runs: dict[str, ClosedLoopResult]) -> None:
    sc = load("nominal")
    whole = runs["nominal"]
    stepped = simulate(sc, lib, "step")
    np.testing.assert_array_equal(whole.x, stepped.x)
    for k in whole.telemetry:
        np.testing.assert_array_equal(whole.telemetry[k], stepped.telemetry[k], err_msg=k)
    vm = simulate(sc, None, "casadi")
    np.testing.assert_array_equal(whole.x, vm.x)
    np.testing.assert_array_equal(whole.telemetry["delta"], vm.telemetry["delta"])


def test_a_run_longer_than_one_call_is_chunked(lib: Library, tmp_path: Path) -> None:
    text = (SCENARIO_DIR / "low-fast.toml").read_text().replace("duration_s = 30.0", "duration_s = 31.0")
    p = tmp_path / "long.toml"
    p.write_text(text)
    sc = load(p)
    a, b = simulate(sc, lib, "run"), simulate(sc, lib, "step")
    assert a.t.size == 1550
    np.testing.assert_array_equal(a.x, b.x)
    for k in a.telemetry:  # the first call's histories written in place, the short second one's copied
        np.testing.assert_array_equal(a.telemetry[k], b.telemetry[k], err_msg=k)


def test_cli_run_writes_the_results(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "nominal"
    assert main(["run", "--scenario", "nominal", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    keys = {"alpha_rise_time_s", "alpha_settling_time_s", "alpha_overshoot_deg", "bank_rise_time_s",
            "bank_settling_time_s", "bank_overshoot_deg", "sideslip_peak_deg", "steady_state_error_deg",
            "max_body_rate_rad_s", "max_deflection_deg", "saturated_fraction", "diverged"}
    assert keys <= set(m)
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert {"t_s", "alpha_rad", "d2_hat_wx1_rad_s2", "d2_true_wx1_rad_s2", "delta_z_rad", "x1r_gammaV_rad",
            "mode_wz1_flag", "ok_flag", "Md_z_N_m", "k1_alpha_1_s"} <= set(header)
    from model.layout import CLOSED_LOOP_TELEMETRY, TELEMETRY_CHANNELS

    assert [k for k, _ in CLOSED_LOOP_TELEMETRY] == list(TELEMETRY_CHANNELS)  # every signal has its units
    assert all(len(TELEMETRY_CHANNELS[k][0]) == len(TELEMETRY_CHANNELS[k][1]) == n for k, n in CLOSED_LOOP_TELEMETRY)
    assert all(re.search(r"_(m|rad|rad_s|rad_s2|s|flag|1_s|N_m|m_s)$", h) for h in header), header
    figs = sorted(p.name for p in out.glob("fig*.png"))
    assert [f[:5] for f in figs] == [f"fig{n:02d}" for n in range(5, 20)]
    assert main(["run", "--scenario", "nominal", "--controller", "backstepping", "--out", str(tmp_path / "b")]) == 1
    assert (tmp_path / "b" / "fig22_baseline_deflections.png").exists()


def _broken(tmp_path: Path, old: str, new: str) -> Path:
    text = (SCENARIO_DIR / "nominal.toml").read_text()
    assert old in text, old
    p = tmp_path / "bad.toml"
    p.write_text(text.replace(old, new, 1))
    return p


@pytest.mark.parametrize("old,new,needle", [
    ("speed_m_s = 5000.0", "speed_m_s = -5.0", "[initial] speed_m_s must be > 0"),
    ("speed_m_s = 5000.0", "", "missing key 'speed_m_s' in [initial]"),
    ("altitude_m = 50000.0", "altitude_m = 95000.0", "altitude_m = 95000.0 must satisfy"),
    ("alpha_deg = 15.0", 'alpha_deg = "high"', "[command] alpha_deg must be a finite number"),
    ('form = "constant"', 'form = "gusty"', "[disturbance] form must be"),
    ("moment_N_m = [50.0, 10.0, 100.0]", "moment_N_m = [50.0, 10.0]", "moment_N_m must be a list of 3"),
    ('controller = "neso"', 'controller = "pid"', "key 'controller' must be"),
    ("duration_s = 30.0", "duration_s = 30.01", "whole multiple of the period"),
    ("[command]", "[commands]", "unknown key(s) ['commands']"),
    ("step_time_s = 0.0", "step_time_s = 0.0\nramp = 1", "unknown key(s) ['ramp'] in [command]"),
    ('vehicle = "b1"', 'vehicle = "x51"', "key 'vehicle': unknown vehicle 'x51'"),
    ("[disturbance]", "[controller_params]\nwindow_samples = 0\n\n[disturbance]", "window_samples = 0.0 must satisfy"),
    # a key without its unit (4 meant as deg/s^2 would fly 229 deg/s^2): refused, the key with its unit named
    ("[disturbance]", "[controller_params]\ncmd_accel = [4.0, 20.0, 20.0]\n\n[disturbance]",
     "cmd_accel is written cmd_accel_rad_s2 (its unit, rad/s^2, in its name)"),
    ("[disturbance]", "[controller_params]\nwindow = 0.4\n\n[disturbance]", "window is written window_samples"),
    ("[disturbance]", "[controller_params]\nneso1 = [30, 50, 1.5, 1e-4]\n\n[disturbance]", "neso1 exponent a = 1.5"),
    ("[disturbance]", "[plant]\nmass_scale = 0\n\n[disturbance]", "[plant] mass_scale = 0.0 must satisfy"),
    ('name = "nominal"', "name = ", "malformed TOML"),
    ('form = "constant"', 'form = "constant"\nomega_rad_s = "garbage"', "[disturbance] omega_rad_s must be a finite"),
    ('form = "constant"', "form = 3", "[disturbance] form must be"),
    ('description = "paper', 'description = 5 # "paper', "key 'description' must be a string"),
    ('vehicle = "b1"', "vehicle = 1", "key 'vehicle' must be a vehicle name or path"),
    ("[disturbance]", "[controller_params]\nuse_neso = 0\n\n[disturbance]", "use_neso = 0 contradicts controller"),
    ("duration_s = 30.0", "duration_s = 1e9", "at most 200000 samples per run"),
    ("duration_s = 30.0", "duration_s = 1e308", "at most 200000 samples per run"),
    # the controller's input ranges, the table the C wrapper's input and init checks are generated from
    ("rates_rad_s = [0.0, 0.0, 0.0]", "rates_rad_s = [1e300, 0.0, 0.0]", "[initial] rates_rad_s[0] = 1e+300 must"),
    ("rates_rad_s = [0.0, 0.0, 0.0]", "rates_rad_s = [0.0, 25.0, 0.0]", "[initial] rates_rad_s[1] = 25 must satisfy"),
    ("gammaV_deg = 60.0", "gammaV_deg = 1e6", "[initial] gammaV_deg = 1e+06 must satisfy -720 <="),
    ("alpha_deg = 15.0", "alpha_deg = 95.0", "[command] alpha_deg = 95 must satisfy"),
])
def test_malformed_scenario_names_the_key(tmp_path: Path, old: str, new: str, needle: str) -> None:
    with pytest.raises(ScenarioError, match=re.escape(needle)):
        load(_broken(tmp_path, old, new))


@pytest.mark.parametrize("old,new", [("rates_rad_s = [0.0, 0.0, 0.0]", "rates_rad_s = [25.0, 0.0, 0.0]"),
                                     ("alpha_deg = 15.0", "alpha_deg = 95.0")])
def test_run_refuses_what_the_c_wrapper_refuses_before_anything_runs(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                                     old: str, new: str) -> None:
    assert main(["run", "--scenario", str(_broken(tmp_path, old, new)), "--out", str(tmp_path / "r")]) == 2
    assert "the controller's input range" in capsys.readouterr().err and not (tmp_path / "r").exists()


def test_a_random_disturbance_of_a_tiny_corner_is_a_finite_random_constant() -> None:
    sc = load("nominal")
    sc.md_form, sc.md_omega, sc.md_seed = "random", 1e-20, 3
    md = sc.disturbances()
    assert np.isfinite(md).all() and np.ptp(md, axis=1).max() < 1e-6 * np.abs(md).max()


def test_unknown_scenario(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["run", "--scenario", "nosuch", "--out", str(tmp_path)]) == 2
    assert "unknown scenario 'nosuch'" in capsys.readouterr().err


def test_a_run_that_leaves_the_model_names_the_condition_and_keeps_no_row_after(lib: Library) -> None:
    sc = load("nominal")
    sc.md = np.array([3e4, 3e4, 3e4])  # far beyond the surfaces' authority: the vehicle tumbles
    runs = {b: simulate(sc, lib, b) for b in ("run", "step")}
    for b, r in runs.items():
        assert r.diverged and "the plant left its model in the period from t = " in r.status, b
        assert "|beta| < 90 deg (sideslip) does not hold: beta = " in r.status, r.status
        assert r.x.shape[0] < sc.steps and np.isfinite(r.x).all()
        assert all(validation.state_violations(x) == [] for x in r.x), "every kept row is inside the model"
    np.testing.assert_array_equal(runs["run"].x, runs["step"].x)


def test_the_paper_run_flies_outside_the_alpha_tables_and_says_so(lib: Library) -> None:
    sc = load("nominal")
    r = simulate(sc, lib, "run")
    assert r.status == "ok" and not r.diverged
    names = {w["name"]: w for w in r.warnings}
    alpha = np.asarray(r.x[:, IDX["alpha"]])
    grid = load_vehicle(sc.vehicle).table_alpha
    outside = int(((alpha < grid[0]) | (alpha > grid[-1])).sum())
    assert outside > 0 and names["alpha_outside_aero_tables"]["samples"] == outside
    assert "mach_outside_aero_tables" not in names  # Mach 15 is inside [5, 24]


def test_aero_warnings_count_each_quantity(lib: Library) -> None:
    r = simulate(load("nominal"), lib, "run")
    flags = np.zeros((r.t.size, 2))
    flags[3:7, 0] = 1.0
    w = compute(dataclasses.replace(r, telemetry={**r.telemetry, "aero_outside": flags}))["warnings"]
    assert [x["name"] for x in w] == ["mach_outside_aero_tables"]
    assert w[0]["samples"] == 4 and w[0]["of"] == r.t.size and w[0]["first_t_s"] == pytest.approx(0.06)


def test_diagnostics_count_switches_trust_and_estimate_errors(lib: Library) -> None:
    r = simulate(load("nominal"), lib, "run")
    d = compute(r)
    mode = r.telemetry["mode"]
    assert d["mode_switches"][0] == int(np.any(mode[1:, :3] != mode[:-1, :3], axis=1).sum())
    assert d["trusted_fraction"][1] == pytest.approx(float(np.mean(np.all(mode[:, 3:] == 1.0, axis=1))))
    err = np.abs(r.telemetry["d2_hat"] - r.telemetry["d2_true"]).max(axis=0)
    assert d["d2_estimate_error_peak"] == [float(v) for v in err]
    base = compute(simulate(load("backstepping"), lib, "run"))
    assert base["trusted_fraction"] == [0.0, 0.0] and base["mode_switches"] == [0, 0]  # no NESO, no switching


def test_the_initial_states_are_the_functions_own_per_code_and_read_only(lib: Library) -> None:
    """The remembered initial states are what the loop's and the controller's init functions give
    for that x0, that loop and that code (the library's or CasADi's), and cannot be changed."""
    from model import interface
    from model.layout import LOOP_STATE_SLICES
    from runtime.sim.closed_loop_run import initial_states

    sc = load("nominal")
    other = sc.x0.copy()
    other[IDX["alpha"]] += 0.01
    for x0 in (sc.x0, other):
        for folder in (lib, None):
            ls, s = initial_states(x0, sc.loop_params, folder)
            want_ls = np.asarray(interface.loop_init_function()(x0, sc.loop_params)).ravel()
            y0 = want_ls[LOOP_STATE_SLICES["y_delayed"]]
            want_s = (lib["hgv_controller_init"](attitude=y0[:3], rates=y0[3:])["state"] if folder is not None
                      else np.asarray(interface.controller_init_function()(y0[:3], y0[3:])).ravel())
            np.testing.assert_array_equal(ls, want_ls)
            np.testing.assert_array_equal(s, want_s)
            assert not ls.flags.writeable and not s.flags.writeable
    a, b = initial_states(sc.x0, sc.loop_params, lib)[1], initial_states(other, sc.loop_params, lib)[1]
    assert not np.array_equal(a, b)  # each x0 its own


def test_a_repeated_column_is_a_read_only_view_of_the_column() -> None:
    from runtime.sim.scenario import repeated_column

    col = np.array([1.0, -2.0, 3.5])
    seq = repeated_column(col, 7)
    np.testing.assert_array_equal(seq, np.broadcast_to(col[:, None], (3, 7)))
    assert not seq.flags.writeable and np.shares_memory(seq, col)
    with pytest.raises(ValueError):
        seq[0, 0] = 0.0


@pytest.mark.parametrize("form", ["constant", "sine"])
def test_the_results_disturbance_is_the_scenarios_at_each_sample_and_read_only(lib: Library, form: str) -> None:
    sc = dataclasses.replace(load("nominal"), md_form=form, md_omega=0.5, duration=2.0)
    r = simulate(sc, lib, "run")
    np.testing.assert_array_equal(r.md, sc.disturbances().T[: r.x.shape[0]])
    assert r.md.shape == (r.x.shape[0], 3) and not r.md.flags.writeable
