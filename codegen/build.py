"""Every compiler call of the project: the shared library, and the C programs around the wrapper.

Usage: ``python -m codegen.build [--src DIR] [--out FILE] [--cc CC]`` builds the shared library
``build/libhgv.so`` from ``generated/hgv.c``. The flags are the ones the equivalence tests pin:
ISO C99 (no FMA contraction, so results are bit-identical to the CasADi VM), -O2, every warning an
error, hidden visibility except CasADi's API (exported through ``CASADI_SYMBOL_EXPORT`` once
``GCC_HASCLASSVISIBILITY`` is defined). Never add -ffast-math: it changes NaN handling
(docs/codegen.md).

:func:`compile_c` is the one place a compiler is run; :func:`build_library`, :func:`build_program`
(the SIL, the golden replay, sanitizer and single-precision builds), :func:`compile_object`
(strict-warning, stack-usage and symbol checks), the libFuzzer target, the processor-in-the-loop
programs (:func:`build_target_program`, cross-compiled for :data:`TARGETS`) and the emulator's
instruction-counting plugin (:func:`build_plugin`) all go through it, with the flag sets named
below. The callers pass the source files: this module knows no folder of the runtime.

Beside the library a small ``.json`` records the sha256 of the C source it was built from and of the
library itself, so that the runtime can tell a stale library from a current one, and a damaged one
(truncated by a full disk, replaced by hand) from a whole one before it maps it: a truncated shared
object crashes the process that loads it (``SIGBUS``), it raises nothing.
"""

from __future__ import annotations

import argparse
import fcntl
import functools
import hashlib
import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GeneratedDir = Path | None
GENERATED = ROOT / "generated"
LIBRARY = ROOT / "build" / "libhgv.so"

#: libm's functions never set errno for the generated code: it never reads errno, and the flag leaves
#: every value unchanged (IEEE results are the same). Without errno, exp, log and sqrt are pure, so
#: the compiler moves each into the branch of the ``if_else`` that uses it (fal's |e|^a, eq. 8, is
#: then computed only outside fal's linear zone) and emits sqrt as one instruction.
MATH_FLAGS = ("-fno-math-errno",)
CFLAGS = (
    "-std=c99", "-O2", *MATH_FLAGS, "-fPIC", "-Wall", "-Wextra", "-Werror",
    # CasADi's entry points take iw/w/mem even when a function needs none (docs/codegen.md).
    "-Wno-unused-parameter",
    "-fvisibility=hidden", "-DGCC_HASCLASSVISIBILITY",
)
#: A harness program's flags: the library's, so that it links the very object libhgv.so is made of
#: (:func:`generated_object`; position-independent code and hidden symbols are harmless in a program).
PROGRAM_FLAGS = CFLAGS
#: ISO C, pedantic, every warning an error: the embedded gate of the wrapper and the generated code.
PEDANTIC_FLAGS = ("-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror")
#: What the wrapper alone must also pass.
WRAPPER_STRICT_FLAGS = (*PEDANTIC_FLAGS, "-Wconversion", "-Wshadow")
#: AddressSanitizer and UndefinedBehaviorSanitizer, any report fatal; at -O0 (appended after a
#: build's -O2, so it wins). Unoptimised code keeps every access the source makes, so the checks
#: see at least what they see at -O1, and the generated file compiles in a quarter of the time
#: (11 s against 42 s with gcc 12); the sanitized runs are short, their slowdown is not felt.
SANITIZER_FLAGS = ("-O0", "-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-g")
#: Single precision: casadi_real is float and so is every literal.
FLOAT_FLAGS = ("-Dcasadi_real=float", "-fsingle-precision-constant")
#: The clean single-precision compile (no silent promotion to double).
FLOAT_STRICT_FLAGS = ("-std=c99", "-O2", *MATH_FLAGS, *FLOAT_FLAGS, "-Wall", "-Wextra", "-Wdouble-promotion", "-Werror")
#: The embeddable build: optimised for size, every function and object in its own section, the
#: unreferenced ones dropped at link time (the plant and the whole-run function never reach it).
FOOTPRINT_FLAGS = ("-std=c99", "-Os", *MATH_FLAGS, "-ffunction-sections", "-fdata-sections", "-Wl,--gc-sections",
                   "-Wall", "-Wextra", "-Wno-unused-parameter", "-Werror")
