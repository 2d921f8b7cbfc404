"""Processor in the loop: the generated controller on emulated flight processors, against the host.

``python -m runtime.embedded.pil [--targets m7,m4f] [--out results/pil] [--json]`` (``make pil``).
Every target program is cross-compiled by :mod:`codegen.build` (picolibc, semihosting) and run under
``qemu-system-arm`` on the target's board (:data:`codegen.build.TARGETS`), bounded by a timeout.
Per target:

* **golden replay** (``pil_step.c``): the golden vectors' 1,500 inputs through ``hgv_fsw_step``;
  the deflections, statuses and final state against the host's (the golden file): bit-exact, or
  the count of differing steps and the largest difference; in single precision the same inputs
  give the float controller's distance to the double one;
* **libm** (``pil_libm.c``, double targets): the target's elementary functions against the host's
  on the arguments the controller's steps pass them (recorded on the host, ``pil_libm_log.h``):
  per function, how many results differ and by how many ulps, the sources of any difference;
* **SIL** (``sil.c``): the C-only closed loop of the nominal case on the target against the host's
  double SIL: the largest attitude and deflection differences;
* **faults** (``pil_faults.c``): the wrapper's fault handling script on the target and on the host:
  the same statuses, line for line;
* **cost**: machine instructions per ``hgv_controller_step`` and per ``hgv_fsw_step`` (mean, min,
  max over the 1,500 steps; exact counts by the TCG plugin ``pil_insn_plugin.c``, less the markers'
  own, calibrated), the stack's high-water mark (painted and scanned on the target), and text +
  rodata + data + bss of the embeddable build (``footprint.c`` less ``empty.c``) at -Os and -O2;
* **frame budget**: the largest step's instructions against a 20 ms frame at stated clock rates,
  with an assumed cycles-per-instruction figure (QEMU models no cycles: the CPI is an assumption,
  not a measurement).

Writes ``pil.json`` and ``pil.md`` into ``--out``. Exit status 0 when every verdict holds
(:func:`verdicts`), 1 otherwise; a missing tool is named with its Debian package
(:func:`missing_packages`) and exits 2.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from codegen import build as cb
from runtime import paths, strict_json
from runtime.embedded import gates as harness
from runtime.errors import HGVError, InputError
from runtime.sim.scenario import load

HARNESS = paths.HARNESS
GOLDEN = paths.GENERATED / "golden_nominal.txt"
#: Each tool and the Debian package that provides it.
PACKAGES = {cb.TARGET_CC: "gcc-arm-none-eabi", "picolibc.specs": "picolibc-arm-none-eabi",
            "qemu-system-arm": "qemu-system-arm"}
#: Seconds one emulator run may take before it counts as hung (a fault can hang a guest).
TIMEOUT_S = 900
#: The frame the controller must fit: 50 Hz.
FRAME_S = 0.02
#: Clock rates [MHz] of parts of each class, for the frame budget (examples, not a survey).
CLOCKS_MHZ = {"m7": (216.0, 480.0), "m4f": (168.0,), "m4f-float-libm": (168.0,)}
#: The assumed cycles per instruction (the emulator counts instructions, not cycles).
ASSUMED_CPI = (1.0, 1.5)
#: The stated bound of the single-precision run against the double one [deg] (as on the host).
FLOAT_BOUND_DEG = harness.FLOAT_BOUND_DEG
#: The marker windows of pil_step.c, in the plugin's order.
WINDOWS = (("calibration", "pil_cal_begin", "pil_cal_end"), ("fsw_step", "pil_fsw_begin", "pil_fsw_end"),
           ("controller_step", "pil_ctl_begin", "pil_ctl_end"))


def missing_packages(cc: str = cb.TARGET_CC) -> list[str]:
    """The Debian packages whose tools are missing (empty: everything is there)."""
    missing = []
    if shutil.which(cc) is None:
        missing.append(PACKAGES[cb.TARGET_CC])
    else:
        found = subprocess.run([cc, "-print-file-name=picolibc.specs"], capture_output=True, text=True,
                               check=False).stdout.strip()
        if not Path(found).is_absolute():  # gcc echoes the bare name when it finds no such file
            missing.append(PACKAGES["picolibc.specs"])
    if shutil.which("qemu-system-arm") is None:
        missing.append(PACKAGES["qemu-system-arm"])
    return missing


@dataclass
class Run:
    """One emulator run: its exit status, the guest's standard output, the plugin's log."""

    rc: int
    stdout: str
    stderr: str
    plugin_log: str


def qemu(target: cb.Target, elf: Path, args: list[str], cwd: Path, plugin: Path | None = None,
         windows: list[tuple[int, int]] | None = None) -> Run:
    """Run ``elf`` on ``target``'s board with semihosting (``args`` its argv[1:]), bounded by :data:`TIMEOUT_S`."""
    cmd = ["qemu-system-arm", "-M", target.board, "-display", "none", "-monitor", "none", "-serial", "none",
           "-chardev", "stdio,id=s0",
           "-semihosting-config", ",".join(["enable=on", "chardev=s0", *(f"arg={a}" for a in args)])]
    log = cwd / f"{elf.stem}.plugin.log"
    if plugin is not None:
        spec = ",".join([str(plugin), *(f"w={b:x}:{e:x}" for b, e in windows or [])])
        cmd += ["-plugin", spec, "-d", "plugin", "-D", str(log)]
    cmd += ["-kernel", str(elf)]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False, cwd=cwd, stdin=subprocess.DEVNULL,
                              timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        raise HGVError(f"{elf.name} on {target.board} did not finish within {TIMEOUT_S} s") from None
    plugin_log = log.read_text() if plugin is not None and log.exists() else ""
    return Run(proc.returncode, proc.stdout, proc.stderr, plugin_log)


