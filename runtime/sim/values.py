"""Equality of the results and scenarios that hold numpy arrays: a dataclass's generated ``==``
compares arrays element by element and raises on the truth value of the array it gets."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import numpy as np


def equal(a: Any, b: Any) -> bool:
    """Whether ``a`` and ``b`` hold the same values: arrays of one shape and the same elements (NaN
    equal to NaN), pandas tables by :meth:`pandas.DataFrame.equals` (NaN equal to NaN), mappings,
    lists and tuples by their items, two NaN floats (an undefined metric) as equal, anything else
    by ``==``."""
    if _is_frame(a) or _is_frame(b):  # a table: its columns, index and cells (NaN equal to NaN)
        return _is_frame(a) and _is_frame(b) and bool(a.equals(b))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.shape == b.shape
                and bool(np.array_equal(a, b, equal_nan=a.dtype.kind in "fc" and b.dtype.kind in "fc")))
    if isinstance(a, Mapping) and isinstance(b, Mapping):
        return a.keys() == b.keys() and all(equal(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(equal(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return bool(a == b)


def _is_frame(v: Any) -> bool:
    """Whether ``v`` is a pandas DataFrame or Series (pandas is not imported for it)."""
    return type(v).__module__.split(".")[0] == "pandas" and hasattr(v, "equals")


def fields_equal(self: Any, other: Any) -> bool:
    """A dataclass's ``==``: the same class and every compared field :func:`equal`."""
    if other.__class__ is not self.__class__:
        return NotImplemented
    return all(equal(getattr(self, f.name), getattr(other, f.name)) for f in dataclasses.fields(self) if f.compare)
