"""The invariant-set certificates: the interval graph encloses the model's functions, the (x̃1, v) form
equals eq. (12), proofs hold at a level above the critical one and fail (with a re-checked
counterexample) below it, and the resonant adversaries land inside the proved bounds."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from model import interface, invariant
from runtime.stability import design
from runtime.stability import invariant as inv
from runtime.stability.bound_sim import simulate_bound
from runtime.stability.interval_graph import IA, evaluate

G1 = (30.0, 50.0, 0.75, 1.5e-4)  # the paper's group 1 (eq. 44)
EPS1 = 6.774360050618908  # a shape the search found for it (any ε in (0, β1) is a valid candidate)
C1 = 4.08887444992041e-05  # its continuous level in floats


@pytest.fixture(scope="module")
def group1() -> tuple[inv.Channel, float]:
    d = design.inverse(*G1)
    return inv.Channel(*G1, d.dv), d.r0


def test_interval_graph_encloses_the_sampled_map() -> None:
    f = interface.sampled_error_map_function(2)
    rng = np.random.default_rng(1)
    p = [100.0, 500.0, 0.65, 0.015]
    c1, c2 = rng.uniform(-0.03, 0.03, 300), rng.uniform(-0.5, 0.5, 300)
    w1, w2 = 1e-3, 2e-2
    out = evaluate(f, [[IA.of(c1 - w1, c1 + w1)], [IA.of(c2 - w2, c2 + w2)], [IA.of(-8.0, 8.0)], [IA.of(-0.1, 0.1)],
                       [IA.of(-0.01, 0.01)], [IA.of(-0.01, 0.01)], [IA.of(t) for t in p], [IA.of(0.02)]])
    fm = f.map(300)
    for _ in range(5):
        args = [c1 + rng.uniform(-w1, w1, 300), c2 + rng.uniform(-w2, w2, 300), rng.uniform(-8, 8, 300),
                rng.uniform(-0.1, 0.1, 300), rng.uniform(-0.01, 0.01, 300), rng.uniform(-0.01, 0.01, 300)]
        r = fm(*[a.reshape(1, -1) for a in args], ca.repmat(ca.DM(p), 1, 300), 0.02)
        for k in range(2):
            val = np.asarray(r[k]).ravel()
            assert np.all(out[k][0].lo <= val) and np.all(val <= out[k][0].hi)
    # and the enclosure is not vacuous: a thin box gives a thin interval
    thin = evaluate(f, [[IA.of(0.01)], [IA.of(0.1)], [IA.of(1.0)], [IA.of(0.0)], [IA.of(0.0)], [IA.of(0.0)],
                        [IA.of(t) for t in p], [IA.of(0.02)]])
    assert thin[0][0].hi - thin[0][0].lo < 1e-10 * abs(thin[0][0].hi)


def test_if_else_is_the_hull_of_its_branches() -> None:
    x = ca.SX.sym("x")
    f = ca.Function("f", [x], [ca.if_else(x > 1.0, 2.0 * x, x + 1.0)])
    out = evaluate(f, [[IA.of(0.9, 1.1)]])[0][0]
    assert 1.79 < out.lo <= 1.8 and 2.2 <= out.hi < 2.21  # the hull [1.8, 2.2], not [0, 4.3]


def test_v_form_equals_eq12() -> None:
    e1, e2, w, n = (ca.SX.sym(k) for k in ("e1", "e2", "w", "n"))
    p = ca.SX.sym("p", 4)
    f1, f2 = invariant.noisy_error_dynamics(e1, e2, w, n, p)
    g1, g2 = invariant.noisy_error_dynamics_v(e1, e2 - p[0] * e1, w, n, p)
    fn = ca.Function("d", [e1, e2, w, n, p], [f1 - g1, (f2 - p[0] * f1) - g2])
    rng = np.random.default_rng(2)
    for _ in range(50):
        a, b = fn(*rng.normal(size=4) * [1e-2, 1e-1, 1.0, 1e-2], [30.0, 50.0, 0.75, 1.5e-4])
        assert abs(float(a)) < 1e-12 and abs(float(b)) < 1e-9


def test_candidate_is_quadratic_in_v() -> None:
    e1, v, q, p = ca.SX.sym("e1"), ca.SX.sym("v"), ca.SX.sym("q", 3), ca.SX.sym("p", 4)
    h = ca.jacobian(ca.jacobian(invariant.candidate(e1, v, q, p), v), v)
    assert float(ca.Function("h", [e1, v, q, p], [h])(0.3, -0.2, [1.0, 2.0, 1.0], [30.0, 50.0, 0.75, 1e-4])) == 1.0


@pytest.mark.slow
def test_continuous_bound_holds_and_contains_the_resonant_peak(group1: tuple[inv.Channel, float]) -> None:
    ch, r0 = group1
    cert = inv.prove_continuous(ch, EPS1, C1 * 1.02)
    assert cert.verdict == "holds" and cert.margin < 0.0
    sim = simulate_bound(*G1, ch.dv, r0)
    peak = sim["by_strategy"]["resonant"]["x1"]
    assert peak > r0  # the adversary leaves G0 ...
    assert peak < cert.x1_bound  # ... and stays inside the proved set


@pytest.mark.slow
def test_sampled_bound_holds_and_contains_its_resonant_peak(group1: tuple[inv.Channel, float]) -> None:
    ch, r0 = group1
    cert = inv.prove_sampled(ch, EPS1, C1 * 0.9022 * 1.2, 0.02, 1)
    assert cert.verdict == "holds" and cert.margin <= 0.0
    sim = inv.simulate_sampled(ch, 0.02, 1, 300, r0)
    assert sim["x1"] > r0 and sim["x1"] < cert.x1_bound


@pytest.mark.slow
def test_sampled_bound_fails_when_too_small(group1: tuple[inv.Channel, float]) -> None:
    ch, _ = group1
    cert = inv.prove_sampled(ch, EPS1, C1 * 0.3, 0.02, 1)
    assert cert.verdict == "fails"
    cx = cert.counterexample
    assert cx is not None and abs(cx["sigma"]) * 0.02 + abs(cx["jump"]) <= ch.dv * 0.02 * (1 + 1e-12)
    q = inv.shape(ch, EPS1)
    nxt = interface.sampled_error_map_function(1)(cx["x1"], cx["v"], cx["sigma"], cx["jump"], cx["n0"], cx["n1"],
                                                  ch.p, 0.02)
    vf = interface.invariant_candidate_function()
    assert float(vf(cx["x1"], cx["v"], q, ch.p)) <= C1 * 0.3 < float(vf(nxt[0], nxt[1], q, ch.p))


@pytest.mark.slow
def test_noise_widens_the_continuous_bound(group1: tuple[inv.Channel, float]) -> None:
    ch, _ = group1
    noisy = inv.Channel(*G1, ch.dv, noise=2e-4)
    lev = inv.continuous_level(noisy, EPS1)
    assert lev > C1
    cert = inv.prove_continuous(noisy, EPS1, lev * 1.1)
    assert cert.verdict == "holds" and cert.x1_bound > inv.x1_extent(C1, inv.shape(ch, EPS1), ch)


def test_verify_options_are_checked() -> None:
    from runtime.errors import InputError
    from runtime.stability import report as vf

    with pytest.raises(InputError, match="--paper takes no --substeps/--noise"):
        vf.group_specs(True, noise=1e-3)
    with pytest.raises(InputError, match="--noise must be >= 0"):
        vf.group_specs(False, 30.0, 50.0, a=0.75, delta=1.5e-4, noise=-1.0)
    with pytest.raises(InputError, match="--substeps"):
        vf.group_specs(False, 30.0, 50.0, a=0.75, delta=1.5e-4, substeps=0)
    (g,) = vf.group_specs(False, 30.0, 50.0, a=0.75, delta=1.5e-4, substeps=2, noise=1e-4)
    assert (g.substeps, g.noise) == (2, 1e-4)


def test_sensor_noise_is_read_from_the_realism_spec() -> None:
    from runtime.campaign import spec as cs
    att, rate = cs.sensor_error("realism")
    keys = {d.key: d for d in cs.load("realism").dispersions}
    sigma = keys["sensor.noise_deg[0]"].bounds()[1]
    bias = max(abs(v) for v in keys["sensor.bias_deg[0]"].bounds())
    assert att == pytest.approx((3 * sigma + bias) * np.pi / 180.0)
    assert rate == pytest.approx(3 * keys["sensor.rate_noise_rad_s[0]"].bounds()[1]
                                 + max(abs(v) for v in keys["sensor.rate_bias_rad_s[0]"].bounds()))
