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
from tests.conftest import AT_A_TERMINAL


def test_subset_simulation_finds_a_closed_form_probability() -> None:
    import openturns as ot

    # P(3 - x1 < 0) for standard normals: Phi(-3) = 1.35e-3, three levels at p0 = 0.1
    runs = [rv.estimate(lambda x: 3.0 - x[:, :1], [ot.Normal(0, 1)] * 2, 1000, 0.1, seed) for seed in range(6)]
    probs = np.array([r.probability for r in runs])
    exact = float(stats.norm.cdf(-3.0))
    spread = probs.std(ddof=1)
    assert abs(probs.mean() - exact) <= 2 * spread / np.sqrt(len(runs)) + 0.1 * exact
    assert all(r.evaluations == 1000 * len(r.thresholds) and 3 <= len(r.thresholds) <= 4 for r in runs)
    assert all(r.failures.shape[0] > 0 and (r.failures[:, 0] > 3.0).all() for r in runs)  # in the failure domain
    assert rv.monte_carlo_runs(exact, 0.1) == pytest.approx((1 - exact) / (exact * 0.01))


@pytest.mark.slow  # about 17 s: `make test-slow`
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
    bodies = ["\n".join(x for x in (out / "failures" / n).read_text().splitlines() if not x.startswith("name ="))
              for n in res["failure_scenarios"]]
    assert len(bodies) >= 2 and len(set(bodies)) == len(bodies)  # distinct failure samples, each once
    assert all("seed" in r and "probability" in r for r in res["runs"]) and res["reached"] == 2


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
    assert not deep.reached and deep.probability is None and deep.below == pytest.approx(0.1 ** rv.MAX_LEVELS)
    assert deep.evaluations == 200 * rv.MAX_LEVELS


def test_a_level_flies_exactly_per_level_runs() -> None:
    import openturns as ot

    # 199 is not a multiple of any block size: every level flies 199 runs, and the budget is 6 levels
    r = rv.estimate(lambda x: 3.0 - x[:, :1], [ot.Normal(0, 1)] * 2, 199, 0.1, 5)
    assert r.reached and r.evaluations == 199 * len(r.thresholds)
    deep = rv.estimate(lambda x: 8.0 - x[:, :1], [ot.Normal(0, 1)], 199, 0.1, 1)
    assert deep.evaluations == 199 * rv.MAX_LEVELS


