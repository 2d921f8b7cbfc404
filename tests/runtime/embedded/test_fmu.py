"""The controller and plant FMUs through fmpy: valid, equal to the C SIL bit for bit, the golden vectors
replayed, the wrapper's fault handling and the FMI life cycle (reset, terminate, re-instantiation,
independent instances)."""

from __future__ import annotations

import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from runtime.embedded.fmu_description import CONTROLLER_ID, PLANT_ID

from .conftest import FMPY_MISSING

fmpy = pytest.importorskip("fmpy", reason=FMPY_MISSING)

from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from codegen import build as cb  # noqa: E402
from model import controller_params as cp  # noqa: E402
from model.layout import DEFLECTION, STATE  # noqa: E402
from runtime.backend.binding import Library  # noqa: E402
from runtime.embedded import fmu_build  # noqa: E402
from runtime.embedded import fmu_cosim as fc  # noqa: E402
from runtime.embedded import fmu_description as fd  # noqa: E402
from runtime.embedded.gates import run_sil  # noqa: E402
from runtime.paths import GOLDEN  # noqa: E402
from runtime.sim.closed_loop_run import simulate  # noqa: E402
from runtime.sim.scenario import load  # noqa: E402

DEG = math.pi / 180.0
NOMINAL = load("nominal")
T = NOMINAL.period
FSW_OK, FSW_NOT_INIT, FSW_FAULT_INPUT, FSW_INIT_INPUT = 0, 3, 4, 7
FMI_OK, FMI_WARNING, FMI_ERROR = 0, 1, 3


def _inputs(x: np.ndarray, cmd: np.ndarray) -> list[float]:
    return [*x[6:12], x[0], x[1], *cmd]


NOMINAL_IN = _inputs(NOMINAL.x0, NOMINAL.command)


def _controller(unzipped: dict[str, Path], name: str = "c", log: fc.Log | None = None,
                params: dict[str, float] | None = None) -> fc.Slave:
    s = fc.Slave(unzipped[CONTROLLER_ID], name, log, logging_on=log is not None)
    s.start(params, dict(zip(fc.CONTROLLER_INPUTS, NOMINAL_IN)))
    return s


def _open_loop(s: fc.Slave, steps: int, inputs: list[float] | None = None, t0: float = 0.0) -> np.ndarray:
    """``steps`` controller steps with fixed inputs: the deflections after each."""
    out = np.empty((steps, 3))
    for k in range(steps):
        s.set(fc.CONTROLLER_INPUTS, inputs or NOMINAL_IN)
        s.fmu.doStep(t0 + k * T, T)
        out[k] = s.get(DEFLECTION)
    return out


def _step(s: fc.Slave, t: float, h: float = T) -> int:
    """fmi2DoStep's status (fmpy raises above fmi2Warning)."""
    return int(s.fmu.fmi2DoStep(s.fmu.component, t, h, 1))


@pytest.mark.parametrize("model_id", [CONTROLLER_ID, PLANT_ID])
def test_fmpy_validates_the_fmu(fmus: dict[str, Path], model_id: str) -> None:
    assert validate_fmu(str(fmus[model_id])) == []


def test_the_fmu_loop_equals_the_c_sil_and_the_python_loop_bit_for_bit(unzipped: dict[str, Path], lib: Library,
                                                                      tmp_path: Path) -> None:
    r = fc.co_simulate(unzipped[CONTROLLER_ID], unzipped[PLANT_ID], NOMINAL)
    sil = run_sil(NOMINAL, tmp_path)  # runtime/embedded/c/sil.c: hgv_fsw_step + hgv_plant_step, the same C
    assert r.x.shape == (NOMINAL.steps, 12)
    np.testing.assert_array_equal(r.x, sil[:, 1:13])
    np.testing.assert_array_equal(r.delta, sil[:, 13:16])
    np.testing.assert_array_equal(r.status, sil[:, 16])
    py = simulate(NOMINAL, lib)  # the generated closed-loop function, the Python backend
    np.testing.assert_array_equal(r.x, py.x)
    np.testing.assert_array_equal(r.delta, py.telemetry["delta"])
    assert abs(r.x[-1, 8] - 15 * DEG) < 0.1 * DEG and abs(r.x[-1, 6] + 60 * DEG) < 0.5 * DEG  # it flew


