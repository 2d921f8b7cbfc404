"""Tuning: candidate 0 is the campaign as it is, the held-out check flies other samples, and the
tuned scenario carries the tuned values."""

from __future__ import annotations

import csv
import dataclasses
import json
from pathlib import Path

import pytest

from model import controller_params as cp
from runtime.campaign import engine, runner
from runtime.clearance import tune
from runtime.cli.main import main
from runtime.sim.scenario import load

SPEC = """
name = "tiny"
scenario = "nominal"
runs = 6
seed = 9
sampler = "lhs"
controllers = ["neso"]
batch_size = 3

[criteria]
no_departure = true
steady_state_error_deg = 0.05
sideslip_peak_deg = 5.0

[[dispersion]]
key = "plant.control_scale_y"
dist = "uniform"
lo = 0.5
hi = 1.0

[[dispersion]]
key = "disturbance.moment_N_m"
op = "scale"
dist = "uniform"
lo = 0.5
hi = 2.5
"""


def test_tune_scores_the_campaign_as_it_is_first_and_checks_on_held_out_samples(tmp_path: Path) -> None:
    path = tmp_path / "tiny.toml"
    path.write_text(SPEC)
    spec = runner.load(path)
    out = tmp_path / "t"
    assert main(["tune", str(path), "--out", str(out), "--candidates", "3", "--workers", "1", "--json"]) == 0
    res = json.loads((out / "tune.json").read_text())
    # candidate 0 is the parameters in use, and its score is the plain campaign's
    assert res["in_use"] == {"controller_params.window_samples": 20.0, "controller_params.cmd_h0_s": 0.04,
                             "controller_params.cmd_accel_rad_s2[1]": cp.DEFAULT[cp.OFFSET["cmd_accel"] + 1]}
    table = engine.run_campaign(spec, tmp_path / "c", workers=1)
    assert res["training"]["in_use"]["passed"] == sum(table.column("passed").to_pylist())
    with (out / "candidates.csv").open() as fh:
        cands = list(csv.DictReader(fh))
    assert len(cands) == 3 and float(cands[0]["controller_params.window_samples"]) == 20.0
    for c in cands[1:]:  # inside the box, the window an integer
        for key, lo, hi, integer in tune.TUNABLES:
            assert lo <= float(c[key]) <= hi and (not integer or float(c[key]).is_integer())
    best = cands[res["best_candidate"]]
    assert float(best["lower_bound"]) == max(float(c["lower_bound"]) for c in cands)
    # the held-out check: another seed, the in-use parameters again and the tuned ones
    assert res["held_out"]["seed"] == spec.seed + 1
    held_table = engine.run_campaign(dataclasses.replace(spec, seed=spec.seed + 1), tmp_path / "h", workers=1)
    assert res["held_out"]["in_use"]["passed"] == sum(held_table.column("passed").to_pylist())
    assert res["improved_held_out"] == (res["held_out"]["tuned"]["lower_bound"] >
                                        res["held_out"]["in_use"]["lower_bound"])
    # the tuned scenario flies the tuned values
    sc = load(out / "tuned.toml")
    assert sc.params[cp.OFFSET["window"]] == res["tuned"]["controller_params.window_samples"]
    assert sc.params[cp.OFFSET["cmd_h0"]] == res["tuned"]["controller_params.cmd_h0_s"]
    assert sc.params[cp.OFFSET["cmd_accel"] + 1] == res["tuned"]["controller_params.cmd_accel_rad_s2[1]"]


def test_tune_refuses_a_single_candidate(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "tiny.toml"
    path.write_text(SPEC)
    assert main(["tune", str(path), "--out", str(tmp_path / "t"), "--candidates", "1"]) == 2
    assert "--candidates must satisfy 2 <=" in capsys.readouterr().err


@pytest.mark.parametrize("key", ["controller_params.cmd_h0_s", "controller_params.cmd_accel_rad_s2",
                                 "controller_params.window_samples"])
def test_a_spec_that_disperses_a_tunable_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                     key: str) -> None:
    path = tmp_path / "tiny.toml"
    dist = 'dist = "choice"\nvalues = [10, 20]' if key.endswith("window_samples") else \
        'op = "scale"\ndist = "uniform"\nlo = 0.9\nhi = 1.1'
    path.write_text(SPEC + f'\n[[dispersion]]\nkey = "{key}"\n{dist}\n')
    assert main(["tune", str(path), "--candidates", "2", "--runs", "2", "--out", str(tmp_path / "t")]) == 2
    assert f"dispersion key '{key}' is set by tune" in capsys.readouterr().err
    assert not (tmp_path / "t").exists()


def test_the_governed_set_tunes_every_shaping_parameter_and_the_governor(tmp_path: Path) -> None:
    path = tmp_path / "tiny.toml"
    path.write_text(SPEC)
    out = tmp_path / "t"
    assert main(["tune", str(path), "--out", str(out), "--candidates", "2", "--runs", "2", "--workers", "1",
                 "--parameters", "governed", "--scenario", "cleared", "--json"]) == 0
    res = json.loads((out / "tune.json").read_text())
    keys = {t["key"] for t in res["tunables"]}
    for name in ("cmd_accel", "pf_rate", "pf_amp", "cmd_governor"):
        assert {f"controller_params.{cp.ENTRY[name].key}[{i}]" for i in range(cp.ENTRY[name].size)} <= keys
    assert {"controller_params.cmd_h0_s", "controller_params.window_samples",
            "controller_params.cmd_governor_floor_rad_s"} <= keys
    # candidate 0 is the base scenario's parameters: cleared's r_gammaV, the governor off
    cleared = load("cleared")
    assert res["in_use"]["controller_params.cmd_accel_rad_s2[0]"] == cleared.params[cp.OFFSET["cmd_accel"]]
    assert res["in_use"]["controller_params.cmd_governor[1]"] == 0.0
    sc = load(out / "tuned.toml")
    for key, value in res["tuned"].items():
        name, i = key.removeprefix("controller_params.").rstrip("]").split("[") if "[" in key else (
            key.removeprefix("controller_params."), "0")
        assert sc.params[cp.OFFSET[cp.BY_KEY[name].name] + int(i)] == value


def test_tune_refuses_an_unknown_parameter_set(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "tiny.toml"
    path.write_text(SPEC)
    assert main(["tune", str(path), "--out", str(tmp_path / "t"), "--parameters", "all"]) == 2
    err = capsys.readouterr().err
    assert "--parameters must be one of ['governed', 'governor', 'open', 'rudder', 'shaping'], got 'all'" in err
    assert not (tmp_path / "t").exists()
