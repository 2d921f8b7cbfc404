"""Scenario exports (``runtime.sim.scenario.write_files``): whole or not at all, never a mix of two."""

from __future__ import annotations

import errno
import os
from pathlib import Path
from typing import Any

import pytest

from runtime.atomic_files import NotWritten
from runtime.sim import scenario as scn


def _docs(n: int, duration: float) -> dict[str, dict[str, Any]]:
    doc = scn.to_document(scn.load("nominal"))
    return {f"failure-{i:02d}": {**doc, "duration_s": duration + i} for i in range(n)}


def test_an_export_replaces_the_earlier_one_whole(tmp_path: Path) -> None:
    folder = tmp_path / "failures"
    scn.write_files(folder, _docs(6, 10.0))
    written = scn.write_files(folder, _docs(3, 20.0))
    assert sorted(p.name for p in folder.iterdir()) == [p.name for p in written] == [
        "failure-00.toml", "failure-01.toml", "failure-02.toml"]
    assert [scn.load(p).duration for p in written] == [20.0, 21.0, 22.0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["failures"]


def test_a_full_disk_mid_export_leaves_the_earlier_export_as_it_was(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    folder = tmp_path / "failures"
    scn.write_files(folder, _docs(6, 10.0))
    before = {p.name: p.read_text() for p in folder.iterdir()}
    real = Path.write_text

    def full(self: Path, text: str, *args: Any, **kw: Any) -> int:
        if self.name == "failure-02.toml":
            real(self, text[:10], *args, **kw)  # a partial write, then the disk is full
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(self, text, *args, **kw)

    monkeypatch.setattr(Path, "write_text", full)
    with pytest.raises(NotWritten) as err:
        scn.write_files(folder, _docs(4, 20.0))
    assert err.value.path == folder / "failure-02.toml"
    assert {p.name: p.read_text() for p in folder.iterdir()} == before  # not a mix of the two exports
    assert sorted(p.name for p in tmp_path.iterdir()) == ["failures"]  # no staging folder left
