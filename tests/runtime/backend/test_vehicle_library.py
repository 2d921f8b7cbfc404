"""A vehicle file of one's own flies through generated C: its library generated and compiled once,
cached by the file's content and the model's, equal to CasADi's evaluation of the same vehicle."""

from __future__ import annotations

import errno
import json
import os
import shutil
import stat
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from codegen import generate, vehicle_library
from codegen.build import intact
from model.vehicle import load_vehicle
from runtime import paths
from runtime.backend import binding, selection
from runtime.backend.evaluators import CPlant
from runtime.backend.selection import library_for, make_plant
from runtime.cli.main import main
from runtime.sim import scenario as scn
from runtime.sim.closed_loop_run import simulate
from tests.conftest import own_vehicle_text

ROOT = Path(__file__).resolve().parents[3]


def test_an_own_vehicle_flies_its_own_c_and_it_equals_casadi_s_evaluation(own_vehicle: Path) -> None:
    veh = load_vehicle(own_vehicle)
    lib = library_for(veh)
    assert lib.path.parent.parent == paths.vehicle_libraries()
    assert lib.manifest["vehicle"] == {"name": "B1-own", "sha256": veh.digest}
    assert lib.manifest["model_sha256"] == binding.load(auto_build=True).manifest["model_sha256"]
    sc = scn.load(own_vehicle.parent / "own.toml")
    c, vm = simulate(sc, lib, "run"), simulate(sc, None, "casadi")
    np.testing.assert_array_equal(c.x, vm.x)  # the same Functions, the same arithmetic
    np.testing.assert_array_equal(c.telemetry["delta"], vm.telemetry["delta"])
    b1 = simulate(scn.load("nominal"), binding.load(auto_build=True), "run")
    assert np.max(np.abs(c.telemetry["delta"] - b1.telemetry["delta"])) > 1e-3  # another vehicle flew
    assert isinstance(make_plant(str(own_vehicle), "auto"), CPlant)  # the open loop too, never the VM unasked


