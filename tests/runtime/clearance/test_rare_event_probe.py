"""What a hostile probe of rare-event found: a repeat that did not reach the failure domain without
its levels' thresholds, an undefined coefficient of variation said as a number, a failures export
cut at its cap without a word, and a full disk while the estimate is written."""

from __future__ import annotations

import dataclasses
import errno
import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from runtime import strict_json
from runtime.campaign import runner
from runtime.campaign.sampling import samples
from runtime.clearance import rare_event as rv
from runtime.cli.main import main


def test_a_repeat_that_does_not_reach_the_failure_domain_gives_its_levels_thresholds() -> None:
    import openturns as ot

    # P(x > 8) = 6e-16: the level budget ends it above the failure domain
    deep = rv.estimate(lambda x: 8.0 - x[:, :1], [ot.Normal(0, 1)], 200, 0.1, 1)
    assert not deep.reached and len(deep.thresholds) == rv.MAX_LEVELS
    assert all(t > 0 for t in deep.thresholds) and deep.thresholds == sorted(deep.thresholds, reverse=True)
    res = rv.summarise(runner.load("standard"), "neso", 200, 0.1, [deep])
    assert res["runs"][0]["thresholds"] == deep.thresholds
    row = next(x for x in rv.markdown(res).splitlines() if x.startswith("| 0 |"))
    assert row.endswith(", ".join(rv.fmt(t) for t in deep.thresholds) + " |")


def _run(reached: bool, p: float | None, cov: float | None = None) -> rv.Estimate:
    return rv.Estimate(p, cov, 300, [0.5, 0.0] if reached else [0.5, 0.4, 0.3], np.zeros((0, 2)), reached=reached,
                       below=None if reached else 1e-3, seed=1)


def _line(text: str, start: str) -> str:
    return next(x for x in text.splitlines() if x.startswith(start))


def test_an_undefined_coefficient_of_variation_is_said_undefined_with_its_reason() -> None:
    spec = runner.load("standard")
    one = rv.summarise(spec, "neso", 300, 0.1, [_run(True, 2e-3, None)])
    assert one["cov_over_repeats"] is None and one["monte_carlo_runs_for_the_same_cov"] is None
    assert one["undefined"]["cov_over_repeats"] == "only one repeat reached the failure domain, and a spread needs two"
    assert one["runs"][0]["undefined"] == {"cov": "OpenTURNS gives none for this repeat"}
    text = rv.markdown(one)
    assert _line(text, "Coefficient of variation") == ("Coefficient of variation over the reached repeats: undefined "
                                                       "(null): only one repeat reached the failure domain, and a "
                                                       "spread needs two.")
    assert "undefined (null): the coefficient of variation over the repeats is undefined" in text
    assert "A null CoV is undefined: repeat 0: OpenTURNS gives none for this repeat." in text
    two = rv.summarise(spec, "neso", 300, 0.1, [_run(True, 2e-3, 0.3), _run(True, 4e-3, 0.2)])
    line = _line(rv.markdown(two), "Coefficient of variation")
    assert line == f"Coefficient of variation over the 2 reached repeat(s): {rv.fmt(two['cov_over_repeats'])}."
    assert two["undefined"] == {} and "null" not in line and "undefined" not in rv.markdown(two)
    equal = rv.summarise(spec, "neso", 300, 0.1, [_run(True, 2e-3, 0.3), _run(True, 2e-3, 0.3)])
    assert equal["cov_over_repeats"] == 0.0 and "cov_over_repeats" not in equal["undefined"]
    assert "runs for the same coefficient of variation: undefined (null): the repeats' estimates are all equal" in \
        rv.markdown(equal)
    mixed = rv.summarise(spec, "neso", 300, 0.1, [_run(True, 2e-3, 0.3), _run(False, None)])
    assert mixed["undefined"] == {"cov_over_reached": "only one repeat reached the failure domain, and a spread "
                                                      "needs two"}
    assert "repeat 1: the repeat did not reach the failure domain: no estimate" in rv.markdown(mixed)
    none = rv.summarise(spec, "neso", 300, 0.1, [_run(False, None)])
    assert "Coefficient of variation" not in rv.markdown(none)  # nothing reached: no spread to speak of
    for res in (one, two, equal, mixed, none):
        json.loads(strict_json.dumps(res))
        assert "(null: fewer than two)" not in rv.markdown(res)


