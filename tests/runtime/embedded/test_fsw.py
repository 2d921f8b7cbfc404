"""The flight-software wrapper: validation, fault handling, independence, and the C-only SIL."""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

from codegen import build as cb
from codegen.golden import golden_text
from model import controller_params as cp
from model import interface
from runtime import validation
from runtime.backend import fsw_binding as fsw
from runtime.backend.binding import Library
from runtime.embedded.gates import HARNESS, WRAPPER, build_program, case_text, run_sil
from runtime.paths import GENERATED, GOLDEN
from runtime.sim.closed_loop_run import simulate
from runtime.sim.scenario import load

DEG = math.pi / 180.0
ATT = np.array([60 * DEG, 0.0, 0.0])
RATES = np.zeros(3)
FLIGHT = np.array([50e3, 5000.0])
CMD = np.array([-60 * DEG, 0.0, 15 * DEG])


@pytest.fixture(scope="module")
def fsw_lib(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return cb.cached_library(tmp_path_factory.mktemp("fsw") / "libhgv_fsw.so", extra_sources=[WRAPPER],
                             include=[HARNESS])


def _ready(path: Path) -> fsw.Controller:
    c = fsw.Controller(path)
    assert c.init(cp.DEFAULT, ATT, RATES) == fsw.OK
    for _ in range(20):
        assert c.step(ATT, RATES, FLIGHT, CMD) == fsw.OK
    return c


def test_step_before_init_is_refused(fsw_lib: Path) -> None:
    c = fsw.Controller(fsw_lib)
    assert c.step(ATT, RATES, FLIGHT, CMD) == fsw.ERR_NOT_INIT


@pytest.mark.parametrize("k", range(len(cp.CONDITIONS)))
def test_each_parameter_condition_is_refused_with_its_code(fsw_lib: Path, k: int) -> None:
    cond = cp.CONDITIONS[k]
    p = np.array(cp.DEFAULT)
    # a value that violates this condition and (for ranges) only this one
    bad = {"window_samples is an integer": 30.5, "use_neso is 0 or 1": 0.5, "beta1 > 0": -1.0, "beta2 > 0": -1.0,
           "0 < a < 1": 1.5, "delta > 0": -1.0}.get(cond.text)
    if cond.text.startswith("cmd_h0_s >= period_s"):
        p[cp.OFFSET["period"]], p[cp.OFFSET["cmd_h0"]] = 0.05, 0.03
    elif cond.label.endswith("observer sub-step"):  # a stiff linear zone: beta2 far up, inside its range
        p[cp.OFFSET[cond.label.split()[0]] + 1] = 1e6
    elif cond.label.endswith("filter sub-step"):  # omega = 150 rad/s (range [0.1, 200]): |h lambda| = 3
        p[cond.index] = 150.0
    elif bad is not None:
        p[cond.index] = bad
    else:
        e = cp.BY_KEY[cond.label.split("[")[0]]
        p[cond.index] = e.hi * 2 + 1 if math.isfinite(e.hi) else -1.0
    want = next(i + 1 for i, c in enumerate(cp.CONDITIONS) if c.predicate(p) == 0 or not bool(c.predicate(p)))
    c = fsw.Controller(fsw_lib)
    assert c.init(p, ATT, RATES) == fsw.ERR_PARAM
    assert c.status.param_code == want
    assert validation.controller_param_violations(p), "the Python side refuses it too"
    p[cond.index] = float("nan")
    assert c.init(p, ATT, RATES) == fsw.ERR_PARAM


@pytest.mark.parametrize("channel", range(len(interface.INPUTS)))
@pytest.mark.parametrize("value", [float("nan"), float("inf"), "out"])
def test_each_bad_input_is_flagged_held_and_recovered(fsw_lib: Path, channel: int, value: object) -> None:
    c = _ready(fsw_lib)
    last_delta, last_state = c.delta.copy(), c.state()
    vec = np.concatenate([ATT, RATES, FLIGHT, CMD])
    _, lo, hi = interface.INPUTS[channel]
    vec[channel] = (hi + 1.0 + abs(hi)) if value == "out" else float(value)  # type: ignore[arg-type]
    for n in (1, 2, 3):
        code = c.step(vec[0:3], vec[3:6], vec[6:8], vec[8:11])
        assert code == fsw.FAULT_INPUT
        assert c.status.input_mask == 1 << channel
        assert c.status.consecutive_faults == n
        np.testing.assert_array_equal(c.delta, last_delta)
        np.testing.assert_array_equal(c.state(), last_state)
    assert c.step(ATT, RATES, FLIGHT, CMD) == fsw.OK
    assert c.status.consecutive_faults == 0 and not np.array_equal(c.state(), last_state)


def test_two_instances_interleaved_equal_each_alone(fsw_lib: Path) -> None:
    def inputs(k: int, which: int) -> tuple[np.ndarray, ...]:
        att = ATT + np.array([0.01, 0.001, 0.02]) * math.sin(0.1 * k + which)
        return att, RATES + 0.01 * which, FLIGHT, CMD * (1 - 0.1 * which)

    alone = []
    for which in (0, 1):
        c = fsw.Controller(fsw_lib)
        c.init(cp.DEFAULT, ATT, RATES)
        alone.append([(c.step(*inputs(k, which)), c.delta.copy()) for k in range(100)][-1][1])
    a, b = fsw.Controller(fsw_lib), fsw.Controller(fsw_lib)
    a.init(cp.DEFAULT, ATT, RATES)
    b.init(cp.DEFAULT, ATT, RATES)
    for k in range(100):
        a.step(*inputs(k, 0))
        b.step(*inputs(k, 1))
    np.testing.assert_array_equal(a.delta, alone[0])
    np.testing.assert_array_equal(b.delta, alone[1])


def test_wrapper_matches_the_generated_step(fsw_lib: Path, lib: Library) -> None:
    c = fsw.Controller(fsw_lib)
    c.init(cp.DEFAULT, ATT, RATES)
    state = lib["hgv_controller_init"](attitude=ATT, rates=RATES)["state"]
    for _ in range(10):
        c.step(ATT, RATES, FLIGHT, CMD)
        ref = lib["hgv_controller_step"](attitude=ATT, rates=RATES, flight=FLIGHT, command=CMD, state=state,
                                         param=cp.DEFAULT)
        state = ref["state_next"]
        np.testing.assert_array_equal(c.delta, ref["delta"])
        np.testing.assert_array_equal(c.state(), state)


def test_sil_equals_the_python_closed_loop_bit_for_bit(lib: Library, tmp_path: Path) -> None:
    sc = load("nominal")
    rows = run_sil(sc, tmp_path)
    r = simulate(sc, lib)
    np.testing.assert_array_equal(rows[:, 1:13], r.x)
    np.testing.assert_array_equal(rows[:, 13:16], r.telemetry["delta"])
    assert not rows[:, 16].any()


def test_objects_reference_no_allocation_or_stdio(tmp_path: Path) -> None:
    # the generated file's object is the one every harness program and the library link (cached)
    for obj in (cb.generated_object(cb.PROGRAM_FLAGS, []),
                cb.compile_object(WRAPPER, tmp_path / "hgv_fsw.o", [HARNESS], cb.PROGRAM_FLAGS)):
        undefined = subprocess.run(["nm", "-u", str(obj)], check=True, capture_output=True, text=True).stdout
        names = {line.split()[-1] for line in undefined.splitlines() if line.strip()}
        assert not names & {"malloc", "free", "calloc", "realloc", "printf", "fprintf", "puts", "fopen", "stdout",
                            "stderr"}, names


def test_sil_runs_clean_under_sanitizers(tmp_path: Path) -> None:
    sc = load("nominal")
    sc.duration = 2.0
    try:
        rows = run_sil(sc, tmp_path, extra=cb.SANITIZER_FLAGS)
    except Exception as exc:  # a toolchain without the sanitizer runtimes
        if "cannot find" in str(exc) or "libasan" in str(exc) or "libubsan" in str(exc):
            pytest.skip(f"sanitizer runtime not installed: {exc}")
        raise
    assert rows.shape[0] == 100


def test_wrapper_compiles_with_strict_warnings(tmp_path: Path) -> None:
    cb.compile_object(WRAPPER, tmp_path / "w.o", [HARNESS], cb.WRAPPER_STRICT_FLAGS)
    cb.compile_object(HARNESS / "sil.c", tmp_path / "sil.o", [HARNESS], (*cb.PROGRAM_FLAGS, "-pedantic"))
    # ISO C is the front end's to check: the generated file parsed with -pedantic (a second -O2 compile of
    # the 1 MB file would add nothing; its optimiser's warnings are the cached object's, also -Werror)
    cb.compile_c([*cb.PROGRAM_FLAGS, "-pedantic", "-fsyntax-only", f"-I{GENERATED}", str(GENERATED / "hgv.c")],
                 "checking hgv.c against ISO C")


@pytest.mark.slow  # about 30 s of compiling; make test-slow, and make embedded-gates runs the same gate
def test_stack_use_of_a_step_is_within_the_stated_bound(tmp_path: Path) -> None:
    from runtime.embedded.gates import stack_usage

    rep = stack_usage(tmp_path)
    assert rep["within"], rep
    assert rep["hgv_fsw_step_frame"] > 0


def test_golden_vectors_are_current(tmp_path: Path) -> None:
    case = tmp_path / "nominal_case.txt"
    case.write_text(case_text(load("nominal")))
    assert GOLDEN.read_text() == golden_text(case), "generated/golden_nominal.txt is stale: run make golden"


def test_golden_vectors_equal_the_c_closed_loop(lib: Library) -> None:
    # the golden file is computed with CasADi's VM; the C run must give the same controller inputs and outputs
    rows = np.array([[float(v) for v in ln.split()] for ln in GOLDEN.read_text().splitlines()[5:-1]])
    r = simulate(load("nominal"), lib)
    np.testing.assert_array_equal(rows[:, 0:3], r.x[:, 6:9])
    np.testing.assert_array_equal(rows[:, 11:14], r.telemetry["delta"])


def test_golden_replay_through_the_api(tmp_path: Path) -> None:
    exe = build_program(tmp_path / "golden_replay", [HARNESS / "golden_replay.c"])
    proc = subprocess.run([str(exe), str(GOLDEN)], capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "1500 steps equal, final state equal" in proc.stdout
    # a corrupted golden value is caught
    bad = tmp_path / "bad.txt"
    lines = GOLDEN.read_text().splitlines()
    row = lines[100].split()
    row[11] = repr(float(row[11]) + 1e-12)
    lines[100] = " ".join(row)
    bad.write_text("\n".join(lines) + "\n")
    proc = subprocess.run([str(exe), str(bad)], capture_output=True, text=True, check=False)
    assert proc.returncode == 1 and "mismatch at step 95" in proc.stdout


def test_golden_replay_runs_clean_under_sanitizers(tmp_path: Path) -> None:
    exe = build_program(tmp_path / "golden_asan", [HARNESS / "golden_replay.c"], extra=cb.SANITIZER_FLAGS)
    proc = subprocess.run([str(exe), str(GOLDEN)], capture_output=True, text=True, check=False)
    assert proc.returncode == 0 and "runtime error" not in proc.stderr, proc.stdout + proc.stderr


@pytest.mark.slow  # about 25 s of compiling; make test-slow, and make embedded-gates runs the same gate
def test_single_precision_build_is_clean_and_tracks_double(tmp_path: Path) -> None:
    from runtime.embedded.gates import FLOAT_BOUND_DEG, float_vs_double

    for src, extra in ((GENERATED / "hgv.c", ("-Wno-unused-parameter",)),
                       (WRAPPER, ("-pedantic", "-Wconversion", "-Wshadow"))):
        cb.compile_object(src, tmp_path / "f.o", [HARNESS], (*cb.FLOAT_STRICT_FLAGS, *extra))
    rep = float_vs_double(load("nominal"), tmp_path)
    assert 0.0 < rep["max_attitude_difference_deg"] <= FLOAT_BOUND_DEG, rep
