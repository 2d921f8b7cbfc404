"""Each block of the controller against its equation (paper Section 3)."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from model import controller as ctl
from model import controller_params as cp
from model.layout import CONTROLLER_STATE_SLICES as CS
from model.layout import CONTROLLER_TELEMETRY_SLICES, NCONTROLLER_STATE
from model.neso import neso_step
from model.vehicle import Vehicle
from runtime.backend.binding import Library

DEG = math.pi / 180.0
SL = CONTROLLER_TELEMETRY_SLICES


def _params(**over: list[float]) -> np.ndarray:
    p = np.array(cp.DEFAULT)
    for k, v in over.items():
        p[cp.slice_of(k)] = v
    return p


def test_command_filter_reaches_a_step_within_its_acceleration_limit() -> None:
    x, v, c, r, h0, h = (ca.SX.sym(n, k) for n, k in (("x", 3), ("v", 3), ("c", 3), ("r", 3), ("h0", 1), ("h", 1)))
    f = ca.Function("td", [x, v, c, r, h0, h], list(ctl.td_step(x, v, c, r, h0, h)))
    r_val = np.array([5, 20, 20]) * DEG
    xs, vs = np.array([60, 0, 0]) * DEG, np.zeros(3)
    target = np.array([-60, 0, 15]) * DEG
    hist = []
    for _ in range(1000):  # 20 s
        xn, vn = (np.asarray(o).ravel() for o in f(xs, vs, target, r_val, 0.02, 0.02))
        hist.append((vn - vs) / 0.02)
        xs, vs = xn, vn
    acc = np.abs(np.array(hist))
    assert np.all(acc <= r_val * (1 + 1e-12)), acc.max(axis=0) / r_val
    np.testing.assert_allclose(xs, target, atol=1e-9)
    # the time-optimal bound: a 120 deg reversal at 5 deg/s^2 needs 2*sqrt(120/5) = 9.8 s
    xs2, vs2, t_reach = np.array([60, 0, 0]) * DEG, np.zeros(3), None
    for k in range(1000):
        xs2, vs2 = (np.asarray(o).ravel() for o in f(xs2, vs2, target, r_val, 0.02, 0.02))
        if t_reach is None and abs(xs2[0] - target[0]) < 0.01 * DEG:
            t_reach = (k + 1) * 0.02
    assert t_reach is not None and 9.7 < t_reach < 11.0


def test_pseudo_control_filter_respects_rate_and_amplitude_limits() -> None:
    q1, q2, x2c = ca.SX.sym("q1", 3), ca.SX.sym("q2", 3), ca.SX.sym("x2c", 3)
    p = _params()
    args = [p[cp.slice_of(k)] for k in ("pf_zeta", "pf_omega", "pf_rate", "pf_amp")]
    f = ca.Function("pf", [q1, q2, x2c], list(ctl.pseudo_filter_step(q1, q2, x2c, *args, 0.02)))
    rate, amp = args[2], args[3]
    rng = np.random.default_rng(0)
    a, b, cmd = np.zeros(3), np.zeros(3), np.zeros(3)
    for k in range(3000):
        if k % 50 == 0:  # a new command, held for 50 periods
            cmd = rng.uniform(-3, 3, 3)
        a, b = (np.asarray(o).ravel() for o in f(a, b, cmd))
        assert np.all(np.abs(b) <= rate * (1 + 1e-9)), (k, b, rate)
        assert np.all(np.abs(a) <= amp * (1 + 1e-3)), (k, a, amp)
    # and it reaches a command inside the limits
    for _ in range(500):
        a, b = (np.asarray(o).ravel() for o in f(a, b, 0.5 * amp))
    np.testing.assert_allclose(a, 0.5 * amp, atol=1e-9)


def _step(lib: Library, attitude: np.ndarray, rates: np.ndarray, state: np.ndarray, p: np.ndarray,
          flight: tuple[float, float] = (50e3, 5000.0), command: np.ndarray | None = None) -> dict[str, np.ndarray]:
    return lib["hgv_controller_step"](attitude=attitude, rates=rates, flight=list(flight),
                                      command=attitude if command is None else command, state=state, param=p)


def _random_state(rng: np.random.Generator, attitude: np.ndarray, rates: np.ndarray) -> np.ndarray:
    s = np.zeros(NCONTROLLER_STATE)
    s[CS["td_x"]] = attitude + rng.uniform(-0.05, 0.05, 3)
    s[CS["td_v"]] = rng.uniform(-0.05, 0.05, 3)
    s[CS["pf_q1"]] = rng.uniform(-0.05, 0.05, 3)
    s[CS["pf_q2"]] = rng.uniform(-0.05, 0.05, 3)
    s[CS["gamma1"]] = rng.uniform(-0.01, 0.01, 3)
    s[CS["z1"]] = attitude
    s[CS["z3"]] = rates
    return s


def test_corrected_error_obeys_eq41_without_saturation(lib: Library) -> None:
    """On the nominal system (d = 0, plain backstepping), V2 = ½ē1ᵀē1 + ½e2ᵀe2 decreases as (43)."""
    rng = np.random.default_rng(4)
    nf, bf = lib["hgv_kinematics_matrix"], lib["hgv_control_matrix"]
    p = _params(use_neso=[0.0])
    for _ in range(200):
        att = np.array([rng.uniform(-1, 1), rng.uniform(-0.05, 0.05), rng.uniform(0.1, 0.3)])
        w = rng.uniform(-0.05, 0.05, 3)
        out = _step(lib, att, w, _random_state(rng, att, w), p)
        tel = out["telemetry"]
        u = tel[SL["delta_cmd"]]
        if np.any(np.abs(u) >= 20 * DEG):
            continue
        n = nf(attitude=att)["N"]
        b = bf(attitude=att, altitude=50e3, speed=5000.0)["B"]
        k1, k2 = tel[SL["k1"]], tel[SL["k2"]]
        e1c, e2 = tel[SL["e1_corrected"]], tel[SL["e2"]]
        gamma_dot = -k1 * tel[SL["gamma1"]] + n @ (tel[SL["x2r"]] - tel[SL["x2c"]])
        e1c_dot = n @ w - tel[SL["x1r_dot"]] - gamma_dot
        e2_dot = b @ u - tel[SL["x2r_dot"]]
        v2_dot = e1c @ e1c_dot + e2 @ e2_dot
        want = -e1c @ (k1 * e1c) - e2 @ (k2 * e2)
        assert v2_dot == pytest.approx(want, rel=1e-9, abs=1e-15)


def _reference_modes(errors: np.ndarray, th: float, n: int) -> np.ndarray:
    """Eqs. (50)-(51) written literally: trusted when max of the last n |errors| < th."""
    return np.array([1.0 if np.max(np.abs(errors[max(0, k - n + 1): k + 1])) < th and k >= n - 1 else 0.0
                     for k in range(errors.size)])


@pytest.mark.parametrize("n", [1, 5, 30])
def test_mode_switches_exactly_when_the_window_peak_crosses_the_threshold(lib: Library, n: int) -> None:
    """A sequence of observation errors, fed step by step, against a literal sliding window."""
    att, w = np.array([0.5, 0.0, 0.25]), np.zeros(3)
    p = _params(window=[float(n)])
    th = p[cp.slice_of("th1")][0]
    rng = np.random.default_rng(n)
    errors = np.where(rng.uniform(size=400) < 0.08, 1.5 * th, rng.uniform(0, 0.999 * th, 400))
    errors[200] = th  # exactly at the threshold: not below it
    s = lib["hgv_controller_init"](attitude=att, rates=w)["state"]
    got = []
    for e in errors:
        s = s.copy()
        s[CS["z1"]] = att + np.array([e, 0.0, 0.0])  # the error the step sees:
        s[CS["started"]] = 0.0  # no past period to bring the observers over
        out = _step(lib, att, w, s, p)
        tel = out["telemetry"]
        got.append(tel[SL["mode"]][0])
        trusted = tel[SL["mode"]][0] == 1.0
        assert tel[SL["k1"]][0] == (1.0 if trusted else 1.5)
        assert tel[SL["d1_used"]][0] == (tel[SL["d1_hat"]][0] if trusted else 0.0)
        s = out["state_next"]
    np.testing.assert_array_equal(np.array(got), _reference_modes(errors, th, n))
    # use_neso = 0 never trusts
    s[CS["below"]] = 1e6
    s[CS["z1"]] = att
    assert not _step(lib, att, w, s, _params(use_neso=[0.0]))["telemetry"][SL["mode"]].any()


def test_observers_receive_the_saturated_deflection(lib: Library) -> None:
    """The deflection kept for the next period is the saturated one, and the next step brings the
    rate observer over the period with B̄·δ_applied (linear between the two samples' B̄)."""
    att, w = np.array([0.2, 0.0, 0.3]), np.zeros(3)
    s = lib["hgv_controller_init"](attitude=att, rates=w)["state"]
    s[CS["pf_q1"]] = np.array([0.0, 0.0, 0.5])  # a large pitch-rate error: the elevator saturates
    p = _params(use_neso=[0.0])
    out = _step(lib, att, w, s, p)
    tel = out["telemetry"]
    assert abs(tel[SL["delta_cmd"]][2]) > 20 * DEG and abs(out["delta"][2]) == pytest.approx(20 * DEG)
    s1 = out["state_next"]
    np.testing.assert_array_equal(s1[CS["delta_prev"]], out["delta"])
    b0 = lib["hgv_control_matrix"](attitude=att, altitude=50e3, speed=5000.0)["B"]
    att1, w1 = att + np.array([0.0, 0.0, 1e-3]), np.array([0.0, 0.0, 0.02])
    b1 = lib["hgv_control_matrix"](attitude=att1, altitude=50e3, speed=5000.0)["B"]
    np.testing.assert_allclose(s1[CS["known_prev"]][3:], b0 @ out["delta"], rtol=1e-14, atol=1e-15)
    out2 = _step(lib, att1, w1, s1, p)
    y0, y1, k0, k1 = (ca.SX.sym(n, 3) for n in ("y0", "y1", "k0", "k1"))
    z, prm = ca.SX.sym("z", 6), ca.SX.sym("prm", 4)
    lin = ca.Function("lin", [z, y0, y1, k0, k1, prm],
                      [neso_step(z, y0, k0, prm, 0.02, cp.SUBSTEPS["neso2"], y_end=y1, known_end=k1)])
    z34 = np.concatenate([s1[CS["z3"]], s1[CS["z4"]]])

    def propagated(delta: np.ndarray) -> np.ndarray:
        return np.asarray(lin(z34, w, w1, b0 @ delta, b1 @ delta, p[cp.slice_of("neso2")])).ravel()

    got = np.concatenate([out2["telemetry"][SL["obs_error"]][3:] + w1, out2["telemetry"][SL["d2_hat"]]])
    np.testing.assert_allclose(got, propagated(out["delta"]), rtol=1e-12, atol=1e-15)
    assert not np.allclose(got, propagated(tel[SL["delta_cmd"]]))


def test_pseudo_filter_discretisation_matches_a_100x_finer_reference() -> None:
    q1, q2, x2c = ca.SX.sym("q1", 3), ca.SX.sym("q2", 3), ca.SX.sym("x2c", 3)
    p = _params()
    args = [p[cp.slice_of(k)] for k in ("pf_zeta", "pf_omega", "pf_rate", "pf_amp")]
    coarse = ca.Function("c", [q1, q2, x2c], list(ctl.pseudo_filter_step(q1, q2, x2c, *args, 0.02)))
    fine = ca.Function("f", [q1, q2, x2c], list(ctl.pseudo_filter_step(q1, q2, x2c, *args, 0.0002, 1)))
    rng = np.random.default_rng(9)
    a, b, fa, fb, cmd = np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3)
    worst = 0.0
    for k in range(500):
        if k % 40 == 0:
            cmd = rng.uniform(-0.4, 0.4, 3)
        a, b = (np.asarray(o).ravel() for o in coarse(a, b, cmd))
        for _ in range(100):
            fa, fb = (np.asarray(o).ravel() for o in fine(fa, fb, cmd))
        worst = max(worst, float(np.max(np.abs(a - fa) / args[3])))
    assert worst < 1e-3, worst


