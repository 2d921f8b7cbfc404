"""The two FMUs' variables, model descriptions and C configuration, from the project's tables.

Nothing here is written by hand per variable: the controller's inputs and their ranges come from the
input check the wrapper runs (:data:`model.interface.INPUTS`), its parameters from the parameter table
(:data:`model.controller_params.TABLE`: names, units, ranges), its telemetry from
:data:`model.layout.CONTROLLER_TELEMETRY` and :data:`model.layout.TELEMETRY_CHANNELS`; the plant's
states, parameters and their ranges from :mod:`model.layout`. The start values are a scenario's
(``nominal`` by default). The same lists give ``modelDescription.xml`` (:func:`model_description`),
the C header the FMU sources compile with (:func:`config_header`: value references, start values,
GUIDs) and the documentation's variable tables (:func:`variables_page`), so the three cannot drift.

Value references (unique per FMI base type, and here across types too): the controller's Real inputs
0-10 in the order of ``HGV_IN_*``, deflections 100-102, telemetry 200-259, parameters 1000-1047,
Integer status 300-303, Boolean fault flags 400-410; the plant's inputs 0-5 (deflections, then the
disturbance moment), states 100-111, plant parameters 1000-1022, initial state 1100-1111, ``max_step``
1200.
"""

from __future__ import annotations

import hashlib
import uuid
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

import numpy as np

from model import controller_params as cp
from model import interface
from model.layout import (
    CONTROLLER_TELEMETRY,
    DEFLECTION,
    DISTURBANCE,
    NX,
    PLANT_PARAM,
    PLANT_PARAM_DOC,
    PLANT_PARAM_RANGE,
    STATE,
    STATE_UNITS,
    TELEMETRY_CHANNELS,
)
from runtime.sim.scenario import Scenario

#: The FMUs' model identifiers: the names of their shared libraries under ``binaries/<platform>/``.
CONTROLLER_ID = "hgv_controller"
PLANT_ID = "hgv_plant"

#: Value-reference bases (see the module's docstring); the C reads them from the config header.
C_VR_INPUT, C_VR_DELTA, C_VR_TELEMETRY, C_VR_STATUS, C_VR_FAULT, C_VR_PARAM = 0, 100, 200, 300, 400, 1000
P_VR_INPUT, P_VR_STATE, P_VR_PARAM, P_VR_X0, P_VR_MAX_STEP = 0, 100, 1000, 1100, 1200

#: The FMI unit of each unit string the project's tables use (None: dimensionless, no unit attribute).
UNIT_OF = {"m": "m", "m/s": "m/s", "s": "s", "rad": "rad", "rad/s": "rad/s", "rad/s^2": "rad/s2", "rad/s2": "rad/s2",
           "1/s": "1/s", "N.m": "N.m", "-": None, "samples": None, "flag": None, "": None}
#: Each FMI unit's exponents of the SI base units (and rad), for ``<UnitDefinitions>``.
BASE_UNITS: dict[str, dict[str, int]] = {
    "m": {"m": 1}, "m/s": {"m": 1, "s": -1}, "s": {"s": 1}, "rad": {"rad": 1}, "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2}, "1/s": {"s": -1}, "N.m": {"kg": 1, "m": 2, "s": -2},
}

#: The controller's inputs: unit and meaning, by the prefix of their name in :data:`model.interface.INPUTS`.
INPUT_DOC = {
    "attitude.gammaV": ("rad", "measured velocity roll (bank) angle"),
    "attitude.beta": ("rad", "measured sideslip angle"),
    "attitude.alpha": ("rad", "measured angle of attack"),
    "rates.wx1": ("rad/s", "measured body roll rate (x1 forward)"),
    "rates.wy1": ("rad/s", "measured body yaw rate (y1 up)"),
    "rates.wz1": ("rad/s", "measured body pitch rate (z1 right)"),
    "flight.altitude": ("m", "altitude above the spherical Earth"),
    "flight.speed": ("m/s", "speed relative to the Earth"),
    "command.gammaV": ("rad", "commanded velocity roll angle"),
    "command.beta": ("rad", "commanded sideslip angle"),
    "command.alpha": ("rad", "commanded angle of attack"),
}
#: The deflections' meanings (:data:`model.layout.DEFLECTION`).
DEFLECTION_DOC = {"delta_x": "aileron deflection, saturated at the vehicle's limit",
                  "delta_y": "rudder deflection, saturated at the vehicle's limit",
                  "delta_z": "elevator deflection, saturated at the vehicle's limit"}
