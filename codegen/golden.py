"""Write the golden vectors: a closed-loop case's controller steps, evaluated on the model.

Usage: ``python -m codegen.golden --case FILE [--out FILE]``. The case file holds plain numbers
(the runtime writes it from a scenario: ``python -m runtime.embedded.gates case nominal``): the
number of periods N, the plant's initial state x0[12], the controller parameters param, the plant
parameters p, then per period the command x1c[3] and the disturbance Md[3]. This module flies the
case through CasADi's own evaluation of ``hgv_closed_loop_step`` (bit-identical to the generated C,
which the equivalence tests establish) and records, per period, the controller's inputs and the
deflection that ``hgv_controller_step`` returns, then the final controller state. The header names
the sha256 of the ``hgv.c`` they prove; ``runtime/embedded/c/golden_replay.c`` replays the file
through the flight-software API and requires exact equality.
"""

from __future__ import annotations

import argparse
import hashlib
import sys
from pathlib import Path

import casadi as ca
import numpy as np

from model import interface
from model.layout import ATTITUDE, FLIGHT, LOOP_PARAM_DEFAULT, NNOISE, NP, NX, RATES
from model.vehicle import load_vehicle

ROOT = Path(__file__).resolve().parent.parent
GENERATED = ROOT / "generated"
GOLDEN = GENERATED / "golden_nominal.txt"
VEHICLE = "b1"


class GoldenError(ValueError):
    """A malformed case file, or a controller step that disagrees with the closed loop."""


def read_case(path: Path, nparam: int) -> tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(N, x0, param, p, per-period [command, Md] rows (N, 6)) of a case file."""
    lines = path.read_text().split("\n")
    try:
        n = int(lines[0])
        x0, prm, pp = (np.array([float(v) for v in lines[i].split()]) for i in (1, 2, 3))
        rows = np.array([[float(v) for v in ln.split()] for ln in lines[4:4 + n]])
    except (ValueError, IndexError) as exc:
        raise GoldenError(f"{path}: malformed case file ({exc})") from None
    if x0.size != NX or prm.size != nparam or pp.size != NP or rows.shape != (n, 6):
        raise GoldenError(f"{path}: expected x0[{NX}], param[{nparam}], p[{NP}] and {n} rows of 6 numbers")
    return n, x0, prm, pp, rows


def _vec(v: ca.DM) -> np.ndarray:
    return np.asarray(v, dtype=np.float64).ravel()


def golden_text(case: Path, src_dir: Path = GENERATED) -> str:
    """The golden file's text for ``case`` (see the module docstring for the format)."""
    veh = load_vehicle(VEHICLE)
    loop = interface.closed_loop_step_function(veh)
    step = interface.controller_step_function(veh)
    init = interface.controller_init_function()
    n, x0, prm, pp, rows = read_case(case, int(step.nnz_in(5)))
    sha = hashlib.sha256((src_dir / "hgv.c").read_bytes()).hexdigest()
    x = x0.copy()
    s_loop = s_ctl = _vec(init(x0[ATTITUDE], x0[RATES]))
    u = np.array(LOOP_PARAM_DEFAULT)  # the ideal loop: the wrapper is given the exact measurement
    ls = _vec(interface.loop_init_function()(x0, u))
    noise = np.zeros(NNOISE)
    lines = [f"# hgv golden {sha}", str(n), " ".join(map(repr, map(float, prm))),
             " ".join(map(repr, map(float, x0[ATTITUDE]))), " ".join(map(repr, map(float, x0[RATES])))]
    for k in range(n):
        cmd, md = rows[k, :3], rows[k, 3:]
        delta, s_ctl_dm, _ = step(x[ATTITUDE], x[RATES], x[FLIGHT], cmd, s_ctl, prm)
        x_next, ls_dm, s_loop_dm, _ = loop(x, ls, s_loop, cmd, md, prm, pp, u, noise)
        ls = _vec(ls_dm)
        d = _vec(delta)
        s_ctl, s_loop = _vec(s_ctl_dm), _vec(s_loop_dm)
        if not np.array_equal(s_ctl, s_loop):
            raise GoldenError(f"controller step {k} differs from the closed loop's")
        vals = [*x[ATTITUDE], *x[RATES], *x[FLIGHT], *cmd, *d]
        lines.append(" ".join(repr(float(v)) for v in vals) + " 0")
        x = _vec(x_next)
    lines.append(" ".join(repr(float(v)) for v in s_ctl))
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """``python -m codegen.golden``: write the golden vectors of a case file."""
    ap = argparse.ArgumentParser(prog="python -m codegen.golden", description=__doc__.splitlines()[0])
    ap.add_argument("--case", type=Path, required=True, help="the case file (plain numbers)")
    ap.add_argument("--out", type=Path, default=GOLDEN)
    ap.add_argument("--src", type=Path, default=GENERATED, help="the generated folder whose hgv.c they prove")
    args = ap.parse_args(argv)
    try:
        text = golden_text(args.case, args.src)
    except GoldenError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    args.out.write_text(text)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
