"""A campaign counts what flew as it reports: dispersions compose with the user's base scenario, a
base value a dispersion would discard is refused, whatever cannot be flown is refused before anything
runs, a run that raised is counted apart from the rate, and the manifest records what flew."""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from model.layout import PLANT_PARAM
from model.vehicle import VEHICLE_DIR
from runtime.campaign import engine, report, runner, sampling
from runtime.campaign import spec as cs
from runtime.cli.main import main
from runtime.errors import InputError, RunsRaisedWarning
from runtime.sim import scenario as scn

SPEC = """
name = "composed"
scenario = "{scenario}"
runs = 8
seed = 5
sampler = "lhs"
controllers = ["neso"]
batch_size = 4

[criteria]
no_departure = true

[[dispersion]]
key = "plant.control_scale_y"
dist = "uniform"
lo = 0.7
hi = 1.3

[[dispersion]]
key = "disturbance.moment_N_m"
op = "scale"
dist = "uniform"
lo = 0.0
hi = 2.0
"""


def _base(tmp_path: Path, extra: str, name: str = "my_vehicle") -> Path:
    """The nominal scenario with ``extra`` TOML appended (a user's changed vehicle)."""
    p = tmp_path / f"{name}.toml"
    p.write_text((scn.SCENARIO_DIR / "nominal.toml").read_text() + "\n" + extra)
    return p


def _spec(tmp_path: Path, base: Path | str, text: str = SPEC) -> cs.CampaignSpec:
    p = tmp_path / "spec.toml"
    p.write_text(text.replace("{scenario}", str(base)))
    return runner.load(p)


def test_a_factor_dispersion_composes_with_the_base_value_and_the_table_holds_what_flew(tmp_path: Path) -> None:
    spec = _spec(tmp_path, _base(tmp_path, "[plant]\ncontrol_scale_y = 0.7\n"))
    values = sampling.samples(spec)
    t = engine.run_campaign(spec, tmp_path / "c", workers=1).to_pydict()
    flown = np.array(t["plant.control_scale_y"])
    np.testing.assert_array_equal(flown, 0.7 * values[:, 0])  # the box is relative to the base's 0.7
    assert 0.49 <= flown.min() and flown.max() <= 0.91 and flown.max() > 0.8
    base = runner.base_document(spec)
    j = PLANT_PARAM.index("control_scale_y")
    for i in range(spec.runs):  # what the table says is what the run's scenario flew
        sc = scn.parse(runner.document_for(spec, base, values[i], i, "neso"), "run")
        assert sc.plant_params[j] == t["plant.control_scale_y"][i]
    # the report and the manifest state the base value and the box flown
    s = report.summary(spec, pq.read_table(tmp_path / "c" / engine.TABLE))
    d = next(x for x in s["dispersions"] if x["key"] == "plant.control_scale_y")
    assert d["base_value"] == 0.7 and d["box_flown"] == pytest.approx([0.49, 0.91])
    man = json.loads((tmp_path / "c" / engine.MANIFEST).read_text())
    m = next(x for x in man["dispersions_flown"] if x["key"] == "plant.control_scale_y")
    assert m["base_value"] == 0.7 and m["box_flown"] == pytest.approx([0.49, 0.91])


def test_on_the_default_base_a_factor_dispersion_flies_its_box_as_written(tmp_path: Path) -> None:
    spec = _spec(tmp_path, "nominal")
    rows = runner.run_batch(spec, sampling.samples(spec)[:2], [0, 1], "neso")
    assert [r["plant.control_scale_y"] for r in rows] == sampling.samples(spec)[:2, 0].tolist()


def test_a_dispersion_that_would_discard_the_base_value_is_refused_by_name(tmp_path: Path) -> None:
    base = _base(tmp_path, "[actuator]\ntau_s = [0.02, 0.02, 0.02]\n")
    text = SPEC + '\n[[dispersion]]\nkey = "actuator.tau_s[2]"\ndist = "uniform"\nlo = 0.0\nhi = 0.03\n'
    with pytest.raises(cs.SpecError, match=r"'actuator.tau_s\[2\]' \(uniform\(0, 0.03\)\) would replace the base "
                                           r"scenario's value 0.02 \(the key's default: 0.0\); write op = \"set\""):
        _spec(tmp_path, base, text)
    # said explicitly, it flies the box as written
    spec = _spec(tmp_path, base, text.replace('key = "actuator.tau_s[2]"', 'key = "actuator.tau_s[2]"\nop = "set"'))
    row = runner.run_batch(spec, sampling.samples(spec)[:1], [0], "neso")[0]
    assert row["actuator.tau_s[2]"] == sampling.samples(spec)[0, 2]
    # on a base that leaves the key at its default, the box is flown as written without a word
    assert _spec(tmp_path, "nominal", text).dispersions[2].op == "auto"


def test_the_cli_campaign_on_a_changed_base_composes_and_says_the_base_value(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    base = _base(tmp_path, "[plant]\ncontrol_scale_y = 0.7\n")
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC.replace('scenario = "{scenario}"', 'scenario = "nominal"'))
    assert main(["campaign", str(spec), "--scenario", str(base), "--workers", "1", "--out", str(tmp_path / "o")]) == 0
    text = (tmp_path / "o" / "report.md").read_text()
    assert "| `plant.control_scale_y` | uniform lo 0.7, hi 1.3 | base value × sample | 0.7 | [0.49, 0.91] |" in text
    flown = pq.read_table(tmp_path / "o" / engine.TABLE).column("plant.control_scale_y").to_numpy()
    assert flown.max() <= 0.91


