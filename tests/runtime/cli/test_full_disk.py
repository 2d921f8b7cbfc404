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
    (["margins", "--altitude", "50000:50000:1", "--speed", "5000:5000:1"], "margins.md"),
    (["realisation", "--period", "0.02"], "realisation.json"),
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


class _FullAfter:
    """A text file whose disk fills after its first few characters (what a full disk gives ``write``)."""

    def __init__(self, fh: Any) -> None:
        self.fh = fh

    def write(self, text: str) -> int:
        self.fh.write(text[:10])
        self.fh.flush()
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    def __enter__(self) -> _FullAfter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.fh.close()


#: Commands that write a CSV table with the csv module, each with the table the full disk hits.
CSV_COMMANDS = [
    (["run", "--scenario", "nominal"], "timeseries.csv"),
    (["plant", "--duration", "2"], "timeseries.csv"),
    (["tune", "standard", "--runs", "2", "--candidates", "2", "--workers", "1"], "candidates.csv"),
    (["envelope", "--altitude", "33000:33000:1", "--speed", "4000:4000:1"], "envelope.csv"),
    (["margins", "--altitude", "50000:50000:1", "--speed", "5000:5000:1"], "margins.csv"),
]


@pytest.mark.parametrize(("argv", "fails"), CSV_COMMANDS, ids=[c[0][0] for c in CSV_COMMANDS])
def test_a_full_disk_while_a_csv_table_is_written_is_one_line_naming_it(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], argv: list[str],
        fails: str) -> None:
    real = Path.open

    def full(self: Path, mode: str = "r", *args: Any, **kw: Any) -> Any:
        fh = real(self, mode, *args, **kw)
        if "w" in mode and (self.name == fails or self.name.startswith(fails + ".")):
            return _FullAfter(fh)
        return fh

    monkeypatch.setattr(Path, "open", full)
    out = tmp_path / "o"
    assert main(argv + ["--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err and err[-1].startswith(f"error: cannot write {out / fails}: No space left on device; "), err
    assert not (out / fails).exists() and not list(out.rglob("*.tmp"))  # never a truncated table


def test_a_full_disk_while_a_figure_is_written_is_one_line_naming_it(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    from matplotlib.figure import Figure

    def full(self: Figure, fname: Any, *args: Any, **kw: Any) -> None:
        Path(fname).write_bytes(b"\x89PNG\r\n")  # the first bytes, then the disk is full
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(Figure, "savefig", full)
    out = tmp_path / "o"
    assert main(["run", "--scenario", "nominal", "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: cannot write {out / 'fig05_command.png'}: No space left "), err
    assert not list(out.glob("*.png")) and not list(out.rglob("*.tmp"))
