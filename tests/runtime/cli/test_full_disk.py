"""A full disk while a command writes its results: one line naming the file, exit status 1, no
traceback, and no half-written file (each file is written whole or not at all)."""

from __future__ import annotations

import errno
import os
from pathlib import Path
from typing import Any

import pytest

from runtime.cli.main import main

#: A command, its arguments (the output folder appended) and the file the full disk hits.
COMMANDS = [
    (["rate-sweep", "standard", "--param", "moment_scale=0.7", "--runs", "2", "--durations", "5", "--workers", "1"],
     "rate_sweep.md"),
    (["variants", "standard", "--scenario", "nominal", "--scenario", "cleared", "--runs", "2", "--workers", "1"],
     "variants.md"),
    (["envelope", "--altitude", "33000:33000:1", "--speed", "4000:4000:1"], "envelope.json"),
    (["margins"], "margins.md"),
    (["realisation"], "realisation.json"),
]


@pytest.mark.parametrize(("argv", "fails"), COMMANDS, ids=[c[0][0] for c in COMMANDS])
def test_a_full_disk_is_one_line_naming_the_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                  capsys: pytest.CaptureFixture[str], argv: list[str],
                                                  fails: str) -> None:
    real = Path.write_text

    def full(self: Path, text: str, *args: Any, **kw: Any) -> int:
        if self.name.startswith(fails + "."):  # the temporary file of that file
            real(self, text[:10], *args, **kw)  # a partial write, then the disk is full
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(self, text, *args, **kw)

    monkeypatch.setattr(Path, "write_text", full)
    out = tmp_path / "o"
    assert main(argv + ["--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: cannot write {out / fails}: No space left on device; "), err
    assert not (out / fails).exists() and not list(out.rglob("*.tmp"))
