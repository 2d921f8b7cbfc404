"""``make bench``: the cost of one plant step (ctypes and CasADi's VM), and of ``verify --paper``.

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

from model.functions import plant_step_function
from model.layout import PLANT_PARAM_DEFAULT
from model.vehicle import load_vehicle
from runtime import binding
from runtime.trim import level_glide


def _median_per_call(fn: Callable[[], object], calls: int, repeats: int) -> float:
    fn()  # warm up
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        samples.append((time.perf_counter() - t0) / calls)
    return statistics.median(samples)


def main() -> int:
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

    from runtime.verify import check_group, paper_specs

    t0 = time.perf_counter()
    groups = [check_group(s) for s in paper_specs()]
    t_verify = time.perf_counter() - t0
    print("verify --paper (both NESO groups: rigorous engine, sampler, dynamic cross-check)")
    print(f"  wall time                   {t_verify:9.2f} s (goal < 30 s); verdicts "
          f"{[g['verdict'] for g in groups]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
