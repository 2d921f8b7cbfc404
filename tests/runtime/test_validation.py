"""The controller parameter check of runtime/validation.py, remembered per parameter vector."""

from __future__ import annotations

import numpy as np

from model import controller_params as cp
from runtime import validation


def test_a_remembered_check_gives_the_same_violations_and_a_fresh_list() -> None:
    bad = np.array(cp.DEFAULT, dtype=np.float64)
    bad[0] = float("nan")
    first = validation.controller_param_violations(bad)
    assert first and all(isinstance(v, str) for v in first)
    first.append("changed by the caller")
    again = validation.controller_param_violations(bad.copy())
    assert again == first[:-1]  # the caller's change did not reach the remembered result
    assert validation.controller_param_violations(np.array(cp.DEFAULT, dtype=np.float64)) == []
    bad[0] = cp.DEFAULT[0]  # the same vector changed in place is checked as what it now is
    assert validation.controller_param_violations(bad) == []
