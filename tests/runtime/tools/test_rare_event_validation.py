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
