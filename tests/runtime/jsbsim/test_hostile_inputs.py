"""A hostile user's inputs to the JSBSim layer: a vehicle name that is a path, a vehicle file of
one's own written over the committed aircraft, a base scenario JSBSim cannot fly, JSBSim missing,
two campaigns into one folder, and the results compared by value."""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest

pytest.importorskip("jsbsim", reason="JSBSim is not installed (pip install '.[jsbsim]')")

from model.vehicle import VEHICLE_DIR  # noqa: E402

B1 = (VEHICLE_DIR / "b1.toml").read_text(encoding="utf-8")


def _vehicle(folder: Path, name: str) -> Path:
    path = folder / "mine.toml"
    path.write_text(B1.replace('name = "B1"', f'name = "{name}"', 1), encoding="utf-8")
    return path


def test_a_vehicle_named_as_a_path_writes_nothing_outside_the_run_s_folder(tmp_path: Path,
                                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    from runtime.jsbsim.engine import JSBSimPlant

    veh = _vehicle(tmp_path, "../escaped")
    runs = tmp_path / "tmp"
    runs.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(runs))
    (tmp_path / "escaped.xml").write_text("the user's own file", encoding="utf-8")
    js = JSBSimPlant.of(veh)
    assert js.fdm["hgv/plant/density_scale"] == 1.0  # the aircraft loaded
    assert (tmp_path / "escaped.xml").read_text(encoding="utf-8") == "the user's own file"
    assert not (tmp_path / "escaped").exists() and not any(runs.iterdir())


def test_codegen_jsbsim_keeps_the_committed_aircraft_and_refuses_a_path_name(tmp_path: Path,
                                                                            monkeypatch: pytest.MonkeyPatch,
                                                                            capsys: pytest.CaptureFixture[str]) -> None:
    from codegen.jsbsim import __main__ as gen

    committed = tmp_path / "generated"
    monkeypatch.setattr(gen, "OUT", committed)
    heavy = tmp_path / "heavy.toml"
    heavy.write_text(B1.replace("mass_kg = 907.185", "mass_kg = 1800.0", 1), encoding="utf-8")
    assert gen.main([str(heavy)]) == 2
    assert "not a shipped vehicle" in capsys.readouterr().err and not committed.exists()
    assert gen.main([str(heavy), "--out", str(tmp_path / "mine")]) == 0
    assert (tmp_path / "mine" / "b1" / "b1.xml").is_file()
    assert gen.main([str(_vehicle(tmp_path, "../x")), "--out", str(tmp_path / "o")]) == 2
    assert "name '../x'" in capsys.readouterr().err and not (tmp_path / "x.xml").exists()
    assert gen.main(["nosuch", "--out", str(tmp_path / "o")]) == 2
    assert "unknown vehicle 'nosuch'" in capsys.readouterr().err


SHORT = {"duration_s": 1.0}


