"""The runtime: everything that evaluates the model, drives the generated C and writes results.

Top-level modules (used by every subpackage):

- ``errors``: the exceptions the runtime raises on purpose, each naming the parameter or file.
- ``paths``: where the generated code, the library, the harness and the scenarios live.
- ``validation``: the one validation layer every entry point calls (ranges, finiteness, parameters).
- ``strict_json``: strict JSON for every JSON output (an undefined number is ``null``).
- ``run_files``: a closed-loop scenario flown and its files written (CSV, metrics.json, figures).

Subpackages, in the order they may import each other (a package imports only those before it):

- ``backend``: the ctypes binding of the library, the plant evaluators (C and CasADi), backend
  selection, the flight-software wrapper's binding.
- ``sim``: scenarios, open and closed loop, trim, metrics, CSV.
- ``stability``: Theorem 1: design, exact and interval arithmetic, the checker, the sampler, the
  observer-error bound simulation, the report.
- ``plots``: figures.
- ``paper``: the paper's reported numbers and the comparison report.
- ``campaign``: Monte Carlo campaigns: specs, sampling, the runs, the engine (local or Dask), the
  report, the rate sweep.
- ``clearance``: beyond Monte Carlo: the worst-case search, the flight envelope, linear margins,
  the tuning of the open parameters (Theorem 1 in flight is in ``stability``).
- ``cli``: the command line (parser and dispatch, one module per group of commands).
- ``tools``: ``make bench`` and the flight-software harness tools.
- ``harness``: the C of the flight-software wrapper, the SIL, the golden replay, the fuzz target.
"""
