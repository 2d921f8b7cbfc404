"""Plant functions: saturation, NaN propagation, and the lumped uncertainties of eq. (32)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from model import interface
from model.layout import PLANT_PARAM, PLANT_PARAM_DEFAULT
from model.vehicle import Vehicle
from runtime import validation
from runtime.backend.binding import Library

DEG = math.pi / 180.0
J = np.array([56.5, 555.2, 555.2])


def _state(rng: np.random.Generator) -> np.ndarray:
    x = np.zeros(12)
    x[:6] = [rng.uniform(30e3, 60e3), rng.uniform(2500, 6000), rng.uniform(-5, 5) * DEG,
             rng.uniform(-180, 180) * DEG, rng.uniform(-1, 1), rng.uniform(-0.5, 0.5)]
    x[6:9] = [rng.uniform(-80, 80) * DEG, rng.uniform(-5, 5) * DEG, rng.uniform(0, 20) * DEG]
    x[9:12] = rng.uniform(-0.3, 0.3, 3)
    return x


def test_deflections_saturate_at_the_vehicle_limits(lib: Library, b1: Vehicle) -> None:
    x = _state(np.random.default_rng(0))
    out = lib["hgv_plant_outputs"](x=x, delta=[30 * DEG, -25 * DEG, 10 * DEG], Md=np.zeros(3), p=PLANT_PARAM_DEFAULT)
    np.testing.assert_allclose(out["delta_applied"], [b1.deflection_max[0], -b1.deflection_max[1], 10 * DEG])


def test_nan_command_propagates_and_is_flagged(lib: Library) -> None:
    x = _state(np.random.default_rng(1))
    res = lib["hgv_plant_step"](x=x, delta=[0.0, float("nan"), 0.0], Md=np.zeros(3), p=PLANT_PARAM_DEFAULT, h=0.02)
    assert res["ok"][0] == 0.0 and np.isnan(res["x_next"]).any()
    out = lib["hgv_plant_outputs"](x=x, delta=[0.0, float("nan"), 0.0], Md=np.zeros(3), p=PLANT_PARAM_DEFAULT)
    assert np.isnan(out["delta_applied"][1])  # not turned into a full deflection


def test_step_outside_the_atmosphere_is_flagged(lib: Library) -> None:
    x = _state(np.random.default_rng(2))
    x[0], x[2] = 85_990.0, 30 * DEG
    res = lib["hgv_plant_step"](x=x, delta=np.zeros(3), Md=np.zeros(3), p=PLANT_PARAM_DEFAULT, h=0.02)
    assert res["ok"][0] == 0.0


def test_uncertainties_are_the_model_remainders(lib: Library) -> None:
    """d1 = Ω̇ − N(Ω)ω and d2 = ω̇ − B̄δ; without dispersion d2 holds no deflection term."""
    rng = np.random.default_rng(3)
    dyn, unc, aero = lib["hgv_dynamics"], lib["hgv_uncertainty"], lib["hgv_aero"]
    nfun, bfun = lib["hgv_kinematics_matrix"], lib["hgv_control_matrix"]
    for _ in range(100):
        x = _state(rng)
        d = rng.uniform(-15, 15, 3) * DEG
        md = rng.uniform(-100, 100, 3)
        xdot = dyn(x=x, delta=d, Md=md, p=PLANT_PARAM_DEFAULT)["xdot"]
        u = unc(x=x, delta=d, Md=md, p=PLANT_PARAM_DEFAULT)
        n = nfun(attitude=x[6:9])["N"]
        np.testing.assert_allclose(u["d1"], xdot[6:9] - n @ x[9:12], rtol=1e-12, atol=1e-15)
        w = x[9:12]
        m0 = aero(x=x, delta=d, p=PLANT_PARAM_DEFAULT)["moment_free"]
        np.testing.assert_allclose(u["d2"], (m0 + md - np.cross(w, J * w)) / J, rtol=1e-9, atol=1e-12)
        # a control-power dispersion appears in d2 as (B − B̄)δ = 0.5·B̄δ
        p = list(PLANT_PARAM_DEFAULT)
        p[PLANT_PARAM.index("control_scale")] = 1.5
        u15 = unc(x=x, delta=d, Md=md, p=p)
        b = bfun(attitude=x[6:9], altitude=x[0], speed=x[1])["B"]
        np.testing.assert_allclose(u15["d2"] - u["d2"], 0.5 * b @ d, rtol=1e-9, atol=1e-12)


def test_uncertainty_uses_the_applied_deflection(lib: Library) -> None:
    x = _state(np.random.default_rng(4))
    u_sat = lib["hgv_uncertainty"](x=x, delta=[0.0, 0.0, 40 * DEG], Md=np.zeros(3), p=PLANT_PARAM_DEFAULT)
    u_lim = lib["hgv_uncertainty"](x=x, delta=[0.0, 0.0, 20 * DEG], Md=np.zeros(3), p=PLANT_PARAM_DEFAULT)
    np.testing.assert_array_equal(u_sat["d2"], u_lim["d2"])


@pytest.mark.parametrize("name", ["inertia_scale_x", "mass_scale", "moment_scale"])
def test_dispersions_change_the_truth_plant_not_the_nominal_model(lib: Library, name: str) -> None:
    x = _state(np.random.default_rng(5))
    p = list(PLANT_PARAM_DEFAULT)
    p[PLANT_PARAM.index(name)] = 1.3
    base = lib["hgv_dynamics"](x=x, delta=np.full(3, 0.05), Md=np.zeros(3), p=PLANT_PARAM_DEFAULT)["xdot"]
    disp = lib["hgv_dynamics"](x=x, delta=np.full(3, 0.05), Md=np.zeros(3), p=p)["xdot"]
    assert not np.array_equal(base, disp)


@pytest.mark.parametrize("k", range(len(interface.STATE_LIMITS)))
def test_each_model_condition_broken_at_the_end_of_a_step_is_flagged_and_named(lib: Library, b1: Vehicle,
                                                                              k: int) -> None:
    """A state just outside one condition of STATE_LIMITS (the step from it stays outside): ok = 0
    in C and in CasADi's VM, and the runtime's diagnosis names that condition."""
    label, i, lo, hi, _ = interface.STATE_LIMITS[k]
    x = _state(np.random.default_rng(10 + k))
    x[i] = {0: -50.0, 1: -2.5e3, 2: -95 * DEG, 5: 95 * DEG, 7: 95 * DEG}[i]
    args = {"x": x, "delta": np.zeros(3), "Md": np.zeros(3), "p": PLANT_PARAM_DEFAULT, "h": 1e-3}
    c = lib["hgv_plant_step"](**args)
    vm = interface.plant_step_function(b1)(*args.values())
    assert c["ok"][0] == 0.0 and float(vm[1]) == 0.0
    if np.isfinite(c["x_next"]).all():
        assert any(v.startswith(label) for v in validation.state_violations(c["x_next"])), label
    assert not (lo <= x[i] <= hi)


def test_a_step_that_stays_inside_is_ok(lib: Library) -> None:
    x = _state(np.random.default_rng(4))
    res = lib["hgv_plant_step"](x=x, delta=np.zeros(3), Md=np.zeros(3), p=PLANT_PARAM_DEFAULT, h=0.01)
    assert res["ok"][0] == 1.0 and validation.state_violations(res["x_next"]) == []
