"""The Lyapunov checker: verdicts, counterexamples, the cross-check, and the dynamic check of G0."""

from __future__ import annotations

import json
import math
from typing import Any

import pytest

from runtime.cli.main import main
from runtime.stability.checker import Case, Params, check_all, verdict_of
from runtime.stability.design import design, dv_for_a
from runtime.stability.report import GroupSpec, _cross_check, check_group, paper_specs

B1, B2, A, DELTA = 30.0, 50.0, 0.75, 1.5e-4


def fal(e: float, a: float, d: float) -> float:
    return math.copysign(abs(e) ** a, e) if abs(e) > d else e / d ** (1 - a)


def dvdt_by_hand(region: str, x1: float, x2: float, dd: float, b1: float, b2: float, a: float, d: float) -> float:
    """dVj/dt along eq. (12), written out independently of model/ (eq. 13's V's)."""
    x1dot, x2dot = x2 - b1 * x1, -dd - b2 * fal(x1, a, d)
    return {"G1": b1 / 2 * x1dot, "G2": x2dot - b1 * x1dot, "G3": -b1 / 2 * x1dot, "G4": -x2dot + b1 * x1dot}[region]


def in_region_by_hand(region: str, x1: float, x2: float, b1: float, r0: float) -> bool:
    return {
        "G1": x1 > r0 and 0 <= x2 < b1 * x1,
        "G2": x2 > 0 and x2 >= b1 / 2 * (x1 + r0) and x2 >= b1 * x1,
        "G3": x1 < -r0 and 0 >= x2 > b1 * x1,
        "G4": x2 < 0 and x2 <= b1 / 2 * (x1 - r0) and x2 <= b1 * x1,
    }[region]


@pytest.fixture(scope="module")
def paper() -> list[dict[str, Any]]:
    return [check_group(s) for s in paper_specs()]


def test_paper_group1_holds_in_every_region(paper: list[dict[str, Any]]) -> None:
    g = paper[0]
    assert g["eq9"] and g["eq11"]
    assert {k: r["verdict"] for k, r in g["regions"].items()} == dict.fromkeys(("G1", "G2", "G3", "G4"), "holds")
    assert g["errors"] == []
    # G1/G3: the supremum 0 is approached on the excluded boundary x2 = beta1*x1, never attained
    for k in ("G1", "G3"):
        assert g["regions"][k]["sup"] == 0.0 and "excluded boundary" in g["regions"][k]["sup_note"]
    # G2/G4 at r0*(1+1e-9): the supremum is attained at the corner (r0, beta1*r0), just below 0
    assert -1e-9 < g["regions"]["G2"]["sup"] < 0.0


def test_paper_group2_delta_is_reported_as_not_optimal(paper: list[dict[str, Any]]) -> None:
    g = paper[1]
    assert g["eq11"] is False and g["r0_theorem"] == pytest.approx(g["p3"])
    assert "does NOT satisfy (11)/(29)" in g["statement"]
    assert g["verdict"] == "holds" and g["errors"] == []


def test_json_shape(paper: list[dict[str, Any]]) -> None:
    g = paper[0]
    assert {"name", "beta1", "beta2", "a", "delta", "dv", "eq9", "eq11", "r0", "regions", "counterexamples",
            "simulated_bound", "method"} <= set(g)
    for r in g["regions"].values():
        assert {"verdict", "sup", "sup_at", "cases"} <= set(r)
    assert {"x1", "x2"} <= set(g["simulated_bound"])
    json.dumps(paper)  # serialisable


def test_simulated_bound_of_a_design_that_holds(paper: list[dict[str, Any]]) -> None:
    for g in paper:
        sb = g["simulated_bound"]
        tol = sb["integration"]["relative_change_with_h_halved"] + 1e-6
        static = sb["by_strategy"]["static"]
        # the constant worst case never leaves G0 (its equilibrium is |x1| = p1 <= r0)
        assert static["x1_over_r0"] <= 1.0 + tol and static["x2_over_beta1_r0"] <= 1.0 + tol
        # the resonant switching is at least as strong, and the report says whether G0 was left
        res = sb["by_strategy"]["resonant"]
        assert res["x1_over_r0"] >= static["x1_over_r0"] - tol
        left = max(res["x1_over_r0"], res["x2_over_beta1_r0"], static["x1_over_r0"]) > 1.0 + tol
        assert sb["exceeds_G0"] == left


def test_claimed_radius_below_the_theorem_fails_with_a_real_counterexample() -> None:
    dv = dv_for_a(B1, B2, A)
    r0 = design(B1, B2, dv, DELTA).r0
    claim = 0.85 * r0
    g = check_group(GroupSpec("claim", B1, B2, None, A, DELTA, claim), simulate=False)
    assert g["verdict"] == "fails" and g["errors"] == []
    assert g["counterexamples"]
    for c in g["counterexamples"]:
        assert in_region_by_hand(c["region"], c["x1"], c["x2"], B1, claim)
        assert abs(c["d_dot"]) <= dv
        assert dvdt_by_hand(c["region"], c["x1"], c["x2"], c["d_dot"], B1, B2, A, DELTA) >= 0.0


