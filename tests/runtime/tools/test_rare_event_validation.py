"""The rare-event validation's page section: its table's verdicts and its rewrite of the page."""

from __future__ import annotations

from pathlib import Path

import pytest

from runtime.errors import InputError
from runtime.tools import rare_event_validation as rev


def _row(mean: float | None, within: bool | None, refused: str | None = None) -> dict[str, object]:
    return {"label": "case", "shape": "s", "mc_failures": 25, "mc_runs": 20000, "mc_estimate": 25 / 20000,
            "mc_interval": [0.0009, 0.0017], "seeds": 10, "per_level": 1000, "refused": refused, "reached": 10,
            "cliff": 10, "mean": mean, "cov": 0.4, "range": None if mean is None else [mean / 2, mean * 2],
            "runs_per_estimate": 3000.0, "mc_runs_for_the_same_cov": 5000.0, "within": within}


def test_the_table_gives_each_verdict_and_a_refusal_no_number() -> None:
    lines = rev.table([_row(0.0012, True), _row(0.0006, False), _row(None, None, "tied")])
    assert lines[2].endswith("| yes |") and "0.0012" in lines[2] and "25 of 20000" in lines[2]
    assert lines[3].endswith("| **no** |") and "0.0006" in lines[3]
    assert "refused" in lines[4] and "null" not in lines[4] and "nan" not in "".join(lines)


def test_the_page_s_rare_event_section_alone_is_rewritten(tmp_path: Path) -> None:
    page = tmp_path / "results.md"
    page.write_text("# Results\n\n## Before\n\nkept\n\n## Rare events (old)\n\nold table\n\n## After\n\nkept too\n")
    rev.rewrite(page, ["## Rare events (new)", "", "new table", ""])
    text = page.read_text()
    assert "old table" not in text and "new table" in text
    assert text.index("## Before") < text.index("new table") < text.index("## After") and text.count("kept") == 2
    page.write_text("# Results\n\n## Other\n")
    with pytest.raises(InputError, match="no section '## Rare events'"):
        rev.rewrite(page, ["x"])


def test_the_monte_carlo_reference_draws_its_runs_independently(tmp_path: Path,
                                                                monkeypatch: pytest.MonkeyPatch) -> None:
    import dataclasses
    from types import SimpleNamespace

    import runtime
    from runtime.campaign import runner
    from runtime.clearance import rare_event as rv

    flown: list[object] = []

    def campaign(spec: object, workers: object = None) -> SimpleNamespace:
        flown.append(spec)
        n = spec.runs  # type: ignore[attr-defined]
        return SimpleNamespace(summary={"controllers": {"neso": {"runs": n, "passed": n - 3}}})

    def tied(*args: object, **kw: object) -> None:
        raise rv.Tied("tied")

    monkeypatch.setattr(runtime, "run_campaign", campaign)
    monkeypatch.setattr(rv, "rare_event", tied)
    case = rev.CASES[1]
    row = rev.validate_case(case, tmp_path, quick=True)
    ref = flown[0]
    assert ref.sampler == "random" and ref.runs == case.mc_runs // 10  # type: ignore[attr-defined]
    estimated = rev.case_spec(case, tmp_path)
    assert dataclasses.replace(ref, sampler=estimated.sampler, runs=estimated.runs) == estimated  # nothing else
    assert rev.reference_spec(estimated, case).runs == case.mc_runs
    assert row["mc_runs"] == case.mc_runs // 10 and row["mc_failures"] == 3 and row["refused"] == "tied"
    assert runner.load("standard").sampler == "lhs"  # the shipped spec is as it was


def _noise_row(sampled: float | None, fixed: float, refused: str | None = None) -> dict[str, object]:
    def est(mean: float | None, within: bool | None) -> dict[str, object]:
        return {"refused": refused if mean is None else None, "mean": mean, "within": within, "seeds": 10,
                "range": None if mean is None else [mean * 0.9, mean * 1.1], "cov": 0.1, "reached": 10, "cliff": 0,
                "levels": 2.0, "runs_per_estimate": 2000.0, "thresholds": [0.13, 0.0]}

    return {"label": "cleared", "mc_failures": 480, "mc_runs": 8000, "mc_estimate": 0.06,
            "mc_interval": [0.0565, 0.0637], "sampled": est(sampled, None if sampled is None else True),
            "fixed": est(fixed, False)}


def test_the_noise_table_sets_each_setting_beside_monte_carlo_and_says_what_it_shows() -> None:
    lines = rev.noise_table([_noise_row(0.061, 0.03), _noise_row(None, 0.03, "tied")])
    assert len(lines) == 2 + 4 and all("480 of 8000: 0.06 [0.0565, 0.0637]" in x for x in lines[2:])
    assert "sampled (the campaign's question) | 0.061 |" in lines[2] and lines[2].endswith("| 0.13, 0 | yes |")
    assert "held at run 0's (conditional) | 0.03 |" in lines[3] and lines[3].endswith("| **no** |")
    assert "refused" in lines[4] and "nan" not in "".join(lines)
    said = rev._noise_verdicts([_noise_row(0.061, 0.03)])
    assert "0.061 lies within" in said[0] and "0.50 × the Monte Carlo estimate" in said[0]
    assert "no tied quantile" in said[-1] and "graded down to 0" in said[-1]
    refused = rev._noise_verdicts([_noise_row(None, 0.03, "tied")])
    assert "no mean to compare" in refused[0] and "tied quantiles refused on cleared" in refused[-1]
    assert "graded down to 0" not in refused[-1]  # no claim of a grade where a level was refused


def test_the_noise_validation_s_reference_draws_independent_runs_and_both_settings(
        monkeypatch: pytest.MonkeyPatch) -> None:
    from types import SimpleNamespace

    import runtime
    from runtime.clearance import rare_event as rv

    flown: list[object] = []
    asked: list[bool] = []

    def campaign(spec: object, workers: object = None) -> SimpleNamespace:
        flown.append(spec)
        n = spec.runs  # type: ignore[attr-defined]
        return SimpleNamespace(summary={"controllers": {"neso": {"runs": n, "passed": n - 60}}})

    def tied(*args: object, fixed_noise: bool = False, **kw: object) -> None:
        asked.append(fixed_noise)
        raise rv.Tied("tied")

    monkeypatch.setattr(runtime, "run_campaign", campaign)
    monkeypatch.setattr(rv, "rare_event", tied)
    case = rev.NOISE_CASES[1]
    row = rev.validate_noise(case, quick=True)
    ref = flown[0]
    assert ref.sampler == "random" and ref.runs == case.mc_runs // 10  # type: ignore[attr-defined]
    assert ref.scenario == "cleared" and ref.name == "realism" and ref.controllers == ("neso",)  # type: ignore[attr-defined]
    assert asked == [False, True] and row["sampled"]["refused"] == row["fixed"]["refused"] == "tied"
    assert row["mc_failures"] == 60