def test_the_golden_vectors_through_the_controller_fmu_equal_the_wrapper_s(unzipped: dict[str, Path]) -> None:
    golden = fc.read_golden(GOLDEN)
    rep = fc.replay_golden(unzipped[CONTROLLER_ID], golden)
    assert rep.steps == 1500
    np.testing.assert_array_equal(rep.delta, golden.delta)
    np.testing.assert_array_equal(rep.status, golden.status)


def test_two_controller_instances_at_once_share_nothing(unzipped: dict[str, Path]) -> None:
    other = {"controller_params.k1_small_per_s[2]": 2.0}
    b_in = _inputs(NOMINAL.x0, np.array([30 * DEG, 0.0, 5 * DEG]))
    with _controller(unzipped, "a") as a:
        alone_a = _open_loop(a, 60)
    with _controller(unzipped, "b", params=other) as b:
        alone_b = _open_loop(b, 60, b_in)
    assert not np.array_equal(alone_a, alone_b)
    with _controller(unzipped, "a") as a, _controller(unzipped, "b", params=other) as b:
        both = np.empty((2, 60, 3))
        for k in range(60):
            both[0, k] = _open_loop(a, 1, t0=k * T)[0]
            both[1, k] = _open_loop(b, 1, b_in, t0=k * T)[0]
    np.testing.assert_array_equal(both[0], alone_a)
    np.testing.assert_array_equal(both[1], alone_b)


def test_reset_terminate_and_reinstantiation_start_afresh(unzipped: dict[str, Path]) -> None:
    log = fc.Log()
    s = _controller(unzipped, log=log)
    first = _open_loop(s, 50)
    s.fmu.terminate()
    with pytest.raises(FMICallException):
        s.fmu.doStep(50 * T, T)  # terminated
    s.fmu.reset()
    assert s.get_int(["status.code"]) == [FSW_NOT_INIT] and not s.get(DEFLECTION).any()
    s.start(None, dict(zip(fc.CONTROLLER_INPUTS, NOMINAL_IN)))
    np.testing.assert_array_equal(_open_loop(s, 50), first)
    assert len(log.allocations) == 1 and log.frees == 0  # one instance block, nothing more, through reset too
    s.close()
    assert log.frees == 1
    with _controller(unzipped, log=log) as again:
        np.testing.assert_array_equal(_open_loop(again, 50), first)
    assert len(log.allocations) == 2 and log.frees == 2


def test_a_step_other_than_the_period_is_an_error_and_is_logged(unzipped: dict[str, Path]) -> None:
    log = fc.Log()
    with _controller(unzipped, log=log) as s:
        _open_loop(s, 3)
        with pytest.raises(FMICallException) as err:
            s.fmu.doStep(3 * T, T / 2)
        assert err.value.status == FMI_ERROR
        assert "communication step 0.01 s is not the controller period 0.02" in log.text()
        with pytest.raises(FMICallException):
            s.fmu.doStep(3 * T, T)  # the instance is in its error state until a reset
        s.fmu.reset()
        s.start(None, dict(zip(fc.CONTROLLER_INPUTS, NOMINAL_IN)))
        assert _step(s, 0.0) == FMI_OK


@pytest.mark.parametrize("name,value", [("attitude.beta", float("nan")), ("flight.speed", float("inf")),
                                        ("command.alpha", 2.0), ("rates.wz1", -25.0)])
def test_a_bad_input_is_flagged_logged_held_and_recovered(unzipped: dict[str, Path], name: str, value: float) -> None:
    log = fc.Log()
    with _controller(unzipped, log=log) as s:
        _open_loop(s, 20)
        held = s.get(DEFLECTION)
        bad = list(NOMINAL_IN)
        i = fc.CONTROLLER_INPUTS.index(name)
        bad[i] = value
        for n in (1, 2):
            s.set(fc.CONTROLLER_INPUTS, bad)
            assert _step(s, (19 + n) * T) == FMI_WARNING
            assert s.get_int(list(fc.STATUS)) == [FSW_FAULT_INPUT, 0, 1 << i, n]
            flags = s.get_bool([f"fault.{v}" for v in fc.CONTROLLER_INPUTS])
            assert flags == [k == i for k in range(len(flags))]
            np.testing.assert_array_equal(s.get(DEFLECTION), held)
        assert f"input {name} = " in log.text() and "held" in log.text()
        s.set(fc.CONTROLLER_INPUTS, NOMINAL_IN)
        assert _step(s, 22 * T) == FMI_OK
        assert s.get_int(list(fc.STATUS)) == [FSW_OK, 0, 0, 0]
        assert not np.array_equal(s.get(DEFLECTION), held)