def test_kinematics_inverse(lib: Library) -> None:
    rng = np.random.default_rng(5)
    a = ca.SX.sym("a", 3)
    inv = ca.Function("inv", [a], [ctl.kinematics_matrix_inverse(a)])
    for _ in range(100):
        att = rng.uniform(-1.2, 1.2, 3)
        n = lib["hgv_kinematics_matrix"](attitude=att)["N"]
        np.testing.assert_allclose(n @ np.asarray(inv(att)), np.eye(3), atol=1e-13)


def _filter_function(veh: Vehicle) -> ca.Function:
    """The command filter's step at a sample as a function of (x1r, ẋ1r, command, u_cmd, p)."""
    x, v, c, u = (ca.SX.sym(n, 3) for n in ("x", "v", "c", "u"))
    p = ca.SX.sym("p", cp.NPARAM)
    return ca.Function("cf", [x, v, c, u, p], list(ctl.command_filter_step(veh, x, v, c, u, p)))


def test_command_filter_without_governor_is_the_papers_bit_for_bit(b1: Vehicle) -> None:
    f = _filter_function(b1)
    x, v, c, r, h0, h = (ca.SX.sym(n, k) for n, k in (("x", 3), ("v", 3), ("c", 3), ("r", 3), ("h0", 1), ("h", 1)))
    td = ca.Function("td", [x, v, c, r, h0, h], list(ctl.td_step(x, v, c, r, h0, h)))
    rng = np.random.default_rng(3)
    p = _params()
    assert p[cp.OFFSET["cmd_governor"] + 1] == 0.0  # off by default
    for _ in range(200):
        xs, vs, cs = rng.uniform(-1, 1, 3), rng.uniform(-0.5, 0.5, 3), rng.uniform(-1, 1, 3)
        u = rng.uniform(-2, 2, 3)  # demands beyond the limits: the governor would act if it were on
        got = [np.asarray(o).ravel() for o in f(xs, vs, cs, u, p)]
        want = [np.asarray(o).ravel() for o in td(xs, vs, cs, p[cp.slice_of("cmd_accel")], 0.04, 0.02)]
        for g, w in zip(got, want):
            assert np.array_equal(g, w)