#: The telemetry signals' meanings (:data:`model.layout.CONTROLLER_TELEMETRY`; docs/controller.md).
TELEMETRY_DOC = {
    "x1r": "command filter output, the filtered attitude command", "x1r_dot": "its rate",
    "x2c": "ideal pseudo-control (body-rate command) before its filter", "x2r": "filtered body-rate command",
    "x2r_dot": "its rate", "d1_hat": "NESO 1 estimate of the attitude-loop uncertainty d1",
    "d2_hat": "NESO 2 estimate of the rate-loop uncertainty d2", "d1_used": "the d1 estimate the law applies",
    "d2_used": "the d2 estimate the law applies", "mode": "1 where the channel's variable structure trusts its NESO",
    "e1": "attitude tracking error", "e1_corrected": "attitude error corrected by gamma1", "e2": "body-rate error",
    "gamma1": "gamma1 of eq. (38)", "obs_error": "observation errors of the NESOs",
    "delta_cmd": "deflection demand before saturation", "k1": "K1 gain in use", "k2": "K2 gain in use",
}
#: The wrapper's status, the Integer outputs (runtime/embedded/c/hgv_fsw.h).
STATUS_DOC = (
    ("status.code", "the wrapper's status: 0 ok, 3 not initialised, 4 input fault, 5 output fault, 6 internal "
                    "(HGV_FSW_* of hgv_fsw.h)"),
    ("status.param_code", "at a refused initialisation: the 1-based code of the first violated parameter condition"),
    ("status.input_mask", "at an input fault: bit i set for input i (the order of the inputs)"),
    ("status.consecutive_faults", "faulted steps in a row (0 after a valid step)"),
)
#: The plant's states' meanings (:data:`model.layout.STATE`).
STATE_DOC = {
    "H": "altitude above the spherical Earth", "V": "speed relative to the Earth", "theta": "flight-path angle",
    "sigma": "trajectory deflection angle", "lambda": "longitude", "phi": "latitude",
    "gammaV": "velocity roll (bank) angle", "beta": "sideslip angle", "alpha": "angle of attack",
    "wx1": "body roll rate", "wy1": "body yaw rate", "wz1": "body pitch rate",
}
#: Units of the plant parameters that have one (the others are dimensionless scales).
PLANT_PARAM_UNIT = {"earth_rate": "rad/s"}


@dataclass(frozen=True)
class Variable:
    """One ScalarVariable of a model description (FMI 2.0)."""

    name: str
    vr: int
    type: str  # "Real" | "Integer" | "Boolean"
    causality: str  # "input" | "output" | "parameter"
    variability: str  # "continuous" | "discrete" | "fixed"
    description: str
    start: float | None = None  # None for an output (initial="calculated")
    unit: str | None = None
    lo: float | None = None
    hi: float | None = None
    #: for an output: the 1-based indices of the variables its initial value depends on
    initial_dependencies: tuple[int, ...] = ()


def _unit(u: str) -> str | None:
    return UNIT_OF[u]


