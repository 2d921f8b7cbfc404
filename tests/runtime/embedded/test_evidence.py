"""The reviewer's evidence: coverage of the wrapper and the generated C under the drivers, every
uncovered branch named; the wrapper's MISRA findings each justified; the committed MISRA report of
the generated code is of today's generated code."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from runtime.embedded import evidence as ev

needs_cppcheck = pytest.mark.skipif(shutil.which("cppcheck") is None, reason="cppcheck is not installed")


def test_the_drivers_cover_the_wrapper_and_name_what_they_miss(tmp_path: Path) -> None:
    corpus = tmp_path / "corpus"
    corpus.mkdir()
    (corpus / "a").write_bytes(bytes([8]) + bytes(range(64)))  # a scaled table, then steps
    (corpus / "b").write_bytes(b"\x10" + b"\x00" * 48 + b"\x01" * 40)  # raw initial state
    cov = ev.coverage(tmp_path / "work", corpus)
    assert cov["runs"]["golden_replay"] == "golden replay: 1500 steps equal, final state equal"
    assert cov["runs"]["fuzz_replay"] == "2 inputs replayed" and cov["fuzz_inputs"] == 2
    w, g = cov["wrapper"], cov["generated"]
    assert 0.8 * w["lines"] < w["lines_covered"] <= w["lines"] and 0 < w["branches_covered"] <= w["branches"]
    # each uncovered branch is a line of the wrapper that branches, named with its function
    src = Path(ev.WRAPPER).read_text().splitlines()
    for u in w["uncovered_branches"]:
        assert u["source"] == src[u["line"] - 1].strip()[:160] and u["function"] and u["branches_not_taken"] > 0
        assert any(k in u["source"] for k in ("if", "for", "while", "&&", "||", "?", "return"))
    assert set(ev.WRAPPER_CALLS) <= set(g["functions_executed"]) and g["functions_not_executed"] > 0
    assert all(0 < g["per_function"][f]["lines_covered"] <= g["per_function"][f]["lines"] for f in ev.WRAPPER_CALLS)
    page = ev.markdown(cov, {"cppcheck": "c", "file": "w", "options": [], "rules": {}},
                       {"cppcheck": "c", "file": "g", "options": [], "rules": {}})
    assert f"| {w['uncovered_branches'][0]['line']} |" in page


@needs_cppcheck
def test_every_misra_finding_of_the_wrapper_is_justified(tmp_path: Path) -> None:
    found = ev.misra(ev.WRAPPER, [ev.HARNESS, ev.GENERATED], tmp_path)
    rep = {"rules": ev._justified(found, ev.WRAPPER_DEVIATIONS)}
    assert ev.unjustified(rep) == [], found
    assert "2.5" in found  # the interface headers' macros: the analysis ran with the headers
    # a finding without a justification is one, and the report's parse sees it
    bad = tmp_path / "bad.c"
    bad.write_text("#include <stddef.h>\nint f(const int *p);\nint f(const int *p) { if (p == 0) { return 1; } "
                   "return *p; }\n")
    got = ev.misra(bad, [], tmp_path / "bad")
    assert "11.9" in got and got["11.9"]["lines"] == [3]
    assert "11.9" in ev.unjustified({"rules": ev._justified(got, ev.WRAPPER_DEVIATIONS)})


def test_the_committed_misra_report_is_of_today_s_generated_code(tmp_path: Path) -> None:
    assert ev.check_generated_report(tmp_path) is None
    rep = ev.GENERATED_REPORT.read_text()
    assert '"sha256"' in rep
    stale = tmp_path / "stale.json"
    stale.write_text(rep.replace('"sha256": "', '"sha256": "0'))
    assert "run make misra-generated" in str(ev.check_generated_report(tmp_path, stale))