def test_an_invalid_parameter_table_is_refused_at_initialisation(unzipped: dict[str, Path]) -> None:
    log = fc.Log()
    want = next(i + 1 for i, c in enumerate(cp.CONDITIONS) if c.text == "window_samples is an integer")
    s = fc.Slave(unzipped[CONTROLLER_ID], "bad", log)
    with pytest.raises(FMICallException):
        s.start({"controller_params.window_samples": 20.5})
    assert s.get_int(["status.code", "status.param_code"]) == [2, want]
    assert f"violates condition {want} " in log.text()
    with pytest.raises(FMICallException):
        s.fmu.doStep(0.0, T)
    s.close()


def test_an_invalid_initial_measurement_is_refused(unzipped: dict[str, Path]) -> None:
    log = fc.Log()
    s = fc.Slave(unzipped[CONTROLLER_ID], "bad", log)
    with pytest.raises(FMICallException):
        s.start(None, {"attitude.alpha": float("nan")})
    assert s.get_int(["status.code", "status.input_mask"]) == [FSW_INIT_INPUT, 1 << 2]
    assert "input attitude.alpha = nan" in log.text()
    s.close()


def test_parameters_are_fixed_after_initialisation(unzipped: dict[str, Path]) -> None:
    log = fc.Log()
    with _controller(unzipped, log=log) as s:
        with pytest.raises(FMICallException):
            s.set(["controller_params.k1_small_per_s[0]"], [2.0])
        assert "is fixed" in log.text()
        with pytest.raises(FMICallException):
            s.set(["delta_x"], [0.1])  # an output


def test_the_plant_refuses_a_non_finite_input_and_a_parameter_out_of_range(unzipped: dict[str, Path]) -> None:
    log = fc.Log()
    with fc.Slave(unzipped[PLANT_ID], "p", log) as p:
        p.start(fc.plant_parameters(NOMINAL))
        p.set(["delta_y"], [float("nan")])
        with pytest.raises(FMICallException):
            p.fmu.doStep(0.0, T)
        assert "input delta_y = nan is not finite" in log.text()
    with fc.Slave(unzipped[PLANT_ID], "p", log) as p, pytest.raises(FMICallException):
        p.start({"plant.mass_scale": 20.0})
    assert "parameter plant.mass_scale = 20 is outside [0.1, 10]" in log.text()


def test_a_plant_step_longer_than_max_step_is_split_into_equal_rk4_steps(unzipped: dict[str, Path]) -> None:
    def run(h: float, n: int, max_step: float) -> np.ndarray:
        with fc.Slave(unzipped[PLANT_ID], "p") as p:
            p.start({**fc.plant_parameters(NOMINAL), "max_step": max_step}, {"delta_z": -0.05})
            for k in range(n):
                p.fmu.doStep(k * h, h)
            assert p.fmu.getRealStatus(2) == pytest.approx(n * h)  # fmi2LastSuccessfulTime
            return p.get(STATE)

    two_steps = run(T, 2, T)
    np.testing.assert_array_equal(run(2 * T, 1, T), two_steps)
    assert not np.array_equal(run(2 * T, 1, 2 * T), two_steps)  # one RK4 step of 0.04 s is another result


def test_the_archives_are_byte_reproducible_and_export_the_fmi_api_only(fmus: dict[str, Path],
                                                                        unzipped: dict[str, Path],
                                                                        tmp_path: Path) -> None:
    again = fmu_build.build(tmp_path)
    for m in (CONTROLLER_ID, PLANT_ID):
        assert again[m].read_bytes() == fmus[m].read_bytes(), m
        so = unzipped[m] / "binaries" / "linux64" / f"{m}.so"
        nm = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True, check=True)
        names = {ln.split()[-1] for ln in nm.stdout.splitlines() if ln.strip()}
        assert "fmi2DoStep" in names and "fmi2Instantiate" in names
        assert not {n for n in names if not n.startswith("fmi2")}, names


