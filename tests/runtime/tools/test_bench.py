"""The benchmark's reading of another revision's build flags, its paired ratios, its CPU accounting,
its concurrent C calls and a flight's phases (runtime/tools/bench.py)."""

from __future__ import annotations

import math
import os
import subprocess
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from runtime.tools import bench

SOURCE = '''
from pathlib import Path
ROOT = Path(__file__).resolve().parent
MATH_FLAGS = ("-fno-math-errno",)
CFLAGS = ("-std=c99", "-O2", *MATH_FLAGS, "-fPIC")
PROGRAM_FLAGS = tuple(f for f in CFLAGS if f != "-fPIC")
'''


def _git_show(source: str) -> Any:
    def run(cmd: list[str], **kw: Any) -> subprocess.CompletedProcess[str]:
        assert cmd[:2] == ["git", "show"] and cmd[2].endswith(":codegen/build.py")
        return subprocess.CompletedProcess(cmd, 0, source, "")
    return run


def test_revision_flags_are_the_constants_evaluated_in_order(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(subprocess, "run", _git_show(SOURCE))
    assert bench.revision_cflags("abc") == ("-std=c99", "-O2", "-fno-math-errno", "-fPIC")


def test_a_revision_without_a_flags_tuple_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(subprocess, "run", _git_show("CFLAGS = compute_flags()\n"))
    with pytest.raises(ValueError, match="no CFLAGS tuple"):
        bench.revision_cflags("abc")


def test_a_ratio_is_the_median_of_each_rounds_own() -> None:
    # a slow spell over the last two rounds doubles both sides: each round's own ratio stays 0.5
    rounds = [(1.0, 2.0), (1.0, 2.0), (1.1, 2.2), (2.0, 4.0), (2.2, 4.4)]
    assert bench._paired(rounds, 0, 1) == pytest.approx(0.5)
    assert bench._paired(rounds, 1, 0) == pytest.approx(2.0)
    skewed = [(1.0, 4.0), (2.0, 2.0), (3.0, 3.0)]  # medians 2 and 3: 0.67; own ratios 0.25, 1, 1: median 1
    assert bench._paired(skewed, 0, 1) == pytest.approx(1.0)


def test_a_spread_is_the_range_of_the_rounds_own_ratios() -> None:
    pairs = [(1.0, 2.0), (3.0, 2.0), (2.0, 2.0)]  # own ratios 0.5, 1.5, 1.0
    assert bench._spread(pairs, 0, 1, 100) == "50 to 150"
    assert bench._spread(pairs, 0, 1, 100, -100) == "-50 to 50"  # as an overhead in %


def test_an_aim_is_met_only_on_its_own_side_of_the_limit_and_a_nan_is_not_measured() -> None:
    at_most = bench.Aim("ratio", 1.2, "1.20 x", "<=", 1.2, "1.2 x")
    assert at_most.verdict == "met" and at_most.text() == "aim <= 1.2 x: met"
    assert bench.Aim("ratio", 1.21, "1.21 x", "<=", 1.2, "1.2 x").verdict == "missed"
    assert bench.Aim("efficiency", 89, "89 %", ">=", 90, "90 %").verdict == "missed"
    assert bench.Aim("efficiency", 90, "90 %", ">=", 90, "90 %").verdict == "met"
    strict = bench.Aim("wall time", 30.0, "30.00 s", "<", 30.0, "30 s", "goal")
    assert strict.verdict == "missed" and strict.text() == "goal < 30 s: missed"
    assert bench.Aim("ratio", math.nan, "nan x", "<=", 1.2, "1.2 x").verdict == "not measured"


def test_each_judged_figure_is_recorded_in_order_with_the_text_printed_beside_it(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(bench, "JUDGED", [])
    assert bench.judged("flight", 1.32, "1.32 x", "<=", 1.2, "1.2 x") == "aim <= 1.2 x: missed"
    assert bench.judged("VM", 250.0, "250.0 x", ">=", 200.0, "200 x", "goal") == "goal >= 200 x: met"
    assert [(a.figure, a.verdict, a.kind) for a in bench.JUDGED] == [("flight", "missed", "aim"), ("VM", "met", "goal")]


@pytest.mark.skipif(not Path("/proc/stat").exists(), reason="needs /proc/stat")
def test_a_campaign_s_cpu_counts_the_core_seconds_it_kept_busy() -> None:
    def spin() -> None:  # 0.3 s of this process's CPU
        t0 = time.process_time()
        while time.process_time() - t0 < 0.3:
            pass

    wall, cpu = bench._cpu_of(spin)
    assert cpu is not None
    busy, idle = cpu
    assert wall >= 0.3 and 0.25 <= busy <= wall * (os.cpu_count() or 1) + 0.05 and idle >= 0.0


def test_the_concurrent_c_calls_overlap_and_give_a_time_per_call() -> None:
    # each process's calls begin at one signal once all are warm; the function refuses loops that
    # did not overlap, so a pair came back only from processes that flew at the same time
    (alone, together), = bench.concurrent_c_calls(2, calls=100, rounds=1)
    assert 1e-4 < alone < 1.0 and 1e-4 < together < 1.0  # a 1,500-period run: neither free nor a second


def test_a_flight_s_phases_are_timed_and_the_wrapped_functions_restored() -> None:
    from runtime.backend import binding
    from runtime.sim import closed_loop_run as clr
    from runtime.sim.scenario import load

    lib, sc = binding.load(), load("nominal")
    inputs, finish, flight = clr.flight_inputs, clr._finish, lib["hgv_closed_loop_flight"]
    phases = bench.flight_phases(lib, sc, rounds=1)
    assert set(phases) == {"inputs", "call", "result", "metrics", "rest"}
    assert all(v > 0.0 for v in phases.values()) and phases["call"] > 1e-4  # the C call flies 1,500 periods
    assert clr.flight_inputs is inputs and clr._finish is finish and "call_into" not in vars(flight)


def test_the_bench_s_own_vehicle_differs_from_b1_where_it_says(tmp_path: Path) -> None:
    from model.vehicle import load_vehicle

    own, b1 = load_vehicle(bench.own_vehicle_file(tmp_path)), load_vehicle("b1")
    assert own.digest != b1.digest and own.name == "B1-bench"
    assert (own.mass, own.control_effectiveness) == (880.0, 2.4)
    ratio = np.asarray(own.tables["mz_a"]) / np.asarray(b1.tables["mz_a"])
    np.testing.assert_allclose(ratio, 1.1, rtol=1e-4)
    assert all(own.tables[t] == b1.tables[t] for t in own.tables if t != "mz_a")