#: libFuzzer with the sanitizers (clang).
FUZZ_FLAGS = ("-std=c99", "-O1", "-g", "-fsanitize=fuzzer,address,undefined", "-fno-sanitize-recover=all",
              "-Wall", "-Wextra", "-Wno-unused-parameter", "-Werror")


#: The cross compiler of the processor-in-the-loop targets (Debian package gcc-arm-none-eabi).
TARGET_CC = "arm-none-eabi-gcc"
#: picolibc with semihosting: no start-up code of the project's own; stdio, files and exit(n)
#: reach the host through the emulator (Debian package picolibc-arm-none-eabi).
PICOLIBC_FLAGS = ("--specs=picolibc.specs", "--oslib=semihost", "--crt0=semihost", "-DPICOLIBC_DOUBLE_PRINTF_SCANF")
#: The mps2 boards' memory as picolibc's linker script reads it: 4 MiB of code at 0x0, 4 MiB of
#: data at 0x20000000. The stack starts at the top of the data memory and grows down towards the
#: heap, which begins after .bss: megabytes apart in these programs.
TARGET_MEMORY_FLAGS = ("-Wl,--defsym=__flash=0x0", "-Wl,--defsym=__flash_size=0x400000",
                       "-Wl,--defsym=__ram=0x20000000", "-Wl,--defsym=__ram_size=0x400000")
#: What every target program is compiled with: ISO C99, no contraction of a*b+c into a fused
#: multiply-add (GCC's default -ffp-contract=fast emits vfma.f64 on the M7 and changes the last
#: bits against the host), section garbage collection, every warning an error.
TARGET_FLAGS = ("-std=c99", "-ffp-contract=off", *MATH_FLAGS, "-ffunction-sections", "-fdata-sections",
                "-Wl,--gc-sections", "-Wall", "-Wextra", "-Wno-unused-parameter", "-Werror")


@dataclass(frozen=True)
class Target:
    """A processor-in-the-loop target: the QEMU board, the CPU flags, the arithmetic."""

    name: str
    board: str  # qemu-system-arm -M
    cpu: str
    cpu_flags: tuple[str, ...]
    precision_flags: tuple[str, ...]  # () for double, FLOAT_FLAGS for the single-precision build
    precision: str
    #: The single-precision elementary functions (sinf, expf, ...) instead of libm's double ones:
    #: the caller force-includes its header (runtime/embedded/c/hgv_float_math.h).
    float_math: bool = False


TARGETS: dict[str, Target] = {
    "m7": Target("m7", "mps2-an500", "Cortex-M7", ("-mcpu=cortex-m7", "-mfpu=fpv5-d16", "-mfloat-abi=hard", "-mthumb"),
                 (), "double (FPv5 double-precision FPU)"),
    "m4f": Target("m4f", "mps2-an386", "Cortex-M4F", ("-mcpu=cortex-m4", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard",
                                                       "-mthumb"), FLOAT_FLAGS,
                  "single (casadi_real = float on the FPv4 single-precision FPU; libm's double in software)"),
    "m4f-float-libm": Target("m4f-float-libm", "mps2-an386", "Cortex-M4F", ("-mcpu=cortex-m4", "-mfpu=fpv4-sp-d16",
                                                                           "-mfloat-abi=hard", "-mthumb"),
                             FLOAT_FLAGS, "single, with libm's float functions (sinf, expf, ...)", float_math=True),
}


class BuildError(RuntimeError):
    """The C compiler failed; the message carries its command line and stderr."""


def compiler(cc: str | None = None) -> list[str]:
    """The compiler command: ``cc``, else ``$CC``, else ``gcc``."""
    return shlex.split(cc or os.environ.get("CC") or "gcc")


def compile_c(args: Sequence[str], what: str, cc: str | None = None, cwd: Path | None = None) -> None:
    """Run the compiler with ``args``; raise :class:`BuildError` with the command and stderr."""
    cmd = [*compiler(cc), *args]
    proc = _run_compiler(cmd, cwd)
    if proc.returncode != 0:
        raise BuildError(f"{what} failed ({shlex.join(cmd)}):\n{proc.stderr}")


