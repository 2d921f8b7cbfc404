"""The shipped data files: a name or a path resolved to a file, and TOML read with a named error.

Vehicles (``model/vehicles``) and closed-loop scenarios (the runtime's ``scenarios``) are both
given by a shipped name or by a path; this module is the one place that rule is written.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any


def shipped_names(folder: Path) -> list[str]:
    """Names (file stems) of the TOML files shipped in ``folder``."""
    return sorted(f.stem for f in folder.glob("*.toml"))


def resolve(name_or_path: str | Path, folder: Path, kind: str, error: type[Exception]) -> Path:
    """The file meant by ``name_or_path``: a path to an existing file (or any ``*.toml`` path), else
    ``folder/<name>.toml`` (case-insensitive name). Raises ``error`` naming what is wrong."""
    p = Path(name_or_path)
    if p.suffix != ".toml" and not p.exists():
        p = folder / f"{str(name_or_path).lower()}.toml"
        if not p.exists():
            raise error(f"unknown {kind} '{name_or_path}': not a file, and not one of {shipped_names(folder)}")
    if p.is_dir():
        raise error(f"{kind} file '{p}' is a directory, not a file")
    if not p.is_file():
        raise error(f"{kind} file '{p}' does not exist")
    return p


def read_toml(path: Path, error: type[Exception]) -> tuple[dict[str, Any], bytes]:
    """The parsed TOML document and its raw bytes; ``error`` names the file on malformed input."""
    raw = path.read_bytes()
    try:
        return tomllib.loads(raw.decode("utf-8")), raw
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise error(f"{path}: malformed TOML: {exc}") from exc
