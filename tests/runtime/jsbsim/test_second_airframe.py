"""JSBSim's X-15 flown by the controller (runtime.jsbsim.second_airframe, ``jsbsim-airframe``,
``runtime.jsbsim_airframe``): the refusals name the argument, and the whole flight (slow) measures
what holds and what does not, both plants' metrics by the runtime's one fold."""

from __future__ import annotations

import math

import pytest

import runtime
from runtime.cli.main import main
from runtime.errors import InputError
from runtime.jsbsim import second_airframe as sa


def test_the_api_and_the_command_refuse_what_they_cannot_fly_by_name(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(InputError, match="^aircraft must be one of"):
        runtime.jsbsim_airframe(aircraft="Shuttle")
    with pytest.raises(InputError, match="^cases: unknown case 'nope'"):
        runtime.jsbsim_airframe(cases=["nope"])
    with pytest.raises(InputError, match="^cases must be a list"):
        runtime.jsbsim_airframe(cases="manoeuvre")  # type: ignore[arg-type]
    assert main(["jsbsim-airframe", "--out", "/nonexistent-dir/x", "--aircraft", "B2"]) != 0
    assert "--aircraft must be one of" in capsys.readouterr().err


def test_without_jsbsim_the_command_fails_before_it_writes(tmp_path: sa.Path, monkeypatch: pytest.MonkeyPatch,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    import sys

    out = tmp_path / "x"
    out.mkdir()
    monkeypatch.setitem(sys.modules, "jsbsim", None)
    assert main(["jsbsim-airframe", "--out", str(out)]) == 1
    assert "JSBSim is not installed" in capsys.readouterr().err
    assert list(out.iterdir()) == []  # nor its claim


@pytest.mark.slow
def test_the_x15_flies_the_manoeuvre_in_jsbsim_as_on_its_model_s_plant(tmp_path: sa.Path,
                                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("jsbsim", reason="JSBSim is not installed (pip install '.[jsbsim]')")
    from tests.runtime.plots.test_figures import _check, _record

    seen = _record(monkeypatch)
    res = runtime.jsbsim_airframe(tmp_path / "x15")
    _check(seen, 9)  # three figures per case, each labelled with its units and legends
    cases = {c["case"]: c for c in res.cases}
    assert list(cases) == ["manoeuvre", "manoeuvre-backstepping", "beyond-authority"]
    man = cases["manoeuvre"]
    # both plants' metrics are the runtime's fold of each run's record: the model's those of its run
    model_run = runtime.fly(runtime.load_scenario(sa.AIRFRAMES / "x15-manoeuvre.toml"))
    for key, value in man["model"].items():
        assert value == model_run.metrics[key], key
    # what holds: tracking within 0.05 deg in JSBSim, as on the model's plant, no saturation
    for plant in ("model", "jsbsim"):
        m = man[plant]
        assert max(m["steady_state_error_deg"]) < 0.05, plant
        assert m["sideslip_peak_deg"] < 0.1 and max(m["saturated_fraction"]) == 0.0
        assert m["alpha_settling_time_s"] < 5.0 and m["bank_settling_time_s"] < 8.0
    assert max(man["attitude_difference_deg"]) < 0.05
    err = man["model_error"]
    assert err["moment_error_N_m"][2] < 1e-3 * err["moment_peak_N_m"][2]  # the pitch moment: within 0.1 %
    assert err["lift_error"] > 0.05  # the lift law is the model's largest error
    # the NESO estimates d2 (the X-15's whole pitch stiffness in it) to within 2 % of its peak
    assert err["d2_estimate_error_rms_rad_s2"][2] < 0.02 * err["d2_true_peak_rad_s2"][2]
    # what does not hold: plain backstepping leaves the stiffness uncompensated; beyond authority
    back = cases["manoeuvre-backstepping"]
    assert back["jsbsim"]["steady_state_error_deg"][2] > 1.0 and back["model"]["steady_state_error_deg"][2] > 1.0
    far = cases["beyond-authority"]
    for plant in ("model", "jsbsim"):
        assert far[plant]["saturated_fraction"][2] > 0.5 and far[plant]["steady_state_error_deg"][2] > 1.0
        assert math.isnan(far[plant]["alpha_settling_time_s"])
    names = {p.name for p in (tmp_path / "x15").iterdir()}
    assert {"airframe.json", "airframe.md", "manoeuvre_attitude.png", "beyond-authority_deflections.png",
            "manoeuvre_uncertainty.png"} <= names
    assert "never" in (tmp_path / "x15" / "airframe.md").read_text(encoding="utf-8")