def _run_compiler(cmd: Sequence[str], cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """``cmd`` run, its output captured; :class:`BuildError` naming the compiler when it cannot be run
    (``CC`` names no program): said as the compiler's, not as a traceback."""
    try:
        return subprocess.run(cmd, capture_output=True, text=True, check=False, cwd=cwd)
    except OSError as exc:
        raise BuildError(f"the C compiler {cmd[0]} cannot be run ({shlex.join(cmd[:1])}): {exc}") from exc


def sidecar(lib: Path) -> Path:
    """Path of the build record written beside ``lib``."""
    return lib.with_name(lib.name + ".json")


def source_digest(src_dir: Path = GENERATED) -> str:
    """sha256 of the generated C source."""
    return hashlib.sha256((src_dir / "hgv.c").read_bytes()).hexdigest()


def file_digest(path: Path) -> str:
    """sha256 of a file's bytes."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _recorded(lib: Path, key: str) -> str | None:
    try:
        got = json.loads(sidecar(lib).read_text()).get(key)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, AttributeError):
        return None
    return got if isinstance(got, str) else None


def recorded_source(lib: Path) -> str | None:
    """The sha256 of the ``hgv.c`` that ``lib`` was built from, per its build record (None: no record)."""
    return _recorded(lib, "source_sha256")


def intact(lib: Path) -> bool:
    """True when ``lib``'s bytes are the ones its build record says were written (sha256; about 2 ms
    for the 1.4 MB library): a library truncated by a full disk or replaced since is not, nor one
    whose record predates the library's sha256 (it is rebuilt, never mapped unchecked)."""
    want = _recorded(lib, "library_sha256")
    try:
        return want is not None and file_digest(lib) == want
    except OSError:
        return False


def is_current(lib: Path, source_sha256: str) -> bool:
    """True when ``lib`` exists, whole (:func:`intact`), and was built from the C source with that sha256."""
    return lib.exists() and recorded_source(lib) == source_sha256 and intact(lib)


def build_library(src_dir: Path = GENERATED, out: Path = LIBRARY, cc: str | None = None,
                  extra_flags: tuple[str, ...] = (), extra_sources: Sequence[Path] = (),
                  include: Sequence[Path] = (), flags: Sequence[str] = CFLAGS) -> Path:
    """Compile ``src_dir/hgv.c`` (and ``extra_sources``) to ``out`` atomically and write its build
    record: ``flags`` (:data:`CFLAGS`; another revision's to rebuild its library as it shipped),
    then ``extra_flags``. The checkout's ``generated/hgv.c`` is linked from its cached object
    (:func:`generated_object`), the one the harness programs and the FMUs link: the 1 MB file is
    compiled once for all of them."""
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=out.name + ".", suffix=".tmp", dir=out.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    incs = [f"-I{d}" for d in (src_dir, *include)] if extra_sources else []
    source_sha256 = source_digest(src_dir)  # before the compile: the record names the bytes compiled
    try:
        compiling = [f for f in (*flags, *extra_flags) if not f.startswith("-Wl,")]  # the linker's are for the link
        source = str(generated_object(compiling, (), cc, src_dir)) if src_dir == GENERATED else str(src_dir / "hgv.c")
        args = [*flags, *extra_flags, "-shared", *incs, source, *map(str, extra_sources), "-o", str(tmp), "-lm"]
        compile_c(args, f"compiling {src_dir / 'hgv.c'}", cc)
        _unchanged(src_dir, source_sha256, source_digest)
        library_sha256 = file_digest(tmp)
        # A new inode, never an overwrite of a mapped file: a process that has the old library
        # loaded keeps it, and the next dlopen of this path sees the new one.
        os.replace(tmp, out)
    finally:
        tmp.unlink(missing_ok=True)
    record = {"source_sha256": source_sha256, "library_sha256": library_sha256,
              "command": [*compiler(cc), *(str(out) if c == str(tmp) else c for c in args)]}
    _write_atomic(sidecar(out), json.dumps(record, indent=2) + "\n")
    return out


def _cache_root() -> Path:
    """Where the kept artefacts go: ``build/`` in a checkout; in an installed wheel (no
    ``generated/`` beside this package, whose folder may be a read-only system one) the user's
    cache folder, ``$XDG_CACHE_HOME/hgv-neso-control`` (``~/.cache`` when unset), the runtime's own."""
    if GENERATED.is_dir():
        return ROOT / "build"
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "hgv-neso-control"


#: Objects of the generated file, one per compiler, flags and source (:func:`generated_object`).
OBJECTS = _cache_root() / "objects"
#: Shared libraries, one per compiler, flags and sources (:func:`library_entry`).
LIBRARIES = _cache_root() / "libraries"
#: Days an unused object or library is kept.
OBJECT_DAYS = 7
#: Seconds after which a temporary file of the object cache is an orphan (a compile killed by
#: SIGKILL or a power cut, which no ``finally`` removes): one compile of hgv.c takes 10-15 s.
ORPHAN_SECONDS = 3_600.0


