"""``make bench``: the cost of a plant step (ctypes, CasADi's VM), of closed-loop runs, of ``verify --paper``.

Reports the median over repeated batches (seconds per call) and the VM/ctypes ratio, the
instruction counts from the manifest, and the wall time of the Theorem 1 check of both paper
groups (goal: under 30 s). Nothing here is asserted: timings belong to benchmarks.
"""

from __future__ import annotations

import statistics
import sys
import time
from collections.abc import Callable

import casadi as ca
import numpy as np

from model.interface import plant_step_function
from model.layout import PLANT_PARAM_DEFAULT
from model.vehicle import load_vehicle
from runtime.backend import binding
from runtime.sim.trim import level_glide


def _median_per_call(fn: Callable[[], object], calls: int, repeats: int) -> float:
    fn()  # warm up
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        samples.append((time.perf_counter() - t0) / calls)
    return statistics.median(samples)


def closed_loop_bench(lib: binding.Library) -> None:
    """The nominal 30 s run: one C call, stepped through ctypes, stepped through CasADi's VM."""
    from runtime.sim.closed_loop_run import simulate
    from runtime.sim.scenario import load

    sc = load("nominal")
    t_run = _median_of(lambda: simulate(sc, lib, "run"), 7)
    t_step = _median_of(lambda: simulate(sc, lib, "step"), 3)
    t_vm = _median_of(lambda: simulate(sc, None, "casadi"), 1)
    print("nominal 30 s closed-loop run (1500 periods)")
    print(f"  whole run, one C call       {t_run * 1e3:9.2f} ms (median of 7)")
    print(f"  stepped via ctypes          {t_step * 1e3:9.2f} ms (median of 3)")
    print(f"  stepped via CasADi VM       {t_vm * 1e3:9.2f} ms")
    print(f"  ratio VM-stepped / whole    {t_vm / t_run:9.1f} x (goal >= 200 x)")
    instr = controller_instructions(lib)
    if instr is not None:
        print(f"  instructions per controller step (callgrind) {instr:9.0f} (goal < 10,000)")
    else:
        print("  instructions per controller step: valgrind not found")


def _median_of(fn: Callable[[], object], n: int) -> float:
    samples = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples)


def controller_instructions(lib: binding.Library, calls: int = 2000) -> float | None:
    """Machine instructions of one hgv_controller_step call: callgrind's total for ``calls`` calls
    minus its total for the same number of calls of the trivial ``hgv_kinematics_matrix`` (23
    CasADi instructions), divided by ``calls``: Python's start-up and the ctypes call overhead
    cancel out (the trivial function's own few dozen instructions do not)."""
    import shutil
    import subprocess
    import tempfile
    from pathlib import Path

    if shutil.which("valgrind") is None:
        return None
    code = """
import sys
from pathlib import Path
import numpy as np
from model import controller_params as cp
from runtime.backend.binding import Library
from runtime.sim.scenario import load
lib = Library(Path(sys.argv[1]))
# a realistic operating point: the nominal run 5 s in, mid bank reversal, observers converged
sc = load("nominal")
step = lib["hgv_closed_loop_step"]
x = sc.x0.copy()
st = lib["hgv_controller_init"](attitude=x[6:9], rates=x[9:12])["state"]
for k in range(250):
    o = step(x=x, state=st, command=sc.commands()[:, k], Md=sc.md, param=sc.params, p=sc.plant_params)
    x, st = o["x_next"], o["state_next"]
f = lib["hgv_controller_step"]
f.inp["attitude"][:] = x[6:9]; f.inp["rates"][:] = x[9:12]; f.inp["flight"][:] = x[:2]
f.inp["command"][:] = sc.command; f.inp["state"][:] = st; f.inp["param"][:] = sc.params
g = lib["hgv_kinematics_matrix"]
g.inp["attitude"][:] = x[6:9]
call = f.call if sys.argv[3] == "ctrl" else g.call
for _ in range(int(sys.argv[2])):
    call()
"""
    totals = []
    with tempfile.TemporaryDirectory() as tmp:
        script = Path(tmp) / "drive.py"
        script.write_text(code)
        for which in ("trivial", "ctrl"):
            out = Path(tmp) / f"cg_{which}.out"
            cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", sys.executable, str(script),
                   str(lib.path), str(calls), which]
            proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
            if proc.returncode != 0 or not out.exists():
                return None
            tot = [int(ln.split()[1]) for ln in out.read_text().splitlines() if ln.startswith(("summary:", "totals:"))]
            if not tot:
                return None
            totals.append(max(tot))
    return (totals[1] - totals[0]) / calls


def main() -> int:
    """Print every benchmark; nothing is asserted."""
    lib = binding.load(auto_build=True)
    veh = load_vehicle("b1")
    x = level_glide(veh, 50_000.0, 5000.0).state()
    step = lib["hgv_plant_step"]
    step.inp["x"][:] = x
    step.inp["delta"][:] = [0.0, 0.0, -0.05]
    step.inp["p"][:] = PLANT_PARAM_DEFAULT
    step.inp["h"][0] = 0.02
    c_time = _median_per_call(step.call, 20_000, 7)

    f = plant_step_function(veh)
    args = [ca.DM(x), ca.DM([0.0, 0.0, -0.05]), ca.DM.zeros(3), ca.DM(PLANT_PARAM_DEFAULT), ca.DM(0.02)]
    vm_time = _median_per_call(lambda: f(*args), 2_000, 7)
    vm_np = [np.asarray(a) for a in args]
    vm_np_time = _median_per_call(lambda: f(*vm_np), 2_000, 7)

    spec = next(s for s in lib.manifest["functions"] if s["name"] == "hgv_plant_step")
    print("hgv_plant_step (one RK4 step of the 12-state plant, B1)")
    print(f"  generated C via ctypes      {c_time * 1e6:9.2f} us/call (median of 7 x 20000)")
    print(f"  CasADi VM, DM arguments     {vm_time * 1e6:9.2f} us/call (median of 7 x 2000)")
    print(f"  CasADi VM, numpy arguments  {vm_np_time * 1e6:9.2f} us/call")
    print(f"  ratio VM(DM) / C            {vm_time / c_time:9.1f} x")
    print(f"  CasADi instructions         {spec['n_instructions']:9d}")

    closed_loop_bench(lib)

    from runtime.stability.report import check_group, paper_specs

    t0 = time.perf_counter()
    groups = [check_group(s) for s in paper_specs()]
    t_verify = time.perf_counter() - t0
    print("verify --paper (both NESO groups: rigorous engine, sampler, dynamic cross-check)")
    print(f"  wall time                   {t_verify:9.2f} s (goal < 30 s); verdicts "
          f"{[g['verdict'] for g in groups]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