def test_a_base_whose_vehicle_the_library_was_not_generated_for_is_refused_before_anything_runs(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    veh = tmp_path / "b1_heavy.toml"
    veh.write_text((VEHICLE_DIR / "b1.toml").read_text().replace("mass_kg = 907.185", "mass_kg = 880.0"))
    base = tmp_path / "heavy.toml"
    base.write_text((scn.SCENARIO_DIR / "nominal.toml").read_text().replace('vehicle = "b1"', f'vehicle = "{veh}"'))
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC.replace("{scenario}", str(base)))
    out = tmp_path / "o"
    assert main(["campaign", str(spec), "--workers", "1", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "base scenario vehicle" in err and "the library was generated for" in err and "regenerate" in err
    assert not out.exists()
    for cmd in (["rare-event", str(spec)], ["worst-case", str(spec), "--budget", "40"]):
        assert main([*cmd, "--workers", "1", "--out", str(out)]) == 2, cmd
        assert "the library was generated for" in capsys.readouterr().err and not out.exists()


def test_dispersions_valid_alone_but_not_jointly_are_refused_naming_the_point(tmp_path: Path) -> None:
    text = SPEC + "".join(f'\n[[dispersion]]\nkey = "controller_params.neso2[{i}]"\ndist = "uniform"\nlo = {lo}\n'
                          f'hi = {hi}\n' for i, lo, hi in ((0, 50.0, 210.0), (1, 100.0, 1000.0)))
    with pytest.raises(cs.SpecError, match=r"invalid scenario at a point of their box \(.*controller_params.neso2\[0\] "
                                           r"= 210, controller_params.neso2\[1\] = 100\).*neso2 observer sub-step = "
                                           r"2.079"):
        _spec(tmp_path, "nominal", text)


def test_a_run_that_raised_is_counted_apart_and_the_command_exits_1(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    real = runner.fly_summary
    calls = {"n": 0}

    def third_raises(*args: object, **kw: object) -> object:
        calls["n"] += 1
        if calls["n"] == 3:
            raise RuntimeError("injected")
        return real(*args, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(runner, "fly_summary", third_raises)
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC.replace("{scenario}", "nominal"))
    assert main(["campaign", str(spec), "--workers", "1", "--out", str(tmp_path / "o"), "--json"]) == 1
    cap = capsys.readouterr()
    s = json.loads(cap.out)["controllers"]["neso"]
    assert s["errors"] == 1 and s["runs"] == 7 and s["error_runs"][0]["run"] == 2
    assert s["error_runs"][0]["status"] == "error: RuntimeError: injected"
    assert s["passed"] + sum(s["failures_by_criterion"].values()) == 7  # nothing of the error among the failures
    assert "1 neso run(s) raised and are counted in no rate (run 2" in cap.err
    assert "**1 neso run(s) raised**" in (tmp_path / "o" / "report.md").read_text()


def test_the_api_warns_of_runs_that_raised(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import runtime

    monkeypatch.setattr(runner, "flight_inputs", lambda *a, **k: (_ for _ in ()).throw(RuntimeError("boom")))
    with pytest.warns(RunsRaisedWarning, match="8 neso run"):
        c = runtime.run_campaign(_spec(tmp_path, "nominal"), workers=1)
    assert c.summary["controllers"]["neso"]["runs"] == 0 and c.summary["controllers"]["neso"]["errors"] == 8


def test_the_manifest_records_the_spec_as_flown(tmp_path: Path) -> None:
    spec = _spec(tmp_path, "nominal")
    engine.run_campaign(spec, tmp_path / "a", workers=1)
    man = json.loads((tmp_path / "a" / engine.MANIFEST).read_text())
    assert man["spec_text"] == spec.text and man["spec_document"] == cs.to_document(spec)
    changed = cs.check(dataclasses.replace(spec, criteria={"no_departure": True, "sideslip_peak_deg": 1.0}))
    engine.run_campaign(changed, tmp_path / "b", workers=1)
    man = json.loads((tmp_path / "b" / engine.MANIFEST).read_text())
    assert man["spec_text"] is None and man["spec_document"]["criteria"]["sideslip_peak_deg"] == 1.0


def test_a_relative_base_path_gives_the_same_identity_from_any_working_directory(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "scen").mkdir()
    _base(tmp_path / "scen", "[plant]\ncontrol_scale_y = 0.7\n")
    (tmp_path / "scen" / "spec.toml").write_text(SPEC.replace("{scenario}", "my_vehicle.toml"))
    digests = []
    for cwd in (tmp_path, tmp_path / "scen"):
        monkeypatch.chdir(cwd)
        spec = runner.load(os.path.relpath(tmp_path / "scen" / "spec.toml", cwd))
        assert Path(spec.scenario).is_absolute()
        digests.append(spec.digest)
    assert digests[0] == digests[1]


def test_the_identity_follows_the_base_vehicle_file_s_content(tmp_path: Path) -> None:
    veh = tmp_path / "v.toml"
    veh.write_text((VEHICLE_DIR / "b1.toml").read_text())
    base = tmp_path / "b.toml"
    base.write_text((scn.SCENARIO_DIR / "nominal.toml").read_text().replace('vehicle = "b1"', f'vehicle = "{veh}"'))
    spec = _spec(tmp_path, base)
    before = spec.digest
    veh.write_text((VEHICLE_DIR / "b1.toml").read_text().replace("mass_kg = 907.185", "mass_kg = 880.0"))
    assert spec.digest != before
    with pytest.raises(InputError, match="the library was generated for"):
        runner.check_spec(spec)