def _write_atomic(path: Path, text: str) -> None:
    """``text`` to ``path`` through a temporary file beside it: a reader sees the old file or the
    whole new one, and an interrupted or failed write (Ctrl-C, a full disk) leaves neither a
    half-written file nor the temporary one."""
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, 0o644)  # a record is no secret (mkstemp's 0600 would hide it from the other users)
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    finally:
        Path(tmp).unlink(missing_ok=True)


@contextmanager
def _exclusive(path: Path) -> Iterator[None]:
    """An exclusive lock on ``path`` (created) for the block: two processes that want the same
    artefact at once (the test suite's workers, two sessions) compile it once, the second waiting
    for the first and then finding it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def _once(out: Path, done: Path, build: Callable[[], object], prune: Callable[[float], None]) -> Path:
    """``out``, made by ``build()`` when ``done`` (the last file ``build`` writes) is missing, under a
    lock beside it; its use refreshes its time, and ``prune(t)`` then removes what was last used
    before t, :data:`OBJECT_DAYS` days ago."""
    if not done.exists():
        with _exclusive(out.with_name(out.name + ".lock")):
            if not done.exists():
                build()
        prune(time.time() - OBJECT_DAYS * 86_400.0)
    try:
        os.utime(done)  # used: kept
    except OSError:  # a read-only cache (a mount, another user's): it serves, its use goes unrecorded
        pass
    return out


def _prune_orphans(temporaries: Iterator[Path]) -> None:
    """Remove the temporary files older than :data:`ORPHAN_SECONDS`: a killed compile's or record
    write's, never renamed (a younger one may be another process's, under way)."""
    orphaned = time.time() - ORPHAN_SECONDS
    for tmp in temporaries:
        try:
            if tmp.stat().st_mtime < orphaned:
                tmp.unlink(missing_ok=True)
        except FileNotFoundError:  # renamed or removed by its writer meanwhile
            pass


def _prune_objects(before: float) -> None:
    _prune_orphans(OBJECTS.glob("hgv-*.tmp"))
    for record in OBJECTS.glob("hgv-*.o.sha256"):
        if record.stat().st_mtime < before:  # the record is what a use refreshes
            record.unlink(missing_ok=True)
            record.with_suffix("").unlink(missing_ok=True)
    for obj in OBJECTS.glob("hgv-*.o"):  # one without a record: an interrupted write, or an older checkout's
        if not _object_record(obj).exists() and obj.stat().st_mtime < before:
            obj.unlink(missing_ok=True)


def _prune_libraries(cache: Path) -> Callable[[float], None]:
    def prune(before: float) -> None:
        _prune_orphans(cache.glob("*/libhgv.so.*.tmp"))
        for record in cache.glob("*/libhgv.so.json"):
            if record.stat().st_mtime < before:
                shutil.rmtree(record.parent, ignore_errors=True)
    return prune


def _content_key(cmd: Sequence[str], args: Sequence[str], files: Sequence[Path]) -> str:
    """sha256 of the compiler's identity, its arguments (and the content of any file an argument
    names) and the content of ``files``."""
    key = hashlib.sha256(_compiler_version(tuple(cmd)))
    for part in (*cmd, *args):
        key.update(part.encode() + b"\0")
        if os.path.isfile(part):
            key.update(Path(part).read_bytes())
    for f in files:
        key.update(str(f.name).encode() + b"\0" + f.read_bytes())
    return key.hexdigest()[:16]


def library_entry(src_dir: Path = GENERATED, cc: str | None = None, extra_sources: Sequence[Path] = (),
                  include: Sequence[Path] = (), cache: Path | None = None) -> Path:
    """:func:`build_library`'s library of ``src_dir/hgv.c`` and ``extra_sources`` (flags
    :data:`CFLAGS`), compiled once per content: kept in ``cache`` under the sha256 of the compiler's
    identity, the flags, the sources and every header of ``src_dir`` and ``include``, with its build
    record (written last: a library without one is being built); ``cache`` default :data:`LIBRARIES`.
    Returns the kept library; callers
    that load it in a process that may also load another build copy it (:func:`cached_library`)."""
    cache = LIBRARIES if cache is None else cache
    headers = sorted(h for d in (src_dir, *include) for h in Path(d).glob("*.h"))
    key = _content_key(compiler(cc), CFLAGS, [src_dir / "hgv.c", *extra_sources, *headers])
    out = cache / key / "libhgv.so"
    if sidecar(out).exists() and not intact(out):  # damaged since (a full disk, a hand): built again
        sidecar(out).unlink(missing_ok=True)
    try:
        return _once(out, sidecar(out), lambda: build_library(src_dir, out, cc, extra_sources=extra_sources,
                                                               include=include), _prune_libraries(cache))
    except OSError as exc:  # a full disk, a read-only folder: said as the cache's, not as a traceback
        raise BuildError(f"the library cache {cache} cannot keep {out}: {exc}") from exc


def cached_library(out: Path, src_dir: Path = GENERATED, cc: str | None = None,
                   extra_sources: Sequence[Path] = (), include: Sequence[Path] = (), cache: Path | None = None) -> Path:
    """:func:`library_entry`'s library copied to ``out`` with its build record (a new inode at a path of
    the caller's: dlopen caches a library by its path, so a test session's private path never maps
    another build's library). Written atomically."""
    entry = library_entry(src_dir, cc, extra_sources, include, cache)
    out.parent.mkdir(parents=True, exist_ok=True)
    for src, dst in ((entry, out), (sidecar(entry), sidecar(out))):
        fd, tmp = tempfile.mkstemp(prefix=dst.name + ".", suffix=".tmp", dir=dst.parent)
        os.close(fd)
        try:
            shutil.copyfile(src, tmp)
            os.replace(tmp, dst)
        finally:
            Path(tmp).unlink(missing_ok=True)
    return out


