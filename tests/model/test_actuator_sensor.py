"""Each uncertainty channel changes the plant the way it says: actuator lag, rate limit and bias;
sensor noise, bias and delay; the per-axis aerodynamic scales; ramped parameters; disturbance forms."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from model import interface
from model.layout import (
    ATTITUDE,
    CLOSED_LOOP_TELEMETRY_SLICES,
    LOOP_PARAM_DEFAULT,
    LOOP_PARAM_NAMES,
    NNOISE,
    PLANT_PARAM,
    PLANT_PARAM_DEFAULT,
    RATES,
)
from model.vehicle import Vehicle
from runtime.backend.binding import Library
from runtime.sim.closed_loop_run import simulate
from runtime.sim.scenario import SCENARIO_DIR, load
from runtime.sim.trim import level_glide

TEL = CLOSED_LOOP_TELEMETRY_SLICES


def _loop(**kw: float) -> np.ndarray:
    u = np.array(LOOP_PARAM_DEFAULT)
    for k, v in kw.items():
        u[LOOP_PARAM_NAMES.index(k)] = v
    return u


def _period(b1: Vehicle, u: np.ndarray, dc: list[float], da0: list[float], T: float = 0.02) -> np.ndarray:
    x = level_glide(b1, 50_000.0, 5000.0).state()
    f = interface.loop_period_function(b1)
    _, da, ok = f(x, da0, dc, np.zeros(3), PLANT_PARAM_DEFAULT, u, T)
    assert float(ok) == 1.0
    return np.asarray(da, dtype=np.float64).ravel()


def test_a_lag_follows_a_first_order_step_response_and_ideal_channels_apply_at_once(b1: Vehicle) -> None:
    da = _period(b1, _loop(act_tau_z=0.05), [0.01, -0.02, 0.1], [0.0, 0.0, 0.0])
    assert da[0] == 0.01 and da[1] == -0.02  # ideal: the command itself
    assert da[2] == pytest.approx(0.1 * (1.0 - math.exp(-0.02 / 0.05)), rel=1e-14)  # the exact response


def test_a_rate_limit_caps_the_lagged_deflection_rate(b1: Vehicle) -> None:
    da = _period(b1, _loop(act_tau_z=0.05, act_rate_z=1.0), [0.0, 0.0, 0.1], [0.0, 0.0, 0.0])
    assert da[2] == pytest.approx(1.0 * 0.02, rel=1e-12)  # (0.1 - da)/tau > 1 rad/s throughout
    da = _period(b1, _loop(act_rate_z=1.0), [0.0, 0.0, 0.1], [0.0, 0.0, 0.0])
    assert da[2] == pytest.approx(0.02, rel=1e-12)  # tau = 0: a pure rate limiter


def _lag_numeric(e0: float, tau: float, r: float, h: float, n: int) -> tuple[float, float]:
    """The mean and end of δa over h from δa = 0, δt = e0, by the midpoint rule with n steps of the ODE."""
    dt, d, area = h / n, 0.0, 0.0
    for _ in range(n):
        rate = (e0 - d) / tau
        rate = max(-r, min(r, rate)) if r > 0 else rate
        half = d + 0.5 * dt * rate
        rate_h = (e0 - half) / tau
        rate_h = max(-r, min(r, rate_h)) if r > 0 else rate_h
        area += dt * half
        d += dt * rate_h
    return area / h, d


@pytest.mark.parametrize("e0,tau,r", [(0.1, 0.05, 0.0), (-0.1, 0.05, 1.0), (0.2, 0.004, 2.0), (-0.03, 0.3, 0.5),
                                      (0.05, 0.001, 0.0), (0.3, 0.02, 30.0)])
def test_the_lag_solution_is_the_ode_s_solution(e0: float, tau: float, r: float) -> None:
    import casadi as ca

    from model import actuator_sensor as act

    da, dt, u = ca.SX.sym("da", 3), ca.SX.sym("dt", 3), ca.SX.sym("u", len(LOOP_PARAM_NAMES))
    f = ca.Function("lag", [da, dt, u], list(act.lag_over(da, dt, u, 0.01)))
    mean, end = f([0.0] * 3, [0.0, 0.0, e0], _loop(act_tau_z=tau, act_rate_z=r))
    want_mean, want_end = _lag_numeric(e0, tau, r, 0.01, n=20_000)
    assert float(mean[2]) == pytest.approx(want_mean, rel=1e-6, abs=1e-12)
    assert float(end[2]) == pytest.approx(want_end, rel=1e-6, abs=1e-12)


@pytest.mark.parametrize("tau,rate", [(0.0035, 0.0), (0.03, 0.0), (0.0035, 1.0), (0.3, 1.0)])
def test_two_sub_steps_of_a_period_are_close_to_many(b1: Vehicle, tau: float, rate: float) -> None:
    # The plant holds the lag's exact mean per RK4 step: second order in the step; 2 against 256 steps
    # of one period, the change of the body rates agrees to 2e-4 of its size (1e-4 seen).
    x = level_glide(b1, 50_000.0, 5000.0).state()
    u = _loop(**{f"act_{q}_{a}": v for a in "xyz" for q, v in (("tau", tau), ("rate", rate))})
    out = []
    for m in (2, 256):
        xn, _, ok = interface.loop_period_function(b1, m)(x, np.zeros(3), [0.05, -0.05, 0.1], np.zeros(3),
                                                          PLANT_PARAM_DEFAULT, u, 0.02)
        out.append(np.asarray(xn, dtype=np.float64).ravel())
    change = np.abs(out[1][RATES] - x[RATES])
    assert (np.abs(out[0][RATES] - out[1][RATES]) <= 2e-4 * change).all()


def _lagged_nominal(lib: Library, tau: float, rate: float) -> tuple[np.ndarray, np.ndarray, str]:
    sc = load("nominal")
    for a in "xyz":
        sc.loop_params[LOOP_PARAM_NAMES.index(f"act_tau_{a}")] = tau
        sc.loop_params[LOOP_PARAM_NAMES.index(f"act_rate_{a}")] = rate
    r = simulate(sc, lib, "run")
    return r.x, r.telemetry["delta_actual"], r.status


@pytest.mark.parametrize("rate", [0.0, 2.0])
def test_the_lag_flies_the_nominal_case_for_every_tau_and_tends_to_the_lag_free_run(lib: Library, rate: float
                                                                                   ) -> None:
    x0, d0, _ = _lagged_nominal(lib, 0.0, rate)  # the lag-free run (with the rate limit: a pure rate limiter)
    calm = np.abs(np.diff(d0[-250:], axis=0)).max()
    dist = {}
    for tau in (1e-6, 1e-4, 5e-4, 2e-3, 3.5e-3, 0.03, 0.3):
        x, d, status = _lagged_nominal(lib, tau, rate)
        assert status == "ok" and len(x) == len(x0), (tau, status)
        # no chatter: the deflection's largest period-to-period change over the last 5 s stays that of
        # the lag-free run (an explicit lag integrator chattered by 0.12-0.65 deg there)
        assert np.abs(np.diff(d[-250:], axis=0)).max() <= 1.2 * calm, tau
        dist[tau] = np.abs(x[:, ATTITUDE] - x0[:, ATTITUDE]).max()
    # converges as tau -> 0, at first order
    assert dist[1e-6] < dist[1e-4] < dist[5e-4] < dist[2e-3]
    assert dist[1e-6] <= 0.05 * dist[1e-4] and math.degrees(dist[1e-4]) < 2e-3


def test_an_actuator_bias_adds_to_the_command_before_saturation(b1: Vehicle) -> None:
    lim = b1.deflection_max[0]
    da = _period(b1, _loop(act_bias_x=0.01, act_bias_y=-0.01), [0.05, lim, 0.0], [0.0, 0.0, 0.0])
    assert da[0] == pytest.approx(0.06, rel=1e-15) and da[1] == pytest.approx(lim - 0.01, rel=1e-15)
    da = _period(b1, _loop(act_bias_x=0.01), [lim, 0.0, 0.0], [0.0, 0.0, 0.0])
    assert da[0] == lim  # saturated


def _one_step(b1: Vehicle, u: np.ndarray, noise: np.ndarray, y_delayed: np.ndarray) -> dict[str, np.ndarray]:
    sc = load("nominal")
    f = interface.closed_loop_step_function(b1)
    init = interface.controller_init_function()
    s = init(sc.x0[ATTITUDE], sc.x0[RATES])
    ls = np.concatenate([np.zeros(3), y_delayed])
    _, ls_next, _, tel = f(sc.x0, ls, s, sc.command, sc.md, sc.params, sc.plant_params, u, noise)
    tel = np.asarray(tel, dtype=np.float64).ravel()
    return {"measurement": tel[TEL["measurement"]], "next_delayed": np.asarray(ls_next).ravel()[3:],
            "y_true": np.concatenate([sc.x0[ATTITUDE], sc.x0[RATES]])}


def test_sensor_noise_and_bias_appear_in_the_measurement(b1: Vehicle) -> None:
    noise = np.array([1e-3, -2e-3, 3e-3, -4e-3, 5e-3, -6e-3])
    u = _loop(sensor_bias_beta=0.01, sensor_bias_wz1=-0.02)
    r = _one_step(b1, u, noise, np.zeros(6))
    bias = np.array([0.0, 0.01, 0.0, 0.0, 0.0, -0.02])
    np.testing.assert_allclose(r["measurement"], r["y_true"] + bias + noise, rtol=0, atol=1e-16)
    np.testing.assert_array_equal(r["next_delayed"], r["measurement"])  # carried for the delay


def test_a_transport_delay_gives_the_controller_the_previous_measurement(b1: Vehicle) -> None:
    prev = np.array([0.9, 0.01, 0.2, 0.1, -0.1, 0.05])
    r = _one_step(b1, _loop(sensor_delay=1.0), np.zeros(NNOISE), prev)
    np.testing.assert_array_equal(r["measurement"], prev)
    np.testing.assert_array_equal(r["next_delayed"], r["y_true"])


@pytest.mark.parametrize("name,moment,cdelta", [
    ("static_scale_x", [0], []), ("static_scale_y", [1], []), ("static_scale_z", [2], []),
    ("damping_scale_x", [0], []), ("damping_scale_y", [1], []), ("damping_scale_z", [2], []),
    ("control_scale_x", [], [(0, 0), (0, 1)]), ("control_scale_y", [], [(1, 0), (1, 1)]),
    ("control_scale_z", [], [(2, 2)]), ("cross_coupling_scale", [0, 1], [(0, 1), (1, 0)]),
])
def test_each_per_axis_scale_multiplies_its_terms_only(lib: Library, name: str, moment: list[int],
                                                       cdelta: list[tuple[int, int]]) -> None:
    x = np.array([50e3, 5000.0, 0.0, 0.0, 0.0, 0.0, 0.3, 0.05, 0.25, 0.1, -0.08, 0.06])
    out = {}
    for v in (0.0, 1.0, 2.0):
        p = np.array(PLANT_PARAM_DEFAULT)
        p[PLANT_PARAM.index(name)] = v
        out[v] = lib["hgv_aero"](x=x, delta=np.zeros(3), p=p)
    for key, want in (("moment_free", {(i,) for i in moment}), ("C_delta", set(cdelta))):
        a, b, c = (np.asarray(out[v][key]).reshape((3,) if key == "moment_free" else (3, 3)) for v in (0.0, 1.0, 2.0))
        np.testing.assert_allclose(c - b, b - a, rtol=1e-12, atol=1e-9)  # linear in the scale
        changed = {tuple(int(j) for j in i) for i in np.argwhere(np.abs(b - a) > 1e-9 * float(np.abs(b).max()))}
        assert changed == want, (key, changed, want)
    f = np.asarray(out[1.0]["forces"])
    np.testing.assert_array_equal(np.asarray(out[0.0]["forces"]), f)  # forces untouched


def test_a_ramped_parameter_has_its_value_at_every_period(lib: Library, tmp_path: Path) -> None:
    text = (SCENARIO_DIR / "nominal.toml").read_text()
    path = tmp_path / "ramp.toml"
    path.write_text(text + '\n[[plant_ramp]]\nparam = "control_scale_z"\nto = 0.7\nstart_s = 10.0\nduration_s = 5.0\n')
    sc = load(path)
    seq = sc.plant_params_sequence()[PLANT_PARAM.index("control_scale_z")]
    t = np.arange(sc.steps) * sc.period
    np.testing.assert_allclose(seq, np.interp(t, [0, 10, 15, 30], [1.0, 1.0, 0.7, 0.7]), rtol=0, atol=1e-15)
    run, step = simulate(sc, lib, "run"), simulate(sc, lib, "step")
    np.testing.assert_array_equal(run.x, step.x)  # the whole run takes the parameters per period
    assert not np.array_equal(run.x, simulate(load("nominal"), lib, "run").x)


def test_disturbance_forms() -> None:
    sc = load("nominal")
    sc.md_form, sc.md_ramp = "ramp", 4.0
    md = sc.disturbances()
    t = np.arange(sc.steps) * sc.period
    np.testing.assert_allclose(md[2], 100.0 * np.minimum(t / 4.0, 1.0))
    sc.md_form, sc.md_omega, sc.md_seed = "random", 2.0, 7
    a, b = sc.disturbances(), sc.disturbances()
    np.testing.assert_array_equal(a, b)  # a seeded sequence
    assert np.std(a[2]) == pytest.approx(100.0, rel=0.35)  # unit variance before the scale
    lag1 = np.corrcoef(a[2, :-1], a[2, 1:])[0, 1]
    assert lag1 == pytest.approx(math.exp(-2.0 * sc.period), abs=0.02)  # band-limited, corner 2 rad/s
    sc.md_seed = 8
    assert not np.array_equal(sc.disturbances(), a)


def test_noise_sequence_is_seeded_data() -> None:
    sc = load("nominal")
    assert not sc.noise_sequence().any()
    sc.noise_sigma = np.array([1e-3] * 3 + [1e-2] * 3)
    sc.noise_seed = 3
    n1, n2 = sc.noise_sequence(), sc.noise_sequence()
    np.testing.assert_array_equal(n1, n2)
    assert np.std(n1[0]) == pytest.approx(1e-3, rel=0.1) and np.std(n1[5]) == pytest.approx(1e-2, rel=0.1)


def test_vm_and_c_agree_on_a_realistic_loop(lib: Library) -> None:
    sc = load("nominal")
    sc.loop_params = _loop(act_tau_x=0.02, act_tau_y=0.03, act_tau_z=0.025, act_rate_z=1.0, act_bias_y=0.002,
                           sensor_bias_alpha=0.001, sensor_delay=1.0)
    sc.noise_sigma, sc.noise_seed = np.array([1e-4] * 3 + [1e-3] * 3), 5
    sc.duration = 2.0
    run, step, vm = (simulate(sc, lib, b) for b in ("run", "step", "casadi"))
    np.testing.assert_array_equal(run.x, step.x)
    np.testing.assert_array_equal(run.x, vm.x)
    assert np.abs(run.telemetry["delta_actual"] - run.telemetry["delta"]).max() > 1e-4  # the lag acts


def test_constant_per_period_inputs_are_views_of_one_column() -> None:
    sc = load("nominal")  # a constant Md, no plant ramp, no noise
    for seq, col in ((sc.disturbances(), sc.md), (sc.plant_params_sequence(), sc.plant_params),
                     (sc.noise_sequence(), np.zeros(6))):
        assert seq.shape == (col.size, sc.steps) and seq.strides[1] == 0 and not seq.flags.writeable
        np.testing.assert_array_equal(seq, np.repeat(col[:, None], sc.steps, axis=1))
    sc.noise_sigma, sc.noise_seed = np.full(6, 1e-3), 3
    assert sc.noise_sequence().flags.writeable  # noise is a sequence of its own