def test_governor_brakes_the_reference_to_its_floor_speed_while_the_demand_is_high(b1: Vehicle) -> None:
    f = _filter_function(b1)
    dmax = np.asarray(b1.deflection_max)
    floor_speed = 5 * DEG
    p = _params(cmd_governor=[0.5, 0.25], cmd_governor_floor=[floor_speed])
    r = p[cp.slice_of("cmd_accel")]
    x0, v0, target = np.array([60, 0, 0]) * DEG, np.array([-20, 0, 0]) * DEG, np.array([-60, 0, 0]) * DEG
    low, high, mid = 0.4 * dmax, 0.8 * dmax, 0.625 * dmax  # weights 0, 1 and 0.5
    plain = np.asarray(f(x0, v0, target, low, _params())[1]).ravel()
    # below the onset: Han's filter
    np.testing.assert_array_equal(np.asarray(f(x0, v0, target, low, p)[1]).ravel(), plain)
    # w = 1: the bank channel brakes at r (its speed above the floor is larger than r·h)
    v_high = np.asarray(f(x0, v0, target, high, p)[1]).ravel()
    assert v_high[0] == pytest.approx(v0[0] + 0.02 * r[0], rel=1e-12)
    # w = 1/2: half Han's acceleration, half the braking one
    a_plain = (plain[0] - v0[0]) / 0.02
    v_mid = np.asarray(f(x0, v0, target, mid, p)[1]).ravel()
    assert (v_mid[0] - v0[0]) / 0.02 == pytest.approx(0.5 * a_plain + 0.5 * r[0], rel=1e-9)
    # braked down to the floor speed within a step, never beyond it
    v_near = np.array([-(floor_speed + 0.3 * r[0] * 0.02), 0, 0])
    assert np.asarray(f(x0, v_near, target, high, p)[1]).ravel()[0] == pytest.approx(-floor_speed, rel=1e-12)
    # at or below the floor speed: Han's filter, so a high demand never stalls the reference
    v_slow = np.array([-0.5 * floor_speed, 0, 0])
    np.testing.assert_array_equal(np.asarray(f(x0, v_slow, target, high, p)[1]).ravel(),
                                  np.asarray(f(x0, v_slow, target, high, _params())[1]).ravel())


