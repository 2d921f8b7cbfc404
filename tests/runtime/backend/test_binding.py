"""The binding refuses a library that does not match generated/, saying rebuild and naming it."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from codegen.build import build_library, intact, is_current, sidecar, source_digest
from runtime.backend.binding import GENERATED, Library, load
from runtime.errors import LibraryError

ROOT = Path(__file__).resolve().parents[3]
GENERATED_SOURCE = source_digest(GENERATED)


def _copy_generated(tmp_path: Path) -> Path:
    gen = tmp_path / "generated"
    shutil.copytree(GENERATED, gen)
    return gen


def _copy_library(tmp_path: Path, lib_path: Path) -> Path:
    lib = tmp_path / "libhgv.so"
    shutil.copy(lib_path, lib)
    shutil.copy(sidecar(lib_path), sidecar(lib))
    return lib


def test_missing_library_says_build(tmp_path: Path) -> None:
    with pytest.raises(LibraryError, match=r"libhgv\.so not found: build it"):
        Library(tmp_path / "libhgv.so", GENERATED)


def test_library_built_from_other_source_says_rebuild(tmp_path: Path, lib_path: Path) -> None:
    lib = tmp_path / "libhgv.so"
    shutil.copy(lib_path, lib)
    sidecar(lib).write_text(json.dumps({"source_sha256": "0" * 64}))
    with pytest.raises(LibraryError, match=rf"{lib}.*built from another hgv.c.*rebuild"):
        Library(lib, GENERATED)


_LOAD = "import sys\nfrom runtime.backend.binding import Library\ntry:\n    Library(sys.argv[1])\n" \
        "except Exception as exc:\n    print(exc)\n"


def test_a_truncated_library_is_refused_before_it_is_mapped(tmp_path: Path, lib_path: Path) -> None:
    # a full disk or a killed copy leaves the first bytes: mapped, they killed the process with SIGBUS
    lib = _copy_library(tmp_path, lib_path)
    with open(lib, "r+b") as f:
        f.truncate(1000)
    assert not is_current(lib, GENERATED_SOURCE) and not intact(lib)
    proc = subprocess.run([sys.executable, "-c", _LOAD, str(lib)], capture_output=True, text=True, check=False,
                          cwd=ROOT)
    assert proc.returncode == 0, (proc.returncode, proc.stderr)
    assert f"{lib} does not match generated/ (its bytes are not the ones libhgv.so.json records" in proc.stdout
    assert is_current(lib_path, GENERATED_SOURCE)  # the whole one is current


def test_manifest_shape_mismatch_is_caught(tmp_path: Path, lib_path: Path) -> None:
    gen = _copy_generated(tmp_path)
    man = json.loads((gen / "MANIFEST.json").read_text())
    spec = next(f for f in man["functions"] if f["name"] == "hgv_plant_step")
    spec["inputs"][0]["shape"] = [13, 1]
    (gen / "MANIFEST.json").write_text(json.dumps(man))
    lib = _copy_library(tmp_path, lib_path)
    with pytest.raises(LibraryError, match=r"hgv_plant_step input 'x' is \[12, 1\].*manifest \[13, 1\].*rebuild"):
        Library(lib, gen)


def test_manifest_name_mismatch_is_caught(tmp_path: Path, lib_path: Path) -> None:
    gen = _copy_generated(tmp_path)
    man = json.loads((gen / "MANIFEST.json").read_text())
    man["functions"][0]["outputs"][0]["name"] = "temp"
    (gen / "MANIFEST.json").write_text(json.dumps(man))
    lib = _copy_library(tmp_path, lib_path)
    with pytest.raises(LibraryError, match=r"output 0 is 'temperature', manifest 'temp'"):
        Library(lib, gen)


@pytest.mark.slow  # the library compiled from scratch (about 30 s); make test-slow
def test_auto_build_builds_a_missing_library(tmp_path: Path) -> None:
    lib = load(tmp_path / "libhgv.so", GENERATED, auto_build=True)
    out = lib["hgv_atmosphere"](altitude=0.0)
    assert out["pressure"][0] == 101325.0


def test_unknown_function_and_input_are_named(lib: Library) -> None:
    with pytest.raises(LibraryError, match="no function 'hgv_nothing'"):
        lib["hgv_nothing"]
    with pytest.raises(KeyError, match="has no input 'y'"):
        lib["hgv_euler_angles"](y=np.zeros(12))


def test_calls_reuse_buffers(lib: Library) -> None:
    f = lib["hgv_kinematics_matrix"]
    buf = f.out["N"]
    f.inp["attitude"][:] = [0.1, 0.2, 0.3]
    f.call()
    first = buf.copy()
    f.inp["attitude"][:] = [0.0, 0.0, 0.0]
    f.call()
    assert f.out["N"] is buf and np.array_equal(buf, np.eye(3)) and not np.array_equal(first, buf)


def test_call_into_writes_the_given_array_and_leaves_the_buffer(lib: Library) -> None:
    f = lib["hgv_kinematics_matrix"]
    f.inp["attitude"][:] = [0.0, 0.0, 0.0]
    f.call()
    f.inp["attitude"][:] = [0.1, 0.2, 0.3]
    into = np.full(9, np.nan)
    f.call_into(N=into)
    assert np.array_equal(f.out["N"], np.eye(3))  # the buffer keeps the previous call's values
    f.call()
    assert np.array_equal(into, f.out["N"].ravel(order="F"))  # the same values, in column-major order
    ro = np.zeros(9)
    ro.setflags(write=False)
    for bad, why in ((np.zeros(8), "it has 8 elements"), (np.zeros((3, 3)).T, "it is not C-contiguous"),
                     (np.zeros(9, dtype=np.float32), "its dtype is not float64"), (ro, "it is read-only")):
        with pytest.raises(ValueError, match=f"output 'N' needs .*: {why}"):
            f.call_into(N=bad)
    with pytest.raises(KeyError, match="has no output 'M'"):
        f.call_into(M=np.zeros(9))
    f.inp["attitude"][:] = [0.0, 0.0, 0.0]
    f.call()  # a refused call_into left the buffer's pointer in place
    assert np.array_equal(f.out["N"], np.eye(3))


def test_build_failure_reports_compiler_stderr(tmp_path: Path) -> None:
    from codegen.build import BuildError

    src = tmp_path / "src"
    src.mkdir()
    (src / "hgv.c").write_text("int broken( {\n")
    with pytest.raises(BuildError, match="compiling .*hgv.c failed"):
        build_library(src, tmp_path / "out.so")


def test_a_library_serves_the_thread_that_loaded_it_and_refuses_another(lib_path: Path) -> None:
    import threading

    mine = Library(lib_path, GENERATED)
    f = mine["hgv_atmosphere"]
    f.inp["altitude"][:] = 30_000.0
    f.call()
    errors: list[BaseException] = []
    theirs: list[float] = []

    def other() -> None:
        try:
            f.call()
        except LibraryError as exc:
            errors.append(exc)
        own = Library(lib_path, GENERATED)["hgv_atmosphere"]  # a thread's own library serves it
        own.inp["altitude"][:] = 30_000.0
        own.call()
        theirs.append(float(own.out["density"][0]))

    t = threading.Thread(target=other)
    t.start()
    t.join()
    assert len(errors) == 1 and "thread other than the one that loaded it" in str(errors[0])
    assert theirs == [float(f.out["density"][0])]


def test_a_thread_s_load_of_unchanged_files_is_its_library_again_and_a_changed_file_loads_anew(
        tmp_path: Path, lib_path: Path) -> None:
    import os
    import threading

    gen = _copy_generated(tmp_path)
    path = _copy_library(tmp_path, lib_path)
    first = load(path, gen)
    assert load(path, gen) is first
    other: list[Library] = []
    t = threading.Thread(target=lambda: other.append(load(path, gen)))
    t.start()
    t.join()
    assert other[0] is not first and other[0].thread != first.thread  # each thread its own
    shutil.copy(lib_path, tmp_path / "new.so")
    os.replace(tmp_path / "new.so", path)  # rebuilt: another file at the same path
    rebuilt = load(path, gen)
    assert rebuilt is not first and load(path, gen) is rebuilt
    manifest = gen / "MANIFEST.json"
    st = manifest.stat()
    os.utime(manifest, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000_000))  # regenerated
    assert load(path, gen) is not rebuilt