def controller_variables(sc: Scenario) -> list[Variable]:
    """The controller FMU's variables, start values from ``sc`` (its initial measurement, first
    command and parameter table)."""
    x0 = sc.x0
    start_in = [*x0[6:12], x0[0], x0[1], *sc.commands()[:, 0]]
    out = []
    for i, (name, lo, hi) in enumerate(interface.INPUTS):
        unit, doc = INPUT_DOC[name]
        out.append(Variable(name, C_VR_INPUT + i, "Real", "input", "continuous", doc, float(start_in[i]), unit,
                            float(lo), float(hi)))
    for i, name in enumerate(DEFLECTION):
        out.append(Variable(name, C_VR_DELTA + i, "Real", "output", "discrete", DEFLECTION_DOC[name], unit="rad"))
    o = 0
    for sig, size in CONTROLLER_TELEMETRY:
        channels, units = TELEMETRY_CHANNELS[sig]
        assert len(channels) == size
        for j in range(size):
            out.append(Variable(f"telemetry.{sig}.{channels[j]}", C_VR_TELEMETRY + o + j, "Real", "output",
                                "discrete", f"{TELEMETRY_DOC[sig]} ({channels[j]})", unit=_unit(units[j])))
        o += size
    for i, (name, doc) in enumerate(STATUS_DOC):
        out.append(Variable(name, C_VR_STATUS + i, "Integer", "output", "discrete", doc))
    for i, (name, _, _) in enumerate(interface.INPUTS):
        out.append(Variable(f"fault.{name}", C_VR_FAULT + i, "Boolean", "output", "discrete",
                            f"at the last step, {name} was NaN, infinite or out of range (bit {i} of "
                            "status.input_mask)"))
    for e in cp.TABLE:
        for k in range(e.size):
            i = cp.OFFSET[e.name] + k
            name = f"controller_params.{e.key}" + (f"[{k}]" if e.size > 1 else "")
            out.append(Variable(name, C_VR_PARAM + i, "Real", "parameter", "fixed", e.doc, float(sc.params[i]),
                                _unit(e.unit), e.lo, e.hi))
    return out


def plant_variables(sc: Scenario) -> list[Variable]:
    """The plant FMU's variables, start values from ``sc`` (its initial state, plant parameters and
    first disturbance moment; the deflections start at 0)."""
    if sc.plant_ramps:
        raise ValueError(f"scenario {sc.name}: the plant FMU's parameters are fixed; a ramped plant parameter "
                         "cannot be its start value")
    md0 = sc.disturbances()[:, 0]
    out = [Variable(name, P_VR_INPUT + i, "Real", "input", "continuous", DEFLECTION_DOC[name].split(",")[0]
                    + " applied to the plant", 0.0, "rad") for i, name in enumerate(DEFLECTION)]
    out += [Variable(name, P_VR_INPUT + len(DEFLECTION) + i, "Real", "input", "continuous",
                     f"disturbance moment about body axis {name[-1]}1", float(md0[i]), "N.m")
            for i, name in enumerate(DISTURBANCE)]
    first_x0 = len(out) + NX + len(PLANT_PARAM) + 1  # 1-based index of x0.H: after the states and parameters
    out += [Variable(name, P_VR_STATE + i, "Real", "output", "continuous", STATE_DOC[name], unit=STATE_UNITS[i],
                     initial_dependencies=(first_x0 + i,)) for i, name in enumerate(STATE)]
    out += [Variable(f"plant.{name}", P_VR_PARAM + i, "Real", "parameter", "fixed", PLANT_PARAM_DOC[i],
                     float(sc.plant_params[i]), PLANT_PARAM_UNIT.get(name), lo, hi)
            for i, (name, (lo, hi)) in enumerate(zip(PLANT_PARAM, PLANT_PARAM_RANGE))]
    out += [Variable(f"x0.{name}", P_VR_X0 + i, "Real", "parameter", "fixed", f"initial {STATE_DOC[name]}",
                     float(sc.x0[i]), STATE_UNITS[i]) for i, name in enumerate(STATE)]
    out.append(Variable("max_step", P_VR_MAX_STEP, "Real", "parameter", "fixed",
                        "longest RK4 step of the plant: a communication step is split into the fewest equal steps "
                        "no longer than this", sc.period / interface.PLANT_SUBSTEPS, "s"))
    assert out[first_x0 - 1].name == "x0.H"
    return out


def _num(v: float) -> str:
    return repr(float(v))


