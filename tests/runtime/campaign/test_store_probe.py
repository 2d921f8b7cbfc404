"""What a hostile probe of the campaign folder found: a part named for other runs, a part set aside
twice, exports of an earlier run left standing, a stopped campaign's progress, a second writer
between the runs and the report, a stray part of a larger campaign, a full disk while the report is
written, and a killed writer's temporary files."""

from __future__ import annotations

import dataclasses
import errno
import json
import os
import shutil
import sys
import threading
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from runtime.campaign import engine, report
from runtime.cli.main import main
from runtime.errors import InputError
from runtime.result_folders import OWNER_FILE
from tests.runtime.campaign.test_campaign import SMALL, _same, _table_of
from tests.runtime.campaign.test_store import _rewrite, _rows, _set, _spec


def test_a_part_named_for_other_runs_is_set_aside_and_no_run_is_lost(tmp_path: Path) -> None:
    spec = _spec(tmp_path, controllers=("neso", "backstepping"))
    want = _table_of(engine.run_campaign(spec, tmp_path / "ref", workers=1))
    out = tmp_path / "c"
    shutil.copytree(tmp_path / "ref", out)
    (out / engine.TABLE).unlink()
    parts = out / engine.PARTS
    (parts / "backstepping-0000002-0000003.parquet").unlink()
    (parts / "neso-0000002-0000003.parquet").rename(parts / "backstepping-0000002-0000003.parquet")
    with pytest.warns(engine.RecoveredPartWarning, match="its name says other runs than it holds "
                                                         r"\(neso-0000002-0000003\)"):
        got = _table_of(engine.run_campaign(spec, out, workers=1))
    assert _same(got, want) and len(_rows(out)) == 8


def test_a_part_set_aside_twice_under_one_name_keeps_both(tmp_path: Path) -> None:
    spec = _spec(tmp_path)
    out = tmp_path / "c"
    engine.run_campaign(spec, out, workers=1)
    part = out / engine.PARTS / "neso-0000000-0000001.parquet"
    bads = []
    for _ in range(2):
        _rewrite(part, lambda t: _set(t, "passed", pa.array([None] * t.num_rows, pa.bool_())))
        bads.append(part.read_bytes())
        with pytest.warns(engine.RecoveredPartWarning):
            engine.run_campaign(spec, out, workers=1)
    kept = sorted(p.name for p in part.parent.glob(part.name + ".bad*"))
    assert kept == [part.name + ".bad", part.name + ".bad.1"]
    assert [(part.parent / k).read_bytes() for k in kept] == bads


def test_the_worst_runs_are_those_of_the_table_as_it_is(tmp_path: Path) -> None:
    spec = _spec(tmp_path, runs=8)
    out = tmp_path / "c"
    table = engine.run_campaign(spec, out, workers=1)
    stale = out / "worst" / "neso-999999.toml"
    stale.parent.mkdir()
    stale.write_text("name = 'an earlier export'\n")
    paths = report.export_worst(spec, table, out)
    assert sorted((out / "worst").glob("*.toml")) == sorted(paths) and len(paths) == 5


