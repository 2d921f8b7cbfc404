"""A campaign folder counts every run once: one writer at a time, a part whose rows are not runs of
the campaign (a stray copy, a run out of range, another controller, a damaged column) set aside, a
full disk named, runs that raised counted apart, a sequential campaign stopped near its verdict and
extended; the workers end with their campaign."""

from __future__ import annotations

import dataclasses
import errno
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
import uuid
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from runtime.campaign import engine, runner
from runtime.campaign import spec as cs
from runtime.campaign.statistics import clopper_pearson, sequential_verdict
from runtime.cli.main import main
from runtime.errors import InputError
from tests.runtime.campaign.test_campaign import SMALL, _same, _table_of

ROOT = Path(__file__).resolve().parents[3]


def _spec(tmp_path: Path, sampler: str = "random", runs: int = 4, controllers: tuple[str, ...] = ("neso",)
          ) -> cs.CampaignSpec:
    p = tmp_path / f"store_{sampler}.toml"
    p.write_text(SMALL.replace("{sampler}", sampler))
    return dataclasses.replace(runner.load(p), runs=runs, controllers=controllers)


def _rows(out: Path) -> list[tuple[str, int]]:
    t = pq.read_table(out / engine.TABLE, columns=["controller", "run"])
    return list(zip(t.column("controller").to_pylist(), t.column("run").to_pylist()))


