"""The vehicle file built from JSBSim's X-15 (codegen.jsbsim.from_aircraft): the bare copy keeps the
shipped aircraft's data byte for byte, the committed file is the tool's output byte for byte, and
the vehicle file's moments (the model's equations, CasADi) are JSBSim's within the residual its
header states."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from codegen.jsbsim import from_aircraft as fa
from model.vehicle import VEHICLE_DIR, load_vehicle

X15_FILE = fa.Path(__file__).resolve().parents[2] / "runtime" / "jsbsim" / "airframes" / "x15.toml"

SAMPLE = """<?xml version="1.0"?>
<fdm_config name="t">
    <fileheader>
        <author> someone </author>
    </fileheader>
    <metrics> <wingarea unit="FT2"> 200 </wingarea> </metrics>
    <autopilot file="ap"/>
    <flight_control name="t">
        <channel name="Pitch">
            <summer name="A"> <input>x</input> <clipto> <min>-0.26</min> <max>0.61</max> </clipto> </summer>
            <lag_filter name="B"> <input>fcs/a</input> <c1>600</c1> <output>fcs/elevator-pos-rad</output> </lag_filter>
        </channel>
        <channel name="Roll">
            <summer name="C"> <input>y</input> <clipto> <min>-0.35</min> <max>0.35</max> </clipto>
                <output>fcs/left-aileron-pos-rad</output> </summer>
        </channel>
        <channel name="Yaw">
            <summer name="D"> <input>z</input> <clipto> <min>-0.52</min> <max>0.5</max> </clipto>
                <output>fcs/rudder-pos-rad</output> </summer>
        </channel>
    </flight_control>
    <aerodynamics> <axis name="LIFT"/> </aerodynamics>
</fdm_config>
"""


def test_the_bare_copy_removes_the_fcs_and_autopilot_adds_the_planet_and_keeps_the_rest() -> None:
    out = fa.bare_xml(SAMPLE)
    assert "<channel" not in out and "<autopilot" not in out and '<flight_control name="none' in out
    assert "<planet" in out and "<rotation_rate unit=\"RAD/SEC\">0.0</rotation_rate>" in out
    for tag in ("metrics", "aerodynamics", "fileheader"):
        assert fa.section(out, tag) == fa.section(SAMPLE, tag) != ""
    with pytest.raises(fa.AircraftError, match="flight_control"):
        fa.bare_xml(SAMPLE.replace("flight_control", "nothing"))
    with pytest.raises(fa.AircraftError, match="planet of its own"):
        fa.bare_xml(SAMPLE.replace("<metrics>", "<planet/><metrics>"))


def test_the_limits_are_each_surface_channel_s_clip_its_smaller_side() -> None:
    assert fa.surface_limits(SAMPLE, fa.AIRCRAFT["X15"]) == (0.35, 0.5, 0.26)
    with pytest.raises(fa.AircraftError, match="rudder"):
        fa.surface_limits(SAMPLE.replace("fcs/rudder-pos-rad", "fcs/other"), fa.AIRCRAFT["X15"])


def test_the_exponential_fit_recovers_a_law_of_its_form() -> None:
    rng = np.random.default_rng(3)
    a, m = rng.uniform(-2, 8, 40), rng.uniform(3, 7, 40)
    y = 0.02 + 0.05 * a - 0.3 * np.exp(-0.25 * m)
    (c0, ca, cm, k), err = fa.fit_exponential(a, m, y)
    assert k == -0.25 and err < 1e-12
    assert (c0, ca, cm) == pytest.approx((0.02, 0.05, -0.3), abs=1e-10)


def test_numbers_are_written_as_toml_reads_them() -> None:
    assert [fa._g(v) for v in (5.0, -0.0, 1e-12, 0.123456789, 1234567.0, -2.5e-7)] == \
        ["5.0", "0.0", "0.0", "0.123457", "1.23457e+06", "-2.5e-07"]


def test_the_vehicle_file_is_not_a_shipped_vehicle() -> None:
    # model/vehicles is hashed into the generated code's identity: the X-15 lives elsewhere
    assert not any("x15" in p.name.lower() for p in VEHICLE_DIR.iterdir())
    assert load_vehicle(X15_FILE).name == "X15-JSBSim"


def test_the_committed_vehicle_file_is_the_tool_s_output_byte_for_byte() -> None:
    pytest.importorskip("jsbsim", reason="JSBSim is not installed (pip install '.[jsbsim]')")
    text = X15_FILE.read_text(encoding="utf-8")
    assert fa.build("X15").text == text
    raw = fa.shipped_file("X15").read_bytes()
    assert fa.hashlib.sha256(raw).hexdigest() in text  # the header names the file it was built from


def _stated(text: str, key: str) -> float:
    got = re.search(rf"^#   {re.escape(key)}: (\S+)$", text, flags=re.M)
    assert got is not None, key
    return float(got.group(1))


def test_the_vehicle_file_s_moments_are_jsbsim_s_within_the_stated_residual() -> None:
    pytest.importorskip("jsbsim", reason="JSBSim is not installed (pip install '.[jsbsim]')")
    import tempfile

    text = X15_FILE.read_text(encoding="utf-8")
    body = text[text.index("name = "):]
    with tempfile.TemporaryDirectory() as tmp:
        ev = fa.Evaluator(fa.AIRCRAFT["X15"], fa.bare_aircraft("X15", fa.Path(tmp)))
        # other random points than the header's (seed 43)
        got = fa.model_check(ev, body, fa.ALTITUDE_M, 60, seed=7)
        for axis in ("roll", "yaw", "pitch"):
            stated = _stated(text, f"model {axis} moment")
            assert got[f"model {axis} moment"] <= 1.25 * stated, axis
        assert got["model pitch moment"] < 1e-3  # the pitch moment within 0.1 % of JSBSim's largest
        # one point by hand: a pure elevator deflection at Mach 5, alpha 2 deg, in the model's axes
        veh = load_vehicle(X15_FILE)
        lo = ev.loads(fa.ALTITUDE_M, 5.0, math.radians(2.0), delta=(0.0, 0.0, math.radians(-5.0)))
        i = veh.table_mach.index(5.0)
        k = min(range(len(veh.table_alpha)), key=lambda j: abs(veh.table_alpha[j] - math.radians(2.0)))
        mz_a = 0.5 * (veh.tables["mz_a"][k][i] + veh.tables["mz_a"][k + 1][i])
        mz_dz = 0.5 * (veh.tables["mz_dz"][k][i] + veh.tables["mz_dz"][k + 1][i])
        ours = mz_a * (math.radians(2.0) - veh.balance_alpha) + mz_dz * math.radians(-5.0)
        assert ours == pytest.approx(lo.mz, rel=2e-3)
