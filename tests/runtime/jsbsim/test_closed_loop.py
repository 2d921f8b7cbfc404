"""The controller on JSBSim's vehicle: a flight's metrics by the model's definitions, the plant's
dispersions reaching JSBSim (its properties and its file), a campaign's samples on both plants,
and the refusals by name."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("jsbsim", reason="JSBSim is not installed (pip install '.[jsbsim]')")

import runtime  # noqa: E402
from model.layout import PLANT_PARAM, PLANT_PARAM_DEFAULT  # noqa: E402
from runtime.cli.main import main  # noqa: E402
from runtime.errors import InputError  # noqa: E402
from runtime.jsbsim.engine import JSBSimPlant  # noqa: E402

SHORT = {"duration_s": 4.0}


def test_a_short_flight_on_jsbsim_is_the_model_s_and_is_written(tmp_path: Path) -> None:
    f = runtime.jsbsim_flight("nominal", overrides=SHORT, out=tmp_path / "f")
    assert f.jsbsim.result.backend == "jsbsim" and f.jsbsim.result.t.size == f.model.result.t.size == 200
    assert max(f.attitude_difference_deg) < 0.01, f.attitude_difference_deg
    # the metrics by the same fold: the step response's times equal, the peaks within the difference
    assert 0 < f.jsbsim.metrics["alpha_rise_time_s"] == f.model.metrics["alpha_rise_time_s"]
    assert abs(f.jsbsim.metrics["sideslip_peak_deg"] - f.model.metrics["sideslip_peak_deg"]) < 0.01
    # JSBSim gives no lumped uncertainty: the NESO's estimate error is undefined there, not zero
    assert all(math.isnan(v) for v in f.jsbsim.metrics["d2_estimate_error_peak"])
    doc = json.loads((tmp_path / "f" / "flight.json").read_text(), parse_constant=lambda c: pytest.fail(c))
    assert doc["jsbsim"]["d2_estimate_error_peak"] == [None, None, None]
    assert doc["attitude_difference_deg"] == f.attitude_difference_deg
    assert {p.name for p in (tmp_path / "f").iterdir()} >= {"flight.json", "flight.md", "timeseries_jsbsim.csv",
                                                           "jsbsim_flight.png"}


def test_the_plant_s_dispersions_reach_jsbsim() -> None:
    """A dispersed flight on JSBSim follows the model's dispersed flight, far from either nominal one:
    the aerodynamic scales through the aircraft's properties, the inertia through its file."""
    ov = {**SHORT, "plant.inertia_scale_x": 0.8, "plant.control_scale_z": 0.7, "plant.static_scale_y": 1.3,
          "plant.density_scale": 1.2}
    nominal = runtime.jsbsim_flight("nominal", overrides=SHORT)
    dispersed = runtime.jsbsim_flight("nominal", overrides=ov)
    apart = np.abs(dispersed.jsbsim.result.x - nominal.jsbsim.result.x)[:, 6:9].max()
    alike = np.abs(dispersed.jsbsim.result.x - dispersed.model.result.x)[:, 6:9].max()
    assert alike < 0.02 * apart, (alike, apart)
    p = np.array(PLANT_PARAM_DEFAULT)
    p[PLANT_PARAM.index("inertia_scale_z")] = 1.2
    js = JSBSimPlant.of("b1", p)
    js.start(nominal.model.scenario.x0, np.zeros(3), np.zeros(3))
    ref = JSBSimPlant.of("b1")
    ref.start(nominal.model.scenario.x0, np.zeros(3), np.zeros(3))
    # the model's Jz1 is JSBSim's Iyy
    assert js.fdm["inertia/iyy-slugs_ft2"] == pytest.approx(1.2 * ref.fdm["inertia/iyy-slugs_ft2"], rel=1e-12)
    assert js.fdm["inertia/ixx-slugs_ft2"] == ref.fdm["inertia/ixx-slugs_ft2"]
    p[PLANT_PARAM.index("earth_rate")] = 7.292115e-5
    with pytest.raises(InputError, match="earth_rate"):
        JSBSimPlant.of("b1", p)


def test_a_campaign_s_runs_are_judged_alike_on_both_plants(tmp_path: Path) -> None:
    c = runtime.jsbsim_campaign("standard", runs=3, workers=1, overrides=SHORT, out=tmp_path / "c")
    assert c.runs == 3 and len(c.table) == 3 and c.summary["agree"] == 3
    # the model's row is the campaign's own: the same run flown by the campaign gives its robustness
    own = runtime.run_campaign("standard", runs=3, workers=1, overrides=SHORT).table
    own = own[own["controller"] == "neso"].sort_values("run")
    assert own["robustness"].tolist() == c.table["model_robustness"].tolist()
    assert np.allclose(c.table["jsbsim_robustness"], c.table["model_robustness"], rtol=1e-3)
    assert c.table["model_robustness"].std() > 10 * np.abs(c.table["jsbsim_robustness"]
                                                           - c.table["model_robustness"]).max()
    doc = json.loads((tmp_path / "c" / "summary.json").read_text(), parse_constant=lambda x: pytest.fail(x))
    assert doc["summary"]["jsbsim"]["judged"] == 3 and "rows" not in doc
    assert (tmp_path / "c" / "runs.csv").read_text().count("\n") == 4


def test_bad_input_is_refused_by_name(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    noisy = ["--set", "sensor.noise_deg=[0.01, 0.01, 0.01]", "--set", "sensor.seed=1"]
    for args, said in ((["jsbsim-fly", *noisy, "--out", str(tmp_path / "a")], "sensors, actuators"),
                       (["jsbsim-campaign", "realism", "--out", str(tmp_path / "b")], "no sensors or actuators"),
                       (["jsbsim-campaign", "--runs", "0", "--out", str(tmp_path / "c")], "--runs must satisfy"),
                       (["jsbsim-campaign", "--controller", "pid", "--out", str(tmp_path / "d")], "controller must"),
                       (["jsbsim-fly", "--set", "duration_s", "--out", str(tmp_path / "e")], "--set must be")):
        assert main(args) == 2, args
        assert said in capsys.readouterr().err, args
    assert not any(tmp_path.iterdir())  # nothing left behind by a refusal
    with pytest.raises(InputError, match="scenario must be"):
        runtime.jsbsim_flight(runtime.load_scenario("nominal"))  # type: ignore[arg-type]
    with pytest.raises(InputError, match="runs must satisfy"):
        runtime.jsbsim_campaign(runs=True)  # type: ignore[arg-type]


def test_a_period_the_wrapper_refuses_ends_the_run_there_with_its_code(monkeypatch: pytest.MonkeyPatch) -> None:
    from runtime.backend import fsw_binding as fsw
    from runtime.jsbsim import closed_loop
    real, calls = fsw.Controller.step, [0]

    def faulting(self: fsw.Controller, *args: object) -> int:
        calls[0] += 1
        return fsw.FAULT_INPUT if calls[0] == 6 else real(self, *args)  # type: ignore[arg-type]

    monkeypatch.setattr(fsw.Controller, "step", faulting)
    model = runtime.fly("nominal", overrides=SHORT).result
    sc, lib = model.scenario, model.library
    assert lib is not None
    res = closed_loop.fly(sc, lib)
    assert res.t.size == 6 and res.status != "ok"  # periods 0..4 flown, period 5 refused
    (w,) = [w for w in res.warnings if w["name"] == "wrapper_fault"]
    assert w["code"] == fsw.FAULT_INPUT and w["first_t_s"] == pytest.approx(5 * sc.period)
