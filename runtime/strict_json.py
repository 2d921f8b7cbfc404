"""Strict JSON for every JSON file and printout of the project: an undefined number is ``null``.

Python's ``json`` writes NaN and ±Infinity as bare tokens that no strict parser (RFC 8259)
accepts. A metric that is undefined for a run (a settling time of a run that never settles, a
steady-state error of a run that stopped early) is written as ``null`` instead; numpy scalars and
arrays become plain numbers and lists.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from runtime import atomic_files


def strict(v: Any) -> Any:
    """``v`` with every non-finite float as None, numpy values as Python ones, tuples as lists."""
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, np.ndarray):
        return strict(v.tolist())
    if isinstance(v, dict):
        return {str(k): strict(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [strict(x) for x in v]
    return v


def shown(v: Any, fmt: str = ".4g") -> str:
    """A number as a printout or a Markdown page shows it: ``null`` where it is undefined (None, NaN,
    ±inf, as in the JSON files), else in ``fmt``; anything else by ``str``."""
    if v is None or (isinstance(v, (float, np.floating)) and not math.isfinite(v)):
        return "null"
    if isinstance(v, (float, np.floating)):
        return format(float(v), fmt)
    return str(v)


def dumps(v: Any, indent: int | None = 2) -> str:
    """Strict JSON text of ``v`` (:func:`strict`; ``allow_nan=False`` guards the rest)."""
    return json.dumps(strict(v), indent=indent, allow_nan=False)


def write(path: Path, v: Any) -> None:
    """Write ``v`` to ``path`` as strict JSON with a final newline, whole or not at all
    (:func:`runtime.atomic_files.write_text`)."""
    atomic_files.write_text(path, dumps(v) + "\n")