def test_the_library_is_found_again_by_another_process_without_building(own_vehicle: Path) -> None:
    library_for(load_vehicle(own_vehicle))  # built (or found) here
    proc = subprocess.run([sys.executable, "-m", "runtime", "run", "--scenario", str(own_vehicle.parent / "own.toml"),
                           "--out", str(own_vehicle.parent / "r"), "--json"], capture_output=True, text=True,
                          cwd=ROOT, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "generating" not in proc.stderr and json.loads(proc.stdout)["diverged"] is False


_BUILD = """
import sys
from pathlib import Path
from codegen import generate, vehicle_library
from codegen.build import intact
from model.vehicle import load_vehicle
v = load_vehicle(sys.argv[1])
print(vehicle_library.library_for(Path(v.source), v.digest, v.name, sys.argv[2], Path(sys.argv[3])).library)
"""


@pytest.mark.slow  # a vehicle's C compiled afresh (about 8 s): `make test-slow`
def test_two_processes_that_ask_for_a_new_vehicle_at_once_build_it_once(tmp_path: Path) -> None:
    veh = tmp_path / "v.toml"  # a content no other test builds: this test builds it in its own cache
    veh.write_text(own_vehicle_text().replace("mass_kg = 880.0", f"mass_kg = {870.0 + (tmp_path.stat().st_ino % 97)}"))
    model = binding.load(auto_build=True).manifest["model_sha256"]
    cache = tmp_path / "cache"
    procs = [subprocess.Popen([sys.executable, "-c", _BUILD, str(veh), model, str(cache)], cwd=ROOT,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], outs
    assert outs[0][0] == outs[1][0]  # the same library
    assert sum(err.count("generating and compiling") for _, err in outs) == 1
    built = Path(outs[0][0].strip())
    assert built.is_file()
    assert sorted(p.name for p in cache.iterdir()) == [built.parent.name, built.parent.name + ".lock"]


def test_a_model_changed_since_generated_was_written_is_refused_with_what_to_do(own_vehicle: Path,
                                                                              tmp_path: Path) -> None:
    v = load_vehicle(own_vehicle)
    with pytest.raises(ValueError, match="make generate"):
        vehicle_library.library_for(Path(v.source), v.digest, v.name, "0" * 64, tmp_path / "cache")
    # no folder left, only the lock's file
    assert [p.name for p in (tmp_path / "cache").iterdir()] == [vehicle_library.key(v.digest, "0" * 64) + ".lock"]


def _cached_copy(own_vehicle: Path, cache: Path) -> tuple[Path, Path]:
    """The own vehicle's library (built once in the shared cache) copied into ``cache`` under its
    key: the folder, and the library it was copied from."""
    lib = library_for(load_vehicle(own_vehicle))
    folder = cache / lib.path.parent.name
    shutil.copytree(lib.path.parent, folder)
    return folder, lib.path


@pytest.mark.slow  # a vehicle's C compiled afresh (about 8 s): `make test-slow`
def test_a_truncated_cached_library_is_built_again_and_a_killed_build_s_folder_removed(own_vehicle: Path,
                                                                                     tmp_path: Path) -> None:
    v = load_vehicle(own_vehicle)
    cache = tmp_path / "cache"
    folder, whole = _cached_copy(own_vehicle, cache)
    with open(folder / vehicle_library.LIBRARY_NAME, "r+b") as f:
        f.truncate(1000)  # a full disk's copy: mapped, it killed the process (SIGBUS)
    left = cache / f"{folder.name}.k1ll3d.tmp"  # what a build killed with -9 leaves
    left.mkdir()
    (left / "hgv.c").write_text("/* half */")
    model = binding.load(auto_build=True).manifest["model_sha256"]
    got = vehicle_library.library_for(Path(v.source), v.digest, v.name, model, cache)
    assert intact(got.library) and got.library.stat().st_size == whole.stat().st_size  # built again, whole
    assert not left.exists()
    assert stat.S_IMODE(folder.stat().st_mode) == stat.S_IMODE(cache.stat().st_mode)  # not mkdtemp's 0700


@pytest.mark.slow  # a vehicle's C compiled afresh (about 8 s): `make test-slow`
def test_a_cached_library_that_does_not_load_is_built_again(own_vehicle: Path, tmp_path: Path,
                                                            monkeypatch: pytest.MonkeyPatch) -> None:
    # a manifest edited by hand (the vehicle's sha256 kept): the binding refuses it, and it said 'make build'
    cache = tmp_path / "cache"
    folder, _ = _cached_copy(own_vehicle, cache)
    man = json.loads((folder / "MANIFEST.json").read_text())
    man["functions"][0]["outputs"][0]["name"] = "edited"
    (folder / "MANIFEST.json").write_text(json.dumps(man))
    monkeypatch.setattr(paths, "vehicle_libraries", lambda: cache)
    monkeypatch.setattr(selection, "_FOUND", {})
    lib = library_for(load_vehicle(own_vehicle))
    assert lib.path == folder / vehicle_library.LIBRARY_NAME
    assert lib.manifest["functions"][0]["outputs"][0]["name"] != "edited"


def _fresh_vehicle(tmp_path: Path) -> Path:
    """A vehicle content no other test builds (its library is never found in a cache)."""
    veh = tmp_path / "fresh.toml"
    veh.write_text(own_vehicle_text().replace("mass_kg = 880.0", f"mass_kg = {800.0 + time.time_ns() % 10_000 / 100}"))
    return veh


def test_a_compiler_that_fails_is_one_line_naming_the_vehicle(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    veh = _fresh_vehicle(tmp_path)
    monkeypatch.setattr(paths, "vehicle_libraries", lambda: tmp_path / "cache")
    monkeypatch.setenv("CC", f"{sys.executable} -c 'import sys; sys.exit(\"cc: error: no space left\")'")
    assert main(["plant", "--vehicle", str(veh), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == (f"error: the C of vehicle B1-own ({veh}) could not be compiled into {tmp_path / 'cache'}: "
                       "cc: error: no space left; fix what the compiler says (a full disk: make room) and run the "
                       "same command again"), err
    assert not [p for p in (tmp_path / "cache").iterdir() if not p.name.endswith(".lock")]


def test_a_full_disk_while_the_c_is_generated_names_the_vehicle_s_folder(tmp_path: Path,
                                                                         monkeypatch: pytest.MonkeyPatch,
                                                                         capsys: pytest.CaptureFixture[str]) -> None:
    veh = _fresh_vehicle(tmp_path)
    cache = tmp_path / "cache"
    monkeypatch.setattr(paths, "vehicle_libraries", lambda: cache)

    def full() -> str:  # a write's error names no file (the generator writes hgv_layout.h with it)
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(generate, "layout_header", full)
    assert main(["plant", "--vehicle", str(veh), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    folder = cache / vehicle_library.key(load_vehicle(veh).digest,
                                         binding.load(auto_build=True).manifest["model_sha256"])
    assert err[-1].startswith(f"error: cannot write {folder}: No space left on device; "), err
    assert [p.name for p in cache.iterdir()] == [folder.name + ".lock"]
