"""Odd command lines: bad --out folders, negative values after options, overflowing arguments, and
every JSON output read by a strict parser (no NaN or Infinity tokens)."""

from __future__ import annotations

import json
import os
import re
import subprocess
from pathlib import Path
from typing import Any

import pytest

from runtime.campaign import engine
from runtime.cli.main import join_negative_values, main
from runtime.sim.scenario import SCENARIO_DIR
from tests.conftest import AT_A_TERMINAL

ROOT = Path(__file__).resolve().parents[3]


def strict_load(text: str) -> Any:
    """json.loads that refuses NaN, Infinity and -Infinity (RFC 8259)."""
    def refuse(token: str) -> None:
        raise AssertionError(f"non-JSON token {token!r}")
    return json.loads(text, parse_constant=refuse)


def _bad_out(tmp_path: Path, kind: str) -> str:
    f = tmp_path / "a_file"
    f.write_text("x")
    # /proc takes no new folders, not even from root
    return {"empty": "", "file": str(f), "under_file": str(f / "sub"), "unwritable": "/proc/hgv-results/out"}[kind]


@pytest.mark.parametrize("kind,needle", [("empty", "must name a folder"), ("file", "is an existing file"),
                                         ("under_file", "which is a file, not a folder"),
                                         ("unwritable", "cannot be created")])
@pytest.mark.parametrize("command", [
    ["run", "--scenario", "nominal"], ["plant", "--duration", "0.1"], ["realisation", "--period", "0.02"],
    ["verify", "--beta1", "30", "--beta2", "50", "--dv", "1", "--no-simulate", "--report"]])
def test_a_bad_output_folder_is_refused_before_the_run(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                       command: list[str], kind: str, needle: str) -> None:
    out = _bad_out(tmp_path, kind)
    argv = [*command, out] if command[-1] == "--report" else [*command, "--out", out]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err and ("--out" in err or "--report" in err), err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"], "nothing written anywhere"


def test_an_empty_out_writes_nothing_into_the_current_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["run", "--scenario", "nominal", "--out", ""]) == 2
    assert list(tmp_path.iterdir()) == []


def test_negative_values_after_options_are_values() -> None:
    argv = ["plant", "--disturbance", "-50,10,-100", "--deflection", "-0.0:-1,2,-3", "--json"]
    assert join_negative_values(argv) == ["plant", "--disturbance=-50,10,-100", "--deflection=-0.0:-1,2,-3", "--json"]
    assert join_negative_values(["plant", "--deflection", "0:-1,2,-3"]) == ["plant", "--deflection", "0:-1,2,-3"]
    assert join_negative_values(["trim", "--altitude", "-5"]) == ["trim", "--altitude=-5"]
    assert join_negative_values(["run", "--out", "-results"]) == ["run", "--out", "-results"]  # not a number


def test_plant_takes_negative_disturbances_and_deflections(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plant", "--out", str(tmp_path), "--duration", "0.1", "--disturbance", "-50,10,-100",
                 "--deflection", "0:-1,2,-3", "--json"]) == 0
    assert strict_load(capsys.readouterr().out)["status"] == "ok"


@pytest.mark.parametrize("argv,needle", [
    (["design-neso", "--beta1", "1e300", "--beta2", "1e300", "--dv", "1"], "--beta1 = 1e+300 must satisfy"),
    (["design-neso", "--beta1", "30", "--beta2", "1e300", "--dv", "1"], "--beta2 = 1e+300 must satisfy"),
    (["verify", "--beta1", "30", "--beta2", "50", "--dv", "1e300"], "--dv = 1e+300 must satisfy"),
    (["verify", "--beta1", "30", "--beta2", "50", "--a", "0.5", "--delta", "1e308"], "--delta = 1e+308 must satisfy"),
    (["plant", "--out", "{tmp}", "--duration", "1e9"], "at most 200000 samples per run"),
    (["plant", "--out", "{tmp}", "--dt", "1e-300"], "at most 200000 samples per run"),
    (["plant", "--out", "{tmp}", "--substeps", "100000000"], "substeps must be an integer with 1 <= substeps"),
    (["realisation", "--out", "{tmp}", "--period", "1e-300"], "every --period must satisfy"),
])
def test_huge_arguments_get_a_named_refusal(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str],
                                            needle: str) -> None:
    assert main([a.replace("{tmp}", str(tmp_path / "o")) for a in argv]) == 2
    assert needle in capsys.readouterr().err