@functools.cache
def _compiler_version(cmd: tuple[str, ...]) -> bytes:
    return _run_compiler([*cmd, "--version"]).stdout.encode()


def generated_object(flags: Sequence[str], include: Sequence[Path], cc: str | None = None,
                     src_dir: Path = GENERATED) -> Path:
    """``src_dir/hgv.c`` compiled (``-c``) with ``flags``, kept in :data:`OBJECTS` under the sha256 of
    the compiler's identity, the flags (and the content of any file a flag names, such as a
    ``-include`` header), the include folders and the source with its folder's headers: a harness
    program links it instead of compiling the 1 MB file again (the test suite builds a dozen with
    the same flags). Written atomically, once (:func:`_once`: two processes that ask at once compile it
    once), with its sha256 beside it (written last): an object whose bytes are not those (truncated,
    replaced by hand) is compiled again, never linked; one unused for :data:`OBJECT_DAYS` days is removed."""
    key = _content_key(compiler(cc), [*flags, *map(str, include)], [])
    source = _source_state(src_dir)
    out = OBJECTS / f"hgv-{source[:16]}-{key}.o"
    record = _object_record(out)
    if record.exists() and not _object_intact(out):  # damaged since: compiled again below
        record.unlink(missing_ok=True)

    def build() -> None:
        fd, tmp_name = tempfile.mkstemp(prefix=out.name + ".", suffix=".tmp", dir=OBJECTS)
        os.close(fd)
        try:
            compile_object(src_dir / "hgv.c", Path(tmp_name), include, flags, cc, src_dir)
            _unchanged(src_dir, source, _source_state)
            digest = file_digest(Path(tmp_name))
            os.replace(tmp_name, out)
        finally:
            Path(tmp_name).unlink(missing_ok=True)
        _write_atomic(record, digest + "\n")

    try:
        _once(out, record, build, _prune_objects)
    except OSError as exc:  # a full disk, a read-only folder: said as the cache's, not as a traceback
        raise BuildError(f"the object cache {OBJECTS} cannot keep {out.name}: {exc}") from exc
    return out


def _source_state(src_dir: Path) -> str:
    """sha256 of ``src_dir/hgv.c`` and its folder's headers (what an object of it is named by)."""
    state = hashlib.sha256((src_dir / "hgv.c").read_bytes())
    for header in sorted(src_dir.glob("*.h")):
        state.update(header.read_bytes())
    return state.hexdigest()


def _unchanged(src_dir: Path, before: str, state: Callable[[Path], str]) -> None:
    """Refuse a compile whose source changed while it ran (``make generate`` in another shell): its
    output would be kept or recorded under the bytes it was not made from."""
    if state(src_dir) != before:
        raise BuildError(f"{src_dir / 'hgv.c'} changed while it was compiled (a generation beside the build?); "
                         "nothing was kept: build again")


