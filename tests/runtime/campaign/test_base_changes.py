"""A change to the base scenario (``--set KEY=VALUE``, a spec's ``[set]``, ``overrides=``) is one
home for a vehicle that differs from the scenario's: every command that flies a spec's runs flies
it, its outputs move with it, and the campaign's identity holds it."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

import runtime
from model.layout import PLANT_PARAM
from runtime.cli.main import main
from runtime.errors import InputError
from runtime.sim import scenario as scn

SPEC = """
name = "changed"
scenario = "nominal"
runs = 6
seed = 3
sampler = "lhs"
controllers = ["neso"]
batch_size = 3
{extra}
[criteria]
no_departure = true

[[dispersion]]
key = "plant.control_scale_y"
dist = "uniform"
lo = 0.7
hi = 1.3

[[dispersion]]
key = "plant.moment_scale"
dist = "uniform"
lo = 0.9
hi = 1.1
"""
WEAKER = "plant.control_scale_y=0.7"


def _spec(tmp_path: Path, extra: str = "", name: str = "spec.toml") -> Path:
    p = tmp_path / name
    p.write_text(SPEC.format(extra=extra))
    return p


def _table(out: Path) -> dict[str, list[object]]:
    t = pq.read_table(out / "campaign.parquet").to_pydict()
    return {k: v for k, v in t.items() if k not in ("status", "warnings")}


def test_set_flies_the_changed_base_as_a_scenario_file_and_a_spec_set_do(tmp_path: Path) -> None:
    spec = _spec(tmp_path)
    assert main(["campaign", str(spec), "--out", str(tmp_path / "set"), "--workers", "1", "--set", WEAKER,
                 "--json"]) == 0
    flown = np.asarray(pq.read_table(tmp_path / "set" / "campaign.parquet")["plant.control_scale_y"])
    assert flown.min() >= 0.49 - 1e-12 and flown.max() <= 0.91 + 1e-12  # 0.7 × U(0.7, 1.3): composed
    # the same change in a scenario file of one's own, and in the spec's [set]: the same table
    base = (Path(runtime.__file__).parent / "sim" / "scenarios" / "nominal.toml").read_text()
    mine = base.replace("[disturbance]", "[plant]\ncontrol_scale_y = 0.7\n\n[disturbance]")
    (tmp_path / "mine.toml").write_text(mine)
    assert main(["campaign", str(spec), "--out", str(tmp_path / "file"), "--workers", "1", "--scenario",
                 str(tmp_path / "mine.toml"), "--json"]) == 0
    in_spec = _spec(tmp_path, '\n[set]\n"plant.control_scale_y" = 0.7\n', "in_spec.toml")
    assert main(["campaign", str(in_spec), "--out", str(tmp_path / "spec"), "--workers", "1", "--json"]) == 0
    assert _table(tmp_path / "set") == _table(tmp_path / "file") == _table(tmp_path / "spec")
    report = (tmp_path / "set" / "report.md").read_text()
    assert "Base scenario `nominal with plant.control_scale_y = 0.7`" in report
    summary = json.loads((tmp_path / "set" / "summary.json").read_text())
    assert summary["base_set"] == {"plant.control_scale_y": 0.7}
    manifest = json.loads((tmp_path / "set" / "manifest.json").read_text())
    assert manifest["set"] == {"plant.control_scale_y": 0.7} and manifest["spec_document"]["set"] == manifest["set"]


def test_a_change_is_part_of_the_campaigns_identity(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec, out = _spec(tmp_path), tmp_path / "c"
    assert main(["campaign", str(spec), "--out", str(out), "--workers", "1", "--json"]) == 0
    capsys.readouterr()
    # the same folder with the vehicle changed: another campaign, refused (its runs never counted with these)
    assert main(["campaign", str(spec), "--out", str(out), "--workers", "1", "--set", WEAKER]) == 2
    assert "holds another campaign" in capsys.readouterr().err
    assert len(pq.read_table(out / "campaign.parquet")) == 6


def test_a_bad_change_is_refused_by_name_before_anything_flies(tmp_path: Path,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    spec = _spec(tmp_path)
    for item, said in [("plant.control_scale_y=20", "control_scale_y"), ("plant.nosuch=1", "nosuch"),
                       ("controller_params.cmd_accel[0]=4", "cmd_accel is written cmd_accel_rad_s2"),
                       ("control_scale_y", "--set must be KEY=VALUE")]:
        assert main(["campaign", str(spec), "--out", str(tmp_path / "bad"), "--workers", "1", "--set", item]) == 2
        assert said in capsys.readouterr().err
        assert not (tmp_path / "bad").exists()


def test_every_command_that_flies_a_spec_flies_the_change(tmp_path: Path) -> None:
    spec = _spec(tmp_path)
    # variants: each variant's campaign and its nominal tracking cost fly the weaker rudder
    for name, extra in [("plain", []), ("weak", ["--set", WEAKER])]:
        assert main(["variants", str(spec), "--scenario", "nominal", "--scenario", "cleared", "--out",
                     str(tmp_path / name), "--workers", "1", "--json", *extra]) == 0
    plain = json.loads((tmp_path / "plain" / "variants.json").read_text())
    weak = json.loads((tmp_path / "weak" / "variants.json").read_text())
    assert weak["set"] == {"plant.control_scale_y": 0.7} and "plant.control_scale_y = 0.7" in (
        tmp_path / "weak" / "variants.md").read_text()
    for p, w in zip(plain["variants"], weak["variants"]):
        assert w["nominal"]["max_deflection_deg"][1] > p["nominal"]["max_deflection_deg"][1]  # the rudder works harder
        table = pq.read_table(tmp_path / "weak" / w["variant"] / "campaign.parquet")
        flown = np.asarray(table["plant.control_scale_y"])
        assert flown.max() <= 0.91 + 1e-12
    # worst-case: its worst point is a scenario of the changed vehicle
    assert main(["worst-case", str(spec), "--budget", "10", "--out", str(tmp_path / "w"), "--workers", "1",
                 "--set", WEAKER, "--json"]) == 0
    worst = scn.to_document(runtime.load_scenario(tmp_path / "w" / "worst_case.toml"))
    assert 0.49 - 1e-12 <= worst["plant"]["control_scale_y"] <= 0.91 + 1e-12
    # envelope: its cells fly the changed vehicle
    for name, extra in [("env", []), ("env_weak", ["--set", "plant.control_scale_y=0.4"])]:
        assert main(["envelope", "--altitude", "40000:50000:2", "--speed", "4000:5000:2", "--out", str(tmp_path / name),
                     "--workers", "1", "--json", *extra]) == 0
    cells = [json.loads((tmp_path / n / "envelope.json").read_text())["cells"] for n in ("env", "env_weak")]
    assert json.loads((tmp_path / "env_weak" / "envelope.json").read_text())["set"] == {"plant.control_scale_y": 0.4}
    assert cells[0] != cells[1]  # the same grid, another vehicle
    # tune: its candidates fly the changed vehicle, and the tuned configuration is of it
    assert main(["tune", str(spec), "--candidates", "2", "--runs", "2", "--out", str(tmp_path / "t"), "--workers",
                 "1", "--set", WEAKER, "--json"]) == 0
    assert json.loads((tmp_path / "t" / "tune.json").read_text())["set"] == {"plant.control_scale_y": 0.7}
    assert scn.to_document(runtime.load_scenario(tmp_path / "t" / "tuned.toml"))["plant"]["control_scale_y"] == 0.7
    # rare-event: every failure sample it exports is of the changed vehicle
    weak = runtime.rare_event(spec, per_level=100, repeats=1, workers=1, overrides={"plant.control_scale_y": 0.4})
    assert weak.raw["set"] == {"plant.control_scale_y": 0.4} and weak.failures
    assert all(sc.plant_params[PLANT_PARAM.index("control_scale_y")] <= 0.52 + 1e-12 for sc in weak.failures)
    with pytest.raises(InputError, match="100 samples of 100 have robustness exactly 1"):
        runtime.rare_event(spec, per_level=100, repeats=1, workers=1)  # the paper's rudder: no run departs


FIXED = '\n[[dispersion]]\nkey = "plant.rudder_scale"\ndist = "fixed"\nvalue = 0.4\n'


def test_a_change_written_as_a_fixed_dispersion_moves_the_tracking_cost_and_the_envelope(tmp_path: Path) -> None:
    plain, fixed = _spec(tmp_path), tmp_path / "fixed.toml"
    fixed.write_text(SPEC.format(extra="") + FIXED)
    costs = []
    for spec in (plain, fixed):
        res = runtime.variants(["nominal", "cleared"], spec, runs=2, workers=1, out=tmp_path / f"v-{spec.stem}")
        costs.append([v.nominal["max_deflection_deg"][1] for v in res.variants])
    assert all(f > p for p, f in zip(*costs)), costs  # a rudder at 40 % works harder in the nominal flight
    cells = []
    for spec in (plain, fixed):
        assert main(["envelope", str(spec), "--altitude", "40000:50000:2", "--speed", "4000:5000:2", "--out",
                     str(tmp_path / f"e-{spec.stem}"), "--workers", "1", "--json"]) == 0
        cells.append(json.loads((tmp_path / f"e-{spec.stem}" / "envelope.json").read_text())["cells"])
    peaks = [[c["sideslip_peak_deg"] for c in cs if c["trim"]] for cs in cells]
    assert len(peaks[0]) == 3 and all(f > p for p, f in zip(*peaks)), peaks  # every cell flies the weaker rudder


def test_the_api_takes_the_commands_options_by_their_python_names(tmp_path: Path) -> None:
    spec = _spec(tmp_path)
    a = runtime.run_campaign(spec, workers=1, overrides={"plant.control_scale_y": 0.7})
    assert main(["campaign", str(spec), "--out", str(tmp_path / "cli"), "--workers", "1", "--set", WEAKER,
                 "--json"]) == 0
    assert a.table["passed"].tolist() == pq.read_table(tmp_path / "cli" / "campaign.parquet")["passed"].to_pylist()
    b = runtime.run_campaign(spec, workers=1, seed=4)
    assert a.table["plant.moment_scale"].tolist() != b.table["plant.moment_scale"].tolist()
    c = runtime.run_campaign(spec, workers=1, runs=40, until_bound=0.5)
    assert len(c.table) < 40  # decided (met) before the most runs
    for kwargs, said in [({"overrides": "plant.control_scale_y=0.7"}, "overrides must be a mapping"),
                         ({"until_bound": 1.5}, "until_bound must satisfy"),
                         ({"until_bound": True}, "until_bound must satisfy"),
                         ({"seed": -1}, "seed must satisfy"),
                         ({"scenario": 3}, "scenario must be")]:
        with pytest.raises(InputError, match=said):
            runtime.run_campaign(spec, workers=1, **kwargs)  # type: ignore[arg-type]
