"""A run's time series as CSV reads back exactly: every value bit for bit, NaN kept as NaN."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from runtime.backend.binding import Library
from runtime.sim.closed_loop_run import simulate
from runtime.sim.scenario import load
from runtime.sim.timeseries_csv import closed_loop_columns, read_csv, write_csv


def test_a_closed_loop_run_reads_back_bit_for_bit(lib: Library, tmp_path: Path) -> None:
    cols = closed_loop_columns(simulate(load("nominal"), lib, "run"))
    # values a shortest-repr writer must keep: NaN, ±inf, −0.0, a subnormal, one ulp off a round number
    odd = np.array([np.nan, np.inf, -np.inf, -0.0, 5e-324, np.nextafter(0.1, 1.0)])
    cols["odd"] = np.resize(odd, cols["t_s"].size)
    back = read_csv(write_csv(tmp_path / "timeseries.csv", cols))
    assert list(back) == list(cols)
    for name, values in cols.items():
        got, want = back[name], np.asarray(values, dtype=np.float64)
        assert got.shape == want.shape, name
        nan = np.isnan(want)
        assert np.array_equal(np.isnan(got), nan), name  # a NaN stays a NaN (its sign and payload are not kept)
        assert np.array_equal(got[~nan].view(np.uint64), want[~nan].view(np.uint64)), name  # the same bits, −0.0 too