def test_governed_filter_still_reaches_the_command_under_a_permanently_high_demand(b1: Vehicle) -> None:
    f = _filter_function(b1)
    p = _params(cmd_governor=[0.3, 0.2], cmd_governor_floor=[5 * DEG])
    high = 0.9 * np.asarray(b1.deflection_max)
    xs, vs, target = np.array([60, 0, 0]) * DEG, np.zeros(3), np.array([-60, 0, 15]) * DEG
    for _ in range(3000):  # 60 s
        xs, vs = (np.asarray(o).ravel() for o in f(xs, vs, target, high, p))
    np.testing.assert_allclose(xs, target, atol=1e-9)
    assert np.all(np.abs(vs) <= 5 * DEG)



def test_relief_and_scale_at_their_defaults_leave_the_governed_filter_bit_for_bit(b1: Vehicle) -> None:
    """q = 0 and scale = 1 (the defaults): the step is the governed filter's without them, bit for bit;
    w = 0 (a demand below the onset) with q > 0: Han's filter."""
    f = _filter_function(b1)
    assert cp.ENTRY["cmd_governor_relief"].default == (0.0, 0.0, 0.0)
    assert cp.ENTRY["cmd_governor_scale"].default == (1.0, 1.0, 1.0)
    x, v, c, r, h0, h, w = (ca.SX.sym(n, k) for n, k in (("x", 3), ("v", 3), ("c", 3), ("r", 3), ("h0", 1),
                                                         ("h", 1), ("w", 1)))
    fl = ca.SX.sym("fl")
    governed = ca.Function("g", [x, v, c, r, h0, h, w, fl], list(ctl.td_step(x, v, c, r, h0, h, (w, fl))))
    rng = np.random.default_rng(11)
    on = _params(cmd_governor=[0.5, 0.25], cmd_governor_floor=[5 * DEG])
    relieved = _params(cmd_governor=[0.5, 0.25], cmd_governor_floor=[5 * DEG], cmd_governor_relief=[0.9, 0.9, 0.9])
    dmax = np.asarray(b1.deflection_max)
    low = 0.4 * dmax  # below the onset: w = 0
    for _ in range(100):
        xs, vs, cs = rng.uniform(-1, 1, 3), rng.uniform(-0.5, 0.5, 3), rng.uniform(-1, 1, 3)
        u = rng.uniform(-2, 2, 3) * dmax
        weight = float(np.clip((np.max(np.abs(u) / dmax) - 0.5) / 0.25, 0.0, 1.0))
        want = governed(xs, vs, cs, on[cp.slice_of("cmd_accel")], 0.04, 0.02, weight, 5 * DEG)
        for g, ww in zip(f(xs, vs, cs, u, on), want):
            np.testing.assert_array_equal(np.asarray(g), np.asarray(ww))
        for g, ww in zip(f(xs, vs, cs, low, relieved), f(xs, vs, cs, low, _params())):
            np.testing.assert_array_equal(np.asarray(g), np.asarray(ww))