GLUE = ("hgv_controller_fmi2.c", "hgv_plant_fmi2.c", "hgv_fmi2_common.c")


def _glue_include(tmp_path: Path) -> list[Path]:
    (tmp_path / "hgv_fmu_config.h").write_text(fd.config_header(NOMINAL, {CONTROLLER_ID: "{c}", PLANT_ID: "{p}"}))
    return [fmu_build.paths.HARNESS, fmu_build.FMU_C, tmp_path, fmu_build.fmi_headers()]


def test_the_glue_allocates_only_through_the_fmi_callbacks_and_has_no_stdio(tmp_path: Path) -> None:
    include = _glue_include(tmp_path)
    for src in GLUE:
        obj = cb.compile_object(fmu_build.FMU_C / src, tmp_path / f"{src}.o", include, fmu_build.GLUE_FLAGS)
        undefined = subprocess.run(["nm", "-u", str(obj)], check=True, capture_output=True, text=True).stdout
        names = {ln.split()[-1] for ln in undefined.splitlines() if ln.strip()}
        assert not names & {"malloc", "calloc", "realloc", "free", "printf", "fprintf", "snprintf", "vsnprintf",
                            "sprintf", "puts", "fopen", "stdout", "stderr"}, (src, names)


@pytest.mark.parametrize("cc", ["gcc", "clang"])
def test_the_glue_compiles_with_the_wrapper_s_strict_flags(cc: str, tmp_path: Path) -> None:
    if shutil.which(cc) is None:
        pytest.skip(f"{cc} is not installed")
    include = _glue_include(tmp_path)
    for src in GLUE:  # ISO C99, pedantic, -Wconversion -Wshadow, every warning an error, unused parameters too
        cb.compile_object(fmu_build.FMU_C / src, tmp_path / f"{cc}_{src}.o", include, cb.WRAPPER_STRICT_FLAGS, cc)


def test_cppcheck_finds_nothing_in_the_glue(tmp_path: Path) -> None:
    if shutil.which("cppcheck") is None:
        pytest.skip("cppcheck is not installed (apt-get install cppcheck)")
    include = _glue_include(tmp_path)
    p = subprocess.run(["cppcheck", "--error-exitcode=1", "--enable=warning,portability,performance", "--std=c99",
                        "--inline-suppr", "--suppress=missingIncludeSystem", "--quiet",
                        *(f"-I{d}" for d in (fmu_build.paths.GENERATED, *include)),
                        *(str(fmu_build.FMU_C / s) for s in GLUE)], capture_output=True, text=True, check=False)
    assert p.returncode == 0, p.stdout + p.stderr


def test_fmpy_s_own_simulation_runs_the_controller_fmu_from_its_start_values(fmus: dict[str, Path],
                                                                           unzipped: dict[str, Path]) -> None:
    r = fmpy.simulate_fmu(str(fmus[CONTROLLER_ID]), stop_time=1.0, output=[*DEFLECTION, "status.code"])
    assert len(r) == 51 and not r["status.code"].any()
    with _controller(unzipped) as s:  # the same steps through this package's master: the inputs' start values
        mine = _open_loop(s, 50)
    np.testing.assert_array_equal(np.column_stack([r[d][1:] for d in DEFLECTION]), mine)
    assert np.abs(mine[-1]).max() > 0.01


