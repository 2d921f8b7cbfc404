"""Shared fixtures: the library built once per session into a private folder, and the registry."""

from __future__ import annotations

import math
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from codegen import registry
from codegen.build import cached_library
from model import controller_params as cp
from model.atmosphere import Z_TOP
from model.layout import CONTROLLER_STATE_SLICES as CS
from model.layout import LOOP_PARAM, NCONTROLLER_STATE, NLOOP_PARAM, NP, PLANT_PARAM, PLANT_PARAM_RANGE
from model.vehicle import VEHICLE_DIR, Vehicle, load_vehicle
from runtime.backend.binding import GENERATED, Library
from runtime.sim.scenario import SCENARIO_DIR

DEG = math.pi / 180.0

#: The command line with Ctrl-C at Python's default: a process started from a shell's background job
#: (or by a parent that ignores SIGINT) inherits SIGINT ignored, keeps ignoring it as POSIX asks, and
#: would fly all its runs; the tests of Ctrl-C are about the user at a terminal.
AT_A_TERMINAL = ("import runpy, signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
                 "sys.argv = ['runtime'] + sys.argv[1:]; runpy.run_module('runtime', run_name='__main__')")


@pytest.fixture(scope="session")
def b1() -> Vehicle:
    return load_vehicle("b1")


@pytest.fixture(scope="session")
def lib_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    # A private path per session: dlopen caches by path, so tests never share a stale mapping. The
    # library is compiled once per content (make build's, or the first worker's), then copied here.
    return cached_library(tmp_path_factory.mktemp("lib") / "libhgv.so")