def test_a_delta_too_wide_is_caught_in_the_linear_branch() -> None:
    dv = dv_for_a(B1, B2, A)
    designed = design(B1, B2, dv)  # Remark 1's delta, r0 = p1(a*)
    wide = 10.0 * designed.delta
    res = check_all(Params(B1, B2, A, wide, designed.r0 * (1 + 1e-9), dv))
    for region in ("G2", "G4"):
        by_branch = {c.branch: c for c in res[region]}
        assert by_branch["linear"].verdict == "fails"
        assert by_branch["nonlinear"].verdict == "holds"
        cx = by_branch["linear"].counterexample
        assert cx is not None and abs(cx["x1"]) <= wide
        assert dvdt_by_hand(region, cx["x1"], cx["x2"], cx["d_dot"], B1, B2, A, wide) >= 0.0


def test_a_design_violating_eq9_is_not_a_region_failure() -> None:
    g = check_group(GroupSpec("bad", 30.0, 500.0, 1.0), simulate=False)
    assert g["eq9"] is False and g["verdict"] == "not applicable" and g["regions"] == {}
    assert "condition (9) fails" in g["statement"]


def test_an_invariant_request_where_eq9_fails_says_the_bounds_were_not_computed() -> None:
    # --invariant on such a group gave "invariant": null with no word of it in the statement
    g = check_group(GroupSpec("bad", 30.0, 500.0, None, 0.75, 1.5e-4), simulate=False, invariant=True,
                    largest=False)
    assert g["invariant"] is None and "invariant" in g["statement"] and "not computed" in g["statement"]
    plain = check_group(GroupSpec("bad", 30.0, 500.0, None, 0.75, 1.5e-4), simulate=False)
    assert "invariant" not in plain["statement"]


def test_a_radius_far_too_small_fails_where_the_corner_is() -> None:
    res = check_all(Params(30.0, 50.0, 0.75, 1.5e-4, 1e-9, 0.0871))
    assert verdict_of(res["G2"]) == "fails" and verdict_of(res["G4"]) == "fails"
    assert verdict_of(res["G1"]) == "holds" and verdict_of(res["G3"]) == "holds"


def test_cross_check_reports_disagreement() -> None:
    prm = Params(B1, B2, A, DELTA, 2.1e-4, 0.0871)
    c = Case("G2", "nonlinear", verdict="holds", sup=-1e-3, sup_upper=-1e-3, sup_at={"x1": 0, "x2": 0, "d_dot": 0})
    assert _cross_check(c, 0.5, {"x1": 3e-4, "x2": 1e-2, "d_dot": -0.0871}, prm) is not None
    assert _cross_check(c, -2e-3, {"x1": 3e-4, "x2": 1e-2, "d_dot": -0.0871}, prm) is None
    failing = Case("G2", "nonlinear", verdict="fails", sup=1e-3, sup_upper=1e-3, sup_at={"x1": 0, "x2": 0, "d_dot": 0})
    assert "sampler's largest" in (_cross_check(failing, -0.1, {"x1": 3e-4, "x2": 1e-2, "d_dot": 0.0}, prm) or "")


@pytest.mark.slow  # about 15 s: `make test-slow`
def test_cli_verify_custom_exit_codes(capsys: pytest.CaptureFixture[str]) -> None:
    base = ["verify", "--beta1", "30", "--beta2", "50", "--a", "0.75", "--delta", "1.5e-4", "--no-simulate", "--json"]
    assert main(base) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["groups"][0]["verdict"] == "holds"
    assert main([*base, "--r0", "1.5e-4"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["groups"][0]["counterexamples"]


@pytest.mark.parametrize("args,needle", [
    (["--beta1", "30", "--beta2", "50", "--a", "1.2", "--delta", "1e-4"], "0 < a < 1"),
    (["--beta1", "30", "--beta2", "50", "--a", "0.5", "--delta", "0"], "--delta must be a finite number > 0"),
    (["--beta1", "-30", "--beta2", "50", "--dv", "1"], "--beta1 must be a finite number > 0"),
    (["--beta1", "30", "--beta2", "50", "--dv", "-1"], "--dv must be a finite number > 0"),
    (["--beta1", "30"], "--beta1 and --beta2"),
    (["--paper", "--r0", "-1"], "--r0 must be a finite number > 0"),
])
def test_cli_verify_bad_arguments_exit_2(capsys: pytest.CaptureFixture[str], args: list[str], needle: str) -> None:
    assert main(["verify", *args]) == 2
    assert needle in capsys.readouterr().err
