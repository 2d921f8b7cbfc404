"""Conservation laws of the plant with the aerodynamics switched off (density_scale = 0)."""

from __future__ import annotations

import math

import numpy as np

from model.layout import EARTH_RATE, PLANT_PARAM, PLANT_PARAM_DEFAULT
from model.plant import MU_EARTH, R_EARTH
from runtime.backend.binding import Library
from runtime.backend.evaluators import CPlant
from runtime.sim.open_loop_run import Schedule, simulate

DEG = math.pi / 180.0
NO_AERO = list(PLANT_PARAM_DEFAULT)
NO_AERO[PLANT_PARAM.index("density_scale")] = 0.0


def _run(lib: Library, x0: np.ndarray, p: list[float], duration: float = 100.0, dt: float = 0.02,
         substeps: int = 1) -> np.ndarray:
    r = simulate(CPlant(lib), x0, Schedule.build([]), [0.0, 0.0, 0.0], p, duration, dt, substeps)
    assert r.ok, r.status
    return r.x


def _x0() -> np.ndarray:
    x = np.zeros(12)
    x[:7] = [60_000.0, 5000.0, 5 * DEG, 30 * DEG, 0.2, 0.3, 40 * DEG]
    x[7:] = [2 * DEG, 10 * DEG, 0.1, -0.05, 0.2]
    return x


def test_orbital_energy_and_angular_momentum_are_conserved(lib: Library) -> None:
    xs = _run(lib, _x0(), NO_AERO)
    r = R_EARTH + xs[:, 0]
    energy = 0.5 * xs[:, 1] ** 2 - MU_EARTH / r
    h = r * xs[:, 1] * np.cos(xs[:, 2])
    assert np.ptp(xs[:, 0]) > 10_000.0 and np.ptp(xs[:, 2]) > 0.05  # a real, curved trajectory
    assert np.max(np.abs(energy / energy[0] - 1.0)) < 1e-9
    assert np.max(np.abs(h / h[0] - 1.0)) < 1e-9


def test_rotating_earth_conserves_the_jacobi_integral(lib: Library) -> None:
    p = list(NO_AERO)
    p[PLANT_PARAM.index("earth_rate")] = EARTH_RATE
    xs = _run(lib, _x0(), p)
    r = R_EARTH + xs[:, 0]
    jacobi = 0.5 * xs[:, 1] ** 2 - MU_EARTH / r - 0.5 * EARTH_RATE**2 * (r * np.cos(xs[:, 5])) ** 2
    assert np.max(np.abs(jacobi / jacobi[0] - 1.0)) < 1e-9
    # and the rotation really acts: the same run without it ends elsewhere
    x_still = _run(lib, _x0(), NO_AERO)
    assert abs(x_still[-1, 2] - xs[-1, 2]) > 1e-5


def test_torque_free_rotation_conserves_angular_momentum_and_energy(lib: Library) -> None:
    j = np.array([56.5, 555.2, 555.2])
    x0 = _x0()
    x0[9:12] = [0.8, -0.3, 0.5]
    xs = _run(lib, x0, NO_AERO, duration=100.0, dt=0.02, substeps=4)
    w = xs[:, 9:12]
    hmag = np.linalg.norm(w * j, axis=1)
    ke = 0.5 * np.sum(j * w**2, axis=1)
    assert np.ptp(w[:, 1]) > 0.1  # the rates do move (nutation): not a trivial constant
    assert np.max(np.abs(hmag / hmag[0] - 1.0)) < 1e-9
    assert np.max(np.abs(ke / ke[0] - 1.0)) < 1e-9
