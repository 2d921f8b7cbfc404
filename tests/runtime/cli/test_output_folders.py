"""One command's results per folder: a folder that holds another command's results is refused by
name (its files would be replaced in part), by the command line and by the Python API alike; the
same command may write into its folder again (a campaign resumes there)."""

from __future__ import annotations

from pathlib import Path

import pytest

import runtime
from runtime.cli.main import main
from runtime.errors import InputError
from runtime.result_folders import OWNER_FILE

SHORT = ["--set", "duration_s=1"]


def test_a_folder_of_another_command_s_results_is_refused_and_kept(tmp_path: Path,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "x"
    assert main(["run", "--scenario", "nominal", "--out", str(out), *SHORT]) == 0
    assert (out / OWNER_FILE).read_text() == "run\n"
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    capsys.readouterr()
    assert main(["margins", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"error: --out '{out}' holds the results of `run`, which `margins` would overwrite in part: "
                   "give `margins` a folder of its own")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # nothing written, nothing lost
    assert main(["run", "--scenario", "nominal", "--out", str(out), *SHORT]) == 0  # the same command again


def test_the_api_keeps_the_same_rule_and_names_its_argument(tmp_path: Path) -> None:
    out = tmp_path / "y"
    runtime.fly("nominal", overrides={"duration_s": 1.0}).save(out)
    with pytest.raises(InputError, match=r"out '.*y' holds the results of `run`, which `envelope` would"):
        runtime.envelope(altitude="50000:50000:1", speed="5000:5000:1", workers=1, out=out)
    with pytest.raises(InputError, match="report '.*y' holds the results of `run`, which `verify` would"):
        runtime.verify(beta1=30.0, beta2=50.0, a=0.75, delta=1.5e-4, simulate=False, report=out)


def test_a_campaign_folder_is_the_command_line_s_and_the_api_s(tmp_path: Path) -> None:
    out = tmp_path / "c"
    assert main(["campaign", "standard", "--runs", "2", "--workers", "1", "--out", str(out), *SHORT]) == 0
    c = runtime.run_campaign("standard", runs=2, workers=1, out=out, overrides={"duration_s": 1.0})  # resumed: flown
    assert len(c.table) == 4 and (out / OWNER_FILE).read_text() == "campaign\n"
    with pytest.raises(InputError, match="holds the results of `campaign`, which `run` would"):
        runtime.fly("nominal", overrides={"duration_s": 1.0}).save(out)


def test_a_refused_command_leaves_no_owner_behind(tmp_path: Path) -> None:
    out = tmp_path / "z"
    assert main(["run", "--scenario", "nominal", "--out", str(out), "--set", "duration_s=-1"]) == 2
    assert not out.exists()


def test_a_folder_is_claimed_when_the_command_starts(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A command still running holds its folder: a second one is refused (a claim made and not released)."""
    from runtime import result_folders

    out = tmp_path / "w"
    out.mkdir()
    held = result_folders.claim("--out", out, "run")
    assert (out / OWNER_FILE).read_text() == "run\n"
    assert main(["plant", "--out", str(out), "--duration", "1"]) == 2
    assert "holds the results of `run`, which `plant` would" in capsys.readouterr().err
    result_folders.release(held)  # it ended having written nothing: its name goes
    assert not (out / OWNER_FILE).exists()


def test_a_command_that_fails_having_written_nothing_leaves_no_claim(tmp_path: Path,
                                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    import sys

    out = tmp_path / "u"
    out.mkdir()
    monkeypatch.setitem(sys.modules, "jsbsim", None)  # JSBSim missing: the command fails before it writes
    assert main(["jsbsim-agreement", "--out", str(out), "--case", "doublet-elevator"]) == 1
    assert list(out.iterdir()) == []


def test_a_folder_of_files_that_name_no_command_is_refused_and_kept(tmp_path: Path,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "mine"
    out.mkdir()
    (out / "metrics.json").write_text("{\"my\": 1}")  # the user's own file of a name a run writes
    assert main(["run", "--scenario", "nominal", "--out", str(out), *SHORT]) == 2
    assert "holds files that are not a command's results (metrics.json)" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["metrics.json"]
    assert (out / "metrics.json").read_text() == "{\"my\": 1}"
    with pytest.raises(InputError, match="out '.*' holds files that are not a command's results"):
        runtime.run_campaign("standard", runs=2, workers=1, out=out, overrides={"duration_s": 1.0})
    assert sorted(p.name for p in out.iterdir()) == ["metrics.json"]


def test_odd_owner_files_and_nested_folders(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import os

    d = tmp_path / "d"
    (d / OWNER_FILE).mkdir(parents=True)  # not a file: neither read nor replaced
    assert main(["run", "--scenario", "nominal", "--out", str(d), *SHORT]) == 2
    assert f"holds a {OWNER_FILE} that is not a regular file" in capsys.readouterr().err
    f = tmp_path / "f"
    f.mkdir()
    os.mkfifo(f / OWNER_FILE)  # a pipe would block a reader: refused without reading it
    assert main(["run", "--scenario", "nominal", "--out", str(f), *SHORT]) == 2
    capsys.readouterr()
    g = tmp_path / "g"
    g.mkdir()
    (g / OWNER_FILE).write_bytes(b"\x1b[31mred\nlines" * 100000)  # not a command's name: no owner, replaced
    assert main(["run", "--scenario", "nominal", "--out", str(g), *SHORT]) == 0
    assert (g / OWNER_FILE).read_text() == "run\n"
    assert main(["plant", "--out", str(g / "inner"), "--duration", "1"]) == 2  # inside run's folder
    err = capsys.readouterr().err
    assert f"lies inside '{g}', which holds the results of `run`" in err and len(err) < 400


def test_a_folder_another_writer_holds_is_refused_by_every_command(tmp_path: Path,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    import threading

    from runtime import result_folders

    out = tmp_path / "r"
    out.mkdir()
    held, done = threading.Event(), threading.Event()

    def writer() -> None:  # another writer of the folder (a thread stands for a second process)
        with result_folders.folder_lock(out, "run"):
            held.set()
            done.wait(30)

    t = threading.Thread(target=writer)
    t.start()
    try:
        assert held.wait(30)
        assert main(["run", "--scenario", "nominal", "--out", str(out), *SHORT]) == 2
        assert f"--out {out} is being written by another command" in capsys.readouterr().err
        with pytest.raises(InputError, match="being written by another command.*give `margins`"):
            runtime.margins(out=out)
        assert list(out.iterdir()) == []  # neither wrote, nor kept a claim
    finally:
        done.set()
        t.join()
    assert main(["run", "--scenario", "nominal", "--out", str(out), *SHORT]) == 0  # free again
