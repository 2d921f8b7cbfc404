"""N(Ω), f_Ω and the body Euler angles against docs/plant.md §1's geometric relations."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from scipy.linalg import expm

from model import plant
from runtime.backend.binding import Library

DEG = math.pi / 180.0


def lx(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[1, 0, 0], [0, c, s], [0, -s, c]])


def ly(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]])


def lz(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])


def skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def body_euler(l_ba: np.ndarray) -> tuple[float, float, float]:
    """(ψ, ϑ, γ) of L_BA = Lx(γ)Lz(ϑ)Ly(ψ), written independently of model.frames."""
    return (math.atan2(-l_ba[0, 2], l_ba[0, 0]), math.asin(l_ba[0, 1]), math.atan2(-l_ba[2, 1], l_ba[1, 1]))


def geometric(psi: float, vt: float, gam: float, theta: float, psi_v: float) -> np.ndarray:
    """[γV, β, α] from body Euler angles and trajectory angles: the three relations of §1."""
    d = psi - psi_v
    sb = math.cos(theta) * (math.cos(gam) * math.sin(d) + math.sin(vt) * math.sin(gam) * math.cos(d)) \
        - math.sin(theta) * math.cos(vt) * math.sin(gam)
    b = math.asin(sb)
    sa = (math.cos(theta) * (math.sin(vt) * math.cos(gam) * math.cos(d) - math.sin(gam) * math.sin(d))
          - math.sin(theta) * math.cos(vt) * math.cos(gam)) / math.cos(b)
    a = math.asin(sa)
    sg = (math.cos(a) * math.sin(b) * math.sin(vt) - math.sin(a) * math.sin(b) * math.cos(gam) * math.cos(vt)
          + math.cos(b) * math.sin(gam) * math.cos(vt)) / math.cos(theta)
    return np.array([math.asin(sg), b, a])


def _kin_function() -> ca.Function:
    att, w, th, thd, sd = (ca.SX.sym(n, k) for n, k in (("att", 3), ("w", 3), ("th", 1), ("thd", 1), ("sd", 1)))
    return ca.Function("kin", [att, w, th, thd, sd], [plant.attitude_kinematics(att, w, th, thd, sd)])


@pytest.mark.parametrize("with_trajectory_rates", [False, True])
def test_attitude_kinematics_match_finite_differences_of_geometric_relations(lib: Library,
                                                                            with_trajectory_rates: bool) -> None:
    rng = np.random.default_rng(7 + with_trajectory_rates)
    kin = _kin_function()
    n_fun = lib["hgv_kinematics_matrix"]
    h = 1e-6
    worst = 0.0
    for _ in range(200):
        gv, b, a = rng.uniform(-60, 60) * DEG, rng.uniform(-40, 40) * DEG, rng.uniform(-40, 40) * DEG
        theta, psi_v = rng.uniform(-50, 50) * DEG, rng.uniform(-170, 170) * DEG
        w = rng.uniform(-1, 1, 3)
        thd, sd = (rng.uniform(-0.5, 0.5, 2) if with_trajectory_rates else (0.0, 0.0))
        l_ba = lz(a) @ ly(b) @ lx(gv) @ lz(theta) @ ly(psi_v)
        fd = []
        for sgn in (+1.0, -1.0):
            l_t = expm(-skew(w) * sgn * h) @ l_ba  # passive DCM: dL/dt = -[ω×] L
            psi, vt, gam = body_euler(l_t)
            fd.append(geometric(psi, vt, gam, theta + sgn * h * thd, psi_v + sgn * h * sd))
        rate_fd = (fd[0] - fd[1]) / (2 * h)
        model = np.asarray(kin([gv, b, a], w, theta, thd, sd)).ravel()
        assert np.allclose(model, rate_fd, rtol=1e-6, atol=1e-7), (model, rate_fd)
        if not with_trajectory_rates:
            n_c = n_fun(attitude=[gv, b, a])["N"]
            np.testing.assert_allclose(n_c @ w, rate_fd, rtol=1e-6, atol=1e-7)
        worst = max(worst, float(np.max(np.abs(model - rate_fd))))
    assert worst < 1e-7


def test_kinematics_matrix_is_the_documented_closed_form(lib: Library) -> None:
    a, b = 0.3, -0.2
    n = lib["hgv_kinematics_matrix"](attitude=[0.7, b, a])["N"]
    want = np.array([[math.cos(a) / math.cos(b), -math.sin(a) / math.cos(b), 0],
                     [math.sin(a), math.cos(a), 0],
                     [-math.cos(a) * math.tan(b), math.sin(a) * math.tan(b), 1]])
    np.testing.assert_allclose(n, want, rtol=1e-15, atol=1e-16)


def test_table2_body_angles_equal_trajectory_angles(lib: Library) -> None:
    x = np.zeros(12)
    x[0], x[1], x[2], x[3], x[6] = 50e3, 5000.0, -0.573 * DEG, -90 * DEG, 60 * DEG
    pitch, yaw, roll = np.degrees(lib["hgv_euler_angles"](x=x)["euler"])
    assert (pitch, yaw, roll) == pytest.approx((-0.573, -90.0, 60.0), abs=1e-12)


def test_body_angles_with_zero_incidence_at_random(lib: Library) -> None:
    rng = np.random.default_rng(3)
    f = lib["hgv_euler_angles"]
    for _ in range(500):
        x = np.zeros(12)
        x[2], x[3], x[6] = rng.uniform(-80, 80) * DEG, rng.uniform(-179, 179) * DEG, rng.uniform(-179, 179) * DEG
        np.testing.assert_allclose(f(x=x)["euler"], [x[2], x[3], x[6]], atol=1e-12)


def test_body_angles_with_incidence_match_the_rotation_product(lib: Library) -> None:
    rng = np.random.default_rng(4)
    f = lib["hgv_euler_angles"]
    for _ in range(500):
        x = np.zeros(12)
        # |γV| < 90°: the sinγV relation of §1 has a unique inverse only there
        x[2], x[3], x[6], x[7], x[8] = (rng.uniform(-40, 40) * DEG, rng.uniform(-170, 170) * DEG,
                                        rng.uniform(-80, 80) * DEG, rng.uniform(-20, 20) * DEG,
                                        rng.uniform(-10, 30) * DEG)
        psi, vt, gam = body_euler(lz(x[8]) @ ly(x[7]) @ lx(x[6]) @ lz(x[2]) @ ly(x[3]))
        np.testing.assert_allclose(f(x=x)["euler"], [vt, psi, gam], atol=1e-12)
        # and the geometric relations recover the aerodynamic attitude from them
        np.testing.assert_allclose(geometric(psi, vt, gam, x[2], x[3]), [x[6], x[7], x[8]], atol=1e-10)