def test_too_few_seeds_per_level_is_refused_by_name(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import runtime
    from runtime.errors import InputError

    with pytest.raises(InputError, match=r"p0 × per_level must be >= 1 .* got 0.005 × 100 = 0.5"):
        runtime.rare_event("standard", per_level=100, p0=0.005)
    assert main(["rare-event", "standard", "--per-level", "100", "--p0", "0.005", "--out", str(tmp_path / "r")]) == 2
    assert "--p0 × --per-level must be >= 1" in capsys.readouterr().err and not (tmp_path / "r").exists()


def test_repeats_never_share_a_seed_across_spec_seeds() -> None:
    seeds = {rv.repeat_seed(s, k) for s in range(20261210, 20261220) for k in range(10)}
    assert len(seeds) == 100  # seed s's repeat 1 is not seed s + 1's repeat 0
    assert all(0 <= s < 2**31 for s in seeds) and rv.repeat_seed(7, 3) == rv.repeat_seed(7, 3)


def test_a_tied_quantile_is_refused_naming_its_criteria(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import openturns as ot

    # 96 % of the samples on a plateau at 1, a graded tail below: the 0.1-quantile is the plateau
    plateau = float(stats.norm.ppf(0.04))
    with pytest.raises(rv.Tied, match="tied: .* robustness exactly 1"):
        rv.estimate(lambda x: np.where(x[:, :1] > plateau, 1.0, 3.0 + x[:, :1]), [ot.Normal(0, 1)], 500, 0.1, 3)
    # only pass/fail criteria on the standard spec: 96 % of the runs have robustness exactly 1
    text = (Path(__file__).parents[3] / "runtime/campaign/specs/standard.toml").read_text()
    text = text.replace("steady_state_error_deg = 0.05\nsideslip_peak_deg = 5.0\n", "")
    (tmp_path / "boolean.toml").write_text(text.replace('name = "standard"', 'name = "boolean"'))
    out = tmp_path / "r"
    assert main(["rare-event", str(tmp_path / "boolean.toml"), "--per-level", "200", "--repeats", "1",
                 "--workers", "1", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "0.1-quantile at level 0 is tied" in err and "no_departure" in err and not out.exists()


def test_a_cliff_is_flagged_not_trusted() -> None:
    import openturns as ot

    # a margin near 0.5 that does not lead to the failure, then a drop to a departure (FLOOR) at x1 > 2.5
    def cliff(x: np.ndarray) -> np.ndarray:
        return np.where(x[:, :1] > 2.5, rv.FLOOR, 0.5 + 0.01 * x[:, 1:2])

    r = rv.estimate(cliff, [ot.Normal(0, 1)] * 2, 500, 0.1, 2)
    assert r.reached and r.cliff is not None and r.cliff >= rv.CLIFF
    graded = rv.estimate(lambda x: 2.5 - x[:, :1], [ot.Normal(0, 1)] * 2, 500, 0.1, 2)
    assert graded.reached and graded.cliff is None


def _run(reached: bool, p: float | None, cov: float | None = None) -> rv.Estimate:
    return rv.Estimate(p, cov, 300, [0.5, 0.0] if reached else [0.5, 0.4, 0.3], np.zeros((0, 2)), reached=reached,
                       below=None if reached else 1e-3, seed=1)


def test_reached_and_not_reached_repeats_are_reported_apart(tmp_path: Path) -> None:
    from runtime.campaign import runner

    spec = runner.load("standard")
    mixed = rv.summarise(spec, "neso", 300, 0.1, [_run(True, 2e-3, 0.3), _run(False, None), _run(True, 4e-3)])
    assert "probability" not in mixed and "below" not in mixed
    assert mixed["reached"] == 2 and mixed["not_reached"] == 1 and mixed["probability_reached"] == pytest.approx(3e-3)
    none = rv.summarise(spec, "neso", 300, 0.1, [_run(False, None), _run(False, None)])
    assert "probability" not in none and "probability_reached" not in none and none["below"] == 1e-3
    one = rv.summarise(spec, "neso", 300, 0.1, [_run(True, 2e-3, None)])  # one repeat: no spread, OpenTURNS' CoV -1
    assert one["probability"] == 2e-3 and one["cov_over_repeats"] is None
    assert one["monte_carlo_runs_for_the_same_cov"] is None and rv._defined(-1.0) is None
    for res in (mixed, none, one):
        res["failure_scenarios"] = []
        text = rv.markdown(res)
        assert "nan" not in text and "inf" not in text.replace("infinite", "") and "| -1 |" not in text
    assert "null" in text


def test_the_api_returns_failure_documents_not_dead_paths() -> None:
    import runtime
    from runtime.sim import scenario as scn

    r = runtime.rare_event("standard", per_level=100, repeats=1, workers=1)
    assert r.failure_files == [] and "failure_scenarios" not in r.raw and r.failures
    assert scn.to_document(r.failures[0]) == scn.to_document(scn.parse(r.raw["failure_documents"][0], "failure"))
    assert r.failures[0].controller == "neso"


@pytest.mark.slow
def test_ctrl_c_stops_cleanly_with_workers(tmp_path: Path) -> None:
    import os
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "r"
    p = subprocess.Popen([sys.executable, "-c", AT_A_TERMINAL, "rare-event", "standard", "--per-level", "1000",
                          "--repeats", "3", "--workers", "2", "--out", str(out)], cwd=Path(__file__).parents[3],
                         start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    time.sleep(4.0)  # inside the first repeat's levels
    os.killpg(p.pid, signal.SIGINT)  # Ctrl-C: the whole foreground group
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130, err.decode()[-500:]
    assert err.decode().strip().splitlines()[-1].startswith("interrupted: no estimate is written"), err.decode()
    assert not out.exists()
    time.sleep(2.0)
    with pytest.raises(ProcessLookupError):  # no worker left behind
        os.killpg(p.pid, 0)


GUARD_PROBE = r"""
import os, signal, sys, time
signal.signal(signal.SIGINT, signal.default_int_handler)  # at a terminal's (a background job inherits it ignored)
import numpy as np
import openturns as ot
from runtime.clearance import rare_event as rv

calls = []

def limit(x):
    # Ctrl-C in the middle of a level, while OpenTURNS' own SIGINT handler would be in place
    calls.append(len(x))
    if len(calls) == 1:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.5)  # a level that takes its time: the signal is noted before it ends
    return np.asarray(x)[:, :1] + 0.5

try:
    rv.estimate(limit, [ot.Uniform(0.0, 1.0), ot.Uniform(0.0, 1.0)], 100, 0.1, 1)
except KeyboardInterrupt:
    print("interrupted after", calls)
    sys.exit(0)
print("not interrupted")
sys.exit(3)
"""


def test_ctrl_c_reaches_no_signal_handler_while_openturns_runs() -> None:
    """Ctrl-C while OpenTURNS calls the limit state (OpenTURNS 1.28 installs a C handler of its own
    then, which throws and aborts the process): noted, the level ends and KeyboardInterrupt follows.
    Repeated: the signal may land on any thread that does not block it."""
    import subprocess
    import sys

    for _ in range(5):
        p = subprocess.run([sys.executable, "-c", GUARD_PROBE], cwd=Path(__file__).parents[3], capture_output=True,
                           text=True, timeout=60)
        assert p.returncode == 0, (p.returncode, p.stdout, p.stderr[-500:])
        assert "interrupted after [100]" in p.stdout


def test_sigint_ignored_by_the_caller_stays_ignored() -> None:
    """A background job's SIGINT (ignored) does not stop a subset simulation, as it does not stop a campaign."""
    import os
    import signal
    import threading

    ran_on: list[threading.Thread] = []

    def run() -> None:
        ran_on.append(threading.current_thread())
        os.kill(os.getpid(), signal.SIGINT)

    interrupted: list[BaseException] = []
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        rv._run_guarded(run, interrupted)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert ran_on == [threading.main_thread()] and interrupted == []