def _object_record(obj: Path) -> Path:
    """The file beside a cached object that holds its sha256 (the last one written)."""
    return obj.with_name(obj.name + ".sha256")


def _object_intact(obj: Path) -> bool:
    """True when the cached object's bytes are those its record says were written."""
    try:
        return _object_record(obj).read_text().strip() == file_digest(obj)
    except OSError:
        return False


def build_program(out: Path, sources: Sequence[Path], include: Sequence[Path], flags: Sequence[str] = PROGRAM_FLAGS,
                  cc: str | None = None, src_dir: Path = GENERATED) -> Path:
    """Compile ``sources`` with ``flags``, then link them with ``generated/hgv.c`` compiled with the
    same flags (:func:`generated_object`), into the executable ``out``. The sources go first: a
    flag they refuse (the wrapper's checks) fails in a fraction of a second."""
    out = out.resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    incs = [f"-I{d}" for d in (src_dir, *include)]
    compiling = [f for f in flags if not f.startswith("-Wl,")]  # the linker's are for the link
    with tempfile.TemporaryDirectory(dir=out.parent) as tmp:
        objs = [compile_object(src, Path(tmp) / f"{i}_{src.stem}.o", include, compiling, cc, src_dir)
                for i, src in enumerate(sources)]
        gen = generated_object(compiling, (), cc, src_dir)  # hgv.c includes none of ``include``'s headers
        compile_c([*flags, *incs, str(gen), *map(str, objs), "-o", str(out), "-lm"], f"linking {out.name}", cc)
    return out


def compile_object(src: Path, out: Path, include: Sequence[Path], flags: Sequence[str], cc: str | None = None,
                   src_dir: Path = GENERATED) -> Path:
    """Compile one translation unit to the object ``out`` (``-c``), in ``out``'s folder."""
    out = out.resolve()  # the compiler runs in that folder: a relative path would name another
    out.parent.mkdir(parents=True, exist_ok=True)
    args = [*flags, *(f"-I{d}" for d in (src_dir, *include)), "-c", str(src), "-o", str(out)]
    compile_c(args, f"compiling {src.name}", cc, cwd=out.parent)
    return out


def build_target_program(target: Target, out: Path, sources: Sequence[Path], include: Sequence[Path],
                         opt: str = "-O2", extra: Sequence[str] = (), cc: str = TARGET_CC,
                         src_dir: GeneratedDir = None) -> Path:
    """Cross-compile ``generated/hgv.c`` with ``sources`` into the ELF ``out`` for ``target``
    (picolibc, semihosting, the board's memory; :data:`TARGET_FLAGS` at ``opt``, then ``extra``)."""
    src = GENERATED if src_dir is None else src_dir
    out.parent.mkdir(parents=True, exist_ok=True)
    args = [*target.cpu_flags, *TARGET_FLAGS, opt, *target.precision_flags, *extra, *PICOLIBC_FLAGS,
            *TARGET_MEMORY_FLAGS,
            *(f"-I{d}" for d in (src, *include)), str(src / "hgv.c"), *map(str, sources), "-o", str(out), "-lm"]
    compile_c(args, f"building {out.name} for {target.cpu}", cc)
    return out


def build_plugin(src: Path, out: Path, cc: str | None = None) -> Path:
    """A QEMU TCG plugin (host code): a shared object, every warning an error."""
    out.parent.mkdir(parents=True, exist_ok=True)
    compile_c(["-shared", "-fPIC", "-O2", "-Wall", "-Wextra", "-Werror", str(src), "-o", str(out)],
              f"building the plugin {out.name}", cc)
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m codegen.build``: the shared library."""
    ap = argparse.ArgumentParser(prog="python -m codegen.build", description=__doc__.splitlines()[0])
    ap.add_argument("--src", type=Path, default=GENERATED)
    ap.add_argument("--out", type=Path, default=LIBRARY)
    ap.add_argument("--cc", default=None, help="C compiler (default: $CC or gcc)")
    args = ap.parse_args(argv)
    if not (args.src / "hgv.c").is_file():
        print(f"--src: {args.src / 'hgv.c'} does not exist (the folder of the generated C)", file=sys.stderr)
        return 2
    try:
        lib = cached_library(args.out, args.src, args.cc)
    except BuildError as exc:
        print(exc, file=sys.stderr)
        return 1
    except OSError as exc:  # the copy to --out: a full disk, a read-only or missing folder
        print(f"--out: {args.out} cannot be written: {exc}", file=sys.stderr)
        return 1
    print(f"built {lib}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
