"""The one validation layer: every entry point (scenario files, CLI flags, NESO design arguments,
simulations) checks user-supplied values here; each failure names the value and the condition."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import numpy.typing as npt

from model import controller_params as cp
from model import interface
from model.layout import NP, NX, PLANT_PARAM, PLANT_PARAM_RANGE, STATE
from runtime.errors import InputError

#: The top of the atmosphere model (US76) [m, geometric]: the highest altitude the plant accepts.
Z_TOP = interface.Z_TOP

HALF_PI = 0.5 * math.pi


def finite(name: str, value: float) -> float:
    """A finite number."""
    v = float(value)
    if not math.isfinite(v):
        raise InputError(f"{name} must be finite, got {v}")
    return v


def positive(name: str, value: float) -> float:
    """A finite number > 0."""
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
        in_range(f"plant parameter {name}", v, lo, hi, symbol=name)
    return arr


def vector(name: str, values: npt.ArrayLike, n: int) -> npt.NDArray[np.float64]:
    """A finite vector of length n."""
    arr = np.asarray(values, dtype=np.float64).reshape(-1)
    if arr.size != n:
        raise InputError(f"{name} must have {n} entries, got {arr.size}")
    for i, v in enumerate(arr):
        finite(f"{name}[{i}]", v)
    return arr


def finite_positive(name: str, value: object) -> float:
    """A finite number > 0 (a real number, not a bool or a string)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise InputError(f"{name} must be a finite number > 0, got {value!r}")
    return float(value)


def open_unit(name: str, value: object) -> float:
    """A number strictly between 0 and 1."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 < float(value) < 1.0:
        raise InputError(f"{name} must satisfy 0 < {name.lstrip('-')} < 1, got {value!r}")
    return float(value)


def in_range(name: str, value: float, lo: float, hi: float, unit: str = "", symbol: str | None = None) -> float:
    """A finite number inside the closed range [lo, hi]; ``symbol`` names it in the inequality."""
    v = finite(name, value)
    if not lo <= v <= hi:
        sym = symbol or name
        raise InputError(f"{name} = {v} must satisfy {lo} <= {sym} <= {hi}{f' [{unit}]' if unit else ''}")
    return v


_PARAM_CHECK: ca.Function | None = None


def controller_param_violations(p: npt.ArrayLike) -> list[str]:
    """Every violated condition of a controller parameter vector, each naming the parameter (empty: valid).

    Evaluated with the same symbolic conditions as the generated ``hgv_param_check``.
    """
    global _PARAM_CHECK
    arr = np.asarray(p, dtype=np.float64).reshape(-1)
    if arr.size != cp.NPARAM:
        return [f"controller parameter vector must have {cp.NPARAM} entries, got {arr.size}"]
    if _PARAM_CHECK is None:
        _PARAM_CHECK = interface.param_check_function()
    met = np.asarray(_PARAM_CHECK(ca.DM(arr))[1], dtype=np.float64).ravel()
    return [f"{c.label} = {arr[c.index]} must satisfy {c.text}" for c, ok in zip(cp.CONDITIONS, met) if ok < 0.5]
