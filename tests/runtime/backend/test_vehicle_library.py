"""A vehicle file of one's own flies through generated C: its library generated and compiled once,
cached by the file's content and the model's, equal to CasADi's evaluation of the same vehicle."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from codegen import vehicle_library
from model.vehicle import load_vehicle
from runtime import paths
from runtime.backend import binding
from runtime.backend.evaluators import CPlant
from runtime.backend.selection import library_for, make_plant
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
from codegen import vehicle_library
from model.vehicle import load_vehicle
v = load_vehicle(sys.argv[1])
print(vehicle_library.library_for(Path(v.source), v.digest, v.name, sys.argv[2], Path(sys.argv[3])).library)
"""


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
