"""The fold's window starts (:func:`runtime.sim.run_summary.first_sample_at`) equal numpy's reading
of the sample times ``numpy.arange(n) * T``, exactly, wherever the window starts (hypothesis)."""

from __future__ import annotations

import os

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from runtime.sim.run_summary import first_sample_at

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
