"""A hostile user's inputs to the JSBSim layer: a vehicle name that is a path, a vehicle file of
one's own written over the committed aircraft, a base scenario JSBSim cannot fly, JSBSim missing,
two campaigns into one folder, and the results compared by value."""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest

pytest.importorskip("jsbsim", reason="JSBSim is not installed (pip install '.[jsbsim]')")

from model.vehicle import VEHICLE_DIR  # noqa: E402

B1 = (VEHICLE_DIR / "b1.toml").read_text(encoding="utf-8")


def _vehicle(folder: Path, name: str) -> Path:
    path = folder / "mine.toml"
    path.write_text(B1.replace('name = "B1"', f'name = "{name}"', 1), encoding="utf-8")
    return path


def test_a_vehicle_named_as_a_path_writes_nothing_outside_the_run_s_folder(tmp_path: Path,
                                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    from runtime.jsbsim.engine import JSBSimPlant

    veh = _vehicle(tmp_path, "../escaped")
    runs = tmp_path / "tmp"
    runs.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(runs))
    (tmp_path / "escaped.xml").write_text("the user's own file", encoding="utf-8")
    js = JSBSimPlant.of(veh)
    assert js.fdm["hgv/plant/density_scale"] == 1.0  # the aircraft loaded
    assert (tmp_path / "escaped.xml").read_text(encoding="utf-8") == "the user's own file"
    assert not (tmp_path / "escaped").exists() and not any(runs.iterdir())


def test_codegen_jsbsim_keeps_the_committed_aircraft_and_refuses_a_path_name(tmp_path: Path,
                                                                            monkeypatch: pytest.MonkeyPatch,
                                                                            capsys: pytest.CaptureFixture[str]) -> None:
    from codegen.jsbsim import __main__ as gen

    committed = tmp_path / "generated"
    monkeypatch.setattr(gen, "OUT", committed)
    heavy = tmp_path / "heavy.toml"
    heavy.write_text(B1.replace("mass_kg = 907.185", "mass_kg = 1800.0", 1), encoding="utf-8")
    assert gen.main([str(heavy)]) == 2
    assert "not a shipped vehicle" in capsys.readouterr().err and not committed.exists()
    assert gen.main([str(heavy), "--out", str(tmp_path / "mine")]) == 0
    assert (tmp_path / "mine" / "b1" / "b1.xml").is_file()
    assert gen.main([str(_vehicle(tmp_path, "../x")), "--out", str(tmp_path / "o")]) == 2
    assert "name '../x'" in capsys.readouterr().err and not (tmp_path / "x.xml").exists()
    assert gen.main(["nosuch", "--out", str(tmp_path / "o")]) == 2
    assert "unknown vehicle 'nosuch'" in capsys.readouterr().err
