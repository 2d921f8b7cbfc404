"""A figure written to its file: whole or not at all (one home for every figure)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from runtime import atomic_files


def save(fig: Any, path: Path, dpi: int) -> Path:
    """``fig`` laid out and written at ``path`` (PNG at ``dpi`` dots per inch, the format from the
    suffix), whole or not at all (:func:`runtime.atomic_files.replace_with`: a file that cannot be
    written, a full disk, raises :class:`runtime.atomic_files.NotWritten` naming it). The figure is
    in no pyplot list (:mod:`runtime.plots`): nothing is closed."""
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_files.replace_with(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=path.suffix.lstrip(".")))
    return path
