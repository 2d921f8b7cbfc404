"""The wide box: its spec, the rudder-governed scenario's tracking cost, and the section's own pieces."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

import runtime
from model import controller_params as cp
from runtime.campaign import runner
from runtime.clearance import tune
from runtime.sim import scenario as scn
from runtime.tools import wide_box

#: The keys each range widens on ``wide``, by how much each side of 1 (``standard``'s plus 0.1).
WIDER = {"plant.static_scale_": 0.4, "plant.damping_scale_": 0.4, "plant.control_scale_": 0.4,
         "plant.inertia_scale_": 0.3, "plant.density_scale": 0.3}


def test_wide_is_standard_with_the_moment_control_inertia_and_density_ranges_widened() -> None:
    std, wide = runner.load("standard"), runner.load("wide")
    assert wide.criteria == std.criteria and wide.sampler == std.sampler and wide.scenario == std.scenario
    assert wide.seed != std.seed
    assert [d.key for d in wide.dispersions] == [d.key for d in std.dispersions]
    doc_s = tomllib.loads(std.text)["dispersion"]
    doc_w = tomllib.loads(wide.text)["dispersion"]
    for s, w in zip(doc_s, doc_w):
        half = next((v for k, v in WIDER.items() if s["key"].startswith(k)), None)
        if half is None:  # CL, CD and the disturbance as in standard
            assert w == s
        else:
            assert (w["lo"], w["hi"]) == pytest.approx((1.0 - half, 1.0 + half))
            assert w["hi"] - w["lo"] > s["hi"] - s["lo"]


def test_rudder_governed_flies_with_the_tracking_its_file_claims() -> None:
    """The shipped comment: bank settling within 3 % of the paper's and no larger sideslip peak; and the
    governor acts in it (the same case with the demand scale of the vehicle's limits flies otherwise)."""
    paper, governed = runtime.fly("nominal").metrics, runtime.fly("rudder-governed").metrics
    assert governed["status"] == "ok"
    assert governed["bank_settling_time_s"] <= 1.03 * paper["bank_settling_time_s"]
    assert governed["bank_settling_time_s"] <= wide_box.SETTLING_AIM_S
    assert governed["sideslip_peak_deg"] <= paper["sideslip_peak_deg"]
    assert governed["bank_settling_time_s"] != paper["bank_settling_time_s"]
    sc = scn.load("rudder-governed")
    np.testing.assert_array_equal(sc.params[cp.slice_of("cmd_governor_scale")], [10.0, 1.0, 10.0])


def test_the_rudder_set_names_existing_entries_within_their_ranges() -> None:
    keys = {e.key for e in cp.TABLE}
    for key, lo, hi, _ in tune.tunable_set("rudder"):
        name = key.removeprefix("controller_params.").split("[")[0]
        assert name in keys
        e = cp.BY_KEY[name]
        assert e.lo <= lo < hi <= e.hi


def test_a_design_variant_is_a_loadable_scenario_with_its_parameters(tmp_path: Path) -> None:
    v = next(d for d in wide_box.DESIGN if d.name == "r4.75-relief-0.45")
    sc = scn.load(wide_box.scenario_file(v, tmp_path))
    assert sc.params[cp.OFFSET["cmd_accel"]] == pytest.approx(math.radians(4.75), rel=1e-15)
    assert sc.params[cp.OFFSET["cmd_governor_floor"]] == 1.0
    np.testing.assert_array_equal(sc.params[cp.slice_of("cmd_governor_scale")], [10.0, 1.0, 10.0])
    assert wide_box.scenario_file(wide_box.DESIGN[0], tmp_path) == "nominal"
    assert len({d.name for d in wide_box.DESIGN}) == len(wide_box.DESIGN)


def test_keeps_tracking_needs_both_the_settling_and_the_sideslip() -> None:
    paper = {"settling_s": 8.74, "sideslip_deg": 2.47}
    assert wide_box.keeps_tracking({"settling_s": 9.0, "sideslip_deg": 2.47}, paper)
    assert not wide_box.keeps_tracking({"settling_s": 9.02, "sideslip_deg": 1.0}, paper)
    assert not wide_box.keeps_tracking({"settling_s": 8.0, "sideslip_deg": 2.5}, paper)
    assert not wide_box.keeps_tracking({"settling_s": float("nan"), "sideslip_deg": 1.0}, paper)


def test_the_figure_is_written(tmp_path: Path) -> None:
    rows = [{"name": "paper", "family": "shipped", "settling_s": 8.74, "lower_bound": 0.88},
            {"name": "r3", "family": "fixed r_γV", "settling_s": 11.1, "lower_bound": 0.996},
            {"name": "x", "family": "relief (r_γV = 5)", "settling_s": float("nan"), "lower_bound": 0.5}]
    out = wide_box.figure(rows, tmp_path / "f.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