def test_a_folder_another_running_campaign_holds_is_refused_and_a_killed_one_leaves_no_lock(tmp_path: Path) -> None:
    spec = _spec(tmp_path)
    out = tmp_path / "c"
    out.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", textwrap.dedent(f"""
        import sys, time
        from pathlib import Path
        from runtime.campaign import engine
        with engine.folder_lock(Path({str(out)!r}), "campaign"):
            print("held", flush=True)
            time.sleep(60)
        """)], cwd=ROOT, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "held"
        with pytest.raises(engine.FolderBusyError, match=f"--out {out} is being written by another command"):
            engine.run_campaign(spec, out, workers=1)
        assert not any(out.iterdir())  # nothing written
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()
        assert holder.stdout is not None
        holder.stdout.close()
    engine.run_campaign(spec, out, workers=1)
    assert _rows(out) == [("neso", i) for i in range(4)]


def test_a_stray_copy_of_a_part_is_set_aside_and_the_table_is_the_campaign_s(tmp_path: Path) -> None:
    spec = _spec(tmp_path)
    want = _table_of(engine.run_campaign(spec, tmp_path / "ref", workers=1))
    out = tmp_path / "c"
    engine.run_campaign(spec, out, workers=1)
    part = out / engine.PARTS / "neso-0000002-0000003.parquet"
    copy = part.with_name("neso-0000002-0000003 (copy).parquet")
    shutil.copy(part, copy)
    with pytest.warns(engine.RecoveredPartWarning, match=r"\(copy\)\.parquet: its run neso 2 is also in "
                                                           r"neso-0000002-0000003\.parquet \(a run counts once\)"):
        got = _table_of(engine.run_campaign(spec, out, workers=1))
    assert _same(got, want) and _rows(out) == [("neso", i) for i in range(4)]
    assert part.exists() and copy.with_name(copy.name + ".bad").exists()  # kept, never deleted
    assert json.loads((out / engine.PROGRESS).read_text())["controllers"]["neso"]["runs"] == 4


def _rewrite(path: Path, change: Any) -> None:
    """The part at ``path`` with its table changed by ``change``, its metadata (identity) kept."""
    t = pq.read_table(path)
    pq.write_table(change(t).replace_schema_metadata(t.schema.metadata), path)


def _set(t: pa.Table, name: str, values: pa.Array) -> pa.Table:
    return t.set_column(t.column_names.index(name), name, values)


DAMAGE = {
    "run outside the campaign": (lambda t: _set(t, "run", pa.array([2, 4])), "run 4 is outside 0..3"),
    "negative run": (lambda t: _set(t, "run", pa.array([-1, 3])), "run -1 is outside 0..3"),
    "another controller": (lambda t: _set(t, "controller", pa.array(["pid", "pid"])),
                           "a run of controller 'pid', which the spec does not fly"),
    "no passed column": (lambda t: t.drop_columns(["passed"]), "no column 'passed'"),
    "a null passed": (lambda t: _set(t, "passed", pa.array([True, None])),
                      "its column 'passed' has 1 null value"),
    "passed as text": (lambda t: _set(t, "passed", pa.array(["yes", "no"])),
                       "its column 'passed' holds string, not booleans"),
    "a run twice": (lambda t: _set(t, "run", pa.array([2, 2])), "it holds a run twice"),
    "no status column": (lambda t: t.drop_columns(["status"]), "no column 'status'"),
    "a null status": (lambda t: _set(t, "status", pa.array(["ok", None], pa.string())),
                      "its column 'status' has 1 null value"),
    "status as numbers": (lambda t: _set(t, "status", pa.array([0, 1])),
                          "its column 'status' holds int64, not strings"),
    "no robustness column": (lambda t: t.drop_columns(["robustness"]), "no column 'robustness'"),
    "no criterion column": (lambda t: t.drop_columns(["pass_no_departure"]), "no column 'pass_no_departure'"),
    "no dispersion column": (lambda t: t.drop_columns(["plant.control_scale_z"]),
                             "no column 'plant.control_scale_z'"),
}


@pytest.mark.parametrize("damage", list(DAMAGE))
def test_a_part_whose_rows_are_not_runs_of_the_campaign_is_set_aside_and_flown_again(tmp_path: Path,
                                                                                      damage: str) -> None:
    spec = _spec(tmp_path)
    want = _table_of(engine.run_campaign(spec, tmp_path / "ref", workers=1))
    out = tmp_path / "c"
    engine.run_campaign(spec, out, workers=1)
    part = out / engine.PARTS / "neso-0000002-0000003.parquet"
    change, reason = DAMAGE[damage]
    _rewrite(part, change)
    with pytest.warns(engine.RecoveredPartWarning, match=re_escape(f"{part.name}: {reason}")):
        got = _table_of(engine.run_campaign(spec, out, workers=1))
    assert _same(got, want)
    assert part.with_name(part.name + ".bad").exists() and part.exists()  # set aside, then flown again


def re_escape(s: str) -> str:
    import re

    return re.escape(s)


def test_a_full_disk_is_named_the_parts_kept_and_the_same_command_resumes(tmp_path: Path,
                                                                          monkeypatch: pytest.MonkeyPatch,
                                                                          capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "full.toml"
    p.write_text(SMALL.replace("{sampler}", "random").replace('controllers = ["neso", "backstepping"]',
                                                              'controllers = ["neso"]').replace("runs = 6", "runs = 4"))
    want = _table_of(engine.run_campaign(runner.load(p), tmp_path / "ref", workers=1))
    real, calls = pq.write_table, {"n": 0}

    def third_fails(table: pa.Table, where: Any, **kw: Any) -> None:
        calls["n"] += 1
        if calls["n"] == 3:  # the second part's signals: the first part is whole by then
            Path(where).write_bytes(b"PAR1")  # a partial write, left for the engine to clear
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real(table, where, **kw)

    monkeypatch.setattr(pq, "write_table", third_fails)
    out = tmp_path / "c"
    assert main(["campaign", str(p), "--workers", "1", "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    where = out / engine.SERIES / "neso-0000002-0000003.parquet"
    assert len(err) == 1 and err[0].startswith(f"error: cannot write {where}: No space left on device; the parts "
                                                "written so far are kept")
    assert "run the same command again to resume" in err[0]
    assert sorted(f.name for f in (out / engine.PARTS).iterdir()) == ["neso-0000000-0000001.parquet"]
    assert not list(out.rglob("*.tmp"))
    monkeypatch.setattr(pq, "write_table", real)
    assert main(["campaign", str(p), "--workers", "1", "--out", str(out), "--json"]) == 0
    assert _same(_table_of(pq.read_table(out / engine.TABLE)), want)


def test_runs_that_raised_are_counted_apart_from_the_rate(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec = _spec(tmp_path, runs=6)
    real = runner.fly_summary
    raised = {1, 4}

    def some_raise(sc: Any, *args: Any, **kw: Any) -> Any:
        if int(sc.name.rsplit("-", 1)[1]) in raised:
            raise RuntimeError("injected")
        return real(sc, *args, **kw)

    monkeypatch.setattr(runner, "fly_summary", some_raise)
    out = tmp_path / "c"
    table = engine.run_campaign(spec, out, workers=1)
    status = table.column("status").to_pylist()
    assert [i for i, s in enumerate(status) if s.startswith("error:")] == sorted(raised)
    passed = [p for p, s in zip(table.column("passed").to_pylist(), status) if not s.startswith("error:")]
    prog = json.loads((out / engine.PROGRESS).read_text())
    neso = prog["controllers"]["neso"]
    assert neso["errors"] == len(raised) and neso["runs"] == len(passed) and neso["passed"] == sum(passed)
    assert neso["clopper_pearson"] == list(clopper_pearson(sum(passed), len(passed), 0.90))
    assert prog["runs_done"] == 6
    seq = engine.Sequential(spec, 0.5, [("neso", None)] * 3 + [("neso", True)] * 2)
    assert seq.counts["neso"] == [2, 2] and seq.errors["neso"] == 3
    tally = engine.Tally(spec, {("neso", i): ok for i, ok in enumerate([None, True, False])}, 6)
    assert tally.state()["controllers"]["neso"]["runs"] == 2 and "1 raised" in tally.line()


def _needed(table: pa.Table, ctrl: str, p: float) -> int:
    """The runs after which the controller's verdict falls, from its rows in run order (errors apart)."""
    rows = sorted((r["run"], r["passed"], r["status"]) for r in table.to_pylist() if r["controller"] == ctrl)
    k = n = 0
    for _, ok, status in rows:
        if status.startswith("error:"):
            continue
        k, n = k + int(ok), n + 1
        if sequential_verdict(k, n, p) is not None:
            return n
    raise AssertionError(f"{ctrl} undecided")


