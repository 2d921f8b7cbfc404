"""Vehicle files: the shipped one loads, malformed ones are rejected naming the field."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from model.vehicle import CONTROL_TABLES, TABLES, VEHICLE_DIR, VehicleError, load_vehicle

B1_TEXT = (VEHICLE_DIR / "b1.toml").read_text()


def test_b1_loads_with_the_documented_numbers() -> None:
    v = load_vehicle("B1")
    assert v.mass == 907.185 and v.inertia == (56.5, 555.2, 555.2)
    assert (v.force_area, v.moment_area, v.chord, v.span) == (0.4839, 1.4412, 1.5997, 1.2001)
    assert v.control_effectiveness == 2.0
    assert math.degrees(v.balance_alpha) == pytest.approx(16.0)
    assert set(v.tables) == set(TABLES) and set(CONTROL_TABLES) < set(TABLES)
    assert v.tables["mz_a"][4][8] == -0.0985 and v.tables["cz_dy"][0][0] == -0.0166
    assert len(v.digest) == 64


def test_a_user_vehicle_file_loads_by_path(tmp_path: Path) -> None:
    p = tmp_path / "heavy.toml"
    p.write_text(B1_TEXT.replace('name = "B1"', 'name = "heavy"').replace("mass_kg = 907.185", "mass_kg = 1200.0"))
    v = load_vehicle(p)
    assert v.name == "heavy" and v.mass == 1200.0


def _broken(tmp_path: Path, old: str, new: str) -> Path:
    assert old in B1_TEXT, old
    p = tmp_path / "broken.toml"
    p.write_text(B1_TEXT.replace(old, new, 1))
    return p


@pytest.mark.parametrize(
    "old,new,needle",
    [
        ("mass_kg = 907.185", "", "missing field 'mass.mass_kg'"),
        ("mass_kg = 907.185", "mass_kg = -1", "'mass.mass_kg' must be > 0"),
        ("mass_kg = 907.185", 'mass_kg = "heavy"', "'mass.mass_kg' must be a number"),
        ("inertia_kg_m2 = [56.5, 555.2, 555.2]", "inertia_kg_m2 = [56.5, 555.2]",
         "'mass.inertia_kg_m2' must be a list of 3"),
        ("chord_m = 1.5997", "chord_m = nan", "'reference.chord_m' must be finite"),
        ("alpha_deg = [4.0, 6.0, 8.0, 10.0, 12.0]", "alpha_deg = [4.0, 8.0, 6.0, 10.0, 12.0]", "strictly increasing"),
        ("control_effectiveness = 2.0", "", "missing field 'moments.control_effectiveness'"),
        ("[lift]", "[lifts]", "unknown field(s) ['lifts']"),
        ("alpha_max_deg = 20.0", "alpha_max_deg = -5.0", "alpha_min_deg' must be <"),
        # distinct in degrees, one number in radians (the model's unit): CasADi's interpolant failed
        ("alpha_deg = [4.0, 6.0, 8.0, 10.0, 12.0]", "alpha_deg = [0.0, 5e-324, 8.0, 10.0, 12.0]",
         "breakpoints 0.0 and 5e-324 are one number once converted"),
        ("alpha_max_deg = 20.0", "alpha_max_deg = 5e-324", "(in radians too)"),
        ("[-0.0885, -0.0801, -0.0641, -0.0491, -0.0352, -0.0164, 0.0001, 0.0098, 0.0259],", "",
         "'moments.tables.mz_a' must have 5 rows"),
        ("[-0.0166, -0.0160, -0.0149, -0.0138, -0.0127, -0.0110, -0.0094, -0.0083, -0.0060],",
         "[-0.0166, -0.0160],", "'moments.tables.cz_dy[0]' must be a list of 9"),
        ('name = "B1"', "name = [", "malformed TOML"),
        ("mass_kg = 907.185", "mass_kg = 907.185\nmass_scale = 2", "unknown field(s) ['mass.mass_scale']"),
        ("chord_m = 1.5997", "chord_m = 1.5997\nchrod_m = 1.6", "unknown field(s) ['reference.chrod_m']"),
        ("control_effectiveness = 2.0", "control_effectiveness = 2.0\ngain = 1", "unknown field(s) ['moments.gain']"),
        ("c_alpha = 0.0513", "c_alpha = 0.0513\nc_beta = 0", "unknown field(s) ['lift.c_beta']"),
        ('description = "CAV-H', 'description = 5 # "CAV-H', "field 'description' must be a string"),
        ("[mass]", "mass = 3\n[massive]", "unknown field(s) ['massive']"),
    ],
)
def test_malformed_vehicle_names_the_field(tmp_path: Path, old: str, new: str, needle: str) -> None:
    with pytest.raises(VehicleError, match=re.escape(needle)):
        load_vehicle(_broken(tmp_path, old, new))


def test_unknown_vehicle_lists_the_shipped_ones() -> None:
    with pytest.raises(VehicleError, match=r"unknown vehicle 'x43'.*\['b1'\]"):
        load_vehicle("x43")


def test_missing_vehicle_file(tmp_path: Path) -> None:
    with pytest.raises(VehicleError, match="does not exist"):
        load_vehicle(tmp_path / "none.toml")


def test_a_relative_path_means_the_file_in_the_current_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch
                                                              ) -> None:
    # the resolution is remembered per name; the same relative name in another folder is another file
    for folder, mass in (("a", "1000.0"), ("b", "1100.0")):
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "v.toml").write_text(B1_TEXT.replace("mass_kg = 907.185", f"mass_kg = {mass}"))
    monkeypatch.chdir(tmp_path / "a")
    assert load_vehicle("v.toml").mass == 1000.0
    monkeypatch.chdir(tmp_path / "b")
    assert load_vehicle("v.toml").mass == 1100.0
    (tmp_path / "b" / "v.toml").unlink()
    with pytest.raises(VehicleError, match="does not exist"):
        load_vehicle("v.toml")
