"""The FMUs' model descriptions and C configuration come from the project's tables (no fmpy needed)."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from model import controller_params as cp
from model import interface
from model.layout import (
    CONTROLLER_TELEMETRY,
    NCONTROLLER_TELEMETRY,
    PLANT_PARAM,
    PLANT_PARAM_RANGE,
    STATE,
    STATE_UNITS,
)
from runtime.embedded import fmu_description as fd
from runtime.sim.scenario import Scenario, load


@pytest.fixture(scope="module")
def nominal() -> Scenario:
    return load("nominal")


def _xml(model_id: str, sc: Scenario) -> ET.Element:
    return ET.fromstring(fd.model_description(model_id, fd.variables_of(model_id, sc), "{guid}", "0", sc.duration,
                                              sc.period))


def test_controller_variables_follow_the_input_parameter_and_telemetry_tables(nominal: Scenario) -> None:
    vs = fd.controller_variables(nominal)
    inputs = [v for v in vs if v.causality == "input"]
    assert [(v.name, v.lo, v.hi) for v in inputs] == [(n, lo, hi) for n, lo, hi in interface.INPUTS]
    x0 = nominal.x0
    np.testing.assert_array_equal([v.start for v in inputs], [*x0[6:12], x0[0], x0[1], *nominal.command])
    params = [v for v in vs if v.causality == "parameter"]
    assert len(params) == cp.NPARAM
    np.testing.assert_array_equal([v.start for v in params], nominal.params)
    assert [v.vr - fd.C_VR_PARAM for v in params] == list(range(cp.NPARAM))
    cmd_accel = next(v for v in params if v.name == "controller_params.cmd_accel_rad_s2[2]")
    e = cp.ENTRY["cmd_accel"]
    assert (cmd_accel.lo, cmd_accel.hi, cmd_accel.unit, cmd_accel.description) == (e.lo, e.hi, "rad/s2", e.doc)
    assert next(v for v in params if v.name == "controller_params.period_s").unit == "s"
    telemetry = [v for v in vs if v.name.startswith("telemetry.")]
    assert len(telemetry) == NCONTROLLER_TELEMETRY and set(fd.TELEMETRY_DOC) == {n for n, _ in CONTROLLER_TELEMETRY}
    assert [v.vr - fd.C_VR_TELEMETRY for v in telemetry] == list(range(NCONTROLLER_TELEMETRY))
    assert next(v for v in telemetry if v.name == "telemetry.x2r_dot.wz1").unit == "rad/s2"
    assert {v.name for v in vs if v.type == "Integer"} == {n for n, _ in fd.STATUS_DOC}
    assert len({v.name for v in vs}) == len(vs) and len({v.vr for v in vs}) == len(vs)


def test_plant_variables_follow_the_layout(nominal: Scenario) -> None:
    vs = fd.plant_variables(nominal)
    states = [v for v in vs if v.causality == "output"]
    assert [(v.name, v.unit) for v in states] == list(zip(STATE, STATE_UNITS))
    params = [v for v in vs if v.name.startswith("plant.")]
    assert [(v.name, v.lo, v.hi) for v in params] == [(f"plant.{n}", lo, hi) for n, (lo, hi) in
                                                      zip(PLANT_PARAM, PLANT_PARAM_RANGE)]
    np.testing.assert_array_equal(fd.start_vector(vs, "x0."), nominal.x0)
    np.testing.assert_array_equal(fd.start_vector(vs, "Md"), nominal.md)
    # each state's initial value depends on its own initial-state parameter (1-based indices)
    for v in states:
        assert vs[v.initial_dependencies[0] - 1].name == f"x0.{v.name}"


def test_a_ramped_plant_parameter_is_refused(nominal: Scenario) -> None:
    sc = load("nominal")
    sc.plant_ramps = [(0, 2.0, 1.0, 1.0)]
    with pytest.raises(ValueError, match="fixed"):
        fd.plant_variables(sc)


@pytest.mark.parametrize("model_id", [fd.CONTROLLER_ID, fd.PLANT_ID])
def test_the_model_description_lists_every_variable_with_a_defined_unit(model_id: str, nominal: Scenario) -> None:
    root = _xml(model_id, nominal)
    units = {u.get("name") for u in root.iter("Unit")}
    svs = root.find("ModelVariables")
    assert svs is not None
    got = [(sv.get("name"), int(sv.get("valueReference") or -1)) for sv in svs]
    assert got == [(v.name, v.vr) for v in fd.variables_of(model_id, nominal)]
    used = {t.get("unit") for sv in svs for t in sv if t.get("unit")}
    assert used and used <= units
    n_out = sum(1 for sv in svs if sv.get("causality") == "output")
    structure = root.find("ModelStructure")
    assert structure is not None and len(structure.find("Outputs") or []) == n_out
    cs = root.find("CoSimulation")
    assert cs is not None and cs.get("modelIdentifier") == model_id
    assert cs.get("canHandleVariableCommunicationStepSize") == ("false" if model_id == fd.CONTROLLER_ID else "true")
    assert [f.get("name") for f in cs.iter("File")] == list(fd.SOURCES[model_id])
    exp = root.find("DefaultExperiment")
    assert exp is not None and float(exp.get("stepSize") or 0) == nominal.period


def test_the_guid_follows_the_content(nominal: Scenario) -> None:
    a = fd.model_description(fd.CONTROLLER_ID, fd.controller_variables(nominal), "{}", "0", 30.0, 0.02)
    changed = load("nominal")
    changed.params = changed.params.copy()
    changed.params[cp.OFFSET["k1_small"]] = 1.25
    b = fd.model_description(fd.CONTROLLER_ID, fd.controller_variables(changed), "{}", "0", 30.0, 0.02)
    assert a != b and 'start="1.25"' in b
    assert fd.guid_of(a.encode()) == fd.guid_of(a.encode()) != fd.guid_of(b.encode())
    uuid4 = r"\{[0-9a-f]{8}-[0-9a-f]{4}-4[0-9a-f]{3}-[89ab][0-9a-f]{3}-[0-9a-f]{12}\}"
    assert re.fullmatch(uuid4, fd.guid_of(a.encode()))


def _array(header: str, macro: str) -> list[float]:
    m = re.search(rf"#define {macro} \{{([^}}]*)\}}", header)
    assert m, macro
    return [float(t) for t in m.group(1).split(",")]


def test_the_config_header_holds_the_start_values_exactly(nominal: Scenario) -> None:
    h = fd.config_header(nominal, {fd.CONTROLLER_ID: "{c}", fd.PLANT_ID: "{p}"})
    np.testing.assert_array_equal(_array(h, "HGV_FMU_C_START_PARAM"), nominal.params)
    np.testing.assert_array_equal(_array(h, "HGV_FMU_P_START_X0"), nominal.x0)
    np.testing.assert_array_equal(_array(h, "HGV_FMU_P_START_PARAM"), nominal.plant_params)
    np.testing.assert_array_equal(_array(h, "HGV_FMU_INPUT_LO"), [lo for _, lo, _ in interface.INPUTS])
    np.testing.assert_array_equal(_array(h, "HGV_FMU_P_PARAM_HI"), [hi for _, hi in PLANT_PARAM_RANGE])
    assert '#define HGV_FMU_CONTROLLER_GUID "{c}"' in h and f"#define HGV_FMU_C_VR_PARAM {fd.C_VR_PARAM}U" in h


def test_the_variables_page_names_every_variable(nominal: Scenario) -> None:
    page = fd.variables_page(nominal)
    for model_id in (fd.CONTROLLER_ID, fd.PLANT_ID):
        for v in fd.variables_of(model_id, nominal):
            assert f"| `{v.name}` | {v.vr} |" in page
