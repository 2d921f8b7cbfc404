"""Every generated function equals CasADi's own evaluation of the same Function.

1,000 seeded random, physically valid inputs per function, through the compiled library with
the production flags (ISO C99, -O2: no FMA contraction), compared bit for bit with the CasADi
VM (docs/codegen.md found the two identical with these flags). A failure names the function,
output, worst sample and both values.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from codegen import registry
from runtime.backend.binding import Library
from tests.conftest import random_inputs

N = 1000
# the whole-run functions (1,500 periods per call) are checked on whole runs in
# tests/runtime/sim/test_closed_loop_run.py and tests/runtime/sim/test_run_summary.py
WHOLE_RUN = ("hgv_closed_loop_run", "hgv_closed_loop_summary", "hgv_closed_loop_flight", "hgv_recorded_summary")
NAMES = [f.name() for f in registry.functions() if f.name() not in WHOLE_RUN]


@pytest.mark.parametrize("name", NAMES)
def test_generated_equals_casadi_vm(lib: Library, registry_functions: dict[str, ca.Function], name: str) -> None:
    f = registry_functions[name]
    cf = lib[name]
    rng = np.random.default_rng(sum(map(ord, name)))  # seeded per function, stable across runs
    samples = {f.name_in(i): random_inputs(f.name_in(i), (f.size1_in(i), f.size2_in(i)), N, rng)
               for i in range(f.n_in())}
    # CasADi VM, all samples in one mapped call (each column is one independent evaluation)
    fm = f.map(N)
    vm = fm.call({k: ca.DM(v.T) for k, v in samples.items()})
    for j in range(f.n_out()):
        out = f.name_out(j)
        r, c = f.size1_out(j), f.size2_out(j)
        # mapped outputs are concatenated horizontally: sample k holds columns k*c .. k*c + c - 1
        want = np.asarray(vm[out]).reshape(r, N, c).transpose(1, 0, 2)  # (N, r, c)
        got = np.empty_like(want)
        for k in range(N):
            for key, v in samples.items():
                cf.inp[key][...] = v[k].reshape(cf.inp[key].shape, order="F")
            cf.call()
            got[k] = np.asarray(cf.out[out]).reshape(r, c, order="F")
        same = (got == want) | (np.isnan(got) & np.isnan(want))
        if not same.all():
            diff = np.where(same, 0.0, np.abs(got - want) / np.maximum(np.abs(want), 1e-300))
            k = int(np.unravel_index(np.nanargmax(np.nan_to_num(diff, nan=np.inf)), diff.shape)[0])
            pytest.fail(f"{name}.{out}: {int((~same).sum())} entries differ; worst sample {k}: "
                        f"C {got[k].ravel().tolist()} vs VM {want[k].ravel().tolist()} "
                        f"(inputs { {key: v[k].tolist() for key, v in samples.items()} })")
        assert np.isfinite(want).all() or name == "hgv_atmosphere", f"{name}.{out}: NaN at a valid input"