def symbols(elf: Path) -> dict[str, int]:
    """The ELF's function addresses by name (``arm-none-eabi-nm``)."""
    out = subprocess.run(["arm-none-eabi-nm", str(elf)], capture_output=True, text=True, check=True).stdout
    return {p[2]: int(p[0], 16) for p in (ln.split() for ln in out.splitlines()) if len(p) == 3}


def plugin_windows(log: str) -> list[dict[str, int]]:
    """The plugin's lines ``pil window I n= sum= min= max=``, in window order."""
    rows = []
    for m in re.finditer(r"pil window (\d+) n=(\d+) sum=(\d+) min=(\d+) max=(\d+)", log):
        rows.append({"n": int(m[2]), "sum": int(m[3]), "min": int(m[4]), "max": int(m[5])})
    return rows


def read_golden(path: Path = GOLDEN) -> dict[str, np.ndarray]:
    """The golden file's rows (N × 15: inputs, the deflections, the status) and final state."""
    lines = path.read_text().splitlines()
    vals = np.array(" ".join(lines[1:]).split(), dtype=np.float64)
    n = int(vals[0])
    from model import controller_params as cp
    from model.layout import NCONTROLLER_STATE

    start = 1 + cp.NPARAM + 6
    rows = vals[start:start + 15 * n].reshape(n, 15)
    return {"rows": rows, "final": vals[start + 15 * n:start + 15 * n + NCONTROLLER_STATE]}


def parse_step_output(text: str) -> dict[str, Any]:
    """pil_step.c's standard output: the deflections and statuses, the final state, the stack."""
    delta, status, final, stack = [], [], [], {}
    for line in text.splitlines():
        p = line.split()
        if not p:
            continue
        if p[0] == "step":
            delta.append([float.fromhex(v) for v in p[2:5]])
            status.append(int(p[5]))
        elif p[0] == "final":
            final.append(float.fromhex(p[2]))
        elif p[0] == "stack":
            stack[p[1]] = int(p[2])
    return {"delta": np.array(delta), "status": np.array(status), "final": np.array(final), "stack": stack}


def _extra(target: cb.Target) -> tuple[str, ...]:
    """The flags a target's float_math needs: its header force-included."""
    return ("-include", str(HARNESS / "hgv_float_math.h")) if target.float_math else ()


def _build(target: cb.Target, work: Path, name: str, sources: list[Path], opt: str = "-O2") -> Path:
    return cb.build_target_program(target, work / f"{name}_{target.name}.elf", [harness.WRAPPER, *sources], [HARNESS],
                                   opt, _extra(target))


