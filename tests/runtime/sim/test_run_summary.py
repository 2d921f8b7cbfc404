"""The run summary: the generated fold equals CasADi's, the flown summary equals the recorded run's,
and the fold's reductions equal plain numpy reductions of the recorded samples."""

from __future__ import annotations

import dataclasses
import json
import math

import casadi as ca
import numpy as np
import pytest

from codegen import registry
from model import interface
from model import run_summary as model_summary
from model.layout import ATTITUDE, CLOSED_LOOP_TELEMETRY_SLICES, IDX, LOOP_PARAM_NAMES, NCLOSED_LOOP_TELEMETRY, RATES
from model.units import RAD2DEG
from model.vehicle import load_vehicle
from runtime.backend.binding import Library
from runtime.campaign.runner import SERIES_EVERY, series
from runtime.sim import run_summary
from runtime.sim.closed_loop_run import ClosedLoopResult, simulate, summarise, summary_of
from runtime.sim.metrics import compute, from_summary
from runtime.sim.scenario import Scenario, load
from runtime.stability import in_flight


def _tumbling() -> Scenario:
    sc = load("nominal")
    sc.md = np.array([3e4, 3e4, 3e4])  # far beyond the surfaces' authority: it leaves its model
    return sc


def _noisy_long() -> Scenario:
    sc = load("nominal")
    sc.duration = 41.0  # two calls of 1,500 periods, the second padded
    sc.noise_sigma = np.array([1e-4, 1e-4, 1e-4, 1e-3, 1e-3, 1e-3])
    sc.noise_seed = 7
    sc.loop_params = sc.loop_params.copy()
    sc.loop_params[0:3] = 0.02  # actuator lags
    sc.loop_params[LOOP_PARAM_NAMES.index("sensor_bias_beta")] = 2e-4
    return sc


CASES = {"nominal": lambda: load("nominal"), "backstepping": lambda: load("backstepping"),
         "low-fast": lambda: load("low-fast"), "tumbling": _tumbling, "noisy-long": _noisy_long}


def _same(a: object, b: object) -> bool:
    return json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)  # NaN equals NaN here


@pytest.mark.parametrize("case", sorted(CASES))
def test_the_flown_summary_gives_the_recorded_run_s_metrics_exactly(lib: Library, case: str) -> None:
    sc = CASES[case]()
    r = simulate(sc, lib, "run")
    smy, signals = summarise(sc, lib)
    assert (smy.samples, smy.diverged, smy.status, smy.warnings) == (r.t.size, r.diverged, r.status, r.warnings)
    m1, m2 = compute(r), from_summary(smy, sc, "run")
    assert [k for k in m1 if not _same(m1[k], m2[k])] == []
    c1, c2 = in_flight.certificate(r), in_flight.from_summary(smy, sc.params, sc.period)
    assert [k for k in c1 if not _same(c1[k], c2[k])] == []
    # the series: numpy's floored modulo on the recorded samples
    err = np.abs((r.x[:, ATTITUDE] - r.command + math.pi) % (2 * math.pi) - math.pi)
    want = np.degrees(np.hstack((err, r.x[:, [IDX["beta"]]], r.telemetry["delta"])))[::SERIES_EVERY]
    got = np.array(list(series(signals, smy.samples).values())).T
    assert got.shape[0] == len(range(0, sc.steps, SERIES_EVERY))
    np.testing.assert_array_equal(got[:want.shape[0]], want)
    assert np.isnan(got[want.shape[0]:]).all()
    if case == "tumbling":
        assert r.diverged and r.t.size < sc.steps and "left its model" in smy.status
    if case == "noisy-long":
        assert sc.steps > interface.RUN_STEPS and smy.samples == sc.steps


def test_the_generated_summary_equals_casadi_s_evaluation_bit_for_bit(lib: Library) -> None:
    sc = _noisy_long()
    sc.duration = 30.0
    f = registry.by_name()["hgv_closed_loop_summary"]
    ls = np.asarray(interface.loop_init_function()(sc.x0, sc.loop_params)).ravel()
    args = dict(x0=sc.x0, loop_state0=ls, state0=lib["hgv_controller_init"](attitude=sc.x0[6:9], rates=sc.x0[9:12])[
        "state"], summary0=np.asarray(interface.RUN_SUMMARY_INITIAL), command=sc.commands(), Md=sc.disturbances(),
        param=sc.params, p=sc.plant_params_sequence(), loop=sc.loop_params, noise=sc.noise_sequence(),
        setting=run_summary.settings(sc))
    c = lib["hgv_closed_loop_summary"](**args)
    vm = f.call({k: ca.DM(v) for k, v in args.items()})
    for name in f.name_out():
        np.testing.assert_array_equal(c[name].reshape(np.asarray(vm[name]).shape, order="F"), np.asarray(vm[name]),
                                      err_msg=name)