@pytest.mark.slow
@pytest.mark.parametrize("model_id", [CONTROLLER_ID, PLANT_ID])
def test_the_glue_runs_clean_under_sanitizers(model_id: str, tmp_path: Path) -> None:
    """A C master (fmi2_drive.c) through the whole life cycle, ASan and UBSan on every file."""
    include = _glue_include(tmp_path)
    flags = (*cb.PROGRAM_FLAGS, *cb.SANITIZER_FLAGS)
    try:  # hgv.c as the wrapper's sanitizer SIL compiles it (tests/runtime/embedded): one cached object
        gen = cb.generated_object(flags, [])
    except cb.BuildError as exc:
        if "libasan" in str(exc) or "libubsan" in str(exc) or "cannot find" in str(exc):
            pytest.skip(f"sanitizer runtime not installed: {exc}")
        raise
    which = "-DHGV_DRIVE_CONTROLLER" if model_id == CONTROLLER_ID else "-DHGV_DRIVE_PLANT"
    glue = [s for s in fd.SOURCES[model_id] if s != "hgv.c"] + ["fmi2_drive.c"]
    objs = [cb.compile_object(fmu_build.source_path(s, tmp_path / "hgv_fmu_config.h"), tmp_path / f"{s}.o",
                              include, (*flags, which)) for s in glue]
    exe = tmp_path / "drive"
    cb.compile_c([*flags, str(gen), *map(str, objs), "-o", str(exe), "-lm"], "linking fmi2_drive")
    p = subprocess.run([str(exe), "60"], capture_output=True, text=True, check=False, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "all calls as expected" in p.stdout and "runtime error" not in p.stderr


@pytest.mark.slow
def test_an_importer_builds_the_fmus_from_their_sources(fmus: dict[str, Path], unzipped: dict[str, Path],
                                                        tmp_path: Path) -> None:
    """sources/ alone (with the importer's FMI headers) build binaries that fly the same loop."""
    rebuilt = {}
    for m in (CONTROLLER_ID, PLANT_ID):
        d = fc.extract(fmus[m], tmp_path / m)
        src = d / "sources"
        so = d / "binaries" / "linux64" / f"{m}.so"
        so.unlink()
        files = [str(src / f) for f in fd.SOURCES[m]]
        cb.compile_c(["-std=c99", "-O2", "-fPIC", "-shared", f"-I{src}", f"-I{fmu_build.fmi_headers()}", *files,
                      "-o", str(so), "-lm"], f"building {m} from its sources")
        rebuilt[m] = d
    sc = load("nominal")
    sc.duration = 4.0
    ref = fc.co_simulate(unzipped[CONTROLLER_ID], unzipped[PLANT_ID], sc)
    got = fc.co_simulate(rebuilt[CONTROLLER_ID], rebuilt[PLANT_ID], sc)
    np.testing.assert_array_equal(got.x, ref.x)
    np.testing.assert_array_equal(got.delta, ref.delta)


def test_the_disturbance_input_acts(unzipped: dict[str, Path]) -> None:
    def final(md: float) -> np.ndarray:
        with fc.Slave(unzipped[PLANT_ID], "p") as p:
            p.start(fc.plant_parameters(NOMINAL), {"Mdz": md})
            for k in range(10):
                p.fmu.doStep(k * T, T)
            return p.get(STATE)

    assert final(5000.0)[11] > final(0.0)[11]  # a pitch-up moment raises the pitch rate


def test_the_example_closes_the_loop_with_a_changed_parameter(fmus: dict[str, Path], tmp_path: Path) -> None:
    root = Path(__file__).resolve().parents[3]
    p = subprocess.run([sys.executable, str(root / "examples" / "fmu_closed_loop.py"), str(tmp_path)],
                       capture_output=True, text=True, timeout=300, check=False)
    assert p.returncode == 0, p.stderr
    assert "runtime.fly with the same change: largest difference 0 " in p.stdout, p.stdout
    paper, changed = (float(ln.split(" at ")[1].split()[0]) for ln in p.stdout.splitlines()[:2])
    assert changed > paper + 0.5  # r_gammaV 4 deg/s^2 instead of 5: the bank reversal is slower
    assert (tmp_path / "hgv_controller.fmu").read_bytes() == fmus[CONTROLLER_ID].read_bytes()


def test_the_docs_variable_table_is_what_the_built_model_descriptions_declare(fmus: dict[str, Path]) -> None:
    from runtime.tools.docs_pages import fmu_variables_page

    page = fmu_variables_page()
    for m in (CONTROLLER_ID, PLANT_ID):
        md = fmpy.read_model_description(str(fmus[m]))
        assert len(md.modelVariables) == len(fd.variables_of(m, NOMINAL))
        for v in md.modelVariables:
            start = "" if v.start is None else f"{float(v.start):.6g}"
            row = f"| `{v.name}` | {v.valueReference} | {v.type} | {v.causality} | {v.unit or ''} | {start} |"
            assert row in page, row