def _units_xml(variables: Sequence[Variable]) -> list[str]:
    used = sorted({v.unit for v in variables if v.unit is not None})
    lines = ["  <UnitDefinitions>"]
    for u in used:
        base = " ".join(f'{k}="{e}"' for k, e in sorted(BASE_UNITS[u].items()))
        lines += [f"    <Unit name={quoteattr(u)}>", f"      <BaseUnit {base}/>", "    </Unit>"]
    return [*lines, "  </UnitDefinitions>"]


def _variable_xml(v: Variable) -> list[str]:
    attrs = f"name={quoteattr(v.name)} valueReference=\"{v.vr}\" description={quoteattr(v.description)} " \
            f"causality=\"{v.causality}\" variability=\"{v.variability}\""
    if v.causality == "output":
        attrs += ' initial="calculated"'
    elem = [f"    <ScalarVariable {attrs}>"]
    t = [f"<{v.type}"]
    if v.unit is not None:
        t.append(f"unit={quoteattr(v.unit)}")
    if v.lo is not None:
        t.append(f'min="{_num(v.lo)}"')
    if v.hi is not None:
        t.append(f'max="{_num(v.hi)}"')
    if v.start is not None:
        t.append(f'start="{_num(v.start)}"')
    return [*elem, "      " + " ".join(t) + "/>", "    </ScalarVariable>"]


#: The source files of each FMU (``sources/``), C files first in compile order, then headers.
SOURCES = {
    CONTROLLER_ID: ("hgv.c", "hgv_fsw.c", "hgv_fmi2_common.c", "hgv_controller_fmi2.c"),
    PLANT_ID: ("hgv.c", "hgv_fmi2_common.c", "hgv_plant_fmi2.c"),
}
HEADERS = {
    CONTROLLER_ID: ("hgv.h", "hgv_layout.h", "hgv_fsw.h", "hgv_fmi2_common.h", "hgv_fmu_config.h"),
    PLANT_ID: ("hgv.h", "hgv_layout.h", "hgv_fmi2_common.h", "hgv_fmu_config.h"),
}
TITLES = {
    CONTROLLER_ID: ("NESO-assisted backstepping attitude controller of the hypersonic glide vehicle: the "
                    "flight-software wrapper hgv_fsw around the generated control law, one step per controller "
                    "period"),
    PLANT_ID: ("12-state hypersonic glide vehicle plant (translational and rotational dynamics, US76 "
               "atmosphere, aerodynamic tables): the generated RK4 step"),
}


def model_description(model_id: str, variables: Sequence[Variable], guid: str, version: str,
                      duration: float, period: float) -> str:
    """``modelDescription.xml`` (FMI 2.0, co-simulation) of ``model_id`` with ``variables``: a
    fixed step for the controller (``canHandleVariableCommunicationStepSize="false"``), any step for
    the plant; the sources listed in ``<SourceFiles>``. No date: the same inputs give the same bytes."""
    variable_step = "true" if model_id == PLANT_ID else "false"
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f'<fmiModelDescription fmiVersion="2.0" modelName="{model_id}" guid="{guid}" '
             f'description={quoteattr(TITLES[model_id])} version="{escape(version)}" '
             'generationTool="hgv-neso-control (runtime.embedded.fmu_build)" variableNamingConvention="structured" '
             'numberOfEventIndicators="0">',
             f'  <CoSimulation modelIdentifier="{model_id}" needsExecutionTool="false" '
             f'canHandleVariableCommunicationStepSize="{variable_step}" canInterpolateInputs="false" '
             'maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" '
             'canNotUseMemoryManagementFunctions="false" canGetAndSetFMUstate="false" canSerializeFMUstate="false" '
             'providesDirectionalDerivative="false">',
             "    <SourceFiles>", *(f'      <File name="{s}"/>' for s in SOURCES[model_id]), "    </SourceFiles>",
             "  </CoSimulation>", *_units_xml(variables),
             "  <LogCategories>",
             '    <Category name="logEvents" description="initialisation done and other events"/>',
             '    <Category name="logStatusWarning" description="a fault the FMU rides through: an input NaN, '
             'infinite or out of range, its deflections held"/>',
             '    <Category name="logStatusError" description="a refused call (always logged)"/>',
             "  </LogCategories>",
             f'  <DefaultExperiment startTime="0.0" stopTime="{_num(duration)}" stepSize="{_num(period)}"/>',
             "  <ModelVariables>"]
    for i, v in enumerate(variables, start=1):
        lines.append(f"    <!-- {i} -->")
        lines += _variable_xml(v)
    lines += ["  </ModelVariables>", "  <ModelStructure>", "    <Outputs>"]
    outputs = [(i, v) for i, v in enumerate(variables, start=1) if v.causality == "output"]
    lines += [f'      <Unknown index="{i}" dependencies=""/>' for i, _ in outputs]
    lines += ["    </Outputs>", "    <InitialUnknowns>"]
    lines += [f'      <Unknown index="{i}" dependencies="{" ".join(map(str, v.initial_dependencies))}"/>'
              for i, v in outputs]
    lines += ["    </InitialUnknowns>", "  </ModelStructure>", "</fmiModelDescription>", ""]
    return "\n".join(lines)