def test_every_json_output_is_strict_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # a run that leaves the model early: its steady-state errors are undefined, written as null
    text = (SCENARIO_DIR / "nominal.toml").read_text()
    assert "moment_N_m = [50.0, 10.0, 100.0]" in text
    tumble = tmp_path / "tumble.toml"
    tumble.write_text(text.replace("moment_N_m = [50.0, 10.0, 100.0]", "moment_N_m = [3e4, 3e4, 3e4]"))
    assert main(["run", "--scenario", str(tumble), "--out", str(tmp_path / "b"), "--json"]) == 1
    printed = strict_load(capsys.readouterr().out)
    written = strict_load((tmp_path / "b" / "metrics.json").read_text())
    assert printed == written and written["diverged"] is True
    assert written["steady_state_error_deg"] == [None, None, None]
    for argv in (["atmosphere", "--altitude", "50000", "--json"],
                 ["trim", "--altitude", "50000", "--speed", "5000", "--json"],
                 ["design-neso", "--beta1", "30", "--beta2", "50", "--dv", "1", "--json"],
                 ["design-neso", "--beta1", "3", "--beta2", "50", "--dv", "1", "--json"],
                 ["plant", "--out", str(tmp_path / "p"), "--duration", "0.1", "--json"],
                 ["verify", "--beta1", "30", "--beta2", "50", "--dv", "1", "--no-simulate", "--json",
                  "--report", str(tmp_path / "v")]):
        main(argv)
        strict_load(capsys.readouterr().out)
    strict_load((tmp_path / "p" / "summary.json").read_text())
    strict_load((tmp_path / "v" / "verify.json").read_text())
    strict_load((ROOT / "generated" / "MANIFEST.json").read_text())


@pytest.mark.slow  # about 14 s: `make test-slow`
def test_compare_writes_its_metrics_as_strict_json_beside_the_report(tmp_path: Path) -> None:
    from runtime.paper.compare import METRICS_FILE, compare

    text = compare(tmp_path).read_text()
    assert "{\"" not in text  # no raw JSON in the markdown
    m = strict_load((tmp_path / METRICS_FILE).read_text())
    assert set(m) == {"nominal", "backstepping", "low-fast"} and m["backstepping"]["diverged"] is True
    assert m["backstepping"]["steady_state_error_deg"] == [None, None, None]  # undefined for a departed run


def test_make_honours_cc_and_defaults_to_gcc() -> None:
    def cc_of(*args: str, **env: str) -> str:
        base = {k: v for k, v in os.environ.items() if k not in ("CC", "MAKEFLAGS", "MFLAGS")}
        out = subprocess.run(["make", "-n", "build", *args], cwd=ROOT, capture_output=True, text=True, check=True,
                             env={**base, **env}).stdout
        m = re.search(r'--cc "([^"]*)"', out)
        assert m, out
        return m.group(1)

    assert cc_of() == "gcc"  # not make's own default "cc"
    assert cc_of("CC=clang") == "clang"
    assert cc_of(CC="tcc") == "tcc"


@pytest.mark.parametrize("argv", [["trim", "--altitude", "50000", "--speed", "5000", "--vehicle", "{dir}"],
                                  ["run", "--scenario", "{dir}", "--out", "{dir}/o"]])
def test_a_folder_given_for_a_file_is_named_a_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                     argv: list[str]) -> None:
    assert main([a.replace("{dir}", str(tmp_path)) for a in argv]) == 2
    err = capsys.readouterr().err
    assert "is a directory, not a file" in err and "does not exist" not in err