def _numpy_oracle(r: ClosedLoopResult) -> dict[str, object]:
    """Plain numpy reductions of the recorded samples, written apart from the fold."""
    sc, x, tel, T = r.scenario, r.x, r.telemetry, r.scenario.period
    t = r.t
    out: dict[str, object] = {}
    for key, q, yc in (("alpha", "alpha", sc.command[2]), ("bank", "gammaV", sc.command[0])):
        y, y0 = x[:, IDX[q]], sc.x0[IDX[q]]
        frac = (y - y0) / (yc - y0)
        out[f"{key}_rise_time_s"] = t[np.argmax(frac >= 0.9)] - t[np.argmax(frac >= 0.1)]
        outside = np.nonzero(np.abs(y - yc) > 0.02 * abs(yc - y0))[0]
        out[f"{key}_settling_time_s"] = t[outside[-1] + 1] - sc.step_time
        out[f"{key}_overshoot_deg"] = max(0.0, float(np.max((y - yc) * np.sign(yc - y0)))) * RAD2DEG
    out["sideslip_peak_deg"] = float(np.max(np.abs(x[:, IDX["beta"]]))) * RAD2DEG
    window = t >= t[-1] - 5.0 + 1e-9
    out["steady_state_error_deg"] = list(np.max(np.abs(x[window][:, ATTITUDE] - r.command[window]), axis=0) * RAD2DEG)
    seen = x[:, ATTITUDE] + sc.attitude_sensor_bias()
    out["measured_steady_state_error_deg"] = list(np.max(np.abs(seen[window] - r.command[window]), axis=0) * RAD2DEG)
    rates = x[:, RATES]
    out["max_body_rate_rad_s"] = [rates[np.argmax(np.abs(rates[:, i])), i] for i in range(3)]
    out["max_deflection_deg"] = list(np.max(np.abs(tel["delta"]), axis=0) * RAD2DEG)
    lim = np.asarray(load_vehicle(sc.vehicle).deflection_max)
    out["saturated_fraction"] = list(np.mean(np.abs(tel["delta_cmd"]) >= lim, axis=0))
    mode = tel["mode"]
    out["mode_switches"] = [int(np.any(mode[1:, g] != mode[:-1, g], axis=1).sum()) for g in (slice(0, 3), slice(3, 6))]
    out["trusted_fraction"] = [float(np.mean(np.all(mode[:, g] == 1.0, axis=1))) for g in (slice(0, 3), slice(3, 6))]
    k0 = int(np.searchsorted(t, run_summary.CONVERGED_S - 1e-9))
    d = np.hstack((tel["d1_true"], tel["d2_true"]))
    out["ddot_peak"] = list(np.max(np.abs(np.diff(d, axis=0)), axis=0) / T)
    out["obs_error_peak"] = list(np.max(np.abs(tel["obs_error"][k0:]), axis=0))
    return out


def test_the_fold_s_reductions_equal_numpy_s_on_a_recorded_run(lib: Library) -> None:
    sc = _noisy_long()
    r = simulate(sc, lib, "run")
    m, c, want = compute(r), in_flight.certificate(r), _numpy_oracle(r)
    assert m["mode_switches"][0] > 0  # the run switches modes
    for key in ("alpha_rise_time_s", "alpha_settling_time_s", "alpha_overshoot_deg", "bank_rise_time_s",
                "bank_settling_time_s", "bank_overshoot_deg", "sideslip_peak_deg", "steady_state_error_deg",
                "measured_steady_state_error_deg", "max_body_rate_rad_s", "max_deflection_deg", "saturated_fraction",
                "mode_switches", "trusted_fraction"):
        np.testing.assert_allclose(m[key], want[key], rtol=1e-12, atol=0, err_msg=key)
    got_rate = [c[f"ddot_peak_{d}_{ax}"] for d in ("d1", "d2") for ax in "xyz"]
    got_obs = [c[f"obs_error_peak_{d}_{ax}"] for d in ("d1", "d2") for ax in "xyz"]
    np.testing.assert_allclose(got_rate, want["ddot_peak"], rtol=1e-12)
    np.testing.assert_allclose(got_obs, want["obs_error_peak"], rtol=1e-12)


