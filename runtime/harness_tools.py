"""Python side of the flight-software harness: SIL input files, building the C programs.

The SIL program and the wrapper are C only; Python just writes a scenario as plain numbers
(``python -m runtime sil-input``) and builds the executables with the library's flags, so the
SIL trajectory can be compared with the Python closed loop bit for bit.
"""

from __future__ import annotations

import shlex
import subprocess
from pathlib import Path
from typing import Any

import numpy as np

from codegen.build import CFLAGS
from runtime.errors import HGVError
from runtime.scenario import Scenario

ROOT = Path(__file__).resolve().parent.parent
HARNESS = ROOT / "runtime" / "harness"
GENERATED = ROOT / "generated"
#: The library's flags minus the shared-object ones: the same arithmetic as libhgv.so.
PROGRAM_FLAGS = tuple(f for f in CFLAGS if f not in ("-fPIC", "-fvisibility=hidden", "-DGCC_HASCLASSVISIBILITY"))


def write_sil_input(sc: Scenario, path: Path) -> Path:
    """N, x0, param, p, then per period command[3] Md[3], with 17 significant digits."""
    cmds, mds = sc.commands(), sc.disturbances()
    lines = [str(sc.steps), " ".join(repr(float(v)) for v in sc.x0), " ".join(repr(float(v)) for v in sc.params),
             " ".join(repr(float(v)) for v in sc.plant_params)]
    lines += [" ".join(repr(float(v)) for v in np.concatenate([cmds[:, k], mds[:, k]])) for k in range(sc.steps)]
    path.write_text("\n".join(lines) + "\n")
    return path


