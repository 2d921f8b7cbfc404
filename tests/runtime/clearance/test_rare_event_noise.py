"""Rare events with the random streams as a sampled input: the noise input selects the streams
deterministically, OpenTURNS' chains keep its prior (a synthetic limit state with a noise input), and
the command and the API say which question they answer."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy import stats

from runtime.campaign import runner
from runtime.campaign.sampling import run_seed
from runtime.clearance import rare_event as rv
from runtime.cli.main import main


def _noise(u: np.ndarray) -> np.ndarray:
    """A standard normal "noise" per stream index, drawn as a run draws its sensor noise: from the
    stream's own seed (runtime.campaign.sampling.run_seed), so a function of U that is a step
    function with independent heights."""
    return np.array([np.random.default_rng(run_seed(7, k, runner.NOISE_STREAM)).standard_normal()
                     for k in rv.noise_index(u)])


def _last_level_u(limit: Any, seeds: range) -> tuple[list[float], np.ndarray]:
    """Each repeat's estimate and the pooled noise inputs of its last level's failure samples."""
    import openturns as ot

    probs, us = [], []
    for seed in seeds:
        r = rv.estimate(limit, [ot.Normal(0, 1), ot.Uniform(0.0, 1.0)], 1000, 0.1, seed)
        assert r.reached
        probs.append(float(r.probability))  # type: ignore[arg-type]
        us.append(r.failures[:, -1])
    return probs, np.concatenate(us)


def test_the_chains_keep_the_noise_input_s_prior_and_the_exact_probability() -> None:
    # failure where x + e > 3 sqrt 2, x ~ N(0, 1) a dispersion, e ~ N(0, 1) the noise of the stream that
    # U selects: P = Phi(-3) = 1.35e-3 exactly, three levels at p0 = 0.1
    t = 3.0 * np.sqrt(2.0)
    probs, u = _last_level_u(lambda x: t - (x[:, :1] + _noise(x[:, 1])[:, None]), range(8))
    exact = float(stats.norm.cdf(-3.0))
    p = np.array(probs)
    assert abs(p.mean() - exact) <= 2 * p.std(ddof=1) / np.sqrt(len(p)) + 0.1 * exact
    # given the failure, U stays uniform (the noise it selects is not): the distinct U the chains flew
    # (a chain repeats a state it does not leave) pass a test of uniformity, and they are many: an
    # accepted move of U is a new realisation
    distinct = np.unique(u)
    assert stats.kstest(distinct, "uniform").pvalue > 1e-3 and len(distinct) >= 10 * len(p)
    assert _noise(distinct[:200]).mean() > 1.5  # the failures' noise is far in its tail
    # the check can fail: with a noise graded in U (e = Phi^-1(U)) the failures' U is not uniform
    _, graded = _last_level_u(lambda x: t - (x[:, :1] + stats.norm.ppf(x[:, 1:2])), range(1))
    assert stats.kstest(np.unique(graded), "uniform").pvalue < 1e-6


def test_the_noise_input_selects_the_streams_deterministically() -> None:
    assert rv.noise_index([0.0, 0.5, 1.0]) == [0, 2**51, rv.NOISE_STREAMS - 1]
    spec = runner.load("realism")
    ev = _Recorder()
    noisy = rv.LimitState(spec, "neso", ev, noise=True)
    free = np.tile(np.array([d.args.get("lo", 0.0) for d in spec.dispersions if d.dist != "fixed"]), (3, 1))
    u = np.array([[0.25], [0.25], [0.75]])
    noisy(np.hstack([free, u]))
    assert ev.calls[-1][0].shape == (3, len(spec.dispersions))  # the noise input is no dispersion
    assert ev.calls[-1][1] == [2**50, 2**50, 3 * 2**50]
    fixed = rv.LimitState(spec, "neso", ev, noise=False)
    fixed(free)
    assert ev.calls[-1][1] == [0, 0, 0]  # run 0's streams for every run
    base = runner.base_document(spec)
    seeds = [runner.document_for(spec, base, noisy.full(free)[0], k, "neso")["sensor"]["seed"]
             for k in rv.noise_index(u)]
    assert seeds[0] == seeds[1] != seeds[2] == run_seed(spec.seed, 3 * 2**50, runner.NOISE_STREAM)


def test_the_streams_flown_follow_the_noise_input() -> None:
    from runtime.campaign.engine import Evaluator

    spec = runner.load("realism")
    d = len(spec.dispersions)
    x = np.tile(runner._trials(spec)[0], (4, 1))  # the same dispersions, 4 runs
    with Evaluator(spec, 1) as ev:
        rows = ev.rows(x, "neso", seed_index=[11, 11, 12, 0])
        again = ev.rows(x[:1], "neso", seed_index=0)
        with pytest.raises(ValueError, match="3 indices for 4 runs"):
            ev.rows(x, "neso", seed_index=[1, 2, 3])
    err = [r["measured_steady_state_error_deg_alpha"] for r in rows]
    assert err[0] == err[1] != err[2] and x.shape[1] == d  # the same stream: the same run; another: not
    assert again[0]["measured_steady_state_error_deg_alpha"] == err[3]  # index 0 is run 0's streams
    assert runner.random_streams(spec) == ("sensor noise",) and runner.random_streams(runner.load("standard")) == ()


class _Recorder:
    """An Evaluator that records what it is asked to fly and answers a robustness of 1."""

    def __init__(self) -> None:
        self.calls: list[tuple[np.ndarray, Any]] = []

    def rows(self, values: np.ndarray, controller: str, seed_index: Any = None) -> list[dict[str, Any]]:
        self.calls.append((values, seed_index))
        return [{"robustness": 1.0, "error": False, "status": "ok"} for _ in values]


def test_the_api_samples_the_noise_by_default_and_its_failures_fly_again_as_failures() -> None:
    import runtime

    spec = runner.load("realism")
    r = runtime.rare_event(spec, per_level=100, repeats=1, workers=1)
    assert r.noise == "sampled" and r.random_streams == ["sensor noise"] and r.inputs[-1] == "noise"
    assert "Monte Carlo campaign of the spec answers" in r.question and r.question in rv.markdown(r.raw)
    run0 = runner.document_for(spec, runner.base_document(spec), runner._trials(spec)[0], 0, "neso")["sensor"]["seed"]
    seeds = [doc["sensor"]["seed"] for doc in r.raw["failure_documents"]]
    assert len(set(seeds)) == len(seeds) >= 2 and run0 not in seeds  # each failure its own realisation
    # an exported failure carries the streams it failed with: flown again, it fails again
    m = runtime.fly(r.failures[0]).metrics
    assert min(runner.criteria_margins(spec, m).values()) < 0.0


def test_the_command_holds_the_noise_when_asked_and_says_so(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = runner.load("realism")
    assert main(["rare-event", "realism", "--per-level", "100", "--repeats", "1", "--workers", "1", "--fixed-noise",
                 "--out", str(tmp_path / "r"), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["noise"] == "fixed" and res["question"].startswith("P(failure | run 0's random streams (sensor noise))")
    assert "noise" not in res["inputs"] and len(res["inputs"]) == sum(d.dist != "fixed" for d in spec.dispersions)
    text = (tmp_path / "r" / "rare_event.md").read_text()
    assert f"estimates {res['question']}" in text and "held at run 0's" in text
    run0 = runner.document_for(spec, runner.base_document(spec), runner._trials(spec)[0], 0, "neso")["sensor"]["seed"]
    assert {doc["sensor"]["seed"] for doc in res["failure_documents"]} == {run0}  # run 0's streams, every one
    assert main(["rare-event", "realism", "--fixed-noise=1", "--out", str(tmp_path / "bad")]) == 2
    assert "--fixed-noise" in capsys.readouterr().err and not (tmp_path / "bad").exists()


def test_a_spec_without_random_streams_has_no_noise_input_and_bad_values_are_refused() -> None:
    import runtime
    from runtime.errors import InputError

    r = runtime.rare_event("standard", per_level=100, repeats=1, workers=1)
    assert r.noise == "none" and r.random_streams == [] and "noise" not in r.inputs
    assert "draw no random streams" in r.question and r.raw["noise"] == "none"
    with pytest.raises(InputError, match="fixed_noise holds the runs' random streams, but .*draw none"):
        runtime.rare_event("standard", per_level=100, repeats=1, workers=1, fixed_noise=True)  # nothing to hold
    with pytest.raises(InputError, match="fixed_noise must be True or False .* got 'yes'"):
        runtime.rare_event("standard", per_level=100, fixed_noise="yes")  # type: ignore[arg-type]
