"""The NESO of eqs. (7), (8), (12): fal, the observer, its error dynamics, its discrete step."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from model.interface import neso_step_function
from model.neso import NESO_SUBSTEPS, NESOParameterError, error_dynamics, fal, neso_rhs
from runtime.backend.binding import Library


def _fal_fn(a: float, delta: float) -> ca.Function:
    e = ca.SX.sym("e")
    return ca.Function("f", [e], [fal(e, a, delta)])


@pytest.mark.parametrize("delta", [1e-12, 1.5e-4, 0.015, 1.0, 1e3])
def test_fal_is_safe_at_zero_continuous_and_odd(delta: float) -> None:
    f = _fal_fn(0.65, delta)
    assert float(f(0.0)) == 0.0
    for e in (delta, 0.3 * delta, 7.0 * delta):
        assert float(f(-e)) == -float(f(e))
    inner, outer = float(f(delta * (1 - 1e-12))), float(f(delta * (1 + 1e-12)))
    assert outer == pytest.approx(inner, rel=1e-9) and inner == pytest.approx(delta**0.65, rel=1e-9)
    assert float(f(4.0 * delta)) == pytest.approx((4.0 * delta) ** 0.65, rel=1e-14)
    assert float(f(0.5 * delta)) == pytest.approx(0.5 * delta / delta**0.35, rel=1e-14)


def test_fal_propagates_nan() -> None:
    assert math.isnan(float(_fal_fn(0.5, 0.1)(float("nan"))))


@pytest.mark.parametrize("a,delta,needle", [(0.0, 0.1, "0 < a < 1"), (1.0, 0.1, "0 < a < 1"), (-0.2, 0.1, "0 < a < 1"),
                                            (0.5, 0.0, "delta > 0"), (0.5, -1.0, "delta > 0"),
                                            (float("nan"), 0.1, "0 < a < 1")])
def test_fal_rejects_bad_parameters(a: float, delta: float, needle: str) -> None:
    with pytest.raises(NESOParameterError, match=needle):
        fal(ca.SX.sym("e"), a, delta)


def test_observer_error_obeys_eq12() -> None:
    """With ẋ = f0 + d, the observer (7) minus the plant is exactly the error dynamics (12)."""
    z1, z2, x, d, dd, known = (ca.SX.sym(n) for n in ("z1", "z2", "x", "d", "dd", "k"))
    b1, b2, a, dl = 30.0, 50.0, 0.75, 1.5e-4
    dz1, dz2 = neso_rhs(z1, z2, x, known, b1, b2, a, dl)
    e1, e2 = dz1 - (known + d), dz2 - dd  # x̃1' = ż1 − ẋ, x̃2' = ż2 − ḋ
    r1, r2 = error_dynamics(z1 - x, z2 - d, dd, b1, b2, fal(z1 - x, a, dl))
    f = ca.Function("diff", [z1, z2, x, d, dd, known], [e1 - r1, e2 - r2])
    rng = np.random.default_rng(1)
    for _ in range(200):
        vals = rng.uniform(-1, 1, 6) * [1e-3, 1, 1e-3, 1, 5, 3]
        out = f(*vals)
        assert abs(float(out[0])) < 1e-15 and abs(float(out[1])) < 1e-12


def test_generated_neso_estimates_a_constant_disturbance(lib: Library) -> None:
    """ẋ = u + d, d = 0.7 unknown: z1 → x and z2 → d (group-1 parameters, sampled at 0.02 s)."""
    step = lib["hgv_neso_step"]
    prm = [30.0, 50.0, 0.75, 1.5e-4]
    d = np.array([0.7, -0.3, 0.05])
    x = np.array([0.1, -0.2, 0.3])
    z = np.zeros(6)
    h = 0.02
    for k in range(500):
        u = np.array([math.sin(0.5 * k * h), 0.0, -0.2])
        out = step(z=z, y=x, known=u, param=prm, h=h)["z_next"]
        x = x + h * (u + d)  # the plant, exactly (u held, d constant)
        z = out
    # the measurement is a sample held over each step (as a flight computer sees it): that lag
    # costs an O(h) bias, here below 1 % of d
    assert np.allclose(z[3:], d, atol=5e-3), z[3:]
    assert np.all(np.abs(z[:3] - x) < h * np.abs(u + d))  # within one sample's motion of the state


@pytest.mark.parametrize("prm", [[30.0, 50.0, 0.75, 1.5e-4], [100.0, 500.0, 0.65, 0.015]])
def test_discrete_step_matches_a_100x_finer_reference(prm: list[float]) -> None:
    f = neso_step_function(3)
    rng = np.random.default_rng(2)
    worst = 0.0
    for _ in range(50):
        z, y, kn = rng.uniform(-0.01, 0.01, 6), rng.uniform(-0.01, 0.01, 3), rng.uniform(-1, 1, 3)
        coarse = np.asarray(f(z, y, kn, prm, 0.02)).ravel()
        fine = z.copy()
        for _ in range(100):
            fine = np.asarray(f(fine, y, kn, prm, 0.0002)).ravel()
        worst = max(worst, float(np.max(np.abs(coarse - fine)) / np.max(np.abs(fine))))
    # fal's kink at |e| = δ limits RK4 to about second order: < 1 % after one step from errors of
    # up to 100 δ (an explicit Euler step of 0.02 s is off by far more, or unstable for group 2)
    assert worst < 1e-2, f"{NESO_SUBSTEPS} RK4 sub-steps per 0.02 s: relative error {worst}"
