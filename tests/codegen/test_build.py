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
    os.utime(kept[0], (0, 0))  # unused for decades: removed at the next compile
    (src / "hgv.c").write_text((src / "hgv.c").read_text() + "/* changed */\n")
    cb.build_program(tmp_path / "d", [main], [], flags, src_dir=src)
    assert len(seen) == 3  # another source: compiled again
    assert not kept[0].exists() and kept[1].exists() and len(list(cb.OBJECTS.glob("hgv-*.o"))) == 2


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_a_source_that_refuses_its_flags_fails_before_the_generated_file_compiles(
        small: tuple[Path, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    src, main = small
    main.write_text("#ifdef __FAST_MATH__\n#error refused\n#endif\n" + PROGRAM)
    seen = _compiles_of_hgv(monkeypatch)
    with pytest.raises(cb.BuildError, match="refused"):
        cb.build_program(tmp_path / "e", [main], [], ("-std=c99", "-ffast-math"), src_dir=src)
    assert seen == []
