"""Part c of the quick results page from real runs (:mod:`tests.runtime.tools.quick_page`)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.runtime.tools.quick_page import PARTS, check_part


@pytest.mark.slow
@pytest.mark.page  # `make test-page`: minutes of real runs, not in `make test-slow` (CI)
def test_the_quick_page_has_its_sections_from_real_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    assert PARTS["c"]
    check_part("c", tmp_path, monkeypatch)
