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