def guid_of(*parts: bytes) -> str:
    """A GUID derived from ``parts`` (the description without its GUID, the sources): the same FMU
    content, the same GUID; any change, another."""
    h = hashlib.sha256()
    for p in parts:
        h.update(hashlib.sha256(p).digest())
    return "{" + str(uuid.UUID(bytes=h.digest()[:16], version=4)) + "}"


def _c_array(values: Sequence[float]) -> str:
    return "{" + ", ".join(_num(v) for v in values) + "}"


def _c_strings(values: Sequence[str]) -> str:
    return "{" + ", ".join(f'"{v}"' for v in values) + "}"


def config_header(sc: Scenario, guids: dict[str, str]) -> str:
    """``hgv_fmu_config.h``: the GUIDs, value references and start values the C of both FMUs
    compiles with, from the same variable lists as the model descriptions."""
    cv = {v.name: v for v in controller_variables(sc)}
    pv = {v.name: v for v in plant_variables(sc)}
    names = [n for n, _, _ in interface.INPUTS]
    p_inputs = [*DEFLECTION, *DISTURBANCE]

    def starts(table: dict[str, Variable], keys: Sequence[str]) -> list[float]:
        got = [table[k].start for k in keys]
        assert all(g is not None for g in got)
        return [float(g) for g in got if g is not None]

    cparam = [v for v in cv.values() if v.causality == "parameter"]
    lines = ["/* hgv_fmu_config.h: value references, start values and GUIDs of the FMUs (written by",
             " * runtime.embedded.fmu_build with modelDescription.xml, from the same tables; do not edit). */",
             "#ifndef HGV_FMU_CONFIG_H", "#define HGV_FMU_CONFIG_H", "",
             f'#define HGV_FMU_CONTROLLER_GUID "{guids[CONTROLLER_ID]}"',
             f'#define HGV_FMU_PLANT_GUID "{guids[PLANT_ID]}"', "",
             "/* controller: Real inputs in the order of HGV_IN_*, deflections, telemetry, parameters (HGV_CP_*);",
             " * Integer status (code, param_code, input_mask, consecutive_faults); Boolean fault flags. */",
             f"#define HGV_FMU_C_VR_INPUT {C_VR_INPUT}U", f"#define HGV_FMU_C_VR_DELTA {C_VR_DELTA}U",
             f"#define HGV_FMU_C_VR_TELEMETRY {C_VR_TELEMETRY}U", f"#define HGV_FMU_C_VR_STATUS {C_VR_STATUS}U",
             f"#define HGV_FMU_C_VR_FAULT {C_VR_FAULT}U", f"#define HGV_FMU_C_VR_PARAM {C_VR_PARAM}U",
             f"#define HGV_FMU_C_START_INPUT {_c_array(starts(cv, names))}",
             f"#define HGV_FMU_C_START_PARAM {_c_array([float(v.start or 0.0) for v in cparam])}",
             f"#define HGV_FMU_INPUT_LO {_c_array([lo for _, lo, _ in interface.INPUTS])}",
             f"#define HGV_FMU_INPUT_HI {_c_array([hi for _, _, hi in interface.INPUTS])}",
             f"#define HGV_FMU_INPUT_NAMES {_c_strings(names)}", "",
             "/* plant: Real inputs (deflections, disturbance moment), states, parameters, initial state, max_step. */",
             f"#define HGV_FMU_P_VR_INPUT {P_VR_INPUT}U", f"#define HGV_FMU_P_VR_STATE {P_VR_STATE}U",
             f"#define HGV_FMU_P_VR_PARAM {P_VR_PARAM}U", f"#define HGV_FMU_P_VR_X0 {P_VR_X0}U",
             f"#define HGV_FMU_P_VR_MAX_STEP {P_VR_MAX_STEP}U",
             f"#define HGV_FMU_P_START_INPUT {_c_array(starts(pv, p_inputs))}",
             f"#define HGV_FMU_P_INPUT_NAMES {_c_strings(p_inputs)}",
             f"#define HGV_FMU_P_START_PARAM {_c_array(starts(pv, [f'plant.{n}' for n in PLANT_PARAM]))}",
             f"#define HGV_FMU_P_PARAM_LO {_c_array([lo for lo, _ in PLANT_PARAM_RANGE])}",
             f"#define HGV_FMU_P_PARAM_HI {_c_array([hi for _, hi in PLANT_PARAM_RANGE])}",
             f"#define HGV_FMU_P_PARAM_NAMES {_c_strings([f'plant.{n}' for n in PLANT_PARAM])}",
             f"#define HGV_FMU_P_START_X0 {_c_array(starts(pv, [f'x0.{n}' for n in STATE]))}",
             f"#define HGV_FMU_P_STATE_NAMES {_c_strings(list(STATE))}",
             f"#define HGV_FMU_P_START_MAX_STEP {_num(float(pv['max_step'].start or 0.0))}", "",
             "#endif /* HGV_FMU_CONFIG_H */", ""]
    return "\n".join(lines)