def build_program(out: Path, sources: list[Path], cc: str = "gcc", extra: tuple[str, ...] = ()) -> Path:
    """Compile ``sources`` with generated/hgv.c and the wrapper into ``out``; raise with stderr."""
    cmd = [*shlex.split(cc), *PROGRAM_FLAGS, *extra, f"-I{GENERATED}", f"-I{HARNESS}", str(GENERATED / "hgv.c"),
           str(HARNESS / "hgv_fsw.c"), *map(str, sources), "-o", str(out), "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise HGVError(f"building {out.name} failed ({shlex.join(cmd)}):\n{proc.stderr}")
    return out


def run_sil(sc: Scenario, workdir: Path, cc: str = "gcc", extra: tuple[str, ...] = ()) -> np.ndarray:
    """Build and run the SIL for ``sc``; return its CSV rows as an array (header dropped)."""
    exe = build_program(workdir / "sil", [HARNESS / "sil.c"], cc, extra)
    inp = write_sil_input(sc, workdir / "sil_input.txt")
    csv = workdir / "sil.csv"
    proc = subprocess.run([str(exe), str(inp), str(csv)], capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise HGVError(f"sil failed ({proc.returncode}): {proc.stderr}")
    return np.loadtxt(csv, delimiter=",", skiprows=1)


#: Flags of the single-precision build: casadi_real is float and so is every literal.
FLOAT_FLAGS = ("-Dcasadi_real=float", "-fsingle-precision-constant")
#: Stated bound of the largest attitude difference, float build vs double, nominal run [deg].
FLOAT_BOUND_DEG = 0.01


def float_vs_double(sc: Scenario, workdir: Path) -> dict[str, Any]:
    """The nominal run in single and double precision through the SIL: largest differences."""
    (workdir / "double").mkdir(exist_ok=True)
    (workdir / "float").mkdir(exist_ok=True)
    d = run_sil(sc, workdir / "double")
    f = run_sil(sc, workdir / "float", extra=FLOAT_FLAGS)
    att = np.degrees(np.abs(f[:, 7:10] - d[:, 7:10]))
    return {"max_attitude_difference_deg": float(att.max()),
            "per_channel_deg": [float(v) for v in att.max(axis=0)],
            "max_deflection_difference_deg": float(np.degrees(np.abs(f[:, 13:16] - d[:, 13:16])).max()),
            "bound_deg": FLOAT_BOUND_DEG}


GOLDEN = GENERATED / "golden_nominal.txt"


def golden_text(lib_path: Path | None = None) -> str:
    """Golden vectors of the nominal run's controller steps (format in golden_replay.c).

    The inputs are those the closed loop fed the controller; the expected outputs come from
    stepping the generated ``hgv_controller_step`` through ctypes, and are checked equal to the
    closed-loop run's deflections.
    """
    from runtime import binding
    from runtime.closed_loop import simulate
    from runtime.scenario import load

    lib = binding.load(auto_build=True) if lib_path is None else binding.Library(lib_path)
    sc = load("nominal")
    run = simulate(sc, lib)
    step = lib["hgv_controller_step"]
    state = lib["hgv_controller_init"](attitude=sc.x0[6:9], rates=sc.x0[9:12])["state"]
    sha = lib.manifest["files"]["hgv.c"]
    lines = [f"# hgv golden {sha}", str(sc.steps), " ".join(map(repr, map(float, sc.params))),
             " ".join(map(repr, map(float, sc.x0[6:9]))), " ".join(map(repr, map(float, sc.x0[9:12])))]
    for k in range(sc.steps):
        x, cmd = run.x[k], run.command[k]
        out = step(attitude=x[6:9], rates=x[9:12], flight=x[0:2], command=cmd, state=state, param=sc.params)
        if not np.array_equal(out["delta"], run.telemetry["delta"][k]):
            raise HGVError(f"controller step {k} differs from the closed-loop run")
        state = out["state_next"]
        vals = [*x[6:9], *x[9:12], *x[0:2], *cmd, *out["delta"]]
        lines.append(" ".join(repr(float(v)) for v in vals) + " 0")
    lines.append(" ".join(repr(float(v)) for v in state))
    return "\n".join(lines) + "\n"


#: Stated bound of the stack a controller step needs (wrapper frame + the deepest generated chain).
STACK_BOUND_BYTES = 16 * 1024


def stack_usage(workdir: Path, cc: str = "gcc") -> dict[str, object]:
    """Frame sizes from ``-fstack-usage`` and a conservative bound for one ``hgv_fsw_step``.

    The bound adds the wrapper's frame to the three largest frames of the generated file (a
    step's chain is hgv_controller_step → its body → the table lookup: three generated frames).
    """
    frames: dict[str, int] = {}
    for src in (GENERATED / "hgv.c", HARNESS / "hgv_fsw.c"):
        obj = workdir / (src.stem + ".o")
        cmd = [*shlex.split(cc), *PROGRAM_FLAGS, "-fstack-usage", f"-I{GENERATED}", f"-I{HARNESS}", "-c", str(src),
               "-o", str(obj)]
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False, cwd=workdir)
        if proc.returncode != 0:
            raise HGVError(f"stack-usage build failed: {proc.stderr}")
        su = obj.with_suffix(".su")
        for line in su.read_text().splitlines():
            where, size, kind = line.split("\t")
            frames[f"{src.name}:{where.rsplit(':', 1)[-1]}"] = int(size)
            if kind.strip() != "static":
                raise HGVError(f"{where} has a {kind.strip()} stack frame")
    generated = sorted((v for k, v in frames.items() if k.startswith("hgv.c:")), reverse=True)
    step = frames.get("hgv_fsw.c:hgv_fsw_step", 0)
    bound = step + sum(generated[:3])
    return {"hgv_fsw_step_frame": step, "largest_generated_frames": generated[:3], "bound_bytes": bound,
            "limit_bytes": STACK_BOUND_BYTES, "within": bound <= STACK_BOUND_BYTES}


def main(argv: list[str] | None = None) -> int:
    import argparse
    import json
    import tempfile

    ap = argparse.ArgumentParser(prog="python -m runtime.harness_tools")
    ap.add_argument("what", choices=("stack", "sil", "golden", "float"))
    ap.add_argument("--out", default="results/sil")
    args = ap.parse_args(argv)
    if args.what == "stack":
        with tempfile.TemporaryDirectory() as tmp:
            rep = stack_usage(Path(tmp))
        print(json.dumps(rep, indent=2))
        return 0 if rep["within"] else 1
    from runtime.scenario import load

    if args.what == "golden":
        GOLDEN.write_text(golden_text())
        print(f"wrote {GOLDEN}")
        return 0
    if args.what == "float":
        with tempfile.TemporaryDirectory() as tmp:
            rep2 = float_vs_double(load("nominal"), Path(tmp))
        print(json.dumps(rep2, indent=2))
        return 0 if rep2["max_attitude_difference_deg"] <= FLOAT_BOUND_DEG else 1
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = run_sil(load("nominal"), out)
    print(f"SIL (C only) nominal scenario: {rows.shape[0]} periods, CSV in {out / 'sil.csv'}")
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(main())