def test_a_campaign_stopped_by_ctrl_c_says_so_in_its_progress(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec = dataclasses.replace(_spec(tmp_path, runs=8), batch_size=2)
    calls = {"n": 0}
    real = engine._write_part

    def interrupted(*args: object, **kw: object) -> None:
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt
        real(*args, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(engine, "_write_part", interrupted)
    with pytest.raises(KeyboardInterrupt):
        engine.run_campaign(spec, tmp_path / "c", workers=1)
    state = json.loads((tmp_path / "c" / engine.PROGRESS).read_text())
    assert state["stopped"] is True and state["eta_s"] is None and state["runs_done"] < 8


def _held(folder: Path) -> bool:
    """Whether some holder has the folder's lock: a second open of the folder cannot take it (flock
    is per open file description, so this process's own hold counts too)."""
    import fcntl

    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    finally:
        os.close(fd)
    return False


def _spec_file(tmp_path: Path, runs: int = 4) -> Path:
    p = tmp_path / "one.toml"
    p.write_text(SMALL.replace("{sampler}", "random").replace('controllers = ["neso", "backstepping"]',
                                                              'controllers = ["neso"]').replace("runs = 6",
                                                                                                f"runs = {runs}"))
    return p


@pytest.mark.skipif(sys.platform == "win32", reason="no flock")
def test_the_folder_is_held_while_the_report_is_written(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    import runtime

    p = _spec_file(tmp_path)
    real, seen = report.write_report, []

    def watched(spec: Any, table: pa.Table, out: Path, *levels: float) -> Path:
        seen.append(_held(out))
        path = real(spec, table, out, *levels)
        seen.append(_held(out))
        return path

    monkeypatch.setattr(report, "write_report", watched)
    out = tmp_path / "c"
    assert main(["campaign", str(p), "--workers", "1", "--out", str(out), "--json"]) == 0
    capsys.readouterr()
    assert seen == [True, True] and not _held(out) and (out / "report.md").exists()
    runtime.run_campaign(str(p), workers=1, out=tmp_path / "api")  # the API's too
    assert seen[2:] == [True, True] and not _held(tmp_path / "api")


@pytest.mark.skipif(sys.platform == "win32", reason="no flock")
def test_the_folder_lock_is_reentrant_in_its_thread_and_refused_to_another(tmp_path: Path) -> None:
    out = tmp_path / "c"
    out.mkdir()
    refused: list[Exception] = []

    def other() -> None:
        try:
            with engine.folder_lock(out, "campaign"):
                pass
        except engine.FolderBusyError as exc:
            refused.append(exc)

    with engine.folder_lock(out, "campaign"):
        with engine.folder_lock(out, "campaign"):
            assert _held(out)
        assert _held(out)  # the inner hold's end leaves the outer one
        t = threading.Thread(target=other)
        t.start()
        t.join()
    assert len(refused) == 1 and "is being written by another command" in str(refused[0])
    assert not _held(out)
    with engine.folder_lock(out, "campaign"):  # taken again after it was released
        assert _held(out)


@pytest.mark.parametrize("sampler", ["lhs", "random"])
def test_a_stray_part_of_a_larger_campaign_is_set_aside_and_its_runs_flown_again(tmp_path: Path,
                                                                                 sampler: str) -> None:
    small, big = _spec(tmp_path, sampler, runs=4), _spec(tmp_path, sampler, runs=8)
    want = _table_of(engine.run_campaign(small, tmp_path / "ref", workers=1))
    engine.run_campaign(big, tmp_path / "big", workers=1)
    out = tmp_path / "c"
    engine.run_campaign(small, out, workers=1)
    parts, theirs = out / engine.PARTS, tmp_path / "big" / engine.PARTS
    # the larger campaign's part under this one's name (its runs in 0..3, another design for lhs),
    # and one of its runs outside 0..3
    shutil.copy(theirs / "neso-0000002-0000003.parquet", parts / "neso-0000002-0000003.parquet")
    shutil.copy(theirs / "neso-0000004-0000005.parquet", parts / "neso-0000004-0000005.parquet")
    with pytest.warns(engine.RecoveredPartWarning,
                      match="belongs to this spec's campaign at 8 runs per controller") as caught:
        got = _table_of(engine.run_campaign(small, out, workers=1))
    said = [str(w.message) for w in caught if issubclass(w.category, engine.RecoveredPartWarning)]
    assert len(said) == 2 and all(len(m.splitlines()) == 1 for m in said)
    assert _same(got, want) and _rows(out) == [("neso", i) for i in range(4)]
    assert sorted(p.name for p in parts.glob("*.bad")) == ["neso-0000002-0000003.parquet.bad",
                                                             "neso-0000004-0000005.parquet.bad"]
    # without a manifest the folder is this campaign's by its own parts: a stray is still set aside
    (out / engine.MANIFEST).unlink()
    shutil.copy(theirs / "neso-0000006-0000007.parquet", parts / "neso-0000006-0000007.parquet")
    with pytest.warns(engine.RecoveredPartWarning, match="neso-0000006-0000007.parquet: it belongs to this spec's "
                                                         "campaign at 8 runs per controller"):
        assert _same(_table_of(engine.run_campaign(small, out, workers=1)), want)
    # a folder of the larger campaign alone is that campaign: refused, with the runs to pass
    with pytest.raises(InputError, match=r"--runs 4: --out .* holds this campaign at 8 runs per controller"):
        engine.run_campaign(small, tmp_path / "big", workers=1)


def test_a_full_disk_while_the_report_is_written_is_one_line_and_the_table_is_kept(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    from matplotlib.figure import Figure

    p = _spec_file(tmp_path)
    real, calls = Figure.savefig, {"n": 0}

    def second_fails(fig: Figure, where: Any, **kw: Any) -> None:
        calls["n"] += 1
        if calls["n"] == 2:
            Path(where).write_bytes(b"\x89PNG")  # a partial write
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real(fig, where, **kw)

    monkeypatch.setattr(Figure, "savefig", second_fails)
    out = tmp_path / "c"
    assert main(["campaign", str(p), "--workers", "1", "--out", str(out), "--json"]) == 1
    cap = capsys.readouterr()
    err = cap.err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: cannot write {out}/campaign_envelopes_neso.png: No space "
                                               "left on device; the campaign's table and parts are kept"), err
    assert "Traceback" not in cap.err and cap.out == ""
    assert (out / engine.TABLE).exists() and (out / "campaign_histograms.png").exists()
    assert not (out / "campaign_envelopes_neso.png").exists() and not list(out.rglob("*.tmp"))
    monkeypatch.setattr(Figure, "savefig", real)
    assert main(["campaign", str(p), "--workers", "1", "--out", str(out), "--json"]) == 0
    assert (out / "campaign_envelopes_neso.png").exists() and (out / "report.md").exists()


def test_an_unwritable_summary_is_one_line_naming_it(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = _spec_file(tmp_path)
    out = tmp_path / "c"
    (out / "summary.json").mkdir(parents=True)  # a folder in the file's place: it cannot be replaced
    (out / OWNER_FILE).write_text("campaign\n")  # a campaign's folder (one of no command's is refused)
    assert main(["campaign", str(p), "--workers", "1", "--out", str(out), "--json"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: cannot write {out}/summary.json: "), err
    assert (out / engine.TABLE).exists() and not list(out.rglob("*.tmp"))


def test_a_killed_writer_s_temporary_files_are_removed_on_resume_and_no_other_file(tmp_path: Path) -> None:
    spec = _spec(tmp_path, runs=4)
    out = tmp_path / "c"
    engine.run_campaign(spec, out, workers=1)
    report.write_report(spec, pq.read_table(out / engine.TABLE), out)
    stale = [out / engine.PARTS / "neso-0000002-0000003.parquet.4242-0a1b2c3d.tmp",
             out / engine.SERIES / "neso-0000002-0000003.parquet.4242-0a1b2c3d.tmp",
             out / "progress.json.17-deadbeef.tmp", out / "campaign.parquet.9-00ff00ff.tmp",
             out / "report.md.3-12345678.tmp", out / "campaign_histograms.png.3-87654321.tmp",
             out / "campaign_histograms.svg.3-87654322.tmp", out / "campaign_theorem1.pdf.3-87654323.tmp",
             out / "worst" / "neso-000001.toml.3-abcdef01.tmp"]
    mine = [out / "notes.tmp", out / "data.csv.17-deadbeef.tmp", out / engine.PARTS / "mine.parquet.tmp",
            out / engine.PARTS / "neso-0000002-0000003.parquet.old.tmp", out / "worst" / "keep.toml.1-xyz.tmp"]
    for f in stale + mine:
        f.write_bytes(b"PAR1 partial")
    engine.run_campaign(spec, out, workers=1)
    assert [f for f in stale if f.exists()] == [] and all(f.read_bytes() == b"PAR1 partial" for f in mine)