@pytest.mark.parametrize("workers", [1, 2])
def test_a_sequential_campaign_stops_within_a_batch_per_worker_of_its_verdict(tmp_path: Path, workers: int) -> None:
    spec = _spec(tmp_path, runs=200, controllers=("neso", "backstepping"))
    out = tmp_path / "s"
    table = engine.run_campaign(spec, out, workers=workers, until_bound=0.5)
    prog = json.loads((out / engine.PROGRESS).read_text())
    for ctrl in spec.controllers:
        flown = sum(1 for c in table.column("controller").to_pylist() if c == ctrl)
        batch_end = math.ceil(_needed(table, ctrl, 0.5) / spec.batch_size) * spec.batch_size
        assert flown <= batch_end + workers * spec.batch_size, (ctrl, flown, batch_end)
    assert prog["eta_s"] is None and prog["stopped"] is True  # stopped: no time left to tell


def test_an_undecided_sequential_campaign_of_a_random_sampler_is_extended_by_more_runs(tmp_path: Path) -> None:
    small, more = _spec(tmp_path, runs=6), _spec(tmp_path, runs=30)
    out = tmp_path / "s"
    first = _table_of(engine.run_campaign(small, out, workers=1, until_bound=0.9))
    assert sequential_verdict(sum(bool(v) for v in first["passed"]), 6, 0.9) is None  # undecided at 6
    assert json.loads((out / engine.PROGRESS).read_text())["eta_s"] is None
    got = engine.run_campaign(more, out, workers=1, until_bound=0.9)
    assert _needed(got, "neso", 0.9) <= got.num_rows < 30  # decided, then stopped
    head = _table_of(got.slice(0, 6))
    assert _same(head, first)  # the first runs kept, not flown again
    fresh = engine.run_campaign(more, tmp_path / "fresh", workers=1, until_bound=0.9)
    assert _same(_table_of(got), _table_of(fresh))  # an extended campaign is the campaign of more runs
    assert json.loads((out / engine.MANIFEST).read_text())["runs"] == 30