def golden_replay(target: cb.Target, work: Path, plugin: Path, golden: Path = GOLDEN) -> dict[str, Any]:
    """The golden inputs through the wrapper on ``target``: the comparison, the instructions, the stack
    (``golden``: another golden file, e.g. a scenario's other than the nominal one)."""
    elf = _build(target, work, "pil_step", [HARNESS / "pil_step.c"])
    sym = symbols(elf)
    run = qemu(target, elf, [str(golden)], work, plugin, [(sym[b], sym[e]) for _, b, e in WINDOWS])
    if run.rc != 0:
        raise HGVError(f"pil_step on {target.board} exited {run.rc}: {run.stderr[-1000:]}")
    got = parse_step_output(run.stdout)
    gold = read_golden(golden)
    ref = gold["rows"][:, 11:14]
    diff = np.abs(got["delta"] - ref)
    differing = diff.max(axis=1) > 0
    win = plugin_windows(run.plugin_log)
    if len(win) != len(WINDOWS) or win[1]["n"] != len(ref) or win[2]["n"] != len(ref):
        raise HGVError(f"the instruction-counting plugin reported {win} for {len(ref)} steps")
    cal = win[0]["min"]  # the markers' own instructions (the empty window)
    cost = {name: {"mean": (w["sum"] - cal * w["n"]) / w["n"], "min": w["min"] - cal, "max": w["max"] - cal,
                   "calls": w["n"]} for (name, _, _), w in zip(WINDOWS[1:], win[1:])}
    return {"steps": len(ref), "bit_exact": bool(not differing.any() and np.array_equal(got["final"], gold["final"])),
            "steps_differing": int(differing.sum()), "first_differing_step": int(np.argmax(differing)) if
            differing.any() else None, "max_deflection_difference_rad": float(diff.max()),
            "max_deflection_difference_deg": float(np.degrees(diff.max())),
            "statuses_equal": bool(np.array_equal(got["status"], gold["rows"][:, 14])),
            "final_state_entries_differing": int((got["final"] != gold["final"]).sum()),
            "instructions": cost, "markers_instructions": cal, "stack_bytes": got["stack"]}


def libm_arguments(work: Path) -> tuple[Path, Path]:
    """Every elementary-function call the generated code makes over the golden replay, recorded on
    the host (``pil_libm_log.h`` force-included): the calls in order with the host's results, and
    each distinct call once."""
    raw = work / "libm_calls.txt"
    exe = harness.build_program(work / "golden_replay_libm_log", [HARNESS / "golden_replay.c"],
                                ("-include", str(HARNESS / "pil_libm_log.h"), f'-DPIL_LIBM_LOG="{raw}"'))
    proc = subprocess.run([str(exe), str(GOLDEN)], capture_output=True, text=True, check=False)
    if proc.returncode != 0:  # the recording must not change the host's result
        raise HGVError(f"the host's golden replay with its libm calls recorded failed: {proc.stdout}{proc.stderr}")
    out = work / "libm_arguments.txt"
    out.write_text("".join(dict.fromkeys(raw.read_text().splitlines(keepends=True))))
    return raw, out


def replay_with_host_libm(target: cb.Target, work: Path, calls: Path) -> bool:
    """The golden replay on ``target`` with every elementary function returning the host's recorded
    result (``pil_libm_host.h``): True when it is bit-exact, i.e. nothing but libm differs."""
    elf = cb.build_target_program(target, work / f"golden_replay_host_libm_{target.name}.elf",
                                  [harness.WRAPPER, HARNESS / "golden_replay.c"], [HARNESS],
                                  extra=("-include", str(HARNESS / "pil_libm_host.h"), f'-DPIL_LIBM_TABLE="{calls}"'))
    run = qemu(target, elf, [str(GOLDEN)], work)
    if run.rc not in (0, 1):
        raise HGVError(f"golden_replay with the host's libm on {target.board} exited {run.rc}: {run.stderr[-500:]}")
    return run.rc == 0


