"""Result files written whole or not at all: each one written to a temporary file beside it and
renamed onto it, so that a full disk or a kill mid-write leaves the earlier file (or none), never a
truncated one.

A temporary file is named ``<name>.<pid>-<8 hex digits>.tmp`` (:data:`TEMPORARY`): no other process
or thread writes that name, and a folder's leftovers of a killed writer are found by it
(:func:`leftovers`).
"""

from __future__ import annotations

import os
import re
import secrets
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TextIO

#: The name of a temporary file :func:`temporary` makes: the target's name, the pid, a random tag.
TEMPORARY = re.compile(r"^(?P<name>.+)\.\d+-[0-9a-f]{8}\.tmp$")


class NotWritten(OSError):
    """A file that could not be written (a full disk, an unwritable folder or file): the operating
    system's error, with ``filename`` the file that was to be written."""

    def __init__(self, path: Path, exc: OSError) -> None:
        super().__init__(exc.errno, exc.strerror or str(exc), str(path))
        self.path = path


def temporary(path: Path) -> Path:
    """A name beside ``path`` no other process or thread writes: its pid and a random tag."""
    return path.with_name(f"{path.name}.{os.getpid()}-{secrets.token_hex(4)}.tmp")


def replace_with(path: Path, write: Callable[[Path], None]) -> None:
    """``write`` a temporary file (:func:`temporary`) and rename it to ``path``: the file is there
    whole or not at all. The temporary file is removed when anything fails; an OSError is raised
    as :class:`NotWritten` naming ``path``."""
    tmp = temporary(path)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException as exc:
        _discard(tmp, path, exc)
        raise


def _discard(tmp: Path, path: Path, exc: BaseException) -> None:
    """Remove the temporary file ``tmp`` of ``path`` after ``exc``; an OSError is raised again as
    :class:`NotWritten` naming ``path`` (the caller re-raises anything else)."""
    tmp.unlink(missing_ok=True)
    if isinstance(exc, OSError) and not isinstance(exc, NotWritten):
        raise NotWritten(path, exc) from None


@contextmanager
def writing(path: Path) -> Iterator[TextIO]:
    """A text file to write (newlines as given: the ``csv`` module's rows) whose content is at ``path``
    when the block ends, whole, or not at all (:func:`replace_with`; an OSError raised as
    :class:`NotWritten` naming ``path``)."""
    tmp = temporary(path)
    try:
        with tmp.open("w", newline="") as fh:
            yield fh
        os.replace(tmp, path)
    except BaseException as exc:
        _discard(tmp, path, exc)
        raise


def write_text(path: Path, text: str) -> None:
    """``text`` at ``path``, whole or not at all (:func:`replace_with`)."""
    def write(tmp: Path) -> None:
        tmp.write_text(text)

    replace_with(path, write)


def leftovers(folder: Path, written: Callable[[str], bool]) -> list[Path]:
    """The temporary files (:data:`TEMPORARY`) in ``folder`` of the files ``written`` says a writer
    makes there (by the name the temporary file was for); none when ``folder`` is not a folder."""
    if not folder.is_dir():
        return []
    out = []
    for p in sorted(folder.iterdir()):
        m = TEMPORARY.match(p.name)
        if m is not None and written(m.group("name")) and p.is_file():
            out.append(p)
    return out
