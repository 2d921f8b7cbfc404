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
from model.vehicle import VEHICLE_DIR, load_vehicle
from runtime import paths
from runtime.backend.selection import library_for
from runtime.campaign import engine, report, runner, sampling
from runtime.campaign import spec as cs
from runtime.cli.main import main
from runtime.errors import RunsRaisedWarning
from runtime.sim import scenario as scn
from tests.conftest import own_vehicle_text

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


def test_a_base_with_a_vehicle_of_its_own_flies_its_own_c_on_every_command(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], own_vehicle: Path) -> None:
    veh, base = own_vehicle, own_vehicle.parent / "own.toml"
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC.replace("{scenario}", str(base)))
    out = tmp_path / "o"
    assert main(["campaign", str(spec), "--workers", "1", "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert all(c["errors"] == 0 for c in summary["controllers"].values())
    lib = library_for(load_vehicle(veh))
    assert lib.manifest["vehicle"]["sha256"] == load_vehicle(veh).digest and lib.path.parent.parent == \
        paths.vehicle_libraries()
    # the manifest names the C that flew: the vehicle's own, not the committed B1's
    assert json.loads((out / "manifest.json").read_text())["hgv_c_sha256"] == lib.manifest["files"]["hgv.c"]
    assert main(["worst-case", str(spec), "--budget", "10", "--workers", "1", "--out", str(tmp_path / "w")]) == 0
    assert "generating" not in capsys.readouterr().err  # built once, by the campaign


def test_a_vehicle_file_edited_while_the_campaign_flies_stops_it_and_the_same_command_finishes_it(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, own_vehicle: Path) -> None:
    # each batch reads the base scenario and its vehicle file again: an edit after the first batch
    # flew the rest on the new content (B1's here) under the identity of the old, one table of two vehicles
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC.replace("{scenario}", str(own_vehicle.parent / "own.toml")))
    own, rows, calls = own_vehicle.read_text(), runner._rows, []

    def edit_after_the_first(*args: object, **kw: object) -> object:
        got = rows(*args, **kw)  # type: ignore[arg-type]
        calls.append(1)
        if len(calls) == 1:
            own_vehicle.write_text((VEHICLE_DIR / "b1.toml").read_text())
        return got

    monkeypatch.setattr(runner, "_rows", edit_after_the_first)
    out = tmp_path / "o"
    argv = ["campaign", str(spec), "--workers", "1", "--out", str(out), "--json"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith(f"error: {spec}: its base scenario {own_vehicle.parent / 'own.toml'} or its vehicle file "
                              f"{own_vehicle} changed while the runs flew"), err
    kept = pq.read_table(out / "parts").num_rows if (out / "parts").is_dir() else 0
    monkeypatch.setattr(runner, "_rows", rows)
    own_vehicle.write_text(own)  # put back: the same command finishes the campaign
    assert main(argv) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["controllers"]["neso"]["runs"] == 8 and kept < 8
    flown = {r: pq.read_table(out / "campaign.parquet").to_pydict()["robustness"][i] for i, r in
             enumerate(pq.read_table(out / "campaign.parquet").to_pydict()["run"])}
    own_only = engine.run_campaign(runner.load(spec), tmp_path / "again", workers=1).to_pydict()
    assert flown == dict(zip(own_only["run"], own_only["robustness"]))  # every run flew the own vehicle


def test_an_evaluator_refuses_to_fly_a_base_scenario_edited_since_it_began(tmp_path: Path) -> None:
    # worst-case, tune, envelope and rare-event fly through one evaluator for minutes: each call read the files again
    base = _base(tmp_path, "")
    spec = _spec(tmp_path, base)
    with engine.Evaluator(spec, workers=1) as ev:
        assert len(ev.rows(np.full((2, 2), 0.5), "neso")) == 2
        base.write_text(base.read_text().replace("duration_s = 30.0", "duration_s = 20.0"))
        with pytest.raises(cs.SpecError, match=f"its base scenario {base} or its vehicle file b1 changed while"):
            ev.rows(np.full((2, 2), 0.5), "neso")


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
    veh.write_text(own_vehicle_text())
    assert spec.digest != before
    runner.check_spec(spec)  # the changed file flies its own C
    assert library_for(load_vehicle(veh)).manifest["vehicle"]["sha256"] == load_vehicle(veh).digest


def _with(text: str, *dispersions: tuple[str, str]) -> str:
    """``text`` with a [[dispersion]] per (key, body) appended."""
    return text + "".join(f'\n[[dispersion]]\nkey = "{k}"\n{body}\n' for k, body in dispersions)


def test_a_factor_dispersion_on_a_base_value_of_zero_is_refused(tmp_path: Path) -> None:
    with pytest.raises(cs.SpecError, match=r"'plant.control_scale_y' \(uniform\(0.7, 1.3\)\) multiplies the base "
                                           r"scenario's value 0, so it would disperse nothing"):
        _spec(tmp_path, _base(tmp_path, "[plant]\ncontrol_scale_y = 0.0\n"))


def test_a_key_without_a_default_is_not_replaced_without_a_word(tmp_path: Path) -> None:
    text = _with(SPEC.split("[[dispersion]]")[0], ("disturbance.moment_N_m", 'dist = "uniform"\nlo = 0.0\nhi = 2.0'))
    with pytest.raises(cs.SpecError, match=r"'disturbance.moment_N_m' \(uniform\(0, 2\)\) would replace the base "
                                           r"scenario's value \[50.0, 10.0, 100.0\] \(a key every scenario gives"):
        _spec(tmp_path, "nominal", text)
    assert _spec(tmp_path, "nominal", text.replace('dist = "uniform"', 'op = "set"\ndist = "uniform"'))
    # a fixed value equal to the base's replaces nothing
    base = _base(tmp_path, "[sensor]\nnoise_deg = [0.01, 0.01, 0.01]\nseed = 1\n")
    ok = _with(SPEC, ("sensor.noise_deg[0]", 'dist = "fixed"\nvalue = 0.01'))
    assert _spec(tmp_path, base, ok).dispersions[-1].op == "auto"


def test_a_list_and_one_of_its_elements_are_not_both_dispersed(tmp_path: Path) -> None:
    text = _with(SPEC, ("actuator.tau_s", 'op = "set"\ndist = "uniform"\nlo = 0.0\nhi = 0.02'),
                 ("actuator.tau_s[2]", 'op = "set"\ndist = "uniform"\nlo = 0.0\nhi = 0.02'))
    with pytest.raises(cs.SpecError, match=r"a list and one of its elements may not both be dispersed .*actuator.tau_s "
                                           r"and actuator.tau_s\[2\]"):
        _spec(tmp_path, "nominal", text)


def test_three_coupled_keys_of_a_large_table_are_checked_together(tmp_path: Path) -> None:
    # every pair of these is valid, the three together break the observer's sub-step bound
    coupled = [("controller_params.neso2[1]", "dist = \"choice\"\nvalues = [600.0, 400.0]"),
               ("controller_params.neso2[2]", "dist = \"choice\"\nvalues = [0.3, 0.9]"),
               ("controller_params.neso2[3]", "dist = \"choice\"\nvalues = [0.002, 0.02]")]
    harmless = [(f"controller_params.{k}[{i}]", 'dist = "uniform"\nlo = 0.9\nhi = 1.1')
                for k in ("k1_small_per_s", "k2_small_per_s", "pf_zeta") for i in range(3)] + [
        ("controller_params.k1_large_per_s[0]", 'dist = "uniform"\nlo = 1.4\nhi = 1.6')]
    text = _with(SPEC, *coupled, *harmless)
    with pytest.raises(cs.SpecError, match=r"neso2\[1\] = 600, .*neso2\[2\] = 0.3, .*neso2\[3\] = 0.002.*neso2 "
                                           r"observer sub-step = "):
        _spec(tmp_path, "nominal", text)
    assert len([d for d in cs.parse(tomllib_loads(text), "x").dispersions if d.key.startswith("controller")]) > \
        runner.MAX_JOINT


def tomllib_loads(text: str) -> dict[str, object]:
    import tomllib

    return tomllib.loads(text.replace("{scenario}", "nominal"))


def test_a_normal_dispersion_is_checked_far_beyond_four_sd(tmp_path: Path) -> None:
    text = _with(SPEC, ("plant.inertia_scale_x", 'dist = "normal"\nmean = 0.51\nsd = 0.1'))
    with pytest.raises(cs.SpecError, match=r"plant.inertia_scale_x = (-0.09|-0.0900*[0-9]*)\b.*inertia_scale_x"):
        _spec(tmp_path, "nominal", text)


def test_a_dispersion_of_a_key_the_base_ramps_is_refused_and_overlapping_ramps_too(tmp_path: Path) -> None:
    ramp = '[[plant_ramp]]\nparam = "control_scale_y"\nto = 0.3\nstart_s = 5.0\nduration_s = 5.0\n'
    with pytest.raises(cs.SpecError, match=r"'plant.control_scale_y': the base scenario ramps control_scale_y to 0.3 "
                                           r"from 5.0 s"):
        _spec(tmp_path, _base(tmp_path, ramp))
    with pytest.raises(scn.ScenarioError, match=r"ramps control_scale_y over \[6, 8\] s, which overlaps "
                                                r"\[\[plant_ramp\]\] #1's \[5, 10\] s"):
        scn.load(_base(tmp_path, ramp + ramp.replace("start_s = 5.0", "start_s = 6.0").replace(
            "duration_s = 5.0", "duration_s = 2.0"), "two"))


def test_a_vehicle_file_beside_the_base_scenario_is_found_from_any_working_directory(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "v").mkdir()
    (tmp_path / "v" / "b1copy.toml").write_text((VEHICLE_DIR / "b1.toml").read_text())
    base = tmp_path / "base.toml"
    base.write_text((scn.SCENARIO_DIR / "nominal.toml").read_text().replace('vehicle = "b1"',
                                                                             'vehicle = "v/b1copy.toml"'))
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path / "elsewhere")
    spec = _spec(tmp_path, base)
    doc = runner.document_for(spec, runner.base_document(spec), sampling.samples(spec)[0], 0, "neso")
    assert doc["vehicle"] == str((tmp_path / "v" / "b1copy.toml").resolve())
    assert scn.load(base).vehicle == doc["vehicle"]


def test_a_refusal_names_the_point_as_flown_and_a_broken_base_as_the_base(tmp_path: Path) -> None:
    base = _base(tmp_path, "[plant]\nmass_scale = 0.12\n")
    text = _with(SPEC, ("plant.mass_scale", 'dist = "uniform"\nlo = 0.7\nhi = 1.3'))
    with pytest.raises(cs.SpecError, match=r"at a point of their box \(.*plant.mass_scale = 0.084\)"):
        _spec(tmp_path, base, text)
    with pytest.raises(cs.SpecError, match=r"its base scenario is invalid: .*\[plant\] control_scale_y"):
        _spec(tmp_path, _base(tmp_path, "[plant]\ncontrol_scale_y = [0.7]\n", "broken"))


def test_a_shipped_base_is_named_in_any_case_and_keys_without_a_default_can_be_set(tmp_path: Path) -> None:
    assert _spec(tmp_path, "Nominal").scenario == "nominal"
    sc = scn.load("nominal")
    from runtime.sim import document

    sine = document.overridden("nominal", {"disturbance.form": "sine", "disturbance.omega_rad_s": 1.0})
    assert sine.md_form == "sine" and sine.md_omega == 1.0 and sc.md_form == "constant"
