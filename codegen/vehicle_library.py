"""A vehicle of one's own at C speed: its library generated and compiled once, then cached.

The committed ``generated/`` holds one vehicle's data (B1) as constants of the generated C. Any
other vehicle file gets a library of its own, generated from the same symbolic model by
:func:`codegen.generate.generate` and compiled by :func:`codegen.build.build_library` with the
same flags, into ``<cache>/<key>/`` (``hgv.c``, ``hgv.h``, ``hgv_layout.h``, ``MANIFEST.json``,
``libhgv.so`` and its build record). The key is the vehicle file's sha256 and the model's
(``model_sha256`` of the committed manifest): the same vehicle under the same model is built once,
a changed vehicle file or model gets a new folder. The C is the same code as B1's, with other
constants, so a run costs what a B1 run costs; the one-time cost is the generation and the
compilation (about 10 s on one core, measured by ``make bench``).

Two processes that ask for the same vehicle at once build it once: the second waits on the first's
lock (``<cache>/<key>.lock``) and then finds the folder built. A folder appears whole or not at
all: it is written under a temporary name and renamed into place; the temporary folders a killed
build left (``<key>.*.tmp``) are removed by the next build of that key, under its lock. A folder is
found built only when its library's bytes are the ones its build record names
(:func:`codegen.build.is_current`): a truncated or replaced library is built again, never mapped.

Why a library per vehicle and not the vehicle's tables as run-time inputs of one library: the
tables are 675 coefficients and their grids, constants that CasADi folds into the interpolation
code; as inputs every generated function (and the flight-software wrapper's table at init, and
its golden vectors) would take them, for a vehicle that an embedded target does not change in
flight. An integrator regenerates for the vehicle instead: ``python -m codegen.generate --vehicle
FILE --out DIR``, the same command this module runs.
"""

from __future__ import annotations

import fcntl
import json
import os
import shutil
import stat
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

#: The library's file name in a vehicle's folder.
LIBRARY_NAME = "libhgv.so"


@dataclass(frozen=True)
class VehicleLibrary:
    """A vehicle's generated folder and the library compiled from it."""

    generated: Path
    library: Path


def key(vehicle_sha256: str, model_sha256: str) -> str:
    """The cache folder's name of a vehicle file's content under a model's sources."""
    return f"{vehicle_sha256[:16]}-{model_sha256[:16]}"


def _built(folder: Path, vehicle_sha256: str) -> bool:
    """True when ``folder`` holds a library generated for that vehicle and compiled from its C."""
    from codegen.build import is_current, source_digest

    try:
        man = json.loads((folder / "MANIFEST.json").read_text())
        return bool(man["vehicle"]["sha256"] == vehicle_sha256
                    and is_current(folder / LIBRARY_NAME, source_digest(folder)))
    except (OSError, ValueError, KeyError, TypeError):
        return False


def library_for(vehicle_path: Path, vehicle_sha256: str, name: str, model_sha256: str, cache: Path,
                cc: str | None = None, rebuild: bool = False) -> VehicleLibrary:
    """The library of the vehicle file at ``vehicle_path`` (content ``vehicle_sha256``, ``name``),
    generated and compiled into ``cache`` on first use with one line on standard error, and found
    there afterwards; ``rebuild``: built again even when its folder looks built (the caller could not
    load it). Raises ``ValueError`` when the file changed while it was generated or when the model's
    sources are not the ones ``model_sha256`` names (``generated/`` not regenerated after a change
    of ``model/``: ``make generate``), :class:`codegen.build.BuildError` when the compiler fails, and
    ``OSError`` naming the folder when the cache cannot be written (a full disk)."""
    folder = cache / key(vehicle_sha256, model_sha256)
    got = VehicleLibrary(folder, folder / LIBRARY_NAME)
    if not rebuild and _built(folder, vehicle_sha256):
        return got
    cache.mkdir(parents=True, exist_ok=True)
    with open(cache / f"{folder.name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # a second process waits here, then finds it built
        if not rebuild and _built(folder, vehicle_sha256):
            return got
        for left in cache.glob(f"{folder.name}.*.tmp"):  # a killed build's: nobody else holds the lock
            shutil.rmtree(left, ignore_errors=True)
        print(f"generating and compiling the C of vehicle {name} ({vehicle_path}) once, into {folder} "
              "(about 10 s)", file=sys.stderr, flush=True)
        t0 = time.perf_counter()
        try:
            _build(vehicle_path, vehicle_sha256, model_sha256, cache, folder, cc)
        except OSError as exc:
            if exc.filename is not None:
                raise
            # a write's error (a full disk) names no file: the folder being written is the one to name
            raise OSError(exc.errno, exc.strerror, str(folder)) from exc
        print(f"built {got.library} in {time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)
    return got


def _build(vehicle_path: Path, vehicle_sha256: str, model_sha256: str, cache: Path, folder: Path,
           cc: str | None) -> None:
    """Generate and compile the vehicle's C under a temporary name in ``cache``, then rename it ``folder``."""
    from codegen.build import build_library
    from codegen.generate import generate

    tmp = Path(tempfile.mkdtemp(prefix=f"{folder.name}.", suffix=".tmp", dir=cache))
    try:
        generate(tmp, vehicle_path)
        man = json.loads((tmp / "MANIFEST.json").read_text())
        if man["vehicle"]["sha256"] != vehicle_sha256:
            raise ValueError(f"{vehicle_path} changed while its C was generated: ask again")
        if man["model_sha256"] != model_sha256:
            raise ValueError("the model's sources differ from those generated/ was written from "
                             f"(model_sha256 {man['model_sha256'][:12]} vs {model_sha256[:12]}): run "
                             "'make generate' first")
        # compiled in place under the temporary name: the build record names the library's path
        build_library(tmp, tmp / LIBRARY_NAME, cc)
        os.chmod(tmp, stat.S_IMODE(cache.stat().st_mode))  # mkdtemp's folder is its owner's alone: the cache's mode
        shutil.rmtree(folder, ignore_errors=True)  # an incomplete folder of a killed build, or a damaged one
        os.replace(tmp, folder)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
