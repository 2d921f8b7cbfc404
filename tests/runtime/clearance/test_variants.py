"""Variants side by side: the same samples for every variant, each one's own campaign and tracking cost."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from runtime.campaign import engine
from runtime.cli.main import main
from runtime.run_files import fly_scenario

from .test_tune import SPEC


def test_variants_fly_the_same_samples_and_report_each_ones_campaign_and_cost(tmp_path: Path) -> None:
    path = tmp_path / "tiny.toml"
    path.write_text(SPEC)
    out = tmp_path / "v"
    assert main(["variants", str(path), "--scenario", "nominal", "--scenario", "cleared", "--runs", "4",
                 "--seed", "11", "--workers", "1", "--out", str(out), "--json"]) == 0
    res = json.loads((out / "variants.json").read_text())
    assert [v["variant"] for v in res["variants"]] == ["nominal", "cleared"] and res["seed"] == 11
    tables = {v["variant"]: pq.read_table(out / v["variant"] / engine.TABLE) for v in res["variants"]}
    for v in res["variants"]:
        t = tables[v["variant"]]
        assert v["runs"] == t.num_rows == 4
        assert v["passed"] == sum(t.column("passed").to_pylist())
        assert v["meets_requirement"] == (v["lower_bound"] >= 0.9973)
        _, _, metrics = fly_scenario(v["scenario"], "neso", "run", None)
        assert v["nominal"]["bank_rise_time_s"] == metrics["bank_rise_time_s"]
    # common random numbers: both variants fly the same dispersion samples
    for col in ("plant.control_scale_y", "disturbance.moment_N_m (factor)"):
        np.testing.assert_array_equal(tables["nominal"].column(col).to_numpy(),
                                      tables["cleared"].column(col).to_numpy())
    # the cleared configuration's slower bank reversal shows in its cost
    cost = {v["variant"]: v["nominal"] for v in res["variants"]}
    assert cost["cleared"]["bank_rise_time_s"] > cost["nominal"]["bank_rise_time_s"]
    md = (out / "variants.md").read_text()
    assert "| `nominal` |" in md and "| `cleared` |" in md and "root seed 11" in md


@pytest.mark.parametrize("scenarios, message", [
    (["nominal"], "--scenario must name at least two scenarios"),
    (["nominal", "nominal"], "--scenario values must have distinct names"),
    (["nominal", "no-such-scenario"], "no-such-scenario"),
])
def test_variants_refuse_bad_scenario_lists(tmp_path: Path, capsys: pytest.CaptureFixture[str], scenarios: list[str],
                                            message: str) -> None:
    path = tmp_path / "tiny.toml"
    path.write_text(SPEC)
    args = [a for s in scenarios for a in ("--scenario", s)]
    assert main(["variants", str(path), *args, "--out", str(tmp_path / "v")]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "v").exists()


def test_variants_on_a_spec_with_a_fixed_sensor_noise_fly_its_undispersed_case_with_run_0_s_noise() -> None:
    import runtime
    from runtime.campaign import runner
    from runtime.campaign.sampling import run_seed

    spec = runner.load("realism")
    nominal = runner.nominal_scenario(spec)  # realism's sensors are fixed dispersions: no seed of their own
    assert nominal.noise_sigma.any() and nominal.noise_seed == run_seed(spec.seed, 0, runner.NOISE_STREAM)
    v = runtime.variants(["nominal", "cleared"], "realism", runs=2, workers=1, overrides={"duration_s": 4.0})
    assert [x.variant for x in v.variants] == ["nominal", "cleared"]
    assert all(x.nominal["status"] == "ok" for x in v.variants)