def test_relief_slows_the_speeding_up_and_leaves_the_braking_to_han(b1: Vehicle) -> None:
    """Floor brake off (a floor above every speed), w = 1: a reference speeding up gains (1 − q)·a per
    step, a braking one Han's full a; w = 1/2: (1 − q/2)·a."""
    f = _filter_function(b1)
    q = np.array([0.8, 0.0, 0.0])
    p = _params(cmd_governor=[0.5, 0.25], cmd_governor_floor=[1.0], cmd_governor_relief=list(q))
    dmax = np.asarray(b1.deflection_max)
    start, target = np.array([60, 0, 0]) * DEG, np.array([-60, 0, 0]) * DEG
    for demand, w in ((0.8 * dmax, 1.0), (0.625 * dmax, 0.5)):
        # from rest towards the target: speeding up
        a_han = (np.asarray(f(start, np.zeros(3), target, demand, _params())[1]).ravel()[0]) / 0.02
        a_got = (np.asarray(f(start, np.zeros(3), target, demand, p)[1]).ravel()[0]) / 0.02
        assert a_han != 0.0 and a_got == pytest.approx((1.0 - q[0] * w) * a_han, rel=1e-12)
        # near the target and fast: braking, as Han's
        near, fast = np.array([-55, 0, 0]) * DEG, np.array([-20, 0, 0]) * DEG
        han = np.asarray(f(near, fast, target, demand, _params())[1]).ravel()
        assert (han[0] - fast[0]) * fast[0] < 0  # it brakes
        np.testing.assert_array_equal(np.asarray(f(near, fast, target, demand, p)[1]).ravel(), han)


