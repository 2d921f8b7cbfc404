"""The invariant-set certificates: the interval graph encloses the model's functions, the (x̃1, v) form
equals eq. (12), proofs hold at a level above the critical one and fail (with a re-checked
counterexample) below it, and the resonant adversaries land inside the proved bounds."""

from __future__ import annotations

import math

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
    with pytest.raises(InputError, match="--noise must satisfy 0 <= --noise <= 1 .*got -1.0"):
        vf.group_specs(False, 30.0, 50.0, a=0.75, delta=1.5e-4, noise=-1.0)
    with pytest.raises(InputError, match="--noise must satisfy 0 <= --noise <= 1 .*got 1000000.0"):
        vf.group_specs(False, 30.0, 50.0, a=0.75, delta=1.5e-4, noise=1e6)  # minutes of a search, then unknown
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


def test_fal_bounded_slope_is_fal_with_a_bounded_enclosed_slope() -> None:
    from model.neso import fal, fal_bounded_slope

    e, a, dl = ca.SX.sym("e"), 0.75, 1.5e-4
    both = ca.Function("f", [e], [fal(e, a, dl), fal_bounded_slope(e, a, dl)])
    for x in np.concatenate([np.linspace(-10 * dl, 10 * dl, 2001), [dl, -dl, np.nextafter(dl, 1.0), 0.0, 3.0]]):
        f0, f1 = (float(v) for v in both(x))
        assert f1 == pytest.approx(f0, rel=4e-15, abs=0.0)  # equal in reals; max(|e|, δ) rounds in floats
    # over an interval straddling δ: fal's own enclosed slope is unbounded, this one's is not
    grads = ca.Function("g", [e], [ca.jacobian(fal(e, a, dl), e), ca.jacobian(fal_bounded_slope(e, a, dl), e)])
    g0, g1 = evaluate(grads, [[IA.of(-0.5 * dl, 2.0 * dl)]])
    assert not np.isfinite(g0[0].hi) and np.isfinite(g1[0].lo) and np.isfinite(g1[0].hi)
    assert g1[0].hi < 10.0 * dl ** (a - 1)  # a few times the linear zone's slope δ^(a−1)


def test_split_items_cover_their_parent() -> None:
    rng = np.random.default_rng(4)
    lo = rng.uniform(-1.0, 0.0, (5, 40))
    lo[0] += 10.0 * np.arange(40)  # disjoint parents: each child has one
    items = tuple(x for pair in zip(lo, lo + rng.uniform(0.1, 1.0, (5, 40))) for x in pair)
    mask = rng.uniform(size=40) < 0.6
    choice = rng.integers(-1, 3, int(mask.sum()))  # the state, or one of the three inputs
    kids = inv._split_items(items, mask, choice)
    parents = [tuple(x[mask][i] for x in items) for i in range(int(mask.sum()))]
    vol = [np.prod([p[2 * d + 1] - p[2 * d] for d in range(5)]) for p in parents]
    got = np.zeros(len(parents))
    for j in range(kids[0].size):
        kid = [kids[2 * d][j] for d in range(5)], [kids[2 * d + 1][j] for d in range(5)]
        inside = [i for i, p in enumerate(parents)
                  if all(p[2 * d] <= kid[0][d] and kid[1][d] <= p[2 * d + 1] for d in range(5))]
        assert inside  # every child lies in a parent ...
        got[inside[0]] += np.prod(np.subtract(kid[1], kid[0]))
    assert got == pytest.approx(vol, rel=1e-12)  # ... and the children fill it
    n_state = int((choice < 0).sum())
    assert kids[0].size == 4 * n_state + 2 * (choice.size - n_state)


@pytest.mark.parametrize("bad", [3, -2])
def test_split_items_refuse_a_choice_that_names_no_part(bad: int) -> None:
    # a dropped item would leave part of the set unproved: the split refuses instead
    items = tuple(np.array([0.0, 1.0]) if i % 2 else np.array([-1.0, 0.0]) for i in range(10))
    with pytest.raises(ValueError, match="choice"):
        inv._split_items(items, np.array([True, True]), np.array([0, bad]))


#: Group 1 at the realism sensors' measurement error (3σ + bias of the attitude, rad), a shape and
#: continuous level the search found for it.
N1 = 0.0013962634015954637
EPS1N = 16.89913935422162
C1N = 0.005965874849518946


