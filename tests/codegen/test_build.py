"""The harness programs' builds: the generated file compiled once per compiler, flags and source."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from codegen import build as cb

PROGRAM = """#include <stdio.h>
#include "hgv.h"
int main(void) { printf("%d\\n", (int) hgv_casadi_real_size()); return 0; }
"""


@pytest.fixture
def small(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> tuple[Path, Path]:
    """A generated folder with a small hgv.c of the same API, and an object cache of the test's own."""
    src = tmp_path / "gen"
    src.mkdir()
    (src / "hgv.h").write_text("int hgv_casadi_real_size(void);\n")
    (src / "hgv.c").write_text('#include "hgv.h"\nint hgv_casadi_real_size(void) { return (int) sizeof(double); }\n')
    main = tmp_path / "main.c"
    main.write_text(PROGRAM)
    monkeypatch.setattr(cb, "OBJECTS", tmp_path / "objects")
    return src, main


def _compiles_of_hgv(monkeypatch: pytest.MonkeyPatch) -> list[Path]:
    seen: list[Path] = []
    real = cb.compile_object

    def counting(src: Path, *args: object, **kw: object) -> Path:
        if src.name == "hgv.c":
            seen.append(src)
        return real(src, *args, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(cb, "compile_object", counting)
    return seen


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_the_generated_object_is_compiled_once_per_flags_and_source(small: tuple[Path, Path], tmp_path: Path,
                                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    import subprocess

    src, main = small
    seen = _compiles_of_hgv(monkeypatch)
    flags = ("-std=c99", "-O2", "-Wall", "-Werror")
    monkeypatch.chdir(tmp_path)
    for name in ("a", "sub/b"):  # relative paths, as the Makefile's targets pass them
        exe = cb.build_program(Path(name), [main], [], flags, src_dir=src)
        assert subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout == "8\n"
    assert len(seen) == 1  # the second program linked the kept object
    cb.build_program(tmp_path / "c", [main], [], (*flags, "-O1"), src_dir=src)
    assert len(seen) == 2  # other flags: compiled again
    kept = sorted(cb.OBJECTS.glob("hgv-*.o"))
    assert len(kept) == 2
    os.utime(cb._object_record(kept[0]), (0, 0))  # unused for decades: removed at the next compile
    (src / "hgv.c").write_text((src / "hgv.c").read_text() + "/* changed */\n")
    cb.build_program(tmp_path / "d", [main], [], flags, src_dir=src)
    assert len(seen) == 3  # another source: compiled again
    assert not kept[0].exists() and kept[1].exists() and len(list(cb.OBJECTS.glob("hgv-*.o"))) == 2


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_the_library_links_the_programs_object_and_a_damaged_object_is_compiled_again(
        small: tuple[Path, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import subprocess

    src, main = small
    monkeypatch.setattr(cb, "GENERATED", src)  # the checkout's generated folder: its object is cached
    seen = _compiles_of_hgv(monkeypatch)
    lib = cb.build_library(src, tmp_path / "libhgv.so")
    exe = cb.build_program(tmp_path / "p", [main], [], cb.CFLAGS, src_dir=src)
    assert len(seen) == 1  # one compile of hgv.c for the library and the program
    (obj,) = cb.OBJECTS.glob("hgv-*.o")
    obj.write_bytes(b"")  # truncated (a hand, a full disk): it would give a library without a symbol
    lib = cb.build_library(src, tmp_path / "libhgv.so")
    assert len(seen) == 2  # compiled again, not linked as found
    symbols = subprocess.run(["nm", str(lib)], capture_output=True, text=True, check=True).stdout
    assert "hgv_casadi_real_size" in symbols  # (hidden, as CFLAGS make every symbol the code does not export)
    assert subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout == "8\n"


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_a_source_that_refuses_its_flags_fails_before_the_generated_file_compiles(
        small: tuple[Path, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    src, main = small
    main.write_text("#ifdef __FAST_MATH__\n#error refused\n#endif\n" + PROGRAM)
    seen = _compiles_of_hgv(monkeypatch)
    with pytest.raises(cb.BuildError, match="refused"):
        cb.build_program(tmp_path / "e", [main], [], ("-std=c99", "-ffast-math"), src_dir=src)
    assert seen == []


COUNTING_CC = """#!/bin/sh
# gcc, with each compile (not --version) logged and slowed, so that two processes overlap
case "$*" in *--version*) ;; *) echo compile >> "{log}"; sleep 0.5 ;; esac
exec gcc "$@"
"""


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_a_library_is_compiled_once_per_content_and_each_caller_gets_its_own_copy(
        small: tuple[Path, Path], tmp_path: Path) -> None:
    src, _ = small
    log, cc = tmp_path / "compiles.log", tmp_path / "cc.sh"
    cc.write_text(COUNTING_CC.format(log=log))
    cc.chmod(0o755)
    cache = tmp_path / "libraries"
    entry = cb.library_entry(src, str(cc), cache=cache)
    assert cb.library_entry(src, str(cc), cache=cache) == entry and log.read_text().count("compile") == 1
    a = cb.cached_library(tmp_path / "a" / "lib.so", src, str(cc), cache=cache)
    assert a.read_bytes() == entry.read_bytes() and cb.is_current(a, cb.source_digest(src))
    assert a.stat().st_ino != entry.stat().st_ino  # a path of the caller's: its own inode
    entry.write_bytes(entry.read_bytes()[:100])  # truncated since: not taken, compiled again
    assert cb.intact(cb.library_entry(src, str(cc), cache=cache)) and log.read_text().count("compile") == 2
    (src / "hgv.h").write_text((src / "hgv.h").read_text() + "/* a header changed */\n")
    assert cb.library_entry(src, str(cc), cache=cache) != entry  # any header of the folder is content


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_two_processes_asking_at_once_compile_the_library_once(small: tuple[Path, Path], tmp_path: Path) -> None:
    import subprocess
    import sys

    src, _ = small
    log, cc = tmp_path / "compiles.log", tmp_path / "cc.sh"
    cc.write_text(COUNTING_CC.format(log=log))
    cc.chmod(0o755)
    code = (f"from pathlib import Path; from codegen import build as cb; "
            f"print(cb.library_entry(Path({str(src)!r}), {str(cc)!r}, cache=Path({str(tmp_path / 'libraries')!r})))")
    procs = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True) for _ in range(2)]
    outs = [p.communicate(timeout=60)[0].strip() for p in procs]
    assert [p.returncode for p in procs] == [0, 0] and outs[0] == outs[1]
    assert log.read_text().count("compile") == 1


def _no_room(monkeypatch: pytest.MonkeyPatch, suffix: str) -> None:
    """A full disk at the rename of a file whose name ends with ``suffix`` (its bytes are written)."""
    import errno

    real = os.replace

    def full(src: str | Path, dst: str | Path) -> None:
        if str(dst).endswith(suffix):
            raise OSError(errno.ENOSPC, "No space left on device")
        real(src, dst)

    monkeypatch.setattr(os, "replace", full)


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_a_full_disk_at_the_objects_record_leaves_no_temporary_file_and_the_next_build_recovers(
        small: tuple[Path, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import subprocess

    src, main = small
    seen = _compiles_of_hgv(monkeypatch)
    with monkeypatch.context() as m:
        _no_room(m, ".o.sha256")
        with pytest.raises(cb.BuildError, match=f"object cache {cb.OBJECTS}.*No space left"):
            cb.build_program(tmp_path / "p", [main], [], cb.CFLAGS, src_dir=src)
    assert sorted(p.name.endswith(".tmp") for p in cb.OBJECTS.iterdir()) == [False, False]  # the object, its lock
    exe = cb.build_program(tmp_path / "p", [main], [], cb.CFLAGS, src_dir=src)
    assert len(seen) == 2  # an object without its record is never linked: compiled again
    assert subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout == "8\n"


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_a_full_disk_at_the_librarys_record_leaves_no_half_written_record(
        small: tuple[Path, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    src, _ = small
    lib = cb.build_library(src, tmp_path / "libhgv.so")
    before = cb.sidecar(lib).read_text()
    assert cb.sidecar(lib).stat().st_mode & 0o044 == 0o044  # readable by all, as any file the build writes
    (src / "hgv.c").write_text((src / "hgv.c").read_text() + "/* changed */\n")
    real = Path.write_text

    def half(self: Path, text: str, *args: object, **kw: object) -> int:  # the disk fills mid-write
        if self.name.startswith("libhgv.so.json"):
            real(self, text[: len(text) // 2])
            raise OSError(28, "No space left on device")
        return real(self, text, *args, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(Path, "write_text", half)
    _no_room(monkeypatch, "libhgv.so.json")
    with pytest.raises(OSError, match="No space left"):
        cb.build_library(src, lib)
    assert cb.sidecar(lib).read_text() in (before, "")  # never half a record (the old one, at worst)
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")] == []


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_the_temporary_files_of_a_killed_compile_are_removed_by_a_later_one(
        small: tuple[Path, Path], tmp_path: Path) -> None:
    src, main = small
    cb.OBJECTS.mkdir(parents=True)
    orphans = [cb.OBJECTS / "hgv-0-0.o.k1l2.tmp", cb.OBJECTS / "hgv-0-0.o.sha256.k1l2.tmp"]  # SIGKILL: no finally
    for orphan in orphans:
        orphan.write_bytes(b"\x7fELF half")
        os.utime(orphan, (0, 0))
    running = cb.OBJECTS / "hgv-1-1.o.r3n4.tmp"  # another process's compile, under way
    running.write_bytes(b"")
    cb.build_program(tmp_path / "p", [main], [], cb.CFLAGS, src_dir=src)
    assert not any(o.exists() for o in orphans) and running.exists()


def test_an_installed_wheel_keeps_its_objects_in_the_users_cache_not_beside_the_package(tmp_path: Path) -> None:
    import subprocess
    import sys

    site = tmp_path / "site"  # an installed package: codegen/ without generated/ beside it
    shutil.copytree(Path(cb.__file__).parent, site / "codegen", ignore=shutil.ignore_patterns("__pycache__"))
    code = "from codegen import build as cb; print(cb.OBJECTS); print(cb.LIBRARIES)"
    env = {**os.environ, "PYTHONPATH": str(site), "XDG_CACHE_HOME": str(tmp_path / "cache")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env,
                         cwd=tmp_path).stdout.split()
    assert out == [str(tmp_path / "cache" / "hgv-neso-control" / n) for n in ("objects", "libraries")]


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_a_read_only_cache_still_serves_its_whole_objects(small: tuple[Path, Path], tmp_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    import errno
    import subprocess

    src, main = small
    cb.build_program(tmp_path / "p", [main], [], cb.CFLAGS, src_dir=src)
    seen = _compiles_of_hgv(monkeypatch)

    def read_only(*args: object, **kw: object) -> None:  # a read-only mount: not even the times change
        raise OSError(errno.EROFS, "Read-only file system")

    monkeypatch.setattr(os, "utime", read_only)
    exe = cb.build_program(tmp_path / "q", [main], [], cb.CFLAGS, src_dir=src)
    assert seen == [] and subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout == "8\n"


def test_the_command_names_a_missing_source_folder_or_compiler(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                               monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(cb, "LIBRARIES", tmp_path / "libraries")  # the test's own cache
    assert cb.main(["--src", str(tmp_path / "nowhere"), "--out", str(tmp_path / "lib.so")]) == 2
    assert f"--src: {tmp_path / 'nowhere' / 'hgv.c'} does not exist" in capsys.readouterr().err
    (tmp_path / "gen").mkdir()
    (tmp_path / "gen" / "hgv.c").write_text("int x;\n")
    assert cb.main(["--src", str(tmp_path / "gen"), "--out", str(tmp_path / "lib.so"),
                    "--cc", str(tmp_path / "no-cc")]) == 1
    assert f"the C compiler {tmp_path / 'no-cc'} cannot be run" in capsys.readouterr().err
    assert not (tmp_path / "lib.so").exists()
    (tmp_path / "a-file").write_text("")
    out = tmp_path / "a-file" / "lib.so"
    assert cb.main(["--src", str(tmp_path / "gen"), "--out", str(out)]) == 1
    assert f"--out: {out} cannot be written" in capsys.readouterr().err


def _damage(obj: Path, how: str, other: Path) -> None:
    record = cb._object_record(obj)
    if how == "zero bytes":
        obj.write_bytes(b"")
    elif how == "another object's bytes":
        obj.write_bytes(other.read_bytes())
    elif how == "record edited":
        record.write_text("0" * 64 + "\n")
    elif how == "record deleted":
        record.unlink()
    elif how == "object deleted":
        obj.unlink()


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
@pytest.mark.parametrize("how", ["zero bytes", "another object's bytes", "record edited", "record deleted",
                                 "object deleted"])
def test_a_damaged_object_or_record_is_compiled_again_never_linked(
        small: tuple[Path, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch, how: str) -> None:
    import subprocess

    src, main = small
    flags = ("-std=c99", "-O2", "-Wall", "-Werror")
    cb.build_program(tmp_path / "p", [main], [], flags, src_dir=src)
    (obj,) = cb.OBJECTS.glob("hgv-*.o")
    other = cb.generated_object((*flags, "-g"), (), None, src)  # another key's object (other bytes)
    assert other.read_bytes() != obj.read_bytes()
    _damage(obj, how, other)
    seen = _compiles_of_hgv(monkeypatch)
    exe = cb.build_program(tmp_path / "q", [main], [], flags, src_dir=src)
    assert len(seen) == 1 and cb._object_intact(obj)
    assert subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout == "8\n"


CHANGING_CC = """#!/bin/sh
# gcc, with the generated file rewritten (make generate in another shell) as its compile starts
case "$*" in *--version*) ;; *hgv.c*) sed -i 's/sizeof(double)/sizeof(float)/' "{src}" ;; esac
exec gcc "$@"
"""


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_a_source_changed_during_its_compile_is_never_kept_under_the_old_sources_key(
        small: tuple[Path, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    src, main = small
    cc = tmp_path / "cc.sh"
    cc.write_text(CHANGING_CC.format(src=src / "hgv.c"))
    cc.chmod(0o755)
    with pytest.raises(cb.BuildError, match="changed while it was compiled"):
        cb.generated_object(cb.CFLAGS, (), str(cc), src)
    assert list(cb.OBJECTS.glob("hgv-*.o")) == []  # no object of the new bytes under the old bytes' name
    (src / "hgv.c").write_text((src / "hgv.c").read_text().replace("float", "double"))
    monkeypatch.setattr(cb, "GENERATED", src)
    with pytest.raises(cb.BuildError, match="changed while it was compiled"):
        cb.build_library(src, tmp_path / "libhgv.so", str(cc))
    assert not (tmp_path / "libhgv.so").exists()


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_a_full_disk_in_the_library_cache_is_the_caches_error_and_leaves_no_temporary_file(
        small: tuple[Path, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    src, _ = small
    cache = tmp_path / "libraries"
    _no_room(monkeypatch, "libhgv.so")
    with pytest.raises(cb.BuildError, match=f"library cache {cache} .*No space left"):
        cb.library_entry(src, cache=cache)
    assert [p.name for p in cache.rglob("*") if p.is_file()] == ["libhgv.so.lock"]


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_the_temporary_files_of_a_killed_library_build_are_removed_by_a_later_one(
        small: tuple[Path, Path], tmp_path: Path) -> None:
    src, _ = small
    cache = tmp_path / "libraries"
    orphan = cache / "0123456789abcdef" / "libhgv.so.k1l2.tmp"  # SIGKILL in a link: no finally
    orphan.parent.mkdir(parents=True)
    orphan.write_bytes(b"\x7fELF half")
    os.utime(orphan, (0, 0))
    running = cache / "fedcba9876543210" / "libhgv.so.r3n4.tmp"  # another process's link, under way
    running.parent.mkdir()
    running.write_bytes(b"")
    cb.library_entry(src, cache=cache)
    assert not orphan.exists() and running.exists()
