"""Checks of user-supplied values, one place; each failure names the value and the condition."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from model.atmosphere import Z_TOP
from model.layout import NP, NX, PLANT_PARAM, PLANT_PARAM_RANGE, STATE
from runtime.errors import InputError

HALF_PI = 0.5 * math.pi


def finite(name: str, value: float) -> float:
    v = float(value)
    if not math.isfinite(v):
        raise InputError(f"{name} must be finite, got {v}")
    return v


def positive(name: str, value: float) -> float:
    v = finite(name, value)
    if v <= 0.0:
        raise InputError(f"{name} must be > 0, got {v}")
    return v


def altitude(name: str, value: float) -> float:
    """An altitude inside the US76 model: 0 ≤ z ≤ Z_TOP (geometric)."""
    v = finite(name, value)
    if not 0.0 <= v <= Z_TOP:
        raise InputError(f"{name} = {v} m is outside the atmosphere model (US76): it must satisfy "
                         f"0 <= {name} <= {Z_TOP:.2f} m (geopotential 84852 m)")
    return v


def state(x: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """A plant state of :data:`model.layout.STATE` that the equations can start from."""
    arr = np.asarray(x, dtype=np.float64).reshape(-1)
    if arr.size != NX:
        raise InputError(f"state must have {NX} entries {list(STATE)}, got {arr.size}")
    for name, v in zip(STATE, arr):
        finite(f"state {name}", v)
    altitude("state H", arr[0])
    positive("state V (speed)", arr[1])
    for i, what in ((2, "theta"), (7, "beta"), (5, "phi")):
        if not abs(arr[i]) < HALF_PI:
            raise InputError(f"state {what} must satisfy |{what}| < 90 deg (the equations are singular "
                             f"there), got {math.degrees(arr[i]):.6g} deg")
    return arr


def plant_params(p: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Plant parameters inside :data:`model.layout.PLANT_PARAM_RANGE`."""
    arr = np.asarray(p, dtype=np.float64).reshape(-1)
    if arr.size != NP:
        raise InputError(f"plant parameters must have {NP} entries {list(PLANT_PARAM)}, got {arr.size}")
    for name, v, (lo, hi) in zip(PLANT_PARAM, arr, PLANT_PARAM_RANGE):
        finite(f"plant parameter {name}", v)
        if not lo <= v <= hi:
            raise InputError(f"plant parameter {name} = {v} must satisfy {lo} <= {name} <= {hi}")
    return arr


def vector(name: str, values: npt.ArrayLike, n: int) -> npt.NDArray[np.float64]:
    """A finite vector of length n."""
    arr = np.asarray(values, dtype=np.float64).reshape(-1)
    if arr.size != n:
        raise InputError(f"{name} must have {n} entries, got {arr.size}")
    for i, v in enumerate(arr):
        finite(f"{name}[{i}]", v)
    return arr
