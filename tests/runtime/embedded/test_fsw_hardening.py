"""The wrapper against hostile callers: init as strict as step, uninitialised or corrupted instances,
-ffast-math builds, and random accepted parameter tables with random valid inputs (hypothesis)."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from codegen import build as cb
from codegen.build import BuildError
from model import controller_params as cp
from model import interface
from runtime import validation
from runtime.backend import fsw_binding as fsw
from runtime.embedded.gates import HARNESS, WRAPPER, build_program

DEG = math.pi / 180.0
ATT = np.array([60 * DEG, 0.0, 0.0])
RATES = np.zeros(3)
FLIGHT = np.array([50e3, 5000.0])
CMD = np.array([-60 * DEG, 0.0, 15 * DEG])
#: Examples of the property test (HGV_PROPERTY_EXAMPLES=600 for a longer search; 600 passed here).
EXAMPLES = int(os.environ.get("HGV_PROPERTY_EXAMPLES", "60"))


@pytest.fixture(scope="module")
def fsw_lib(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return cb.cached_library(tmp_path_factory.mktemp("fswh") / "libhgv_fsw.so", extra_sources=[WRAPPER],
                             include=[HARNESS])


@pytest.mark.parametrize("channel", range(6))
@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf"), 1e308, 5e-324 + 100.0])
def test_init_refuses_an_invalid_attitude_or_rate_and_steps_then_say_not_initialised(
        fsw_lib: Path, channel: int, value: float) -> None:
    att, rates = ATT.copy(), RATES.copy()
    (att if channel < 3 else rates)[channel % 3] = value
    c = fsw.Controller(fsw_lib)
    assert c.init(cp.DEFAULT, ATT, RATES) == fsw.OK  # a good instance first: a refused init must undo it
    code = c.init(cp.DEFAULT, att, rates)
    lo, hi = interface.INPUTS[channel][1:]
    if lo <= value <= hi:  # 100 + a denormal is in range for the rates, not for beta and alpha
        assert code == fsw.OK
        return
    assert code == fsw.ERR_INIT_INPUT and c.status.input_mask == 1 << channel
    c.delta[:] = 7.0
    assert c.step(ATT, RATES, FLIGHT, CMD) == fsw.ERR_NOT_INIT
    assert (c.delta == 7.0).all(), "a refused step writes no deflection"


@pytest.mark.parametrize("byte", [0x00, 0x01, 0x31, 0x5A, 0xAA, 0xFF])
def test_memory_never_initialised_is_not_taken_for_an_instance(fsw_lib: Path, byte: int) -> None:
    c = fsw.Controller(fsw_lib)
    c.fill(byte)
    c.delta[:] = 7.0
    assert c.step(ATT, RATES, FLIGHT, CMD) == fsw.ERR_NOT_INIT
    assert (c.delta == 7.0).all()


def test_a_parameter_table_changed_after_init_stops_the_instance(fsw_lib: Path) -> None:
    c = fsw.Controller(fsw_lib)
    assert c.init(cp.DEFAULT, ATT, RATES) == fsw.OK
    assert c.step(ATT, RATES, FLIGHT, CMD) == fsw.OK
    c.poke_param(cp.OFFSET["neso1"], 1e300)
    assert c.step(ATT, RATES, FLIGHT, CMD) == fsw.ERR_NOT_INIT
    assert c.init(cp.DEFAULT, ATT, RATES) == fsw.OK and c.step(ATT, RATES, FLIGHT, CMD) == fsw.OK


@pytest.mark.parametrize("flag", ["-ffast-math", "-ffinite-math-only"])
def test_a_fast_math_build_is_refused(tmp_path: Path, flag: str) -> None:
    with pytest.raises(BuildError, match="must not be compiled with -ffast-math"):
        build_program(tmp_path / "sil", [HARNESS / "sil.c"], (flag,))


@pytest.mark.parametrize("k", range(4))
def test_huge_observer_entries_are_refused_by_name(fsw_lib: Path, k: int) -> None:
    for group in ("neso1", "neso2"):
        p = np.array(cp.DEFAULT)
        p[cp.OFFSET[group] + k] = 1e300
        c = fsw.Controller(fsw_lib)
        assert c.init(p, ATT, RATES) == fsw.ERR_PARAM
        cond = cp.CONDITIONS[c.status.param_code - 1]
        assert cond.index == cp.OFFSET[group] + k or cond.label.endswith("observer sub-step")
        assert validation.controller_param_violations(p)


def _log_uniform(lo: float, hi: float) -> st.SearchStrategy[float]:
    lo = max(lo, 1e-6)
    return st.floats(math.log(lo), math.log(hi)).map(math.exp).map(lambda v: min(max(v, lo), hi))


@st.composite
def accepted_params(draw: st.DrawFn) -> np.ndarray:
    """A parameter table inside every accepted range, built so that the sub-step conditions hold."""
    p = np.array(cp.DEFAULT)
    for e in cp.TABLE:
        if e.name in ("window", "use_neso", "neso1", "neso2"):
            continue
        for k in range(e.size):
            p[cp.OFFSET[e.name] + k] = draw(_log_uniform(e.lo, e.hi)) if e.lo > 0 else draw(st.floats(e.lo, e.hi))
    per = p[cp.OFFSET["period"]]
    p[cp.OFFSET["cmd_h0"]] = max(p[cp.OFFSET["cmd_h0"]], per)
    for k in range(3):  # the filter sub-step: |h lambda| <= 2 needs omega (zeta + sqrt(zeta^2 - 1)) T <= 2
        z = p[cp.OFFSET["pf_zeta"] + k]
        reach = z + math.sqrt(max(z * z - 1.0, 0.0)) if z >= 1.0 else 1.0
        p[cp.OFFSET["pf_omega"] + k] = min(p[cp.OFFSET["pf_omega"] + k], 1.9 * cp.SUBSTEPS["pf"] / (reach * per))
    for g in ("neso1", "neso2"):
        o, sub = cp.OFFSET[g], cp.SUBSTEPS[g]
        a = draw(st.floats(0.05, 0.95))
        delta = draw(_log_uniform(1e-6, 1.0))
        lam = draw(st.floats(0.01, 0.95)) * 2.0 * sub / per  # the fastest mode inside the RK4 bound
        beta1 = draw(st.floats(0.05, 1.9)) * lam
        slope = delta ** (1.0 - a)
        p[o:o + 4] = [min(beta1, cp.NESO_MAX), min(max(lam * lam * 0.5 * slope, 1e-9), cp.NESO_MAX), a, delta]
        if not cp.fastest_mode(beta1, p[o + 1] / slope) * per / sub <= cp.RK4_STEP_BOUND:
            p[o] = min(lam, cp.NESO_MAX)  # keep inside: the mode of s^2 + lam s + c0 with c0 <= lam^2/2 is below lam
    p[cp.OFFSET["window"]] = float(draw(st.integers(1, 200)))
    p[cp.OFFSET["use_neso"]] = float(draw(st.integers(0, 1)))
    return p


def _valid_input(draw: st.DrawFn, lo: float, hi: float) -> float:
    return draw(st.floats(lo, hi, allow_nan=False, allow_infinity=False))


@st.composite
def input_sequence(draw: st.DrawFn) -> list[list[float]]:
    n = draw(st.integers(1, 40))
    return [[_valid_input(draw, lo, hi) for _, lo, hi in interface.INPUTS] for _ in range(n)]


@settings(max_examples=EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(p=accepted_params(), seq=input_sequence())
def test_accepted_parameters_and_valid_inputs_never_give_a_non_finite_output(
        fsw_lib: Path, p: np.ndarray, seq: list[list[float]]) -> None:
    assert not validation.controller_param_violations(p), validation.controller_param_violations(p)
    c = fsw.Controller(fsw_lib)
    assert c.init(p, seq[0][0:3], seq[0][3:6]) == fsw.OK
    for row in seq:
        code = c.step(row[0:3], row[3:6], row[6:8], row[8:11])
        assert code == fsw.OK, (code, c.status.input_mask)
        assert np.isfinite(c.delta).all() and np.isfinite(c.state()).all()


@st.composite
def raw_params(draw: st.DrawFn) -> np.ndarray:
    """A parameter table whose entries are each the default, a value inside its block's range, or a
    hostile number (NaN, ±Inf, huge, tiny, negative)."""
    p = np.array(cp.DEFAULT)
    for e in cp.TABLE:
        for k in range(e.size):
            p[cp.OFFSET[e.name] + k] = draw(st.one_of(
                st.just(e.default[k]), st.floats(e.lo, e.hi),
                st.sampled_from([float("nan"), float("inf"), -float("inf"), 1e300, -1e300, 5e-324, -1.0, 0.0])))
    return p


@settings(max_examples=EXAMPLES * 3, deadline=None)
@given(p=raw_params())
def test_the_c_parameter_check_and_the_python_validation_agree(fsw_lib: Path, p: np.ndarray) -> None:
    violations = validation.controller_param_violations(p)
    c = fsw.Controller(fsw_lib)
    code = c.init(p, ATT, RATES)
    if not violations:
        assert code == fsw.OK
        return
    assert code == fsw.ERR_PARAM
    first = cp.CONDITIONS[c.status.param_code - 1]
    assert violations[0].startswith(f"{first.label} = "), (violations[0], first.label)


@pytest.mark.parametrize("null", ["param", "attitude", "rates", "status"])
def test_an_init_refused_for_a_null_argument_leaves_the_instance_uninitialised(fsw_lib: Path, null: str) -> None:
    import ctypes

    c = fsw.Controller(fsw_lib)
    assert c.init(cp.DEFAULT, ATT, RATES) == fsw.OK
    args = {k: np.ascontiguousarray(v, dtype=np.float64).ctypes.data_as(ctypes.POINTER(ctypes.c_double))
            for k, v in (("param", cp.DEFAULT), ("attitude", ATT), ("rates", RATES))}
    args[null] = None
    status = None if null == "status" else ctypes.byref(fsw.Status())
    lib = c._lib  # the raw C call: the binding never passes NULL
    assert lib.hgv_fsw_init(c._mem, args["param"], args["attitude"], args["rates"], status) == fsw.ERR_NULL
    assert c.step(ATT, RATES, FLIGHT, CMD) == fsw.ERR_NOT_INIT