def test_a_vehicle_file_of_the_same_name_but_other_content_is_said_to_differ(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from model.vehicle import VEHICLE_DIR, load_vehicle
    from runtime.backend import binding, selection
    from runtime.errors import InputError

    text = (VEHICLE_DIR / "b1.toml").read_text()
    assert "mass_kg = 907.185" in text
    other = tmp_path / "b1_heavier.toml"
    other.write_text(text.replace("mass_kg = 907.185", "mass_kg = 907.0"))
    veh = load_vehicle(other)
    # the command asks for that file's own C (generated for its content), not the committed library,
    # generated for the shipped B1 (the build itself is test_vehicle_library's: not paid again here)
    asked: list[str] = []
    monkeypatch.setattr(selection, "_load_own", lambda v, model, rebuild: asked.append(v.digest) or committed)
    committed = binding.load(auto_build=True)
    assert selection.library_for(veh) is committed and asked == [veh.digest]
    assert main(["plant", "--out", str(tmp_path / "o"), "--vehicle", str(other), "--backend", "c",
                 "--duration", "0.1"]) == 0 and asked == [veh.digest, veh.digest]
    # and the committed library is said to differ from it by content, not by name
    with pytest.raises(InputError, match="named B1 whose content differs") as got:
        selection.require_generated_for(committed, veh, "plant")
    assert "not B1" not in str(got.value)


ALL_FIXED = """
name = "fixed"
scenario = "nominal"
runs = 2
[criteria]
no_departure = true
[[dispersion]]
key = "plant.control_scale_z"
dist = "fixed"
value = 1.0
"""


@pytest.mark.parametrize("argv,needle", [
    (["worst-case", "standard", "--budget", "20", "--trials", "0"], "--trials must satisfy 1 <= --trials"),
    (["worst-case", "{fixed}", "--budget", "20"], "no dispersion has a box to search"),
    (["envelope", "--altitude", "40000:50000:2", "--speed", "4000:5000:2", "--runs", "-1"], "--runs must satisfy"),
    (["margins", "--scenario", "/nonexistent.toml"], "/nonexistent.toml"),
    (["margins", "--scenario", "{bad_toml}"], "malformed TOML"),
    (["campaign", "{bad_base}", "--runs", "2"], "its base scenario"),
    (["campaign", "standard", "--runs", "2", "--scheduler", "tcp://127.0.0.1:9"], "cannot reach the Dask scheduler"),
    (["rate-sweep", "standard", "--runs", "2", "--param", "moment_scale=0.7", "--durations", "inf"],
     "--durations must be finite positive numbers"),
    (["rate-sweep", "standard", "--runs", "2", "--param", "moment_scale=0.7", "--durations", "5,5"],
     "--durations lists 5 more than once"),
    (["rate-sweep", "standard", "--runs", "2", "--param", "moment_scale=0.7", "--param", "moment_scale=0.8"],
     "--param moment_scale is given twice"),
    (["rate-sweep", "standard", "--runs", "2", "--param", "moment_scale=0.7", "--start", "1e300"],
     "--start must satisfy 0 <= --start < 30 s"),
])
def test_a_refused_command_writes_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str],
                                          needle: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(engine, "SCHEDULER_TIMEOUT_S", 1.0)  # an unreachable scheduler refused sooner
    files = {"fixed": ALL_FIXED, "bad_toml": "name = [\n", "bad_base": ALL_FIXED.replace(
        'scenario = "nominal"', f'scenario = "{tmp_path / "broken.toml"}"')}
    (tmp_path / "broken.toml").write_text("name = [\n")
    for k, text in files.items():
        (tmp_path / f"{k}.toml").write_text(text)
    out = tmp_path / "out" / "deeper"
    args = [a.replace("{" + k + "}", str(tmp_path / f"{k}.toml")) for a in argv for k in [next(
        (k for k in files if "{" + k + "}" in a), "")]]
    assert main([*args, "--out", str(out)]) == 2
    assert needle in capsys.readouterr().err
    assert not (tmp_path / "out").exists(), "a refused command leaves no folder behind"


def test_a_rate_sweep_refuses_a_folder_of_another_sweep_before_writing(tmp_path: Path,
                                                                       capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "rs"
    base = ["rate-sweep", "standard", "--runs", "1", "--workers", "1", "--param", "moment_scale=0.7",
            "--durations", "5", "--out", str(out), "--json"]
    assert main(base) == 0
    scenario = (out / "ramp_5s" / "scenario.toml").read_text()
    capsys.readouterr()
    assert main([*base, "--start", "6"]) == 2
    assert "is another sweep's scenario" in capsys.readouterr().err
    assert (out / "ramp_5s" / "scenario.toml").read_text() == scenario


@pytest.mark.slow
def test_ctrl_c_prints_one_line_and_exits_130(tmp_path: Path) -> None:
    import signal
    import time

    proc = subprocess.Popen([os.fspath(Path(os.sys.executable)), "-c", AT_A_TERMINAL, "campaign", "standard", "--runs",
                             "100000", "--workers", "2", "--out", str(tmp_path / "c")], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    parts = tmp_path / "c" / "parts"
    while time.monotonic() < deadline and not (parts.exists() and any(parts.glob("*.parquet"))):
        time.sleep(0.2)
    sent = time.monotonic() < deadline  # parts were written before the signal (else the deadline passed)
    proc.send_signal(signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        pytest.fail(f"no exit 120 s after Ctrl-C (parts before it: {sent}; the process's status when killed: "
                    f"{proc.returncode}); stderr: {err[-2000:]}")
    assert proc.returncode == 130, err
    assert "Traceback" not in err and err.strip().splitlines()[-1].startswith("interrupted:"), err
    assert any(parts.glob("*.parquet"))  # the finished batches are kept


CTRL_C_WHILE_LOADING = r"""
import runpy, sys

class Interrupting:  # Ctrl-C while the command line's modules load
    def find_spec(self, name, path=None, target=None):
        if name == "runtime.cli.main":
            raise KeyboardInterrupt
        return None

sys.meta_path.insert(0, Interrupting())
sys.argv = ["runtime", "--help"]
runpy.run_module("runtime", run_name="__main__")
"""


def test_ctrl_c_while_the_command_loads_exits_130_without_a_traceback() -> None:
    proc = subprocess.run([os.fspath(Path(os.sys.executable)), "-c", CTRL_C_WHILE_LOADING], cwd=ROOT,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 130, proc.stderr
    assert "Traceback" not in proc.stderr and proc.stderr.strip().startswith("interrupted:"), proc.stderr
