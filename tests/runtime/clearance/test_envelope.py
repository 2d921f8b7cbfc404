"""The flight envelope: every grid point trimmed or marked, each flown point a campaign row that the
scenario from its trim flies again, the maps and the table written."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from model.vehicle import load_vehicle
from runtime.backend.binding import Library
from runtime.campaign import runner
from runtime.clearance import envelope as env
from runtime.cli.main import main
from runtime.sim import scenario as scn
from runtime.sim.closed_loop_run import simulate
from runtime.sim.metrics import compute
from runtime.sim.trim import NoTrimError, level_glide

SPEC = """
name = "env"
scenario = "nominal"
controllers = ["neso"]

[criteria]
no_departure = true
sideslip_peak_deg = 5.0
"""


def test_a_six_by_six_map_marks_the_points_without_trim_and_flies_the_others(tmp_path: Path, lib: Library) -> None:
    spec = tmp_path / "env.toml"
    spec.write_text(SPEC)
    out = tmp_path / "map"
    assert main(["envelope", str(spec), "--altitude", "30000:55000:6", "--speed", "3000:7000:6", "--out", str(out),
                 "--workers", "1"]) == 0
    res = json.loads((out / "envelope.json").read_text())
    cells = res["cells"]
    assert len(cells) == 36 and res["points"] == 36
    veh = load_vehicle("b1")
    for c in cells:  # the trim, or its absence, is the trim module's
        try:
            t = level_glide(veh, c["altitude_m"], c["speed_m_s"])
            assert c["trim"] and c["trim_alpha_deg"] == pytest.approx(math.degrees(t.alpha), abs=1e-12)
        except NoTrimError as exc:
            assert not c["trim"] and c["no_trim_reason"] == str(exc) and c["passed"] is None
    assert 0 < res["points_with_trim"] < 36  # both kinds are on this grid
    # a flown point is the base scenario flown from its trim
    c = next(x for x in cells if x["trim"])
    sc = scn.load("nominal")
    base = scn.parse({**_nominal_doc(), "initial": {**_nominal_doc()["initial"], "altitude_m": c["altitude_m"],
                                                     "speed_m_s": c["speed_m_s"], "alpha_deg": c["trim_alpha_deg"],
                                                     "theta_deg": 0.0, "gammaV_deg": 0.0, "beta_deg": 0.0}}, "x")
    m = compute(simulate(base, lib, "run"))
    assert c["sideslip_peak_deg"] == m["sideslip_peak_deg"] and sc.command.tolist() == base.command.tolist()
    for key, _, _ in env.MAPS:
        assert (out / f"envelope_{key}.png").is_file()
    rows = (out / "envelope.csv").read_text().splitlines()
    assert len(rows) == 37 and "no trim" in (out / "envelope.md").read_text()


def _nominal_doc() -> dict[str, object]:
    import tomllib

    return tomllib.loads((scn.SCENARIO_DIR / "nominal.toml").read_text())


@pytest.mark.parametrize(("flag", "value", "needle"), [
    ("--altitude", "30000:55000", "must be LO:HI:N"), ("--altitude", "50000:30000:3", "LO < HI is required"),
    ("--speed", "3000:7000:0", "N must satisfy 1 <= N <= 1000"), ("--altitude", "0:200000:3", "outside the atmosphere"),
    ("--speed", "-5:7000:3", "--speed must be > 0")])
def test_a_bad_axis_is_refused_by_name(tmp_path: Path, flag: str, value: str, needle: str,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    args = {"--altitude": "30000:50000:2", "--speed": "4000:5000:2", flag: value}
    argv = ["envelope", "--out", str(tmp_path / "o"), "--workers", "1"]
    for k, v in args.items():
        argv += [k, v]
    assert main(argv) == 2
    assert needle in capsys.readouterr().err


def test_the_axis_is_evenly_spaced() -> None:
    assert env.parse_axis("--speed", "3000:7000:5").tolist() == np.linspace(3000, 7000, 5).tolist()
    assert env.parse_axis("--speed", "5000:5000:1").tolist() == [5000.0]


def test_a_campaign_per_point_gives_each_trimmed_point_its_rate_and_interval(tmp_path: Path) -> None:
    spec_path = tmp_path / "env.toml"
    spec_path.write_text(SPEC + '\n[[dispersion]]\nkey = "plant.control_scale_y"\ndist = "uniform"\n'
                         'lo = 0.5\nhi = 1.0\n')

    spec = runner.load(spec_path)
    res = env.envelope(spec, np.array([40_000.0, 50_000.0]), np.array([3000.0, 5000.0]), tmp_path / "m", runs=3,
                       workers=1)
    flown = [c for c in res["cells"] if c["trim"]]
    assert res["runs_per_point"] == 3 and flown and all(c["runs"] == 3 for c in flown)
    for c in flown:
        assert c["success_rate"] == c["passed_runs"] / 3 and c["passed"] == (c["passed_runs"] == 3)
        lo, hi = c["clopper_pearson"]
        assert lo <= c["success_rate"] <= hi
    assert any(not c["trim"] for c in res["cells"])  # 50 km at 3000 m/s has none
    # without --runs the spec's dispersions are not flown: one flight of the base scenario per point
    one = env.envelope(spec, np.array([40_000.0]), np.array([5000.0]), tmp_path / "one", workers=1)
    assert one["runs_per_point"] == 1 and one["cells"][0]["runs"] == 1


@pytest.mark.parametrize("key", ["initial.altitude_m", "initial.speed_m_s", "initial.alpha_deg"])
def test_a_spec_that_disperses_a_grid_key_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                      key: str) -> None:
    spec_path = tmp_path / "env.toml"
    spec_path.write_text(SPEC + f'\n[[dispersion]]\nkey = "{key}"\nop = "scale"\ndist = "uniform"\n'
                         'lo = 0.8\nhi = 1.05\n')
    assert main(["envelope", str(spec_path), "--altitude", "40000:50000:2", "--speed", "4000:5000:2", "--runs", "2",
                 "--out", str(tmp_path / "e")]) == 2
    assert f"dispersion key '{key}' is set by envelope" in capsys.readouterr().err
    assert not (tmp_path / "e").exists()