def test_a_biased_sensor_s_error_is_allowed_on_top_of_the_limit(lib: Library) -> None:
    sc = load("nominal")
    sc.loop_params = sc.loop_params.copy()
    sc.loop_params[LOOP_PARAM_NAMES.index("sensor_bias_alpha")] = np.radians(0.05)
    sc.noise_sigma = np.array([1e-5, 1e-5, 1e-5, 0.0, 0.0, 0.0])
    sc.noise_seed = 3
    m = compute(simulate(sc, lib, "run"))
    bound = m["sensor_error_bound_deg"]
    np.testing.assert_allclose(bound, np.degrees([3e-5, 3e-5, np.radians(0.05) + 3e-5]), rtol=1e-12)
    # the controller tracks the biased α: its measured error (without the noise) is small, the true one
    # about the bias
    assert m["measured_steady_state_error_deg"][2] < 0.01 < m["steady_state_error_deg"][2]
    np.testing.assert_allclose(m["steady_state_error_beyond_sensor_deg"],
                               np.maximum(0.0, np.array(m["steady_state_error_deg"]) - bound), rtol=1e-12)
    assert m["steady_state_error_beyond_sensor_deg"][2] < 0.01


def test_a_changed_sample_changes_the_recorded_summary(lib: Library) -> None:
    r = simulate(load("nominal"), lib, "run")
    x = r.x.copy()
    x[100, IDX["beta"]] = math.radians(3.0)  # a sideslip spike no flight had
    smy = summary_of(dataclasses.replace(r, x=x))
    assert smy.peak("beta_peak")[0] == pytest.approx(math.radians(3.0))
    assert summary_of(r).peak("beta_peak")[0] < math.radians(3.0)


def test_the_maxima_ignore_a_nan_sample_as_numpy_s_nanmax_does(lib: Library) -> None:
    r = simulate(load("nominal"), lib, "run")
    tel = dict(r.telemetry)
    delta = tel["delta"].copy()
    delta[200, 0] = math.nan  # a NaN in a counted sample (the plant's flag still 1): no peak of its own
    delta[300, 0] = -0.3  # and a larger deflection after it, which must still count
    tel["delta"] = delta  # (a NaN in the state is the plant leaving its model: the samples end there)
    smy = summary_of(dataclasses.replace(r, telemetry=tel))
    np.testing.assert_array_equal(smy.peak("delta_peak"), np.nanmax(np.abs(delta), axis=0))
    assert smy.peak("delta_peak")[0] == 0.3 and smy.samples == r.t.size and not smy.diverged


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_a_non_finite_next_state_ends_the_counted_samples(value: float) -> None:
    sc = load("nominal")
    n = 10
    x = np.tile(sc.x0, (n, 1))
    x_next = x.copy()
    x_next[4, IDX["V"]] = value
    tel = np.zeros((n, NCLOSED_LOOP_TELEMETRY))
    tel[:, CLOSED_LOOP_TELEMETRY_SLICES["ok"]] = 1.0  # the plant's own flag says nothing here
    acc, _ = run_summary.fold_recorded(sc, x, x_next, tel, sc.commands()[:, :n], n)
    smy = run_summary.read(acc, sc.period)
    assert smy.samples == 5 and smy.diverged and "from t = 0.08 s" in smy.status


@pytest.mark.parametrize("d", [0.0, -0.0, math.pi, -math.pi, 2 * math.pi, 3 * math.pi, -7.5, 1e3, 4.0 - 1e-15])
def test_the_wrapped_error_is_numpy_s_floored_modulo(d: float) -> None:
    a, b = ca.SX.sym("a"), ca.SX.sym("b")
    f = ca.Function("w", [a, b], [model_summary.wrapped_error(a, b)])
    for base in (0.0, 0.3, -2.0):
        want = abs((base + d - base + math.pi) % (2 * math.pi) - math.pi)
        assert float(f(base + d, base)) == want



