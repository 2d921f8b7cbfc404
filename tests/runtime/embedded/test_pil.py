"""Processor in the loop: the target programs under QEMU, the instruction counts, the fault script.

The target tests need the Debian packages gcc-arm-none-eabi, picolibc-arm-none-eabi and
qemu-system-arm (``.ci/run`` installs them); without them they are skipped with the packages named.
The whole comparison (golden replay, libm, SIL, sizes, frame budget) is ``make pil``.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from codegen import build as cb
from runtime.embedded import pil

MISSING = pil.missing_packages()
needs_targets = pytest.mark.skipif(bool(MISSING), reason=f"needs the Debian packages {', '.join(MISSING)}")
M7 = cb.TARGETS["m7"]
COUNTED = """
__attribute__((noipa)) void mark_begin(void) { __asm__ volatile(""); }
__attribute__((noipa)) void mark_end(void) { __asm__ volatile(""); }
__attribute__((noipa)) static void work(volatile int *x, int n) { for (int i = 0; i < n; ++i) *x += i; }
int main(void) {
    volatile int x = 0;
    for (int n = 1; n <= 4; ++n) { mark_begin(); work(&x, 10 * n); mark_end(); }
    return 0;
}
"""


def test_a_missing_tool_is_named_with_its_package(monkeypatch: pytest.MonkeyPatch,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(shutil, "which", lambda name: None)
    assert pil.missing_packages() == ["gcc-arm-none-eabi", "qemu-system-arm"]
    assert pil.main(["--out", "unused"]) == 2
    err = capsys.readouterr().err
    assert "needs the Debian packages gcc-arm-none-eabi, qemu-system-arm" in err


def test_an_unknown_target_is_refused(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert pil.main(["--targets", "m7,z80", "--out", str(tmp_path / "p")]) == 2
    assert "--targets must be a comma-separated list of" in capsys.readouterr().err
    assert not (tmp_path / "p").exists()


@needs_targets
@pytest.mark.slow  # the emulator; make pil runs the same in CI: `make test-slow`
def test_the_plugin_counts_every_instruction_of_a_window_exactly(tmp_path: Path) -> None:
    src = tmp_path / "counted.c"
    src.write_text(COUNTED)
    elf = cb.build_target_program(M7, tmp_path / "counted.elf", [src], [], "-O2")
    plugin = cb.build_plugin(pil.HARNESS / "pil_insn_plugin.c", tmp_path / "libpilinsn.so")
    sym = pil.symbols(elf)
    runs = [pil.qemu(M7, elf, [], tmp_path, plugin, [(sym["mark_begin"], sym["mark_end"])]) for _ in range(2)]
    assert all(r.rc == 0 for r in runs)
    w = [pil.plugin_windows(r.plugin_log) for r in runs]
    assert w[0] == w[1] and w[0][0]["n"] == 4  # deterministic, one sample per window
    # 10, 20, 30, 40 loop iterations: the count grows by the same whole number per 10 iterations
    lo, hi, total = w[0][0]["min"], w[0][0]["max"], w[0][0]["sum"]
    per10 = (hi - lo) // 3
    assert hi - lo == 3 * per10 and per10 >= 30 and total == 4 * lo + 6 * per10


@needs_targets
@pytest.mark.slow  # the emulator; make pil runs the same in CI: `make test-slow`
def test_the_fault_script_gives_the_hosts_statuses_on_the_m7(tmp_path: Path) -> None:
    ref = pil.host_faults(tmp_path)
    assert "step_nan_beta rc=4 code=4" in ref and "init_period_zero rc=2 code=2 param_code=1" in ref
    rep = pil.faults(M7, tmp_path, ref)
    assert rep["identical"], rep["differences"]
    assert rep["cases"] == len(ref.splitlines()) >= 20
    # a difference is found and named
    bad = pil.faults(M7, tmp_path, ref.replace("step_resumes rc=0", "step_resumes rc=9"))
    assert not bad["identical"] and "step_resumes" in bad["differences"][0]


def test_the_golden_reader_and_the_step_output_parser_agree_with_the_file() -> None:
    gold = pil.read_golden()
    assert gold["rows"].shape == (1500, 15)
    text = "\n".join(f"step {k} {r[11].hex()} {r[12].hex()} {r[13].hex()} {int(r[14])}" for k, r in
                     enumerate(gold["rows"])) + "\n" + "\n".join(f"final {i} {v.hex()}" for i, v in
                                                                 enumerate(gold["final"])) + "\nstack fsw 100\n"
    got = pil.parse_step_output(text)
    assert np.array_equal(got["delta"], gold["rows"][:, 11:14]) and np.array_equal(got["final"], gold["final"])
    assert got["stack"] == {"fsw": 100}


def test_the_frame_budget_is_the_count_over_the_frame() -> None:
    rows = pil.frame_budget("m7", 20_000)
    r = next(b for b in rows if b["clock_mhz"] == 216.0 and b["assumed_cpi"] == 1.0)
    assert r["frame_share"] == pytest.approx(20_000 / (216e6 * 0.02)) and r["step_us"] == pytest.approx(20_000 / 216)


def test_every_target_has_its_clock_rates() -> None:
    assert set(pil.CLOCKS_MHZ) == set(cb.TARGETS)
    for name in cb.TARGETS:
        assert pil.frame_budget(name, 1000)
