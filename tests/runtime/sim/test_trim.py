"""Level-glide trim against docs/plant.md, and its errors."""

from __future__ import annotations

import dataclasses
import json
import math

import pytest

from model.vehicle import Vehicle
from runtime.cli.main import main
from runtime.errors import InputError
from runtime.sim.trim import NoTrimError, level_glide

# (altitude m, speed m/s, alpha deg, elevator deg with factor 2, elevator deg with factor 1)
QUICK_SPEC = [(50_000.0, 5000.0, 19.75, -2.93, -5.86), (35_000.0, 2600.0, 13.16, 2.13, 4.25)]


@pytest.mark.parametrize("h,v,alpha,dz2,dz1", QUICK_SPEC)
def test_trim_matches_quick_spec(b1: Vehicle, h: float, v: float, alpha: float, dz2: float, dz1: float) -> None:
    t2 = level_glide(b1, h, v)
    assert math.degrees(t2.alpha) == pytest.approx(alpha, abs=0.05)
    assert math.degrees(t2.delta_z) == pytest.approx(dz2, abs=0.05)
    t1 = level_glide(dataclasses.replace(b1, control_effectiveness=1.0), h, v)
    assert math.degrees(t1.alpha) == pytest.approx(alpha, abs=0.05)
    assert math.degrees(t1.delta_z) == pytest.approx(dz1, abs=0.05)


def test_trim_is_an_equilibrium_of_the_plant(b1: Vehicle) -> None:
    import casadi as ca

    from model.interface import dynamics_function
    from model.layout import PLANT_PARAM_DEFAULT

    t = level_glide(b1, 50_000.0, 5000.0)
    xdot = dynamics_function(b1)(t.state(), [0, 0, t.delta_z], [0, 0, 0], ca.DM(PLANT_PARAM_DEFAULT))
    assert abs(float(xdot[2])) < 1e-12  # theta_dot
    assert abs(float(xdot[11])) < 1e-12  # pitch acceleration


def test_no_trim_outside_alpha_range(b1: Vehicle) -> None:
    with pytest.raises(NoTrimError, match="no level-glide trim.*alpha in"):
        level_glide(b1, 50_000.0, 2000.0)


def test_no_trim_when_elevator_would_saturate(b1: Vehicle) -> None:
    weak = dataclasses.replace(b1, control_effectiveness=0.1)
    with pytest.raises(NoTrimError, match="elevator .* beyond the limit"):
        level_glide(weak, 50_000.0, 5000.0)


@pytest.mark.parametrize("speed", [0.0, -100.0, float("nan")])
def test_non_positive_speed_is_rejected(b1: Vehicle, speed: float) -> None:
    with pytest.raises(InputError, match="speed"):
        level_glide(b1, 50_000.0, speed)


@pytest.mark.parametrize("alt", [-10.0, 90_000.0])
def test_altitude_outside_atmosphere_is_rejected(b1: Vehicle, alt: float) -> None:
    with pytest.raises(InputError, match="altitude .* outside the atmosphere model"):
        level_glide(b1, alt, 5000.0)


def test_cli_trim_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["trim", "--altitude", "35000", "--speed", "2600", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["alpha_deg"] == pytest.approx(13.16, abs=0.05)
    assert out["elevator_deg"] == pytest.approx(2.13, abs=0.05)


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--altitude", "50000", "--speed", "0"], "speed must be > 0"),
        (["--altitude", "50000", "--speed", "5000", "--vehicle", "nosuch"], "unknown vehicle 'nosuch'"),
        (["--altitude", "95000", "--speed", "5000"], "outside the atmosphere model"),
        (["--altitude", "50000", "--speed", "1500"], "no level-glide trim"),
    ],
)
def test_cli_trim_errors_exit_2(capsys: pytest.CaptureFixture[str], args: list[str], needle: str) -> None:
    assert main(["trim", *args]) == 2
    assert needle in capsys.readouterr().err
