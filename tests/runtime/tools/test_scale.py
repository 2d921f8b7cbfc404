"""The scale page's comparison of the local and the Dask campaign tables (runtime/tools/scale.py)."""

from __future__ import annotations

import math
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from runtime.campaign.engine import TABLE
from runtime.tools import scale


def _write(folder: Path, columns: dict[str, list[object]], row_group: int | None = None) -> Path:
    folder.mkdir()
    pq.write_table(pa.table(columns), folder / TABLE, row_group_size=row_group)
    return folder


def _columns() -> dict[str, list[object]]:
    return {"run": [0, 1, 2], "margin": [0.5, None, -math.inf], "signal": [[1.0, math.nan], [2.0], []]}


def test_tables_with_the_same_values_in_other_row_groups_are_the_same(tmp_path: Path) -> None:
    a = _write(tmp_path / "a", _columns())
    b = _write(tmp_path / "b", _columns(), row_group=1)  # a NaN inside a list, a null, -inf: equal to their own
    assert scale.table_difference(a, b) is None


def test_a_changed_value_is_named_by_its_column_and_row(tmp_path: Path) -> None:
    changed = _columns()
    changed["signal"] = [[1.0, math.nan], [2.0 + 2.0 ** -51], []]  # one ulp
    a, b = _write(tmp_path / "a", _columns()), _write(tmp_path / "b", changed)
    assert scale.table_difference(a, b) == "column 'signal', row 1: [2.0] against [2.0000000000000004]"


def test_tables_of_other_lengths_or_columns_differ(tmp_path: Path) -> None:
    short = {k: v[:2] for k, v in _columns().items()}
    renamed = {("margin_x" if k == "margin" else k): v for k, v in _columns().items()}
    a = _write(tmp_path / "a", _columns())
    assert scale.table_difference(a, _write(tmp_path / "b", short)) == "3 rows against 2"
    assert "['margin', 'margin_x']" in str(scale.table_difference(a, _write(tmp_path / "c", renamed)))


def test_the_page_gives_the_machines_speed_before_between_and_after(lib: object) -> None:
    t = scale.summary_call_s(5)
    assert 1e-5 < t < 1.0  # one nominal whole-run summary call, in seconds
    run = {"wall_s": 10.0, "runs": 1000, "passed": 900, "clopper_pearson": [0.8, 0.9],
           "processes": [{"role": "campaign (client) process", "peak_rss_mb": 100.0}]}
    page = scale.markdown({"runs": 1000, "batch_size": 100, "cores": 2, "summary_call_s": [0.002, 0.0031, 0.0024],
                           "tables_differ": None, "local": run, "dask": dict(run, wall_s=11.0)})
    assert "took 2.00 ms before the local campaign, 3.10 ms between the two and 2.40 ms after them" in page
    assert "| local | 10 s | 100 | 900/1,000 | [80.00, 90.00] % | 100 MB | yes |" in page
