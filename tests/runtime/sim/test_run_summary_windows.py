"""The first sample at or after a time (:func:`runtime.sim.scenario.first_sample_at`: the fold's
window starts, the command step) equals numpy's reading of the sample times ``numpy.arange(n) * T``,
exactly, wherever the time falls (hypothesis)."""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from model.layout import ATTITUDE
from runtime.sim.scenario import first_sample_at, load

SETTINGS = settings(max_examples=int(os.environ.get("HGV_PROPERTY_EXAMPLES", "150")), deadline=None)


def _numpy(n: int, period: float, t0: float) -> int:
    return int(np.searchsorted(np.arange(n, dtype=np.float64) * period, t0))  # the first t[k] >= t0


@SETTINGS
@given(n=st.integers(1, 20_000), period=st.floats(1e-4, 1.0), data=st.data())
@example(n=1500, period=0.02, data=None)
def test_the_first_sample_at_a_time_is_numpys(n: int, period: float, data: st.DataObject | None) -> None:
    t = np.arange(n, dtype=np.float64) * period
    # the times on a sample, a hair either side of one, before the first and after the last
    starts = [5.0 - 1e-9, (n - 1) * period - 5.0 + 1e-9, -1.0, t[-1], t[-1] + period, t[n // 2],
              float(np.nextafter(t[n // 2], -np.inf)), float(np.nextafter(t[n // 2], np.inf))]
    if data is not None:
        k = data.draw(st.integers(0, n - 1))
        starts += [t[k], float(np.nextafter(t[k], -np.inf)), float(np.nextafter(t[k], np.inf)),
                   data.draw(st.floats(-10.0, n * period + 10.0))]
    for t0 in starts:
        assert first_sample_at(n, period, t0) == _numpy(n, period, t0), (n, period, t0)


@pytest.mark.parametrize("where", ["on", "before", "after"])
@pytest.mark.parametrize("k", [0, 1, 50, 1499])
def test_the_command_steps_at_the_first_sample_at_or_after_its_time(k: int, where: str) -> None:
    sc = load("nominal")
    assert (sc.x0[ATTITUDE] != sc.command).any()  # a step one sample off shows
    t = np.arange(sc.steps, dtype=np.float64) * sc.period
    sc.step_time = {"on": t[k], "before": float(np.nextafter(t[k], -np.inf)),
                    "after": float(np.nextafter(t[k], np.inf))}[where]
    expected = np.where((t < sc.step_time)[None, :], sc.x0[ATTITUDE, None], sc.command[:, None])
    got = sc.commands()
    assert got.shape == (3, sc.steps)
    assert np.array_equal(got, expected)
