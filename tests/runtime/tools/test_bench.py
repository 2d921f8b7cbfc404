"""The benchmark's reading of another revision's build flags (runtime/tools/bench.py)."""

from __future__ import annotations

import subprocess
from typing import Any

import pytest

from runtime.tools import bench

SOURCE = '''
from pathlib import Path
ROOT = Path(__file__).resolve().parent
MATH_FLAGS = ("-fno-math-errno",)
CFLAGS = ("-std=c99", "-O2", *MATH_FLAGS, "-fPIC")
PROGRAM_FLAGS = tuple(f for f in CFLAGS if f != "-fPIC")
'''


def _git_show(source: str) -> Any:
    def run(cmd: list[str], **kw: Any) -> subprocess.CompletedProcess[str]:
        assert cmd[:2] == ["git", "show"] and cmd[2].endswith(":codegen/build.py")
        return subprocess.CompletedProcess(cmd, 0, source, "")
    return run


def test_revision_flags_are_the_constants_evaluated_in_order(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(subprocess, "run", _git_show(SOURCE))
    assert bench.revision_cflags("abc") == ("-std=c99", "-O2", "-fno-math-errno", "-fPIC")


def test_a_revision_without_a_flags_tuple_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(subprocess, "run", _git_show("CFLAGS = compute_flags()\n"))
    with pytest.raises(ValueError, match="no CFLAGS tuple"):
        bench.revision_cflags("abc")
