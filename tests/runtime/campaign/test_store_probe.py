"""What a hostile probe of the campaign folder found: a part named for other runs, a part set aside
twice, exports of an earlier run left standing, and a stopped campaign's progress."""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import pyarrow as pa
import pytest

from runtime.campaign import engine, report
from tests.runtime.campaign.test_campaign import _same, _table_of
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