def variables_of(model_id: str, sc: Scenario) -> list[Variable]:
    """The variables of ``model_id`` (:data:`CONTROLLER_ID` or :data:`PLANT_ID`) with ``sc``'s start values."""
    return controller_variables(sc) if model_id == CONTROLLER_ID else plant_variables(sc)


def value_references(variables: Sequence[Variable]) -> dict[str, int]:
    """Name → value reference."""
    return {v.name: v.vr for v in variables}


def _cell(v: float | None) -> str:
    return "" if v is None else f"{v:.6g}"


def variables_page(sc: Scenario) -> str:
    """The documentation's reference page: every variable of both FMUs with its value reference,
    causality, unit, start value and range, from the lists the model descriptions are written from."""
    lines = ["# FMU variables", "", "Generated from the lists `modelDescription.xml` is written from "
             "(`runtime/embedded/fmu_description.py`), with the nominal scenario's start values; "
             "the [FMU how-to](../howto/fmu.md) says how to build and use the FMUs.", ""]
    for model_id in (CONTROLLER_ID, PLANT_ID):
        lines += [f"## `{model_id}`", "", "| name | vr | type | causality | unit | start | range | meaning |",
                  "|---|---|---|---|---|---|---|---|"]
        for v in variables_of(model_id, sc):
            rng = f"[{_cell(v.lo)}, {_cell(v.hi)}]" if v.lo is not None else ""
            lines.append(f"| `{v.name}` | {v.vr} | {v.type} | {v.causality} | {v.unit or ''} | {_cell(v.start)} | "
                         f"{rng} | {v.description.replace('|', '/')} |")
        lines.append("")
    return "\n".join(lines)


def start_vector(variables: Sequence[Variable], prefix: str) -> np.ndarray:
    """The start values of the variables whose names begin with ``prefix``, in their order."""
    return np.array([v.start for v in variables if v.name.startswith(prefix)], dtype=np.float64)


def read_sources(paths: Sequence[Path]) -> list[bytes]:
    """The bytes of ``paths`` (for :func:`guid_of`)."""
    return [p.read_bytes() for p in paths]