def _fake_failures(monkeypatch: pytest.MonkeyPatch, n: int) -> None:
    """Every repeat's estimate reached with ``n`` distinct failure samples (the campaign's first
    samples of the spec's free dispersions), without flying."""
    def estimate(limit: Any, marginals: list[Any], n_per_level: int, p0: float, seed: int,
                 criteria: Any = None) -> rv.Estimate:
        values = samples(dataclasses.replace(limit.spec, runs=n))[:, limit.free]
        return rv.Estimate(1e-3, 0.2, n_per_level * 3, [0.6, 0.3, 0.0], values, seed=seed)

    monkeypatch.setattr(rv, "estimate", estimate)


def test_the_failures_export_says_its_cap_and_when_it_cut_the_export(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                                      capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as done:
        main(["rare-event", "--help"])
    assert done.value.code == 0
    assert f"failures/ (at most {rv.MAX_EXPORTED}" in " ".join(capsys.readouterr().out.split())
    _fake_failures(monkeypatch, 37)
    out = tmp_path / "r"
    assert main(["rare-event", "standard", "--per-level", "100", "--repeats", "1", "--workers", "1",
                 "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert f"{rv.MAX_EXPORTED} of 37 distinct failure samples exported (at most {rv.MAX_EXPORTED})" in printed
    assert printed == (out / "rare_event.md").read_text() + "\n"
    res = json.loads((out / "rare_event.json").read_text())
    assert res["failures_distinct"] == 37 and res["failures_exported"] == rv.MAX_EXPORTED
    assert len(list((out / "failures").glob("*.toml"))) == rv.MAX_EXPORTED == len(res["failure_scenarios"])
    _fake_failures(monkeypatch, 3)
    assert main(["rare-event", "standard", "--per-level", "100", "--repeats", "1", "--workers", "1",
                 "--out", str(out)]) == 0
    assert "The 3 distinct failure sample(s) found, as scenario files" in capsys.readouterr().out


@pytest.mark.parametrize("fails", ["failure-03.toml", "rare_event.json", "rare_event.md"])
@pytest.mark.parametrize("as_json", [False, True])
def test_a_full_disk_while_the_estimate_is_written_is_one_line_and_the_estimate_is_printed(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], fails: str,
        as_json: bool) -> None:
    _fake_failures(monkeypatch, 5)
    real = Path.write_text

    def full(self: Path, text: str, *args: Any, **kw: Any) -> int:
        if self.name.startswith(fails):  # the temporary file of that file
            real(self, text[:10], *args, **kw)  # a partial write
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(self, text, *args, **kw)

    monkeypatch.setattr(Path, "write_text", full)
    out = tmp_path / "r"
    argv = ["rare-event", "standard", "--per-level", "100", "--repeats", "1", "--workers", "1", "--out", str(out)]
    assert main(argv + (["--json"] if as_json else [])) == 1
    cap = capsys.readouterr()
    err = cap.err.strip().splitlines()
    where = out / "failures" / fails if fails.endswith(".toml") else out / fails
    assert len(err) == 1 and err[0].startswith(f"error: cannot write {where}: No space left on device; the estimate "
                                               "is not lost"), err
    if as_json:
        assert json.loads(cap.out)["probability"] == pytest.approx(1e-3)
    else:
        assert "**Failure probability ≈ 0.001**" in cap.out
    assert not where.exists() and not list(out.rglob("*.tmp"))
    if fails != "failure-03.toml":  # what was written before it is kept
        assert len(list((out / "failures").glob("*.toml"))) == 5
    if fails == "rare_event.md":
        assert json.loads((out / "rare_event.json").read_text())["probability"] == pytest.approx(1e-3)
