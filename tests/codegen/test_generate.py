"""generated/ is what `make generate` writes now; the library's symbols are clean."""

from __future__ import annotations

import difflib
import json
import subprocess
from pathlib import Path

import pytest

from codegen import generate, registry
from runtime.backend.binding import GENERATED

FILES = ("hgv.c", "hgv.h", "hgv_layout.h", "MANIFEST.json")
# What the generated code may take from outside: libm only (no allocation, no stdio).
ALLOWED_UNDEFINED = {"atan2", "cos", "exp", "fmax", "fmin", "pow", "sin", "sincos", "sqrt", "tan", "fabs",
                     "log", "tanh", "asin", "acos", "atan", "floor", "ceil", "fmod"}
#: What GCC may call in any C environment, hosted or freestanding (its documentation requires
#: memcpy, memmove, memset and memcmp of every target): a zeroing or copying loop can become one.
COMPILER_RUNTIME = {"memcpy", "memmove", "memset", "memcmp"}
WEAK_RUNTIME = {"_ITM_deregisterTMCloneTable", "_ITM_registerTMCloneTable", "__cxa_finalize", "__gmon_start__"}


def test_generated_is_up_to_date(tmp_path: Path) -> None:
    generate.generate(tmp_path)
    for name in FILES:
        fresh, committed = (tmp_path / name).read_bytes(), (GENERATED / name).read_bytes()
        if fresh != committed:
            diff = "".join(list(difflib.unified_diff(committed.decode().splitlines(True),
                                                     fresh.decode().splitlines(True),
                                                     f"generated/{name}", f"fresh/{name}"))[:40])
            pytest.fail(f"generated/{name} is stale: run make generate and commit it\n{diff}")


def test_manifest_describes_the_registry() -> None:
    man = json.loads((GENERATED / "MANIFEST.json").read_text())
    funcs = registry.functions()
    assert [f["name"] for f in man["functions"]] == [f.name() for f in funcs]
    for spec, f in zip(man["functions"], funcs):
        assert [io["name"] for io in spec["inputs"]] == f.name_in()
        assert [io["name"] for io in spec["outputs"]] == f.name_out()
        assert [io["shape"] for io in spec["inputs"]] == [[f.size1_in(i), f.size2_in(i)] for i in range(f.n_in())]
        assert spec["n_instructions"] == f.n_instructions()
    assert man["model_sha256"] == generate.source_hash()
    import casadi

    assert man["casadi_version"] == casadi.CasadiMeta.version() == "3.8.2"


def _nm(lib: Path, *flags: str) -> list[list[str]]:
    out = subprocess.run(["nm", "-D", *flags, str(lib)], check=True, capture_output=True, text=True).stdout
    return [line.split() for line in out.splitlines() if line.strip()]


def test_library_exports_only_hgv_symbols(lib_path: Path) -> None:
    exported = [row[-1] for row in _nm(lib_path, "--defined-only")]
    assert exported, "nothing exported"
    bad = [s for s in exported if not s.startswith("hgv_")]
    assert not bad, f"symbols without the hgv_ prefix: {bad}"
    assert "hgv_plant_step" in exported and "hgv_casadi_int_size" in exported


def test_library_uses_no_allocation_or_stdio(lib_path: Path) -> None:
    undefined = {row[-1].split("@")[0] for row in _nm(lib_path, "--undefined-only")}
    unexpected = undefined - ALLOWED_UNDEFINED - WEAK_RUNTIME - COMPILER_RUNTIME
    assert not unexpected, f"the library needs more than libm: {sorted(unexpected)}"
    assert not undefined & {"malloc", "free", "calloc", "realloc", "printf", "fprintf", "puts", "fopen"}


