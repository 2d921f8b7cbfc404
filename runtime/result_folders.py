"""One command's results per folder: a command claims its output folder before it writes there.

A second command's same-named files (``metrics.json``, ``summary.json``, ``timeseries.csv``) would
replace the first's in part. So a command names itself in its folder (:data:`OWNER_FILE`) when it
starts, created exclusively so that of two commands starting at once one wins; a folder that holds
another command's results, or lies inside one, is refused by name, and so is a folder that holds
files but names no command (the user's own files, another tool's). The same command may write its
folder again (a campaign resumes there). A command that ends having written nothing takes its
name away again; one that wrote (all, or up to a refusal mid-run, Ctrl-C or a full disk) leaves it.
The command line and the Python API claim the same way, under the command line's command names.
"""

from __future__ import annotations

import os
import re
import stat
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from runtime.errors import InputError

#: The file that names the command whose results a folder holds.
OWNER_FILE = ".hgv-command"
class FolderBusyError(InputError):
    """The output folder is being written by another command that is still running."""


#: A command's name as the file holds it (the command line's): anything else is not an owner.
_NAME = re.compile(r"[a-z][a-z0-9-]{0,39}")


def _path(value: object) -> Path | None:
    if not isinstance(value, (str, os.PathLike)) or not os.fspath(value).strip():
        return None
    return Path(os.fspath(value))


def owner(folder: Path) -> str | None:
    """The command named in ``folder``'s :data:`OWNER_FILE`, or None: no such file, or one that does
    not hold a command's name (at most 64 bytes are read). Raises :class:`InputError` when the
    file is there but is not a regular file (a folder, a pipe, a device): it cannot be read safely
    nor replaced."""
    f = folder / OWNER_FILE
    try:
        st = os.stat(f)
    except OSError:
        return None
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"'{folder}' holds a {OWNER_FILE} that is not a regular file: remove it, or give another "
                         "folder")
    for attempt in range(2):
        try:
            with open(f, "rb") as fh:
                raw = fh.read(64)
        except OSError:
            return None
        text = raw.decode("ascii", "replace").strip()
        if text or attempt:
            return text if _NAME.fullmatch(text) else None
        time.sleep(0.05)  # just created by a command starting at the same moment: its name follows
    return None


def check(name: str, value: object, command: str) -> None:
    """Refuse (naming the option ``name``) the folder ``value`` when it, or a folder it lies in,
    holds the results of a command other than ``command``."""
    path = _path(value)
    if path is None:
        return
    here = owner(path) if path.is_dir() else None
    if here is not None and here != command:
        raise InputError(f"{name} '{path}' holds the results of `{here}`, which `{command}` would overwrite in part: "
                         f"give `{command}` a folder of its own")
    for parent in path.absolute().parents:
        above = owner(parent) if parent.is_dir() else None
        if above is not None and above != command:
            raise InputError(f"{name} '{path}' lies inside '{parent}', which holds the results of `{above}`: give "
                             f"`{command}` a folder of its own")


@dataclass(frozen=True)
class Claim:
    """A folder claimed by a command: whether this command wrote the owner file, and what the
    folder held before (the names), to tell at its end whether it wrote anything."""

    folder: Path
    command: str
    created: bool
    before: frozenset[str]


def _names(folder: Path) -> frozenset[str]:
    try:
        return frozenset(p.name for p in folder.iterdir() if p.name != OWNER_FILE)
    except OSError:
        return frozenset()


def claim(name: str, folder: Path, command: str) -> Claim:
    """Claim the existing folder ``folder`` for ``command`` (:func:`check` first): its owner file
    created exclusively, or the one there judged again (a command that started first)."""
    check(name, folder, command)
    before = _names(folder)
    if before and not (folder / OWNER_FILE).exists():
        # Files that no command names as its results: the user's own, or another tool's, whose
        # same-named files (metrics.json, summary.json, ...) this command would replace.
        shown = ", ".join(sorted(before)[:3]) + (", ..." if len(before) > 3 else "")
        raise InputError(f"{name} '{folder}' holds files that are not a command's results ({shown}): give "
                         f"`{command}` a new or empty folder")
    try:
        fd = os.open(folder / OWNER_FILE, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
    except FileExistsError:
        check(name, folder, command)
        return Claim(folder, command, False, before)
    except OSError as exc:
        raise InputError(f"{name} '{folder}' cannot take its {OWNER_FILE}: {exc.strerror}") from None
    with os.fdopen(fd, "w", encoding="ascii") as fh:
        fh.write(command + "\n")
    return Claim(folder, command, True, before)


def release(c: Claim, wrote: bool | None = None) -> None:
    """The command's end. ``wrote`` False (a refusal) or, when None, nothing written since the
    claim: the owner file this command created is removed. Otherwise the folder names the command
    (an owner file of another content, not a command's name, replaced)."""
    f = c.folder / OWNER_FILE
    if wrote is None:
        wrote = _names(c.folder) != c.before
    try:
        if not wrote:
            if c.created:
                f.unlink(missing_ok=True)
            return
        if owner(c.folder) != c.command:
            from runtime import atomic_files

            atomic_files.write_text(f, c.command + "\n")
    except (OSError, InputError):  # a full disk, a folder gone: the folder only goes without its writer's name
        pass


#: The folders this process holds (:func:`folder_lock`), by (device, inode): the descriptor its
#: ``flock`` is on, the thread that holds it and how many times that thread has entered it.
_HELD: dict[tuple[int, int], list[int]] = {}
_HELD_GUARD = threading.Lock()


def _busy(out: Path, command: str) -> FolderBusyError:
    return FolderBusyError(f"--out {out} is being written by another command (a running process holds its "
                           f"lock): wait until it ends, or give `{command}` another folder")


@contextmanager
def folder_lock(out: Path, command: str) -> Iterator[None]:
    """Hold ``out`` for this ``command`` while inside: an exclusive ``flock`` on the folder itself
    (nothing is written for it), refused with :class:`FolderBusyError` while another process, or
    another thread of this one, holds it. Reentrant in the thread that holds it: a nested
    ``folder_lock`` of the same folder (the report, written under the campaign command's hold)
    counts on the one descriptor, and the lock is released when the outermost ends. The operating
    system releases it when this process ends, however it ends, so a killed campaign leaves no stale
    lock. Where there is no ``flock`` (Windows) nothing is held. Every command holds its output
    folders so (the command line's :func:`runtime.cli.main.main`, the API's calls): two writers of
    one folder never interleave their files."""
    try:
        import fcntl
    except ImportError:
        yield
        return
    st = os.stat(out)
    key, me = (st.st_dev, st.st_ino), threading.get_ident()
    with _HELD_GUARD:
        held = _HELD.get(key)
        if held is not None:
            if held[1] != me:
                raise _busy(out, command)
            held[2] += 1
    if held is None:
        fd = os.open(out, os.O_RDONLY)  # not inherited by child processes (Python's descriptors are not)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise _busy(out, command) from None
        with _HELD_GUARD:
            _HELD[key] = [fd, me, 1]
    try:
        yield
    finally:
        with _HELD_GUARD:
            entry = _HELD[key]
            entry[2] -= 1
            if entry[2] == 0:
                del _HELD[key]
                os.close(entry[0])  # releases the lock
