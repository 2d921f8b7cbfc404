"""Sobol indices: the estimator against the Ishigami function's exact indices, a spec's indices on
the campaign engine (the design's size, its outputs, its files), and the refusals by name."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import runtime
from runtime.clearance import sensitivity as sn
from runtime.cli.main import main
from runtime.errors import InputError

SHORT = {"duration_s": 12.0}  # the bank reversal flown, not settled everywhere


def test_the_estimator_finds_the_ishigami_function_s_exact_indices() -> None:
    got = sn.ishigami(4096)["indices"]
    for name in ("x1", "x2", "x3"):
        g = got[name]
        for order in ("first", "total"):
            lo, hi = g[f"{order}_interval"]
            assert lo <= g[f"exact_{order}"] <= hi, (name, order, g)
            assert abs(g[order] - g[f"exact_{order}"]) < 0.05, (name, order, g)
    # x3 acts only with x1: no first-order share, a total one
    assert got["x3"]["first"] < 0.05 < 0.2 < got["x3"]["total"]


def test_a_spec_s_indices_on_the_campaign_engine(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    s = runtime.sensitivity("standard", base_runs=16, workers=1, overrides=SHORT, out=tmp_path / "s")
    assert s.evaluations == 16 * (len(s.inputs) + 2) and len(s.inputs) == 16
    assert set(s.outputs) == {"robustness", "bank_settling_time_s", "sideslip_peak_deg"}
    rob = s.outputs["robustness"]["indices"]
    assert set(rob) == set(s.inputs) and all(v["first_interval"][0] <= v["first_interval"][1] for v in rob.values())
    assert set(s.outputs["bank_settling_time_s"]) <= {"indices", "undefined_runs"}
    doc = json.loads((tmp_path / "s" / "sensitivity.json").read_text(), parse_constant=lambda c: pytest.fail(c))
    assert doc["evaluations"] == s.evaluations and doc["outputs"]["robustness"]["indices"] == rob
    # the same design and runs from the command line
    assert main(["sensitivity", "standard", "--base-runs", "16", "--workers", "1", "--set", "duration_s=12",
                 "--metric", "sideslip_peak_deg", "--json", "--out", str(tmp_path / "c")]) == 0
    cli = json.loads(capsys.readouterr().out)
    assert cli["outputs"]["robustness"] == doc["outputs"]["robustness"] and set(cli["outputs"]) == {
        "robustness", "sideslip_peak_deg"}


def test_bad_input_is_refused_by_name(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="base_runs must be an integer"):
        runtime.sensitivity("standard", base_runs=True)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="base_runs must be an integer"):
        runtime.sensitivity("standard", base_runs=4)
    with pytest.raises(InputError, match="controller must be one of"):
        runtime.sensitivity("standard", controller="pid", base_runs=8)
    with pytest.raises(InputError, match="metrics: unknown column 'nope'"):
        runtime.sensitivity("standard", base_runs=8, metrics=["nope"])
    with pytest.raises(InputError, match="metrics: unknown column"):
        runtime.sensitivity("standard", base_runs=8, metrics="sideslip_peak_deg")  # type: ignore[arg-type]
    assert main(["sensitivity", "standard", "--base-runs", "2", "--out", str(tmp_path / "x")]) == 2
    assert not (tmp_path / "x").exists()
