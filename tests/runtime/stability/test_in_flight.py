"""Theorem 1 in flight: the rate, the radius at that rate and the observed errors of a run."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from model import controller_params as cp
from runtime.backend.binding import Library
from runtime.sim.closed_loop_run import simulate
from runtime.sim.run_summary import CONVERGED_S
from runtime.sim.scenario import load
from runtime.stability import design
from runtime.stability.in_flight import certificate, radius


def test_a_known_rate_and_error_give_the_theorem_s_radius_and_their_ratio(lib: Library) -> None:
    res = simulate(load("nominal"), lib, "run")
    n, T = res.t.size, res.scenario.period
    tel = dict(res.telemetry)
    slope = np.array([0.01, 0.02, 0.04])  # rad/s² on d1
    tel["d1_true"] = res.t[:, None] * slope[None, :]
    tel["d1_hat"] = tel["d1_true"] + 1e-6
    obs = np.zeros((n, 6))
    obs[:, 0] = 3e-6
    obs[res.t < CONVERGED_S - 1e-9, 0] = 1.0  # the transient before convergence is not counted
    tel["obs_error"] = obs
    c = certificate(dataclasses.replace(res, telemetry=tel))
    b1, b2, a, dl = res.scenario.params[cp.slice_of("neso1")]
    for j, ax in enumerate("xyz"):
        assert c[f"ddot_peak_d1_{ax}"] == pytest.approx(slope[j], rel=1e-9)
        r0 = design.given(b1, b2, a, dl, c[f"ddot_peak_d1_{ax}"]).r0
        assert c[f"r0_d1_{ax}"] == r0
        assert c[f"estimate_ratio_d1_{ax}"] == pytest.approx(1e-6 / (b1 * r0))
    assert c["obs_error_peak_d1_x"] == 3e-6 and c["certificate_ratio_d1_x"] == pytest.approx(3e-6 / c["r0_d1_x"])
    assert c["design_dv_d1"] == pytest.approx(design.inverse(b1, b2, a, dl).dv)
    assert c["inside_design_d1"] is (bool(slope.max() <= c["design_dv_d1"]))
    # a rate beyond beta2 voids condition (9): no radius, outside the design
    tel["d1_true"] = res.t[:, None] * np.array([0.0, 0.0, 2.0 * b2])[None, :]
    c = certificate(dataclasses.replace(res, telemetry=tel))
    assert math.isnan(c["r0_d1_z"]) and math.isnan(c["certificate_ratio_d1_z"]) and not c["inside_design_d1"]
    assert c["ddot_peak_d1_z"] == pytest.approx(2.0 * b2) and T == res.scenario.period


def test_the_nominal_run_stays_inside_the_certificate(lib: Library) -> None:
    c = certificate(simulate(load("nominal"), lib, "run"))
    assert c["inside_design_d1"] and c["inside_design_d2"]
    assert all(0.0 < c[f"certificate_ratio_{d}_{ax}"] < 1.0 for d in ("d1", "d2") for ax in "xyz")


@pytest.mark.parametrize("group", ["neso1", "neso2"])
def test_the_in_flight_radius_is_the_design_tool_s_bit_for_bit(group: str) -> None:
    # 2,000 rates across (0, 1.2·β2) on three scales: numpy's vectorised pow, unlike libm's, would
    # differ from the design tool's in the last bit for about 5 % of them
    b1, b2, a, dl = (float(v) for v in np.asarray(cp.DEFAULT)[cp.slice_of(group)])
    rng = np.random.default_rng(7)
    rates = np.concatenate([rng.uniform(0.0, 1.2 * b2, 1800), rng.uniform(0.0, 1e-3 * b2, 100),
                            rng.uniform(0.0, 1e-9 * b2, 99), [0.0]])
    for dv in rates.tolist():
        r = radius(b1, b2, a, dl, dv)
        if dv >= b2:  # condition (9) fails: no radius
            assert math.isnan(r), dv
        else:
            assert r == design.given(b1, b2, a, dl, max(dv, 1e-300)).r0, dv


def test_an_undefined_rate_has_no_radius() -> None:
    b1, b2, a, dl = (float(v) for v in np.asarray(cp.DEFAULT)[cp.slice_of("neso1")])
    assert all(math.isnan(radius(b1, b2, a, dl, q)) for q in (math.nan, math.inf, b2, 2.0 * b2))