def test_the_noisy_continuous_bound_holds_at_the_realism_sensors(group1: tuple[inv.Channel, float]) -> None:
    ch, r0 = group1
    noisy = inv.Channel(*G1, ch.dv, noise=N1)
    cert = inv.prove_continuous(noisy, EPS1N, C1N * 1.02)
    assert cert.verdict == "holds" and cert.margin < 0.0
    assert N1 < cert.x1_bound < 5.0 * N1  # a few times the sensor's error, far above r0
    assert cert.x1_bound > 20 * r0


@pytest.mark.slow
def test_the_noisy_sampled_bound_holds_at_the_realism_sensors(group1: tuple[inv.Channel, float]) -> None:
    ch, _ = group1
    noisy = inv.Channel(*G1, ch.dv, noise=N1)
    c = inv.sampled_level(noisy, EPS1N, C1N, 0.02, 1)
    assert c is not None
    cert = inv.prove_sampled(noisy, EPS1N, 1.5 * c, 0.02, 1)
    assert cert.verdict == "holds" and cert.margin <= 0.0
    # the noiseless sampled set at the same shape is far smaller: the noise is what sets the bound
    assert cert.x1_bound > 10 * inv.x1_extent(C1, inv.shape(ch, EPS1), ch)


@pytest.mark.slow
def test_verify_invariant_reports_every_bound_in_strict_json(tmp_path) -> None:  # type: ignore[no-untyped-def]
    import json
    import subprocess
    import sys

    out = tmp_path / "rep"
    r = subprocess.run([sys.executable, "-m", "runtime", "verify", "--beta1", "30", "--beta2", "50", "--a", "0.75",
                        "--delta", "1.5e-4", "--invariant", "--no-largest-period", "--noise", "2e-4", "--report",
                        str(out), "--no-simulate"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    rep = json.loads((out / "verify.json").read_text(), parse_constant=lambda c: pytest.fail(f"non-strict {c}"))
    inv_part = rep["groups"][0]["invariant"]
    for key in ("continuous", "sampled", "noisy_continuous", "noisy_sampled"):
        assert inv_part[key]["verdict"] == "holds", (key, inv_part[key]["detail"])
    ns = inv_part["noisy_sampled"]
    assert ns["measured_x1_bound"] == pytest.approx(ns["x1_bound"] + 2e-4)
    assert 0.0 < ns["adversary_x1_over_bound"] < 1.0  # the noisy adversary stays inside the proved set
    assert inv_part["noisy_continuous"]["x1_bound"] > inv_part["continuous"]["x1_bound"]
    assert "largest_period" not in inv_part and inv_part["errors"] == []
    md = (out / "verify.md").read_text()
    assert "| sampled, |n| <= n̄ | holds |" in md


def test_a_search_without_a_level_is_unknown_not_a_traceback(monkeypatch: pytest.MonkeyPatch) -> None:
    from runtime.stability import bounds

    def no_level(*a: object, **k: object) -> float:
        raise ValueError("no level of the candidate found whose boundary points inward")

    monkeypatch.setattr(inv, "best_continuous", no_level)
    ch = inv.Channel(*G1, 0.087, noise=1e-3)
    cert, eps, c = bounds.continuous(ch)
    assert cert.verdict == "unknown" and "no candidate level" in cert.detail and math.isnan(c)
    sc = bounds.sampled(ch, eps, c, 0.02, 1)
    assert sc.verdict == "unknown" and "no continuous-time candidate" in sc.detail
    entry = bounds._entry(sc, 1e-4)
    assert entry["x1_bound"] is None and entry["x1_over_r0"] is None and entry["attempted_x1_extent"] is None


def test_the_invariant_settings_without_invariant_are_refused_by_name(capsys: pytest.CaptureFixture[str]) -> None:
    import runtime
    from runtime.cli.main import main
    from runtime.errors import InputError

    with pytest.raises(InputError, match="period set.* only invariant computes"):
        runtime.verify(paper=True, period=0.02, simulate=False)
    with pytest.raises(InputError, match="noise set.* only invariant computes"):
        runtime.verify(beta1=30, beta2=50, a=0.75, delta=1.5e-4, noise=1e-3, simulate=False)
    with pytest.raises(InputError, match="largest_period set"):
        runtime.verify(paper=True, largest_period=False, simulate=False)
    assert main(["verify", "--paper", "--no-largest-period"]) == 2
    assert "--no-largest-period set(s) the invariant bounds" in capsys.readouterr().err