@pytest.fixture(autouse=True)
def _session_library(lib_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every command-line run in a test loads the session's library, never the checkout's build/."""
    monkeypatch.setenv("HGV_LIBRARY", str(lib_path))


def own_vehicle_text() -> str:
    """A vehicle file other than B1 (lighter, 20 % more control effectiveness): one content for
    every test that flies a vehicle of its own, so its C is generated and compiled once
    (``build/vehicles/``) and found there by the other tests and later sessions."""
    text = (VEHICLE_DIR / "b1.toml").read_text()
    for old, new in (("mass_kg = 907.185", "mass_kg = 880.0"), ('name = "B1"', 'name = "B1-own"'),
                     ("control_effectiveness = 2.0", "control_effectiveness = 2.4")):
        assert old in text, old
        text = text.replace(old, new)
    return text


@pytest.fixture
def own_vehicle(tmp_path: Path) -> Path:
    """:func:`own_vehicle_text` as a file, and a scenario ``own.toml`` beside it: nominal on it."""
    veh = tmp_path / "own_vehicle.toml"
    veh.write_text(own_vehicle_text())
    (tmp_path / "own.toml").write_text((SCENARIO_DIR / "nominal.toml").read_text().replace(
        'vehicle = "b1"', f'vehicle = "{veh}"').replace('name = "nominal"', 'name = "own"'))
    return veh


@pytest.fixture(scope="session")
def lib(lib_path: Path) -> Library:
    return Library(lib_path, GENERATED)


@pytest.fixture(scope="session")
def registry_functions(b1: Vehicle) -> dict[str, ca.Function]:
    return registry.by_name(b1)


def random_inputs(name: str, shape: tuple[int, int], n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` physically valid random values of a generated function's input, shape (n, rows*cols)."""
    size = shape[0] * shape[1]
    if name == "x":
        x = np.empty((n, 12))
        x[:, 0] = rng.uniform(1_000.0, 80_000.0, n)  # away from the ground: one step cannot leave US76
        x[:, 1] = rng.uniform(300.0, 7500.0, n)
        x[:, 2] = rng.uniform(-60, 60, n) * DEG
        x[:, 3] = rng.uniform(-180, 180, n) * DEG
        x[:, 4] = rng.uniform(-180, 180, n) * DEG
        x[:, 5] = rng.uniform(-70, 70, n) * DEG
        x[:, 6] = rng.uniform(-180, 180, n) * DEG
        x[:, 7] = rng.uniform(-30, 30, n) * DEG
        x[:, 8] = rng.uniform(-10, 30, n) * DEG
        x[:, 9:12] = rng.uniform(-1.0, 1.0, (n, 3))
        return x
    if name == "delta":
        return rng.uniform(-25, 25, (n, 3)) * DEG  # beyond ±20° too: saturation is exercised
    if name == "Md":
        return rng.uniform(-200.0, 200.0, (n, 3))
    if name == "p":
        lo = np.array([r[0] for r in PLANT_PARAM_RANGE])
        hi = np.array([r[1] for r in PLANT_PARAM_RANGE])
        lo[:9] = np.maximum(lo[:9], 0.5)
        hi[:9] = np.minimum(hi[:9], 2.0)
        axes = np.arange(NP) > PLANT_PARAM.index("earth_rate")  # the per-axis scales: ±30 %
        lo[axes], hi[axes] = 0.7, 1.3
        return rng.uniform(lo, hi, (n, NP))
    if name == "loop":  # actuators and sensors: each lag on or off, rate limits on or off, a delay or not
        u = np.empty((n, NLOOP_PARAM))
        for j, (key, _, lo_, hi_, _) in enumerate(LOOP_PARAM):
            v = rng.uniform(lo_, hi_, n)
            if key.startswith(("act_tau", "act_rate")):
                v = np.where(rng.random(n) < 0.5, 0.0, v)
            if key == "sensor_delay":
                v = rng.integers(0, 2, n).astype(np.float64)
            u[:, j] = v
        return u
    if name == "loop_state":
        return np.column_stack([rng.uniform(-0.3, 0.3, (n, 3)), random_inputs("attitude", (3, 1), n, rng),
                                rng.uniform(-0.5, 0.5, (n, 3))])
    if name == "noise":
        return rng.normal(0.0, 1e-3, (n, size))
    if name == "h":
        return rng.uniform(0.001, 0.05, (n, 1))
    if name == "altitude":
        return rng.uniform(0.0, Z_TOP, (n, 1))
    if name == "speed":
        return rng.uniform(300.0, 7500.0, (n, 1))
    if name == "attitude":
        a = np.empty((n, 3))
        a[:, 0] = rng.uniform(-180, 180, n) * DEG
        a[:, 1] = rng.uniform(-30, 30, n) * DEG
        a[:, 2] = rng.uniform(-10, 30, n) * DEG
        return a
    if name == "flight":
        return np.column_stack([rng.uniform(25e3, 65e3, n), rng.uniform(2000.0, 6500.0, n)])
    if name == "rates":
        return rng.uniform(-0.5, 0.5, (n, 3))
    if name == "command":
        return random_inputs("attitude", (3, 1), n, rng)
    if name in ("state", "state0"):
        st = rng.uniform(-0.05, 0.05, (n, NCONTROLLER_STATE))
        st[:, CS["td_x"]] = random_inputs("attitude", (3, 1), n, rng)
        st[:, CS["z1"]] = st[:, CS["td_x"]] + rng.uniform(-0.003, 0.003, (n, 3))
        st[:, CS["below"]] = rng.integers(0, 60, (n, 6))
        return st
    if name == "param" and size == cp.NPARAM:  # the controller's parameter vector
        base = np.tile(np.asarray(cp.DEFAULT), (n, 1)) * rng.uniform(0.7, 1.3, (n, cp.NPARAM))
        for key in ("neso1", "neso2"):
            base[:, cp.slice_of(key).start + 2] = rng.uniform(0.4, 0.9, n)
        base[:, cp.OFFSET["period"]] = rng.uniform(0.005, 0.04, n)
        base[:, cp.OFFSET["cmd_h0"]] = base[:, cp.OFFSET["period"]] * rng.uniform(1.0, 3.0, n)
        base[:, cp.OFFSET["window"]] = rng.integers(1, 60, n)
        base[:, cp.OFFSET["use_neso"]] = rng.integers(0, 2, n)
        gov = cp.OFFSET["cmd_governor"]  # half the vectors with the authority-aware command filter on
        base[:, gov] = rng.uniform(0.0, 0.9, n)
        base[:, gov + 1] = np.where(rng.integers(0, 2, n) == 1, rng.uniform(0.05, 1.0, n), 0.0)
        base[:, cp.OFFSET["cmd_governor_floor"]] = rng.uniform(0.0, 0.5, n)
        return base
    if name in ("z", "y"):
        return rng.uniform(-0.5, 0.5, (n, size))
    if name == "known":
        return rng.uniform(-2.0, 2.0, (n, size))
    if name == "param":  # NESO [beta1, beta2, a, delta]
        return np.column_stack([rng.uniform(1.0, 200.0, n), rng.uniform(1.0, 1000.0, n),
                                rng.uniform(0.3, 0.95, n), 10.0 ** rng.uniform(-5.0, -1.0, n)])
    raise KeyError(f"no random generator for input '{name}' (size {size}): add one to tests/conftest.py")
