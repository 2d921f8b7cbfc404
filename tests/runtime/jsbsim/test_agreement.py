"""The model's plant against JSBSim: the state set and read back through JSBSim's frames, a short
case inside the aim in ``make test``, every case and its terms in ``make test-slow``."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("jsbsim", reason="JSBSim is not installed (pip install '.[jsbsim]')")

from model.vehicle import load_vehicle  # noqa: E402
from runtime.cli.main import main  # noqa: E402
from runtime.errors import InputError  # noqa: E402
from runtime.jsbsim import agreement as ag  # noqa: E402
from runtime.jsbsim.engine import JSBSimPlant  # noqa: E402


def test_a_state_set_in_jsbsim_reads_back_as_itself() -> None:
    veh = load_vehicle("b1")
    js = JSBSimPlant("b1", veh.deflection_max)
    rng = np.random.default_rng(5)
    for _ in range(20):
        x = np.array([rng.uniform(30e3, 60e3), rng.uniform(2000, 7000), rng.uniform(-0.3, 0.3),
                      rng.uniform(-math.pi, math.pi), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-2.5, 2.5),
                      rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.6), *rng.uniform(-0.5, 0.5, 3)])
        js.start(x, np.zeros(3), np.zeros(3))
        got = js.state()
        d = got - x
        d[2:9] = (d[2:9] + math.pi) % (2 * math.pi) - math.pi
        assert np.all(np.abs(d[2:]) < 1e-9) and abs(d[0]) < 1e-6 and abs(d[1]) < 1e-9, (x, got)


def test_an_elevator_doublet_agrees_within_the_aim(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["jsbsim-agreement", "--out", str(tmp_path / "a"), "--case", "doublet-elevator"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("doublet-elevator  attitude") and "within the aim" in out
    table = (tmp_path / "a" / "agreement.md").read_text()
    assert "| doublet-elevator | 10 s |" in table


def test_bad_arguments_are_refused_by_name(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import runtime

    with pytest.raises(InputError, match=r"dt must be a number of seconds, 1e-5 <= dt <= 0.02 \(100 kHz .*got 0.5"):
        runtime.jsbsim_agreement(dt=0.5)
    with pytest.raises(InputError, match="cases must be a list of case names"):
        runtime.jsbsim_agreement(cases="held")
    assert main(["jsbsim-agreement", "--out", str(tmp_path / "b"), "--case", "loop"]) == 2
    assert "--case: unknown case 'loop'" in capsys.readouterr().err and not (tmp_path / "b").exists()


@pytest.mark.slow  # every case, both engines at two steps each: about 20 s
def test_every_case_and_its_terms() -> None:
    res = ag.agreement()
    rows = {r["case"]: r for r in res["cases"]}
    att = "attitude (γV, β, α)"
    for name, r in rows.items():
        if name != "replay-nominal":
            assert ag.verdict(r) == "within the aim", (name, r["first_10_s"]["difference"])
    assert rows["held"]["whole"]["difference"][att] < ag.AIM_DEG[30.0]
    # the replay of a tumbling open loop: over the aim, and JSBSim's own step change is of its size
    replay = rows["replay-nominal"]["first_10_s"]
    assert replay["difference"][att] > ag.AIM_DEG[10.0]
    assert replay["jsbsim_half_step"][att] > 0.2 * replay["difference"][att]


@pytest.mark.slow  # the wrapper's library built once, two 30 s closed loops on JSBSim
def test_the_wrapper_flies_jsbsim_s_vehicle_as_it_flies_the_model_s() -> None:
    from runtime.jsbsim.closed_loop import compare

    for name in ("nominal", "low-fast"):
        r = compare(name)
        assert max(r["attitude_difference_deg"]) < 0.05, r
        assert max(abs(e) for e in r["final_error_jsbsim_deg"]) < 0.05, r  # the paper's steady-state accuracy
        assert max(r["metrics_jsbsim"]["steady_state_error_deg"]) < 0.05, r  # the campaigns' criterion
    with pytest.raises(InputError, match="unknown scenario"):
        compare("realism")


def test_the_case_names_checked_before_flying_are_the_cases_flown() -> None:
    assert tuple(c.name for c in ag.cases()) == ag.CASE_NAMES
