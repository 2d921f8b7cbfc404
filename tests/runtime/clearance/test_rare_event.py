"""Rare-event estimation: subset simulation against a closed-form probability, on the standard spec
with its exported failures, and its refusals."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from runtime.clearance import rare_event as rv
from runtime.cli.main import main
from runtime.sim.scenario import load


def test_subset_simulation_finds_a_closed_form_probability() -> None:
    import openturns as ot

    # P(3 - x1 < 0) for standard normals: Phi(-3) = 1.35e-3, three levels at p0 = 0.1
    runs = [rv.estimate(lambda x: 3.0 - x[:, :1], [ot.Normal(0, 1)] * 2, 1000, 0.1, seed) for seed in range(6)]
    probs = np.array([r.probability for r in runs])
    exact = float(stats.norm.cdf(-3.0))
    spread = probs.std(ddof=1)
    assert abs(probs.mean() - exact) <= 2 * spread / np.sqrt(len(runs)) + 0.1 * exact
    assert all(r.evaluations == 3000 and len(r.thresholds) == 3 for r in runs)
    assert all(r.failures.shape[0] > 0 and (r.failures[:, 0] > 3.0).all() for r in runs)  # in the failure domain
    assert rv.monte_carlo_runs(exact, 0.1) == pytest.approx((1 - exact) / (exact * 0.01))


def test_the_command_estimates_a_spec_and_exports_flyable_failures(tmp_path: Path,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "r"
    assert main(["rare-event", "standard", "--per-level", "200", "--repeats", "2", "--workers", "1", "--out", str(out),
                 "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["evaluations"] == sum(r["evaluations"] for r in res["runs"]) >= 400
    assert 0.0 < res["probability"] < 0.5  # the paper's configuration fails a few % of standard
    assert json.loads((out / "rare_event.json").read_text())["probability"] == res["probability"]
    assert "an estimate, not a bound" in (out / "rare_event.md").read_text()
    for name in res["failure_scenarios"][:2]:  # each exported failure flies again as a failure
        assert main(["run", "--scenario", str(out / "failures" / name), "--out", str(tmp_path / name)]) in (0, 1)
        m = json.loads((tmp_path / name / "metrics.json").read_text())
        assert m["diverged"] or max(m["steady_state_error_deg"] or [0]) > 0.05 or m["sideslip_peak_deg"] > 5.0
    assert load(out / "failures" / res["failure_scenarios"][0]).controller == "neso"


@pytest.mark.parametrize("argv,needle", [(["--per-level", "10"], "--per-level must satisfy 100 <="),
                                         (["--p0", "0.9"], "--p0 must satisfy 0 < --p0 <= 0.5"),
                                         (["--repeats", "0"], "--repeats must satisfy 1 <="),
                                         (["--controller", "pid"], "--controller must be one of")])
def test_bad_settings_are_refused_by_name(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str],
                                          needle: str) -> None:
    assert main(["rare-event", "standard", *argv, "--out", str(tmp_path / "r")]) == 2
    assert needle in capsys.readouterr().err and not (tmp_path / "r").exists()


def test_a_failure_domain_it_cannot_reach_is_said_so_never_estimated() -> None:
    import openturns as ot

    # no sample can fail: the levels stall above 0, and the estimate is marked not reached
    stalled = rv.estimate(lambda x: 1.0 + np.abs(x[:, :1]), [ot.Normal(0, 1)], 200, 0.1, 1)
    assert not stalled.reached and stalled.failures.shape[0] == 0 and stalled.thresholds[-1] > 0
    # P(x > 8) = 6e-16, beyond MAX_LEVELS levels of p0 = 0.1: the level budget ends it
    deep = rv.estimate(lambda x: 8.0 - x[:, :1], [ot.Normal(0, 1)], 200, 0.1, 1)
    assert not deep.reached and deep.probability == pytest.approx(0.1 ** rv.MAX_LEVELS)
    assert deep.evaluations == 200 * rv.MAX_LEVELS
