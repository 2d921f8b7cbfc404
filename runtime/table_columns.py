"""A campaign table's columns as numpy arrays, each converted on first use.

A 100,000-run table holds some 17 million numbers. As Python objects (``Table.to_pydict``) that is
gigabytes; as numpy arrays, read one column at a time, it is the table's own size. Floating
columns give NaN where the table holds null; the others keep their type (booleans, strings as
objects).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np
import pyarrow as pa


class Columns(Mapping[str, np.ndarray]):
    """``table``'s columns by name, as numpy arrays (converted once, when first asked for)."""

    def __init__(self, table: pa.Table) -> None:
        self._table = table
        self._arrays: dict[str, np.ndarray] = {}

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in self._arrays:
            if name not in self._table.column_names:
                raise KeyError(name)
            col = self._table.column(name)
            if pa.types.is_floating(col.type) or (pa.types.is_integer(col.type) and col.null_count):
                self._arrays[name] = col.to_numpy(zero_copy_only=False).astype(np.float64, copy=False)
            else:
                self._arrays[name] = np.asarray(col.to_numpy(zero_copy_only=False))
        return self._arrays[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._table.column_names)

    def __len__(self) -> int:
        return len(self._table.column_names)

    def __contains__(self, name: Any) -> bool:
        return name in self._table.column_names