def _ulps(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance in units in the last place between doubles of the same sign (as the results here are)."""
    return np.abs(a.view(np.int64) - b.view(np.int64))


def libm(target: cb.Target, work: Path, arguments: Path) -> dict[str, Any]:
    """Each elementary function on the recorded arguments, on ``target`` against the host: per
    function the calls, how many results differ, and the largest difference in ulps."""
    host = harness.build_program(work / "pil_libm_host", [HARNESS / "pil_libm.c"])
    want = subprocess.run([str(host), str(arguments)], capture_output=True, text=True, check=True).stdout.splitlines()
    elf = cb.build_target_program(target, work / f"pil_libm_{target.name}.elf", [HARNESS / "pil_libm.c"], [HARNESS])
    run = qemu(target, elf, [str(arguments)], work)
    got = run.stdout.splitlines()
    if run.rc != 0 or len(got) != len(want):
        raise HGVError(f"pil_libm on {target.board} exited {run.rc} with {len(got)} of {len(want)} results")
    names = np.array([ln.split()[0] for ln in want])
    a = np.array([float.fromhex(ln.split()[1]) for ln in want])
    b = np.array([float.fromhex(ln.split()[1]) for ln in got])
    rep = {}
    for name in sorted(set(names)):
        sel = names == name
        differ = a[sel] != b[sel]
        rep[str(name)] = {"arguments": int(sel.sum()), "results_differing": int(differ.sum()),
                          "max_ulps": int(_ulps(a[sel], b[sel]).max()) if differ.any() else 0}
    return rep


def sil(target: cb.Target, work: Path, host: np.ndarray) -> dict[str, Any]:
    """The nominal closed loop (plant and controller in C) on ``target`` against the host's double one."""
    elf = _build(target, work, "sil", [HARNESS / "sil.c"])
    inp = work / "sil_input.txt"
    inp.write_text(harness.case_text(load("nominal")))
    csv = work / f"sil_{target.name}.csv"
    run = qemu(target, elf, [str(inp), str(csv)], work)
    if run.rc != 0:
        raise HGVError(f"sil on {target.board} exited {run.rc}: {run.stderr[-1000:]}")
    rows = np.loadtxt(csv, delimiter=",", skiprows=1)
    if rows.shape != host.shape:
        raise HGVError(f"sil on {target.board} wrote {rows.shape[0]} periods, the host {host.shape[0]}")
    att = np.degrees(np.abs(rows[:, 7:10] - host[:, 7:10]))
    dfl = np.degrees(np.abs(rows[:, 13:16] - host[:, 13:16]))
    return {"periods": int(rows.shape[0]), "bit_exact": bool(np.array_equal(rows, host)),
            "max_attitude_difference_deg": float(att.max()), "max_deflection_difference_deg": float(dfl.max()),
            "statuses_equal": bool(np.array_equal(rows[:, 16], host[:, 16]))}


def faults(target: cb.Target, work: Path, host_text: str) -> dict[str, Any]:
    """The fault-handling script on ``target`` against the host's output, line for line."""
    elf = _build(target, work, "pil_faults", [HARNESS / "pil_faults.c"])
    run = qemu(target, elf, [], work)
    if run.rc != 0:
        raise HGVError(f"pil_faults on {target.board} exited {run.rc}: {run.stderr[-1000:]}")
    got, want = run.stdout.splitlines(), host_text.splitlines()
    differ = [f"target: {g!r}, host: {w!r}" for g, w in zip(got, want) if g != w]
    if len(got) != len(want):
        differ.append(f"{len(got)} lines on the target, {len(want)} on the host")
    return {"cases": len(want), "identical": not differ, "differences": differ}


def host_faults(work: Path) -> str:
    """The fault-handling script's output on the host (the reference)."""
    exe = harness.build_program(work / "pil_faults_host", [HARNESS / "pil_faults.c"])
    return subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout


def _sections(elf: Path) -> dict[str, int]:
    out = subprocess.run(["arm-none-eabi-size", "-A", str(elf)], capture_output=True, text=True, check=True).stdout
    return {p[0]: int(p[1]) for p in (ln.split() for ln in out.splitlines()) if len(p) >= 2 and p[1].isdigit()}


def sizes(target: cb.Target, work: Path) -> dict[str, Any]:
    """text + rodata + data + bss of the embeddable build (footprint.c less empty.c) at -Os and -O2.
    picolibc's linker script puts read-only data in .text; .init is start-up code, in the baseline."""
    rep: dict[str, Any] = {}
    for opt in ("-Os", "-O2"):
        tag = opt.strip("-")
        s = _sections(_build(target, work / tag, "footprint", [HARNESS / "footprint.c"], opt))
        b = _sections(cb.build_target_program(target, work / tag / f"empty_{target.name}.elf", [HARNESS / "empty.c"],
                                              [HARNESS], opt, _extra(target)))
        row = {sec: s.get(sec, 0) - b.get(sec, 0) for sec in (".text", ".rodata", ".data", ".bss")}
        rep[tag] = {"text_and_rodata_bytes": row[".text"] + row[".rodata"], "data_bytes": row[".data"],
                    "bss_bytes": row[".bss"], "total_bytes": sum(row.values())}
    return rep


def frame_budget(name: str, max_instructions: float) -> list[dict[str, float]]:
    """The largest step against a 20 ms frame at each clock of :data:`CLOCKS_MHZ` and each assumed CPI."""
    return [{"clock_mhz": f, "assumed_cpi": cpi, "step_us": max_instructions * cpi / f,
             "frame_share": max_instructions * cpi / (f * 1e6 * FRAME_S)}
            for f in CLOCKS_MHZ[name] for cpi in ASSUMED_CPI]


def run(targets: list[str], out: Path) -> dict[str, Any]:
    """Everything for each of ``targets``; writes ``pil.json`` and ``pil.md`` into ``out``; returns the result."""
    missing = missing_packages()
    if missing:
        raise ToolsMissing(missing)
    out.mkdir(parents=True, exist_ok=True)
    res: dict[str, Any] = {"date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
                           "host": f"{platform.machine()}, {platform.python_version()}",
                           "tools": tool_versions(), "targets": {}}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        plugin = cb.build_plugin(HARNESS / "pil_insn_plugin.c", work / "libpilinsn.so")
        host_sil = harness.run_sil(load("nominal"), work / "host_sil")
        ref_faults = host_faults(work)
        calls, arguments = libm_arguments(work)
        def one(name: str) -> dict[str, Any]:
            t = cb.TARGETS[name]
            tw = work / name
            tw.mkdir()
            g = golden_replay(t, tw, plugin)
            closed = sil(t, tw, host_sil)
            rep: dict[str, Any] = {
                "cpu": t.cpu, "board": t.board, "precision": t.precision,
                "flags": [*t.cpu_flags, *cb.TARGET_FLAGS, *t.precision_flags, *_extra(t)], "golden": g,
                "sil": closed, "faults": faults(t, tw, ref_faults), "sizes": sizes(t, tw),
                "frame_budget": frame_budget(name, g["instructions"]["fsw_step"]["max"])}
            if not t.precision_flags:  # the float build's differences are its arithmetic's, not libm's
                rep["libm"] = libm(t, tw, arguments)
                g["bit_exact_with_host_libm"] = replay_with_host_libm(t, tw, calls)
            else:
                closed["within_float_bound"] = closed["max_attitude_difference_deg"] <= FLOAT_BOUND_DEG
            return rep

        # the targets are independent: one emulator and one compiler at a time per core
        with ThreadPoolExecutor(max_workers=min(len(targets), os.cpu_count() or 1)) as pool:
            for name, rep in zip(targets, pool.map(one, targets)):
                res["targets"][name] = rep
    res["ok"] = all(verdicts(r) for r in res["targets"].values())
    strict_json.write(out / "pil.json", res)
    (out / "pil.md").write_text(markdown(res))
    return res


def verdicts(rep: dict[str, Any]) -> bool:
    """A target passes when its statuses and fault handling are the host's, its double replay
    differs from the host's by libm alone, and its single-precision run stays within its bound."""
    return bool(rep["faults"]["identical"] and rep["golden"]["statuses_equal"] and rep["sil"]["statuses_equal"]
                and rep["golden"].get("bit_exact_with_host_libm", True) and rep["sil"].get("within_float_bound", True))


class ToolsMissing(HGVError):
    """The cross compiler, picolibc or the emulator is not installed; the message names the packages."""

    def __init__(self, packages: list[str]) -> None:
        super().__init__(f"processor-in-the-loop needs the Debian packages {', '.join(packages)} "
                         f"(apt-get install {' '.join(packages)})")
        self.packages = packages


def tool_versions() -> dict[str, str]:
    """The first line of each tool's ``--version``."""
    out = {}
    for tool in (cb.TARGET_CC, "qemu-system-arm"):
        p = subprocess.run([tool, "--version"], capture_output=True, text=True, check=False)
        out[tool] = p.stdout.splitlines()[0] if p.stdout else "unknown"
    return out


def _n(v: float, fmt: str = ",.0f") -> str:
    return format(v, fmt)


def markdown(res: dict[str, Any]) -> str:
    """The report: the verdicts, the cost and the frame budget per target."""
    lines = [f"Measured on {res['date']} under QEMU ({res['tools']['qemu-system-arm']}), built with "
             f"{res['tools'][cb.TARGET_CC]} and picolibc.", "",
             "| target | arithmetic | golden replay (1,500 steps) | SIL nominal vs host double | fault handling |",
             "|---|---|---|---|---|"]
    for name, r in res["targets"].items():
        g, s, f = r["golden"], r["sil"], r["faults"]
        gv = ("bit-exact" if g["bit_exact"] else f"{g['steps_differing']} steps differ, largest "
              f"{g['max_deflection_difference_deg']:.2g}°; statuses {'equal' if g['statuses_equal'] else 'DIFFER'}")
        sv = ("bit-exact" if s["bit_exact"] else f"attitude {s['max_attitude_difference_deg']:.2g}°, deflection "
              f"{s['max_deflection_difference_deg']:.2g}°" + (
                  f" (bound {FLOAT_BOUND_DEG}°: {'within' if s['within_float_bound'] else 'EXCEEDED'})"
                  if "within_float_bound" in s else ""))
        fv = f"{f['cases']} cases, " + ("identical to the host" if f["identical"] else "DIFFER: " + "; ".join(
            f["differences"]))
        lines.append(f"| `{name}`: {r['cpu']} on `{r['board']}` | {r['precision']} | {gv} | {sv} | {fv} |")
    for name, r in res["targets"].items():
        if "libm" not in r:
            continue
        rows = r["libm"]
        lines += ["", f"`{name}` ({r['cpu']}): picolibc's elementary functions against the host's (glibc) on the "
                  f"{sum(v['arguments'] for v in rows.values()):,} distinct calls the controller makes "
                  "over the golden replay:", "",
                  "| function | arguments | results differing | largest difference [ulp] |", "|---|---|---|---|"]
        lines += [f"| `{k}` | {v['arguments']:,} | {v['results_differing']:,} | {v['max_ulps']} |"
                  for k, v in rows.items()]
        exact = r["golden"]["bit_exact_with_host_libm"]
        lines += ["", "With every elementary function returning the host's result (the host's recorded calls fed "
                  "to the target in call order), the golden replay on the target is "
                  + ("**bit-exact**: libm is the only source of difference." if exact else
                     "**still not bit-exact**: something besides libm differs.")]
    lines += ["", "Instructions per call (exact counts over the 1,500 golden steps; the markers' own subtracted), "
              "the stack's high-water mark of one call (painted and scanned on the target), and the embeddable "
              "build (text + rodata / data / bss, less an empty program's):", "",
              "| target | `hgv_controller_step` mean / max | `hgv_fsw_step` mean / max | stack fsw / ctl [B] | "
              "-Os [B] | -O2 [B] |", "|---|---|---|---|---|---|"]
    for name, r in res["targets"].items():
        c, w, st = r["golden"]["instructions"]["controller_step"], r["golden"]["instructions"]["fsw_step"], \
            r["golden"]["stack_bytes"]
        sz = [f"{r['sizes'][t]['text_and_rodata_bytes']:,} / {r['sizes'][t]['data_bytes']:,} / "
              f"{r['sizes'][t]['bss_bytes']:,}" for t in ("Os", "O2")]
        lines.append(f"| `{name}` | {_n(c['mean'])} / {_n(c['max'])} | {_n(w['mean'])} / {_n(w['max'])} | "
                     f"{st.get('fsw', 0):,} / {st.get('ctl', 0):,} | {sz[0]} | {sz[1]} |")
    lines += ["", "The 50 Hz frame budget: the largest `hgv_fsw_step` at clock rates of parts of each class. QEMU "
              "counts instructions, not cycles: the cycles per instruction (CPI) are an assumption, to be replaced "
              "by a figure measured on the flight processor.", "",
              "| target | clock [MHz] | assumed CPI | largest step [µs] | share of a 20 ms frame |",
              "|---|---|---|---|---|"]
    for name, r in res["targets"].items():
        for b in r["frame_budget"]:
            lines.append(f"| `{name}` | {b['clock_mhz']:g} | {b['assumed_cpi']:g} | {b['step_us']:.1f} | "
                         f"{b['frame_share'] * 100:.2f} % |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m runtime.embedded.pil", description=__doc__.splitlines()[0])
    ap.add_argument("--targets", default=",".join(cb.TARGETS),
                    help=f"comma-separated, of {list(cb.TARGETS)} (default: all)")
    ap.add_argument("--out", default="results/pil", metavar="DIR")
    ap.add_argument("--json", action="store_true", help="print pil.json instead of the report")
    args = ap.parse_args(argv)
    try:
        targets = [t for t in args.targets.split(",") if t]
        bad = [t for t in targets if t not in cb.TARGETS]
        if bad or not targets:
            raise InputError(f"--targets must be a comma-separated list of {sorted(cb.TARGETS)}, got {args.targets!r}")
        res = run(targets, Path(args.out))
    except ToolsMissing as exc:
        print(f"pil: {exc}", file=sys.stderr)
        return 2
    except (InputError, HGVError, cb.BuildError) as exc:
        print(f"pil: {exc}", file=sys.stderr)
        return 2 if isinstance(exc, InputError) else 1
    print(strict_json.dumps(res) if args.json else (Path(args.out) / "pil.md").read_text())
    return 0 if res["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