def test_what_jsbsim_cannot_fly_is_refused_by_name_before_a_run(tmp_path: Path,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    from runtime.cli.main import main

    for args, said in ((["jsbsim-campaign", "--runs", "2", "--workers", "1", "--set", "plant.earth_rate=7.29e-5"],
                        "plant.earth_rate = 7.29e-05"),
                       (["jsbsim-fly", "--set", "plant.earth_rate=7.29e-5"], "plant.earth_rate = 7.29e-05"),
                       (["jsbsim-fly", "--set", "actuator.tau_s=[0.01, 0, 0]"], "(act_tau_x)"),
                       (["jsbsim-campaign", "--runs", "1", "--controller", "pid"], "--controller must be one of")):
        assert main([*args, "--set", "duration_s=1", "--out", str(tmp_path / "o")]) == 2, args
        assert said in capsys.readouterr().err, args
    assert not any(tmp_path.iterdir())


def test_jsbsim_missing_is_said_before_a_campaign_flies(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    import sys

    import runtime
    from runtime.cli.main import main
    from runtime.jsbsim.engine import JSBSimMissing

    monkeypatch.setitem(sys.modules, "jsbsim", None)  # import jsbsim raises ImportError
    with pytest.raises(JSBSimMissing):
        runtime.jsbsim_campaign(runs=1, workers=1, overrides=SHORT)
    assert main(["jsbsim-campaign", "--runs", "1", "--workers", "1", "--set", "duration_s=1",
                 "--out", str(tmp_path / "c")]) == 1
    assert "JSBSim is not installed" in capsys.readouterr().err
    assert not (tmp_path / "c").exists()  # nothing written: the folder it made is gone again


def test_runs_that_raised_on_jsbsim_are_said_by_the_api(monkeypatch: pytest.MonkeyPatch) -> None:
    import runtime
    from runtime.errors import RunsRaisedWarning
    from runtime.jsbsim import closed_loop

    def broken(*args: object, **kw: object) -> None:
        raise RuntimeError("JSBSim broke")

    monkeypatch.setattr(closed_loop, "fly", broken)
    with pytest.warns(RunsRaisedWarning, match="2 of 2 runs raised on JSBSim"):
        c = runtime.jsbsim_campaign(runs=2, workers=1, overrides=SHORT)
    assert c.summary["jsbsim"]["raised"] == 2


def test_a_second_jsbsim_campaign_into_a_held_folder_is_refused(tmp_path: Path) -> None:
    import threading

    import runtime
    from runtime.campaign.engine import FolderBusyError, folder_lock

    out = tmp_path / "c"
    out.mkdir()
    held, done = threading.Event(), threading.Event()

    def hold() -> None:
        with folder_lock(out, "test"):
            held.set()
            done.wait(60)

    t = threading.Thread(target=hold)
    t.start()
    try:
        held.wait(10)
        with pytest.raises(FolderBusyError, match="being written by another command.*give `jsbsim-campaign`"):
            runtime.jsbsim_campaign(runs=1, workers=1, overrides=SHORT, out=out)
    finally:
        done.set()
        t.join()
    assert not any(out.iterdir())


def test_the_results_compare_by_value_after_a_pickle() -> None:
    import math
    import pickle

    import numpy as np

    import runtime
    from runtime.api.jsbsim_airframe import JSBSimAirframe
    from runtime.jsbsim.second_airframe import Flight

    c = runtime.jsbsim_campaign(runs=2, workers=1, overrides=SHORT)
    twin = pickle.loads(pickle.dumps(c))
    assert twin == c and twin is not c
    twin.table.loc[0, "jsbsim_robustness"] += 1.0
    assert twin != c
    f = runtime.jsbsim_flight("nominal", {"duration_s": 0.2})
    g = pickle.loads(pickle.dumps(f))
    assert g == f
    g.attitude_difference_deg[0], f.attitude_difference_deg[0] = math.nan, math.nan  # a run that left its model
    assert g == f
    ts = np.linspace(0.0, 1.0, 3)
    series = {"manoeuvre": Flight(ts, np.zeros((3, 12)), *(np.full((3, 3), math.nan) for _ in range(4)))}
    cases = [{"case": "manoeuvre", "model": {"alpha_settling_time_s": math.nan}}]
    a = JSBSimAirframe("X15", "x15.toml", cases, None, {}, series)
    assert a == pickle.loads(pickle.dumps(a))
    own = runtime.run_campaign("standard", runs=1, workers=1, overrides=SHORT)  # the model's campaign alike
    assert pickle.loads(pickle.dumps(own)) == own


def test_the_plant_s_inputs_are_checked_by_name() -> None:
    import math

    import numpy as np

    import runtime
    from model.layout import PLANT_PARAM, PLANT_PARAM_DEFAULT
    from runtime.errors import InputError
    from runtime.jsbsim.engine import JSBSimPlant

    zero_mass = list(PLANT_PARAM_DEFAULT)
    zero_mass[PLANT_PARAM.index("mass_scale")] = 0.0
    for plant, said in (("abc", "plant must be 23 finite numbers"), ([True] * 23, "plant must be 23"),
                        (zero_mass, r"mass_scale = 0.0 \(range \[0.1, 10\]\)")):
        with pytest.raises(InputError, match=said):
            JSBSimPlant.of("b1", plant)
    with pytest.raises(InputError, match="vehicle must be"):
        JSBSimPlant.of(None)  # type: ignore[arg-type]
    assert JSBSimPlant.of("b1", None, np.float32(0.001)).dt == pytest.approx(0.001)  # a numpy number is a number
    js = JSBSimPlant.of("b1")
    x0 = np.asarray(runtime.load_scenario("nominal").x0, dtype=float)
    with pytest.raises(InputError, match="x must be 12 finite numbers"):
        js.start(np.full(12, math.nan), np.zeros(3), np.zeros(3))
    js.start(x0, np.zeros(3), np.zeros(3))
    for delta, md, said in (([math.nan, 0, 0], [0, 0, 0], "delta must be 3"), ([0.0], [0.0], "delta must be 3"),
                            ([0, 0, 0], [math.inf, 0, 0], "md must be 3")):
        with pytest.raises(InputError, match=said):
            js.set_inputs(delta, md)
    for duration in (math.nan, -0.02, 0.0213, 0.0004):  # 0.0213 s would have been 26 steps: 0.021667 s
        with pytest.raises(InputError, match="whole number of JSBSim's steps"):
            js.advance(duration)
    assert js.time() == 0.0
    js.advance(0.02)
    assert js.time() == pytest.approx(0.02, abs=1e-12)


def test_an_agreement_step_that_does_not_divide_the_sample_is_refused(tmp_path: Path,
                                                                       capsys: pytest.CaptureFixture[str]) -> None:
    from runtime.cli.main import main

    # 0.015 s: one JSBSim step per 20 ms sample, JSBSim flown 3/4 of the model's time and the difference blamed on it
    assert main(["jsbsim-agreement", "--case", "held", "--dt", "0.015", "--out", str(tmp_path / "a")]) == 2
    assert "--dt must divide the 20 ms sample" in capsys.readouterr().err
    assert not (tmp_path / "a").exists()


def test_a_flight_that_never_settles_says_never_not_nan() -> None:
    import runtime
    from runtime.api.jsbsim_checks import flight_markdown

    f = runtime.jsbsim_flight("nominal", {"duration_s": 0.2})  # too short for the bank angle to settle
    assert f.jsbsim.metrics["bank_settling_time_s"] != f.jsbsim.metrics["bank_settling_time_s"]  # NaN
    md = flight_markdown([f])
    assert "nan" not in md.lower() and "| never / never |" in md


def test_a_period_of_no_whole_jsbsim_steps_is_refused_by_name(tmp_path: Path,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    from runtime.cli.main import main

    # 0.0123 s is 14.76 JSBSim steps: rounded, JSBSim flew 0.0125 s a period, beside the model's 0.0123 s
    assert main(["jsbsim-fly", "--set", "duration_s=1.23", "--set", "controller_params.period_s=0.0123",
                 "--out", str(tmp_path / "f")]) == 2
    assert "controller_params.period_s = 0.0123 s is not a whole number of JSBSim's steps" in capsys.readouterr().err
    assert not (tmp_path / "f").exists()


def test_jsbsim_s_bank_angle_is_continued_past_180_degrees_as_the_model_s() -> None:
    import numpy as np

    import runtime
    from model.layout import IDX
    from runtime.jsbsim.engine import JSBSimPlant

    x0 = np.asarray(runtime.load_scenario("nominal").x0, dtype=float)
    x0[IDX["gammaV"]], x0[IDX["wx1"]] = np.radians(179.9), 0.5  # rolling through 180°
    js = JSBSimPlant.of("b1")
    js.start(x0, np.zeros(3), np.zeros(3))
    assert js.state()[IDX["gammaV"]] == pytest.approx(x0[IDX["gammaV"]], abs=1e-9)
    js.advance(0.1)
    assert np.degrees(js.state()[IDX["gammaV"]]) == pytest.approx(179.9 + np.degrees(0.05), abs=0.5)  # not -177°
    # a bank command near 180° flown on both: JSBSim's wrapped angle turned the wrapper's controller the other way
    f = runtime.jsbsim_flight("nominal", {"duration_s": 6.0, "initial.gammaV_deg": 150.0, "command.gammaV_deg": 179.5,
                                          "disturbance.moment_N_m": [0, 0, 0]})
    assert np.degrees(f.model.result.x[:, IDX["gammaV"]]).max() > 180.0
    assert max(f.attitude_difference_deg) < 0.01, f.attitude_difference_deg
    assert f.jsbsim.metrics["status"] == f.model.metrics["status"] == "ok"


def test_from_aircraft_refuses_an_altitude_outside_the_atmosphere_and_a_folder(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from codegen.jsbsim.from_aircraft import main

    for args, said in ((["--altitude-m", "nan"], "--altitude-m must be inside the atmosphere"),
                       (["--altitude-m", "-5"], "--altitude-m must be inside the atmosphere"),
                       ([], "is a folder")):
        out = tmp_path if not args else tmp_path / "x15.toml"
        assert main(["X15", *args, "--out", str(out)]) == 2, args
        assert said in capsys.readouterr().err, args
    assert not any(tmp_path.iterdir())


def test_ctrl_c_during_a_jsbsim_campaign_says_that_its_runs_are_not_kept(tmp_path: Path,
                                                                          monkeypatch: pytest.MonkeyPatch,
                                                                          capsys: pytest.CaptureFixture[str]) -> None:
    from runtime.cli.main import main
    from runtime.jsbsim import campaign as jc

    def interrupted(*args: object, **kw: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(jc, "campaign", interrupted)
    assert main(["jsbsim-campaign", "--runs", "1", "--out", str(tmp_path / "c")]) == 130
    assert "none of this campaign's runs is kept" in capsys.readouterr().err
    assert not (tmp_path / "c").exists()


def test_numpy_integers_are_integers_to_jsbsim_campaign(tmp_path: Path) -> None:
    import json

    import numpy as np

    import runtime

    c = runtime.jsbsim_campaign(runs=np.int64(1), seed=np.int64(3), workers=np.int64(1),
                                overrides={"duration_s": np.float64(0.2)}, out=tmp_path / "c")
    assert c.runs == 1 and type(c.runs) is int
    assert json.loads((tmp_path / "c" / "summary.json").read_text())["seed"] == 3


def test_a_vehicle_file_edited_while_a_jsbsim_campaign_flies_stops_it_by_name(tmp_path: Path) -> None:
    from runtime.api.jsbsim_checks import _campaign
    from runtime.campaign.spec import SpecError

    veh = tmp_path / "mine.toml"
    veh.write_text(B1, encoding="utf-8")

    def edit(done: int, total: int) -> None:  # after the first run: the later ones would fly a heavier vehicle
        if done == 1:
            veh.write_text(B1.replace("mass_kg = 907.185", "mass_kg = 1800.0", 1), encoding="utf-8")

    names = {n: n for n in ("spec", "runs", "controller", "seed", "workers", "out", "overrides")}
    with pytest.raises(SpecError, match="changed while the runs flew"):
        _campaign("standard", 3, "neso", None, 1, tmp_path / "c", {"duration_s": 0.2, "vehicle": str(veh)}, edit,
                  names)
    assert not (tmp_path / "c").exists()


def test_the_agreement_flies_the_vehicle_file_as_it_reads_not_a_stale_committed_aircraft(
        monkeypatch: pytest.MonkeyPatch) -> None:
    import numpy as np

    from codegen.jsbsim import aircraft
    from runtime.jsbsim import agreement as ag

    case = next(c for c in ag.cases() if c.name == "doublet-elevator")
    before = ag._jsbsim_run("b1", case, ag.JSBSIM_DT)[0]
    written = aircraft.aircraft_xml

    def heavier(veh: object, scales: object = None) -> str:  # the vehicle file now reads otherwise than committed
        return written(veh, {**(scales or {}), "mass_scale": 2.0})  # type: ignore[arg-type, dict-item]

    monkeypatch.setattr(aircraft, "aircraft_xml", heavier)
    after = ag._jsbsim_run("b1", case, ag.JSBSIM_DT)[0]
    assert np.abs(after - before).max() > 1e-6  # JSBSim flew the vehicle as it reads, not the committed file


def test_an_x15_other_than_the_one_its_vehicle_file_was_built_from_is_refused(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    from codegen.jsbsim import from_aircraft
    from runtime.cli.main import main

    shipped = from_aircraft.shipped_file("X15")
    other = tmp_path / "X15.xml"  # another JSBSim's X-15: its bytes not the ones recorded
    other.write_text(shipped.read_text(encoding="utf-8").replace("</fdm_config>", "<!-- 1.3.4 -->\n</fdm_config>"),
                     encoding="utf-8")
    monkeypatch.setattr(from_aircraft, "shipped_file", lambda name: other)
    assert main(["jsbsim-airframe", "--case", "manoeuvre", "--out", str(tmp_path / "a")]) == 1
    assert "is not the aircraft x15.toml was built from (jsbsim 1.3.3's" in capsys.readouterr().err
    assert not (tmp_path / "a").exists()


def test_a_vehicle_name_with_quotes_and_markup_makes_a_well_formed_aircraft(tmp_path: Path) -> None:
    import xml.etree.ElementTree as ET

    from codegen.jsbsim.aircraft import aircraft_xml
    from model.vehicle import load_vehicle
    from runtime.jsbsim.engine import JSBSimPlant

    path = tmp_path / "mine.toml"
    path.write_text(B1.replace('name = "B1"', 'name = "B1 \\"q\\" & <x>"', 1), encoding="utf-8")
    assert ET.fromstring(aircraft_xml(load_vehicle(path))).get("name") == 'B1 "q" & <x>'
    JSBSimPlant.of(path)  # JSBSim loads it (it raised its own XML parse error)
