"""Theorem 1's design procedure (Remark 1) and its claims, checked over ranges."""

from __future__ import annotations

import json

import numpy as np
import pytest

from model import theorem1 as th
from runtime.cli.main import main
from runtime.errors import InputError
from runtime.stability.design import Eq9Error, design, dv_for_a, inverse


def test_paper_group1_delta_is_remark1s_within_2_percent() -> None:
    dv = dv_for_a(30.0, 50.0, 0.75)
    d = design(30.0, 50.0, dv)
    assert d.a == pytest.approx(0.75, abs=1e-12)
    assert abs(d.delta / 1.5e-4 - 1.0) < 0.02
    assert d.p1 == pytest.approx(d.p2, rel=1e-12) and d.r0 == pytest.approx(d.p1, rel=1e-12)
    assert d.eq9 and d.eq11


def test_p1_rises_and_p2_falls_in_a() -> None:
    a = np.linspace(0.05, 0.95, 200)
    p1, p2 = th.p1(a, 30.0, 50.0, 0.1), th.p2(a, 30.0, 50.0, 0.1)
    assert np.all(np.diff(p1) > 0) and np.all(np.diff(p2) < 0)


def test_a_star_falls_and_r0_grows_with_dv() -> None:
    dvs = np.geomspace(1e-4, 49.0, 40)  # (9): dv < beta2 = 50 < beta1^2/2 = 450
    designs = [design(30.0, 50.0, float(v)) for v in dvs]
    a = np.array([d.a for d in designs])
    r0 = np.array([d.r0 for d in designs])
    assert np.all(np.diff(a) < 0), a
    assert np.all(np.diff(r0) > 0), r0


def test_r0_shrinks_as_beta2_grows() -> None:
    b2 = np.linspace(1.0, 440.0, 40)  # dv = 0.5 < beta2 < 450
    r0 = np.array([design(30.0, float(v), 0.5).r0 for v in b2])
    assert np.all(np.diff(r0) < 0), r0


def test_inverse_recovers_the_design() -> None:
    for a in (0.3, 0.5, 0.65, 0.75, 0.9):
        inv = inverse(100.0, 500.0, a, 0.01)
        assert design(100.0, 500.0, inv.dv).a == pytest.approx(a, abs=1e-9)


def test_paper_group2_delta_does_not_satisfy_eq11() -> None:
    d = inverse(100.0, 500.0, 0.65, 0.015)
    assert not d.eq11 and d.r0 == d.p3 and d.p3 > 5 * d.p2
    assert th.remark1_delta(0.65, 100.0, 500.0) < 0.015 / 10


@pytest.mark.parametrize("b1,b2,dv,needle", [(30.0, 500.0, 1.0, "beta1^2/2 > beta2 fails"),
                                             (30.0, 50.0, 60.0, "beta2 > dv fails")])
def test_eq9_violation_names_the_part(b1: float, b2: float, dv: float, needle: str) -> None:
    with pytest.raises(Eq9Error, match=needle.replace("^", r"\^")):
        design(b1, b2, dv)


def test_remark1_delta_makes_the_linear_zone_slope_vanish() -> None:
    a, b1, b2 = 0.7, 40.0, 300.0
    dl = th.remark1_delta(a, b1, b2)
    assert 2 * b2 / b1**2 * dl**a == pytest.approx(dl, rel=1e-12)


def test_cli_design_json_keys(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["design-neso", "--beta1", "30", "--beta2", "50", "--dv", "0.0871", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"beta1", "beta2", "dv", "a_star", "delta", "p1", "p2", "p3", "r0", "eq9", "eq11"} <= set(out)
    assert isinstance(out["eq9"], bool) and isinstance(out["eq11"], bool)
    assert main(["design-neso", "--beta1", "30", "--beta2", "50", "--a", "0.75", "--delta", "1.5e-4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["a"] == 0.75 and out["dv"] == pytest.approx(0.0871280, rel=1e-5)


def test_cli_design_reports_eq9_failure(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["design-neso", "--beta1", "30", "--beta2", "500", "--dv", "1", "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["eq9"] is False and "beta1^2/2 > beta2 fails" in out["eq9_detail"]


@pytest.mark.parametrize("args,needle", [
    (["--a", "1.5", "--delta", "0.1"], "a must satisfy 0 < a < 1"),
    (["--a", "0", "--delta", "0.1"], "a must satisfy 0 < a < 1"),
    (["--a", "0.5", "--delta", "-1"], "delta must be a finite number > 0"),
    (["--dv", "-1"], "dv must be a finite number > 0"),
    (["--dv", "0"], "dv must be a finite number > 0"),
])
def test_cli_design_bad_arguments_exit_2(capsys: pytest.CaptureFixture[str], args: list[str], needle: str) -> None:
    assert main(["design-neso", "--beta1", "30", "--beta2", "50", *args]) == 2
    assert needle in capsys.readouterr().err


def test_negative_gain_is_rejected(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["design-neso", "--beta1", "-30", "--beta2", "50", "--dv", "1"]) == 2
    assert "beta1 must be a finite number > 0" in capsys.readouterr().err
    with pytest.raises(InputError, match="beta2"):
        design(30.0, -1.0, 1.0)