def test_relieved_reference_still_reaches_the_command_without_overshoot(b1: Vehicle) -> None:
    f = _filter_function(b1)
    p = _params(cmd_governor=[0.3, 0.2], cmd_governor_floor=[1.0], cmd_governor_relief=[0.9, 0.9, 0.9])
    high = 0.9 * np.asarray(b1.deflection_max)  # w = 1 throughout
    xs, vs, target = np.array([60, 0, 0]) * DEG, np.zeros(3), np.array([-60, 0, 15]) * DEG
    lowest = xs[0]
    for _ in range(5000):  # 100 s
        xs, vs = (np.asarray(o).ravel() for o in f(xs, vs, target, high, p))
        lowest = min(lowest, xs[0])
    np.testing.assert_allclose(xs, target, atol=1e-9)
    assert lowest >= target[0] - 1e-9


def test_governor_scale_divides_each_channels_demand(b1: Vehicle) -> None:
    """scale_i: the demand of channel i counts as |u_i| / (scale_i·δmax_i): a rudder demand of 0.6·δmax with
    scale_y = 0.5 is 1.2, past onset + span."""
    u = ca.SX.sym("u", 3)
    p = ca.SX.sym("p", cp.NPARAM)
    weight = ca.Function("w", [u, p], [ctl.governor_weight(b1, u, p)])
    dmax = np.asarray(b1.deflection_max)
    pv = _params(cmd_governor=[0.7, 0.2])
    assert float(weight(np.array([0.0, 0.6, 0.0]) * dmax, pv)) == 0.0
    assert float(weight(np.array([0.0, 0.6, 0.0]) * dmax, _params(cmd_governor=[0.7, 0.2],
                                                                  cmd_governor_scale=[1.0, 0.5, 1.0]))) == 1.0
    assert float(weight(np.array([0.0, 0.8, 0.0]) * dmax, pv)) == pytest.approx(0.5, rel=1e-12)
    # a large scale silences a channel
    assert float(weight(np.array([0.95, 0.0, 0.0]) * dmax, _params(cmd_governor=[0.7, 0.2],
                                                                   cmd_governor_scale=[10.0, 1.0, 1.0]))) == 0.0


@pytest.mark.parametrize(("name", "value"), [("cmd_governor_relief", -0.01), ("cmd_governor_relief", 0.96),
                                             ("cmd_governor_relief", float("nan")), ("cmd_governor_scale", 0.05),
                                             ("cmd_governor_scale", 10.5)])
def test_relief_and_scale_out_of_their_ranges_are_refused(name: str, value: float) -> None:
    p = _params(**{name: [cp.ENTRY[name].default[0], value, cp.ENTRY[name].default[2]]})
    failed = [c.label for c in cp.CONDITIONS if not bool(c.predicate(ca.DM(p)))]
    assert failed == [f"{name}[1]"]
