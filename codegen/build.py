"""Every compiler call of the project: the shared library, and the C programs around the wrapper.

Usage: ``python -m codegen.build [--src DIR] [--out FILE] [--cc CC]`` builds the shared library
``build/libhgv.so`` from ``generated/hgv.c``. The flags are the ones the equivalence tests pin:
ISO C99 (no FMA contraction, so results are bit-identical to the CasADi VM), -O2, every warning an
error, hidden visibility except CasADi's API (exported through ``CASADI_SYMBOL_EXPORT`` once
``GCC_HASCLASSVISIBILITY`` is defined). Never add -ffast-math: it changes NaN handling
(docs/codegen.md).

:func:`compile_c` is the one place a compiler is run; :func:`build_library`, :func:`build_program`
(the SIL, the golden replay, sanitizer and single-precision builds), :func:`compile_object`
(strict-warning, stack-usage and symbol checks) and the libFuzzer target all go through it, with
the flag sets named below. The callers pass the source files: this module knows no folder of the
runtime.

Beside the library a small ``.json`` records the sha256 of the C source it was built from, so that
the runtime can tell a stale library from a current one.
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
from collections.abc import Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GENERATED = ROOT / "generated"
LIBRARY = ROOT / "build" / "libhgv.so"

CFLAGS = (
    "-std=c99", "-O2", "-fPIC", "-Wall", "-Wextra", "-Werror",
    # CasADi's entry points take iw/w/mem even when a function needs none (docs/codegen.md).
    "-Wno-unused-parameter",
    "-fvisibility=hidden", "-DGCC_HASCLASSVISIBILITY",
)
#: The library's flags minus the shared-object ones: the same arithmetic as libhgv.so.
PROGRAM_FLAGS = tuple(f for f in CFLAGS if f not in ("-fPIC", "-fvisibility=hidden", "-DGCC_HASCLASSVISIBILITY"))
#: ISO C, pedantic, every warning an error: the embedded gate of the wrapper and the generated code.
PEDANTIC_FLAGS = ("-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror")
#: What the wrapper alone must also pass.
WRAPPER_STRICT_FLAGS = (*PEDANTIC_FLAGS, "-Wconversion", "-Wshadow")
#: AddressSanitizer and UndefinedBehaviorSanitizer, any report fatal.
SANITIZER_FLAGS = ("-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-g")
#: Single precision: casadi_real is float and so is every literal.
FLOAT_FLAGS = ("-Dcasadi_real=float", "-fsingle-precision-constant")
#: The clean single-precision compile (no silent promotion to double).
FLOAT_STRICT_FLAGS = ("-std=c99", "-O2", *FLOAT_FLAGS, "-Wall", "-Wextra", "-Wdouble-promotion", "-Werror")
#: The embeddable build: optimised for size, every function and object in its own section, the
#: unreferenced ones dropped at link time (the plant and the whole-run function never reach it).
FOOTPRINT_FLAGS = ("-std=c99", "-Os", "-ffunction-sections", "-fdata-sections", "-Wl,--gc-sections",
                   "-Wall", "-Wextra", "-Wno-unused-parameter", "-Werror")
#: libFuzzer with the sanitizers (clang).
FUZZ_FLAGS = ("-std=c99", "-O1", "-g", "-fsanitize=fuzzer,address,undefined", "-fno-sanitize-recover=all",
              "-Wall", "-Wextra", "-Wno-unused-parameter", "-Werror")


class BuildError(RuntimeError):
    """The C compiler failed; the message carries its command line and stderr."""


def compiler(cc: str | None = None) -> list[str]:
    """The compiler command: ``cc``, else ``$CC``, else ``gcc``."""
    return shlex.split(cc or os.environ.get("CC") or "gcc")


def compile_c(args: Sequence[str], what: str, cc: str | None = None, cwd: Path | None = None) -> None:
    """Run the compiler with ``args``; raise :class:`BuildError` with the command and stderr."""
    cmd = [*compiler(cc), *args]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False, cwd=cwd)
    if proc.returncode != 0:
        raise BuildError(f"{what} failed ({shlex.join(cmd)}):\n{proc.stderr}")


def sidecar(lib: Path) -> Path:
    """Path of the build record written beside ``lib``."""
    return lib.with_name(lib.name + ".json")


def source_digest(src_dir: Path = GENERATED) -> str:
    """sha256 of the generated C source."""
    return hashlib.sha256((src_dir / "hgv.c").read_bytes()).hexdigest()


def recorded_source(lib: Path) -> str | None:
    """The sha256 of the ``hgv.c`` that ``lib`` was built from, per its build record (None: no record)."""
    try:
        got = json.loads(sidecar(lib).read_text()).get("source_sha256")
    except (FileNotFoundError, json.JSONDecodeError, AttributeError):
        return None
    return got if isinstance(got, str) else None


def is_current(lib: Path, source_sha256: str) -> bool:
    """True when ``lib`` exists and was built from the C source with that sha256."""
    return lib.exists() and recorded_source(lib) == source_sha256


def build_library(src_dir: Path = GENERATED, out: Path = LIBRARY, cc: str | None = None,
                  extra_flags: tuple[str, ...] = (), extra_sources: Sequence[Path] = (),
                  include: Sequence[Path] = ()) -> Path:
    """Compile ``src_dir/hgv.c`` (and ``extra_sources``) to ``out`` atomically and write its build record."""
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=out.name + ".", suffix=".tmp", dir=out.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    incs = [f"-I{d}" for d in (src_dir, *include)] if extra_sources else []
    args = [*CFLAGS, *extra_flags, "-shared", *incs, str(src_dir / "hgv.c"), *map(str, extra_sources), "-o", str(tmp),
            "-lm"]
    try:
        compile_c(args, f"compiling {src_dir / 'hgv.c'}", cc)
        # A new inode, never an overwrite of a mapped file: a process that has the old library
        # loaded keeps it, and the next dlopen of this path sees the new one.
        os.replace(tmp, out)
    finally:
        tmp.unlink(missing_ok=True)
    record = {"source_sha256": source_digest(src_dir),
              "command": [*compiler(cc), *(str(out) if c == str(tmp) else c for c in args)]}
    sidecar(out).write_text(json.dumps(record, indent=2) + "\n")
    return out


def build_program(out: Path, sources: Sequence[Path], include: Sequence[Path], flags: Sequence[str] = PROGRAM_FLAGS,
                  cc: str | None = None, src_dir: Path = GENERATED) -> Path:
    """Compile ``generated/hgv.c`` with ``sources`` into the executable ``out``."""
    out.parent.mkdir(parents=True, exist_ok=True)
    args = [*flags, *(f"-I{d}" for d in (src_dir, *include)), str(src_dir / "hgv.c"), *map(str, sources),
            "-o", str(out), "-lm"]
    compile_c(args, f"building {out.name}", cc)
    return out


def compile_object(src: Path, out: Path, include: Sequence[Path], flags: Sequence[str], cc: str | None = None,
                   src_dir: Path = GENERATED) -> Path:
    """Compile one translation unit to the object ``out`` (``-c``), in ``out``'s folder."""
    out.parent.mkdir(parents=True, exist_ok=True)
    args = [*flags, *(f"-I{d}" for d in (src_dir, *include)), "-c", str(src), "-o", str(out)]
    compile_c(args, f"compiling {src.name}", cc, cwd=out.parent)
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m codegen.build``: the shared library."""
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