@pytest.mark.parametrize("name, length", [("nominal", None), ("low-fast", 700), ("nominal", 1501)])
def test_the_generated_fold_of_a_recorded_run_is_casadis_bit_for_bit(lib: Library, name: str,
                                                                      length: int | None) -> None:
    """hgv_recorded_summary (the C path of run, runtime.fly and metrics) against CasADi's evaluation
    of the same Function, over a whole run, a short one (a padded chunk) and one past a chunk."""
    sc = load(name)
    r = simulate(sc, lib, "run")
    x = np.asarray(r.x, dtype=np.float64)
    if length is not None:
        x = np.resize(x, (length, x.shape[1]))  # a run of another length, its samples repeated
    tel = np.resize(np.hstack([r.telemetry[k] for k in CLOSED_LOOP_TELEMETRY_SLICES]),
                    (x.shape[0], NCLOSED_LOOP_TELEMETRY))
    x_next = np.vstack((x[1:], x[-1:]))
    cmd = np.resize(np.asarray(r.command, dtype=np.float64), (x.shape[0], 3)).T
    a_c, s_c = run_summary.fold_recorded(sc, x, x_next, tel, cmd, x.shape[0], lib)
    a_vm, s_vm = run_summary.fold_recorded(sc, x, x_next, tel, cmd, x.shape[0])
    np.testing.assert_array_equal(a_c, a_vm)
    np.testing.assert_array_equal(s_c, s_vm)
    assert r.library is lib and simulate(sc, None, "casadi").library is None


def test_the_blocked_fold_equals_one_flat_fold() -> None:
    """The generated fold runs in blocks of SUMMARY_BLOCK samples; the values are a flat fold's."""
    sc = load("nominal")
    n = 2 * interface.SUMMARY_BLOCK
    rng = np.random.default_rng(5)
    x = np.tile(sc.x0, (n, 1)) + rng.normal(0.0, 1e-3, (n, 12))
    x_next = np.vstack((x[1:], x[-1:]))
    tel = rng.normal(0.0, 1e-2, (n, NCLOSED_LOOP_TELEMETRY))
    tel[:, CLOSED_LOOP_TELEMETRY_SLICES["ok"]] = 1.0
    cmd = sc.commands()[:, :n]
    st = run_summary.settings(sc)
    a0 = np.asarray(interface.RUN_SUMMARY_INITIAL)
    blocked = interface.recorded_summary_function(n)
    flat = model_summary.update_function().mapaccum("flat", n, 1)
    a_b, s_b = blocked(a0, x.T, x_next.T, tel.T, cmd, st)
    accs, s_f = flat(a0, x.T, x_next.T, tel.T, cmd, np.tile(st[:, None], (1, n)))
    np.testing.assert_array_equal(np.asarray(a_b).ravel(), np.asarray(accs)[:, -1])
    np.testing.assert_array_equal(np.asarray(s_b), np.asarray(s_f))


@pytest.mark.parametrize("name", ["nominal", "low-fast"])
def test_the_flight_folds_what_the_campaign_and_the_record_fold(lib: Library, name: str) -> None:
    """hgv_closed_loop_flight (the run backend: histories and summary in one call) against the
    campaign's hgv_closed_loop_summary and against the fold of its own record, value for value."""
    sc = load(name)
    r = simulate(sc, lib, "run")
    assert r.recorded is not None
    flown = r.recorded[3].values
    campaign, _ = summarise(sc, lib)
    refolded = summary_of(dataclasses.replace(r, x=r.x.copy()))  # other arrays: folded anew
    for key in flown:
        if key in ("left_at", "x_left", "x_left_next", "alive"):  # where it stopped: the record's own
            continue
        np.testing.assert_array_equal(flown[key], campaign.values[key], err_msg=key)
        np.testing.assert_array_equal(flown[key], refolded.values[key], err_msg=key)
    with pytest.raises(ValueError):
        r.x[0, 0] = 0.0  # the record is read-only: its fold stays the fold of its arrays
    # an array swapped in the telemetry's dict is folded anew, not read from the record's fold
    beta = r.telemetry["e1"].copy()
    beta[100, 1] = math.radians(40.0)
    r.telemetry["e1"] = beta
    assert summary_of(r).values["beta_peak"] is not flown["beta_peak"]
