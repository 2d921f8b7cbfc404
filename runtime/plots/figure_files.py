"""A figure written to its file: whole or not at all, in the format and at the resolution chosen
(:mod:`runtime.figure_format`; one home for every figure)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from runtime import atomic_files
from runtime.figure_format import SUFFIXES, chosen


def save(fig: Any, path: Path, dpi: int) -> Path:
    """``fig`` laid out and written whole or not at all (:func:`runtime.atomic_files.replace_with`:
    a file that cannot be written, a full disk, raises :class:`runtime.atomic_files.NotWritten`
    naming it) at ``path`` with the suffix of the chosen format
    (:func:`runtime.figure_format.chosen`: PNG without a choice), at ``dpi`` dots per inch unless a
    resolution was chosen; returns the path written (its real name: a caller names the figure by
    it). The same figure in another format, which this command wrote into its folder earlier (a
    folder is one command's: :mod:`runtime.result_folders`), is removed once this one is written:
    the folder holds the figure once, in the format its report names. The figure is in no pyplot
    list (:mod:`runtime.plots`): nothing is closed."""
    choice = chosen()
    path = choice.path(path)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_files.replace_with(path, lambda tmp: fig.savefig(tmp, dpi=choice.dpi_of(dpi), format=choice.format))
    for suffix in SUFFIXES:
        if suffix != path.suffix:
            path.with_suffix(suffix).unlink(missing_ok=True)
    return path
