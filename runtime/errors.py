"""The runtime's exceptions: each message names the offending parameter or file and the fix."""

from __future__ import annotations


class HGVError(Exception):
    """Base class of every error the runtime raises on purpose."""


class InputError(HGVError, ValueError):
    """A user-supplied value outside its valid range; the message names it and the condition."""


class OutputWriteError(HGVError, RuntimeError):
    """A result file could not be written (a full disk, an unwritable folder or file): the message
    names the file, the operating system's error and what is kept (``kept``)."""

    def __init__(self, path: object, exc: OSError, kept: str) -> None:
        super().__init__(f"cannot write {path}: {exc.strerror or exc}; {kept}")
        self.path = path


class LibraryError(HGVError, RuntimeError):
    """The shared library is missing, stale, or does not match the generated manifest."""


class SimulationError(HGVError, RuntimeError):
    """A run left the model's validity (altitude outside US76, non-finite state)."""


class RunsRaisedWarning(UserWarning):
    """Runs of a campaign raised: they were not flown to their end and are counted in no rate (the
    summary's ``errors`` and ``error_runs`` say which and why)."""
