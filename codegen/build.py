"""Compile ``generated/hgv.c`` into the shared library ``build/libhgv.so``.

Usage: ``python -m codegen.build [--src DIR] [--out FILE] [--cc CC]``. The flags are the ones
the equivalence tests pin: ISO C99 (no FMA contraction, so results are bit-identical to the
CasADi VM), -O2, every warning an error, hidden visibility except CasADi's API (exported
through ``CASADI_SYMBOL_EXPORT`` once ``GCC_HASCLASSVISIBILITY`` is defined). Never add
-ffast-math: it changes NaN handling (codegen_notes.md §4).

Beside the library a small ``.json`` records the sha256 of the C source it was built from, so
that the runtime can tell a stale library from a current one.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GENERATED = ROOT / "generated"
LIBRARY = ROOT / "build" / "libhgv.so"

CFLAGS = (
    "-std=c99", "-O2", "-fPIC", "-Wall", "-Wextra", "-Werror",
    # CasADi's entry points take iw/w/mem even when a function needs none (codegen_notes.md §4).
    "-Wno-unused-parameter",
    "-fvisibility=hidden", "-DGCC_HASCLASSVISIBILITY",
)


class BuildError(RuntimeError):
    """The C compiler failed; the message carries its command line and stderr."""


def sidecar(lib: Path) -> Path:
    """Path of the build record written beside ``lib``."""
    return lib.with_name(lib.name + ".json")


def source_digest(src_dir: Path = GENERATED) -> str:
    """sha256 of the generated C source."""
    return hashlib.sha256((src_dir / "hgv.c").read_bytes()).hexdigest()


def build_library(src_dir: Path = GENERATED, out: Path = LIBRARY, cc: str | None = None,
                  extra_flags: tuple[str, ...] = ()) -> Path:
    """Compile ``src_dir/hgv.c`` to ``out`` atomically (os.replace) and write its build record."""
    compiler = cc or os.environ.get("CC", "gcc")
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=out.name + ".", suffix=".tmp", dir=out.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    cmd = [*shlex.split(compiler), *CFLAGS, *extra_flags, "-shared", str(src_dir / "hgv.c"), "-o", str(tmp), "-lm"]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            raise BuildError(f"compiling {src_dir / 'hgv.c'} failed ({shlex.join(cmd)}):\n{proc.stderr}")
        # A new inode, never an overwrite of a mapped file: a process that has the old library
        # loaded keeps it, and the next dlopen of this path sees the new one.
        os.replace(tmp, out)
    finally:
        tmp.unlink(missing_ok=True)
    record = {"source_sha256": source_digest(src_dir), "command": [str(out) if c == str(tmp) else c for c in cmd]}
    sidecar(out).write_text(json.dumps(record, indent=2) + "\n")
    return out


def build_fsw_library(out: Path, src_dir: Path = GENERATED, cc: str | None = None) -> Path:
    """``hgv.c`` plus the hand-written flight-software wrapper (runtime/harness) as one shared
    library, for testing the embedded calling convention from Python."""
    compiler = cc or os.environ.get("CC", "gcc")
    harness = ROOT / "runtime" / "harness"
    out.parent.mkdir(parents=True, exist_ok=True)
    cmd = [*shlex.split(compiler), *CFLAGS, "-shared", f"-I{src_dir}", f"-I{harness}", str(src_dir / "hgv.c"),
           str(harness / "hgv_fsw.c"), "-o", str(out), "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise BuildError(f"building {out} failed ({shlex.join(cmd)}):\n{proc.stderr}")
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m codegen.build", description=__doc__.splitlines()[0])
    ap.add_argument("--src", type=Path, default=GENERATED)
    ap.add_argument("--out", type=Path, default=LIBRARY)
    ap.add_argument("--cc", default=None, help="C compiler (default: $CC or gcc)")
    args = ap.parse_args(argv)
    try:
        lib = build_library(args.src, args.out, args.cc)
    except BuildError as exc:
        print(exc, file=sys.stderr)
        return 1
    print(f"built {lib}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
