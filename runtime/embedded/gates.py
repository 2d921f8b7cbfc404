"""The flight-software harness tools: case files, the SIL, float vs double, stack use, the fuzzer.

``python -m runtime.embedded.gates {case,sil,float,stack,fuzz}``. The C programs (``runtime/embedded/c``)
are compiled through :mod:`codegen.build`, the project's one home of compiler calls; this module
only names the sources and runs the programs.

* ``case NAME``: a scenario as plain numbers (N, x0, param, p, then per period command[3] Md[3]),
  the input of the SIL program and of ``python -m codegen.golden``;
* ``sil``: the C-only closed loop of the nominal scenario (``results/sil/sil.csv``);
* ``float``: the nominal run through the SIL in single and double precision, their largest difference;
* ``stack``: the frame sizes of ``-fstack-usage`` and a bound for one ``hgv_fsw_step``;
* ``fuzz``: libFuzzer (clang) on ``hgv_fsw_step`` with ASan/UBSan for ``--seconds``;
* ``footprint``: text + rodata of the embeddable build (``footprint.c``, section garbage
  collection), at -Os and -O2, less the C start-up code, and the generated functions it keeps;
* ``instructions``: machine instructions per ``hgv_controller_step`` over the nominal SIL run,
  callgrind's inclusive cost of that function alone (``--toggle-collect``), and per closed-loop
  period (the wrapper's step and the plant's steps), each with the functions they go to.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from codegen import build as cb
from runtime import paths, strict_json
from runtime.errors import HGVError
from runtime.sim.scenario import Scenario, load

HARNESS = paths.HARNESS
GENERATED = paths.GENERATED
#: The wrapper: what every harness program links beside hgv.c.
WRAPPER = HARNESS / "hgv_fsw.c"
#: Stated bound of the largest attitude difference, float build vs double, nominal run [deg].
FLOAT_BOUND_DEG = 0.01
#: Stated bound of the stack a controller step needs (wrapper frame + the deepest generated chain).
STACK_BOUND_BYTES = 16 * 1024


def case_text(sc: Scenario) -> str:
    """N, x0, param, p, then per period command[3] Md[3], each number in repr precision (exact)."""
    cmds, mds = sc.commands(), sc.disturbances()
    lines = [str(sc.steps), " ".join(repr(float(v)) for v in sc.x0), " ".join(repr(float(v)) for v in sc.params),
             " ".join(repr(float(v)) for v in sc.plant_params)]
    lines += [" ".join(repr(float(v)) for v in np.concatenate([cmds[:, k], mds[:, k]])) for k in range(sc.steps)]
    return "\n".join(lines) + "\n"


def build_program(out: Path, sources: list[Path], extra: tuple[str, ...] = (), cc: str | None = None,
                  flags: tuple[str, ...] = cb.PROGRAM_FLAGS) -> Path:
    """A harness program: ``sources`` with the wrapper and hgv.c, built by :func:`codegen.build.build_program`."""
    return cb.build_program(out, [WRAPPER, *sources], [HARNESS], (*flags, *extra), cc, GENERATED)


def run_sil(sc: Scenario, workdir: Path, cc: str | None = None, extra: tuple[str, ...] = ()) -> np.ndarray:
    """Build and run the SIL for ``sc``; return its CSV rows as an array (header dropped)."""
    workdir.mkdir(parents=True, exist_ok=True)
    exe = build_program(workdir / "sil", [HARNESS / "sil.c"], extra, cc)
    inp = workdir / "sil_input.txt"
    inp.write_text(case_text(sc))
    csv = workdir / "sil.csv"
    proc = subprocess.run([str(exe), str(inp), str(csv)], capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise HGVError(f"sil failed ({proc.returncode}): {proc.stderr}")
    return np.loadtxt(csv, delimiter=",", skiprows=1)


def float_vs_double(sc: Scenario, workdir: Path) -> dict[str, Any]:
    """The run in single and double precision through the SIL: their largest differences."""
    d = run_sil(sc, workdir / "double")
    f = run_sil(sc, workdir / "float", extra=cb.FLOAT_FLAGS)
    att = np.degrees(np.abs(f[:, 7:10] - d[:, 7:10]))
    return {"max_attitude_difference_deg": float(att.max()),
            "per_channel_deg": [float(v) for v in att.max(axis=0)],
            "max_deflection_difference_deg": float(np.degrees(np.abs(f[:, 13:16] - d[:, 13:16])).max()),
            "bound_deg": FLOAT_BOUND_DEG}


def stack_usage(workdir: Path, cc: str | None = None) -> dict[str, object]:
    """Frame sizes from ``-fstack-usage`` and a conservative bound for one ``hgv_fsw_step``.

    The bound adds the wrapper's frame to the three largest frames of the generated file (a
    step's chain is hgv_controller_step → its body → the table lookup: three generated frames).
    """
    frames: dict[str, int] = {}
    for src in (GENERATED / "hgv.c", WRAPPER):
        obj = cb.compile_object(src, workdir / (src.stem + ".o"), [HARNESS], (*cb.PROGRAM_FLAGS, "-fstack-usage"),
                                cc, GENERATED)
        for line in obj.with_suffix(".su").read_text().splitlines():
            where, size, kind = line.split("\t")
            frames[f"{src.name}:{where.rsplit(':', 1)[-1]}"] = int(size)
            if kind.strip() != "static":
                raise HGVError(f"{where} has a {kind.strip()} stack frame")
    generated = sorted((v for k, v in frames.items() if k.startswith("hgv.c:")), reverse=True)
    step = frames.get("hgv_fsw.c:hgv_fsw_step", 0)
    bound = step + sum(generated[:3])
    return {"hgv_fsw_step_frame": step, "largest_generated_frames": generated[:3], "bound_bytes": bound,
            "limit_bytes": STACK_BOUND_BYTES, "within": bound <= STACK_BOUND_BYTES}


#: What the embeddable build must not contain: the plant and the whole-run machinery.
NOT_EMBEDDED = ("hgv_closed_loop_run", "hgv_closed_loop_step", "hgv_plant_step", "hgv_dynamics")
#: The stated aim for the embeddable footprint (text + rodata) [bytes].
FOOTPRINT_AIM_BYTES = 64 * 1024


def _sections(exe: Path) -> dict[str, int]:
    out = subprocess.run(["size", "-A", str(exe)], capture_output=True, text=True, check=True).stdout
    sizes: dict[str, int] = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            sizes[parts[0]] = int(parts[1])
    return sizes


def footprint(workdir: Path, cc: str | None = None, levels: tuple[str, ...] = ("-Os", "-O2")) -> dict[str, Any]:
    """text + rodata of ``footprint.c`` less ``empty.c`` at each of ``levels`` (-Os: the embeddable
    flags; -O2 beside it for scale), and the generated functions the -Os build keeps (``nm``)."""
    if not set(levels) <= {"-Os", "-O2"} or "-Os" not in levels:
        raise ValueError(f"levels must hold -Os and may add -O2; got {levels!r}")
    rep: dict[str, Any] = {"aim_bytes": FOOTPRINT_AIM_BYTES}
    for opt in levels:
        flags = tuple(opt if f == "-Os" else f for f in cb.FOOTPRINT_FLAGS)
        tag = opt.strip("-")
        exe = build_program(workdir / f"footprint_{tag}", [HARNESS / "footprint.c"], cc=cc, flags=flags)
        base = cb.build_program(workdir / f"empty_{tag}", [HARNESS / "empty.c"], [HARNESS], flags, cc, GENERATED)
        s, b = _sections(exe), _sections(base)
        text = s.get(".text", 0) - b.get(".text", 0)
        rodata = s.get(".rodata", 0) - b.get(".rodata", 0)
        rep[tag] = {"text_bytes": text, "rodata_bytes": rodata, "total_bytes": text + rodata,
                    "within_aim": text + rodata <= FOOTPRINT_AIM_BYTES}
        if opt == "-Os":
            nm = subprocess.run(["nm", str(exe)], capture_output=True, text=True, check=True).stdout
            kept = sorted({ln.split()[-1] for ln in nm.splitlines() if ln.split()[-1].startswith("hgv_")})
            rep["kept_functions"] = kept
            rep["not_embedded_present"] = [f for f in NOT_EMBEDDED if f in kept]
    return rep


#: The functions one closed-loop period runs in the SIL: the wrapper's step (the controller inside)
#: and the plant's RK4 steps. The whole-run call loops over the same generated functions.
PERIOD_FUNCTIONS = ("hgv_fsw_step", "hgv_plant_step")


def controller_instructions(sc: Scenario, workdir: Path) -> dict[str, Any]:
    """Instructions per ``hgv_controller_step`` call over the SIL run of ``sc``: callgrind's cost
    collected only inside that function and what it calls (``--toggle-collect``), divided by the
    number of periods. Needs valgrind."""
    return instructions(sc, workdir, ("hgv_controller_step",))


def instructions(sc: Scenario, workdir: Path, functions: tuple[str, ...]) -> dict[str, Any]:
    """Instructions per period spent inside ``functions`` (and what they call) over the SIL run of
    ``sc``, by callgrind ``--toggle-collect`` on each: the mean per period, the inclusive share of
    each named function and the exclusive share of the costliest functions. Needs valgrind."""
    import shutil

    if shutil.which("valgrind") is None:
        raise HGVError("valgrind not found: the instruction count needs callgrind")
    workdir.mkdir(parents=True, exist_ok=True)
    exe = build_program(workdir / "sil", [HARNESS / "sil.c"])
    inp = workdir / "sil_input.txt"
    inp.write_text(case_text(sc))
    out = workdir / "callgrind.out"
    cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
           *(f"--toggle-collect={f}" for f in functions), str(exe), str(inp), str(workdir / "sil.csv")]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode != 0 or not out.exists():
        raise HGVError(f"callgrind failed ({proc.returncode}): {proc.stderr[-2000:]}")
    total = callgrind_total(out)
    inclusive = _annotate(out, inclusive=True)
    return {"functions": list(functions), "calls": sc.steps, "instructions_per_step": total / sc.steps,
            "inclusive_share": {f: inclusive.get(f, 0) / total for f in functions},
            "breakdown": [(n, c / total) for n, c in sorted(_annotate(out).items(), key=lambda kv: -kv[1])[:8]]}


def callgrind_total(profile: Path) -> int:
    """The instructions a callgrind profile collected in all (its ``summary:``/``totals:`` lines)."""
    totals = [int(ln.split()[1]) for ln in profile.read_text().splitlines() if ln.startswith(("summary:", "totals:"))]
    if not totals:
        raise HGVError(f"no totals in {profile}")
    return max(totals)


def _annotate(profile: Path, inclusive: bool = False) -> dict[str, int]:
    """Instructions per function of a callgrind profile (exclusive, or inclusive), by callgrind_annotate."""
    proc = subprocess.run(["callgrind_annotate", "--threshold=100", f"--inclusive={'yes' if inclusive else 'no'}",
                           str(profile)], capture_output=True, text=True, check=False)
    rows: dict[str, int] = {}
    for line in proc.stdout.splitlines():
        # "  984,168 ( 6.30%)  ./math/w_exp_template.c:exp@@GLIBC_2.29 [libm.so.6]"
        head, sep, rest = line.partition("%)")
        count = head.split("(")[0].strip().replace(",", "")
        if not sep or not count.isdigit() or "PROGRAM" in rest or ":" not in rest:
            continue
        name = rest.split()[0].rsplit(":", 1)[-1].split("@@")[0]
        # libm's functions appear once per source file; the exclusive counts add up, the inclusive
        # ones of one function seen from two files must not be added
        rows[name] = rows.get(name, 0) + int(count) if not inclusive else max(rows.get(name, 0), int(count))
    return rows


def fuzz(seconds: int, workdir: Path, cc: str = "clang") -> int:
    """Build the libFuzzer target (``fuzz_step.c``) with clang and run it for ``seconds``; its exit status."""
    exe = build_program(workdir / "fuzz_step", [HARNESS / "fuzz_step.c"], cc=cc, flags=cb.FUZZ_FLAGS)
    corpus = workdir / "fuzz-corpus"
    corpus.mkdir(parents=True, exist_ok=True)
    return subprocess.run([str(exe), f"-max_total_time={seconds}", "-max_len=1024", "-print_final_stats=1",
                           str(corpus)], check=False).returncode


def main(argv: list[str] | None = None) -> int:
    """The harness command line (see the module docstring)."""
    ap = argparse.ArgumentParser(prog="python -m runtime.embedded.gates", description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=("case", "sil", "float", "stack", "fuzz", "footprint", "instructions"))
    ap.add_argument("scenario", nargs="?", default="nominal", help="the scenario of 'case' (default nominal)")
    ap.add_argument("--out", default=None, help="output file (case) or folder (sil: results/sil; fuzz: build)")
    ap.add_argument("--seconds", type=int, default=60, help="fuzzing time")
    args = ap.parse_args(argv)
    if args.what == "case":
        text = case_text(load(args.scenario))
        if args.out:
            Path(args.out).parent.mkdir(parents=True, exist_ok=True)
            Path(args.out).write_text(text)
        else:
            sys.stdout.write(text)
        return 0
    if args.what == "fuzz":
        return fuzz(args.seconds, Path(args.out or paths.build_dir()))
    with tempfile.TemporaryDirectory() as tmp:
        if args.what == "stack":
            rep = stack_usage(Path(tmp))
            print(strict_json.dumps(rep))
            return 0 if rep["within"] else 1
        if args.what == "footprint":
            rep3 = footprint(Path(tmp))
            print(strict_json.dumps(rep3))
            return 0 if not rep3["not_embedded_present"] else 1
        if args.what == "instructions":
            sc = load("nominal")
            rep4 = {"controller_step": controller_instructions(sc, Path(tmp) / "controller"),
                    "period": instructions(sc, Path(tmp) / "period", PERIOD_FUNCTIONS)}
            print(strict_json.dumps(rep4))
            return 0
        if args.what == "float":
            rep2 = float_vs_double(load("nominal"), Path(tmp))
            print(strict_json.dumps(rep2))
            return 0 if rep2["max_attitude_difference_deg"] <= FLOAT_BOUND_DEG else 1
    out = Path(args.out or "results/sil")
    rows = run_sil(load("nominal"), out)
    print(f"SIL (C only) nominal scenario: {rows.shape[0]} periods, CSV in {out / 'sil.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
