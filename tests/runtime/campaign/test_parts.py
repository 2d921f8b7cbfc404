"""The campaign folder's Parquet parts: the signals' table built from arrays, and the table assembled
from parts in one read each when they agree, by the general path when they do not."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from runtime.campaign import engine
from runtime.campaign.runner import SERIES_KEY, part
from runtime.errors import InputError

IDENT = {"spec_sha256": "s" * 64, "model_sha256": "m" * 64}


def _row(ctrl: str, run: int, n: int = 5, series: bool = True) -> dict[str, Any]:
    rng = np.random.default_rng(run)
    row: dict[str, Any] = {"controller": ctrl, "run": run, "passed": bool(run % 2), "peak": float(rng.normal())}
    if series:
        sig = rng.normal(size=(2, n))
        sig[1, n // 2:] = math.nan  # a run that stopped early: NaN after its samples
        row[SERIES_KEY] = {"a_deg": sig[0], "b_deg": sig[1]}
    return row


def test_the_series_table_is_pyarrows_own_conversion_of_the_rows() -> None:
    rows = [_row("neso", 0), _row("neso", 1, n=3), _row("neso", 2, series=False), _row("neso", 3)]
    want = pa.Table.from_pylist([{"controller": r["controller"], "run": r["run"],
                                  **{k: v.tolist() for k, v in r[SERIES_KEY].items()}}
                                 for r in rows if SERIES_KEY in r])
    got = engine.series_table(part("neso", rows))
    assert got is not None and got.schema.equals(want.schema)
    assert got.column("run").to_pylist() == [0, 1, 3]
    for name in ("a_deg", "b_deg"):  # NaN compared as NaN
        for g, w in zip(got.column(name).to_pylist(), want.column(name).to_pylist()):
            np.testing.assert_array_equal(np.array(g), np.array(w))
    assert engine.series_table(part("neso", [_row("neso", 4, series=False)])) is None


def test_a_part_keeps_every_column_of_every_row_in_first_given_order() -> None:
    # a run that raised has no results: first in its task, its row must not drop the others' columns
    failed = {"controller": "neso", "run": 0, "passed": False, "status": "error: RuntimeError: x"}
    rows = [failed, _row("neso", 1), _row("neso", 2, series=False)]
    p = part("neso", rows)
    assert list(p.columns) == ["controller", "run", "passed", "status", "peak"]
    assert p.columns["peak"] == [None, rows[1]["peak"], rows[2]["peak"]]
    assert p.columns["status"] == ["error: RuntimeError: x", None, None]
    assert p.runs == [0, 1, 2] and p.passed == [False, True, False]
    assert list(p.signal_runs) == [1] and list(p.offsets) == [0, 5]
    np.testing.assert_array_equal(p.signals["a_deg"], rows[1][SERIES_KEY]["a_deg"])
    table = pa.table(p.columns)  # what the part's file holds
    assert table.column("peak").to_pylist() == p.columns["peak"]


def _folder(tmp_path: Path, parts: list[list[dict[str, Any]]]) -> Path:
    out = tmp_path / "c"
    (out / engine.PARTS).mkdir(parents=True)
    (out / engine.SERIES).mkdir()
    for rows in parts:
        engine._write_part(out, part(rows[0]["controller"], rows), IDENT)
    return out


def _expected(parts: list[list[dict[str, Any]]]) -> list[tuple[str, int, float]]:
    return sorted((r["controller"], r["run"], r["peak"]) for rows in parts for r in rows)


def _table_rows(t: pa.Table) -> list[tuple[str, int, float]]:
    return list(zip(t.column("controller").to_pylist(), t.column("run").to_pylist(), t.column("peak").to_pylist()))


def test_parts_in_order_are_streamed_in_row_groups(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(engine, "ROW_GROUP_ROWS", 3)
    parts = [[_row("backstepping", i) for i in (0, 1)], [_row("neso", i) for i in (0, 1)], [_row("neso", 2)]]
    out = _folder(tmp_path, parts)
    t = engine.assemble(out)
    assert _table_rows(t) == _expected(parts)
    meta = pq.ParquetFile(out / engine.TABLE).metadata  # 2 + 2 rows, then the last part's 1
    assert [meta.row_group(i).num_rows for i in range(meta.num_row_groups)] == [4, 1]
    assert t.schema.metadata is None  # the parts' identity stays in the parts


def test_parts_of_differing_schemas_or_out_of_order_take_the_general_path(tmp_path: Path) -> None:
    extra = [dict(_row("neso", 4), note="x")]  # a column only this part has
    parts = [[_row("neso", i) for i in (0, 1)], extra, [_row("neso", 2)]]  # names order 0-1, 2, 4
    t = engine.assemble(_folder(tmp_path / "schemas", parts))
    assert _table_rows(t) == _expected(parts)
    assert t.column("note").to_pylist() == [None, None, None, "x"]
    # overlapping parts (run 1 twice): refused, both named (a run counts once), no table written
    overlapping = [[_row("neso", i) for i in (0, 1)], [_row("neso", i) for i in (1, 2)]]
    out = _folder(tmp_path / "overlap", overlapping)
    with pytest.raises(InputError, match=r"neso-0000000-0000001\.parquet and .*neso-0000001-0000002\.parquet both "
                                         r"hold run neso 1: a run counts once"):
        engine.assemble(out)
    assert not (out / engine.TABLE).exists() and not list(out.glob("*.tmp"))


def test_an_empty_folder_has_no_table(tmp_path: Path) -> None:
    (tmp_path / engine.PARTS).mkdir()
    with pytest.raises(InputError, match="no results yet"):
        engine.assemble(tmp_path)