def test_a_folder_whose_parts_do_not_carry_their_runs_is_extended_by_its_manifest_s(tmp_path: Path) -> None:
    out = tmp_path / "c"
    engine.run_campaign(_spec(tmp_path, "sobol", runs=4), out, workers=1)
    for p in (out / engine.PARTS).glob("*.parquet"):  # parts as written before they carried the runs
        t = pq.read_table(p)
        pq.write_table(t.replace_schema_metadata({k: v for k, v in t.schema.metadata.items() if k != b"hgv.runs"}), p)
    got = engine.run_campaign(_spec(tmp_path, "sobol", runs=8), out, workers=1)
    want = engine.run_campaign(_spec(tmp_path, "sobol", runs=8), tmp_path / "fresh", workers=1)
    assert _same(_table_of(got), _table_of(want))


def test_a_campaign_whose_samples_change_with_the_runs_is_not_extended_and_fewer_runs_are_refused(
        tmp_path: Path) -> None:
    out = tmp_path / "c"
    engine.run_campaign(_spec(tmp_path, "lhs", runs=4), out, workers=1)
    before = {p.name: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    with pytest.raises(InputError, match=r"--runs 8: --out .* holds this campaign at 4 runs per controller, and the "
                                         r"'lhs' sampler's samples change with the number of runs .* cannot be "
                                         r"extended: fly --runs 8 into another folder"):
        engine.run_campaign(_spec(tmp_path, "lhs", runs=8), out, workers=1)
    out2 = tmp_path / "r"
    engine.run_campaign(_spec(tmp_path, runs=4), out2, workers=1)
    with pytest.raises(InputError, match=r"--runs 2: --out .* holds this campaign at 4 runs per controller .*, more "
                                         r"than --runs: pass --runs 4 \(or more\)"):
        engine.run_campaign(_spec(tmp_path, runs=2), out2, workers=1)
    assert {p.name: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before  # nothing written


def test_worst_case_refuses_a_campaign_that_is_not_a_table_of_this_spec(tmp_path: Path,
                                                                        capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "wc.toml"
    p.write_text(SMALL.replace("{sampler}", "random").replace("runs = 6", "runs = 2"))
    junk = tmp_path / "junk.parquet"
    junk.write_text("not parquet")
    out = tmp_path / "w"
    assert main(["worst-case", str(p), "--budget", "10", "--campaign", str(junk), "--out", str(out)]) == 2
    assert f"--campaign {junk}: {junk} is not a readable Parquet table" in capsys.readouterr().err
    assert not out.exists()  # nothing left behind
    assert main(["campaign", str(p), "--workers", "1", "--seed", "5", "--out", str(tmp_path / "other"), "--json"]) == 0
    capsys.readouterr()
    for given in (tmp_path / "other", tmp_path / "other" / engine.TABLE):
        assert main(["worst-case", str(p), "--budget", "10", "--campaign", str(given), "--out", str(out)]) == 2
        assert f"--campaign {given} holds another campaign" in capsys.readouterr().err
        assert not out.exists()


def _marked(mark: str) -> list[int]:
    """The processes whose environment holds ``mark`` (a zombie's is unreadable: it has ended)."""
    pids = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                if mark.encode() in (d / "environ").read_bytes():
                    pids.append(int(d.name))
            except OSError:
                continue
    return pids


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_killed_campaign_leaves_no_worker_process(tmp_path: Path) -> None:
    mark = f"HGV_TEST_MARK={uuid.uuid4().hex}"
    script = textwrap.dedent(f"""
        import dataclasses
        from pathlib import Path
        from runtime.campaign import engine, runner
        if __name__ == "__main__":
            spec = dataclasses.replace(runner.load("standard"), runs=5000, controllers=("neso",))
            engine.run_campaign(spec, Path({str(tmp_path / "c")!r}), workers=2)
        """)
    (tmp_path / "campaign.py").write_text(script)
    env = {**os.environ, "PYTHONPATH": str(ROOT), mark.split("=")[0]: mark.split("=")[1]}
    p = subprocess.Popen([sys.executable, str(tmp_path / "campaign.py")], cwd=tmp_path, env=env)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not list((tmp_path / "c" / engine.PARTS).glob("*.parquet")):
            time.sleep(0.1)  # the workers fly: a part is written
        others = [q for q in _marked(mark) if q != p.pid]
        assert len(others) >= 3, others  # the fork server and its two workers (and the resource tracker)
    finally:
        p.send_signal(signal.SIGKILL)
        p.wait()
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and _marked(mark):
        time.sleep(0.1)
    assert _marked(mark) == []


GUARDLESS = """
import runtime
try:
    runtime.{call}
except runtime.WorkerStartError as exc:
    print("REFUSED:", exc)
"""


@pytest.mark.parametrize("call", ['worst_case("standard", budget=10, workers=2, out="w")',
                                  'envelope(altitude="30000:40000:2", speed="3000:4000:2", workers=2)',
                                  'tune("standard", candidates=2, runs=2, workers=2)',
                                  'rare_event("standard", per_level=100, repeats=1, workers=2)'])
def test_a_script_without_a_main_guard_is_told_so_by_a_search_quietly(tmp_path: Path, call: str) -> None:
    script = tmp_path / "unguarded.py"
    script.write_text(GUARDLESS.format(call=call))
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    p = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300,
                       env=env)
    assert "REFUSED:" in p.stdout and 'if __name__ == "__main__":' in p.stdout, (p.stdout, p.stderr)
    assert "Traceback" not in p.stderr, p.stderr  # the workers end quietly
    assert not (tmp_path / "w").exists()  # the folder the call made is removed again


def test_a_script_from_standard_input_is_told_to_be_saved_to_a_file(tmp_path: Path) -> None:
    script = 'if __name__ == "__main__":\n' + textwrap.indent(GUARDLESS.format(
        call='run_campaign("standard", runs=2, workers=2)'), "    ")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    p = subprocess.run([sys.executable, "-"], input=script, cwd=tmp_path, capture_output=True, text=True,
                       timeout=300, env=env)
    assert "REFUSED:" in p.stdout and "read from standard input" in p.stdout, (p.stdout, p.stderr)
    assert "save the script to a file" in p.stdout and "workers=1" in p.stdout
    assert "Traceback" not in p.stderr, p.stderr


# the report's correlations of a column that is constant over these few runs warn (report.py's own)
@pytest.mark.filterwarnings("ignore::scipy.stats.ConstantInputWarning")
def test_the_command_s_verdict_counts_runs_that_raised_apart(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "seq.toml"
    text = SMALL.replace("{sampler}", "random").replace("runs = 6", "runs = 40")
    p.write_text(text.replace('controllers = ["neso", "backstepping"]', 'controllers = ["neso"]'))
    real = runner.fly_summary

    def odd_raise(sc: Any, *args: Any, **kw: Any) -> Any:
        if int(sc.name.rsplit("-", 1)[1]) % 2:
            raise RuntimeError("injected")
        return real(sc, *args, **kw)

    monkeypatch.setattr(runner, "fly_summary", odd_raise)
    out = tmp_path / "s"
    assert main(["campaign", str(p), "--until-bound", "0.5", "--workers", "1", "--out", str(out), "--json"]) == 1
    ub = json.loads(capsys.readouterr().out)["controllers"]["neso"]["until_bound"]  # exit 1: runs raised
    table = pq.read_table(out / engine.TABLE)
    # every other run raised and every flown one passed: "met" on the flown ones alone (with the
    # raised ones as failures the rate is a half, and the lower bound stays below 0.5)
    assert ub["errors"] == table.num_rows // 2 and ub["runs"] == table.num_rows - ub["errors"]
    assert ub["verdict"] == "met" == sequential_verdict(ub["runs"], ub["runs"], 0.5)
