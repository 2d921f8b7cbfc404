"""``make bench``: the cost of a plant step (ctypes, CasADi's VM), of closed-loop runs, of ``verify --paper``.

Reports the median over repeated batches (seconds per call) and the VM/ctypes ratio, the
instruction counts from the manifest, the embeddable build's text + rodata, the controller
step's machine instructions (callgrind's inclusive cost of that function alone) and a closed-loop
period's (the plant's steps and the wrapper's step: where the whole-run time goes), each with the
functions they go to, the instructions per call of the whole-run run, summary and flight, the
campaign throughput (1 process, every core, Dask; the per-run overhead over the bare C call), and
the wall time of the Theorem 1 check of both paper groups (goal: under 30 s). Each figure with an
aim is printed with its verdict and recorded (:data:`JUDGED`); the run ends with all of them, one
line each. Nothing here is asserted: timings belong to benchmarks.
"""

from __future__ import annotations

import math
import os
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from model.interface import plant_step_function
from model.layout import PLANT_PARAM_DEFAULT
from model.vehicle import load_vehicle
from runtime.backend import binding
from runtime.sim.trim import level_glide

#: How an aim's figure is compared with its limit, by the operator printed beside it.
_MEETS: dict[str, Callable[[float, float], bool]] = {"<=": lambda v, lim: v <= lim, ">=": lambda v, lim: v >= lim,
                                                      "<": lambda v, lim: v < lim}


@dataclass(frozen=True)
class Aim:
    """A figure of the bench beside its aim (``kind`` "aim") or an older goal (``kind`` "goal"):
    ``value`` as measured, ``shown`` as printed (with its unit), met when ``value op limit``."""

    figure: str
    value: float
    shown: str
    op: str
    limit: float
    limit_shown: str
    kind: str = "aim"

    @property
    def verdict(self) -> str:
        """"met", "missed", or "not measured" (a NaN figure)."""
        if math.isnan(self.value):
            return "not measured"
        return "met" if _MEETS[self.op](self.value, self.limit) else "missed"

    def text(self) -> str:
        """What the bench prints beside the figure: the aim and its verdict."""
        return f"{self.kind} {self.op} {self.limit_shown}: {self.verdict}"


#: The aims judged by the bench run in progress (:func:`main` starts it empty), in the order printed.
JUDGED: list[Aim] = []


def judged(figure: str, value: float, shown: str, op: str, limit: float, limit_shown: str, kind: str = "aim") -> str:
    """Record ``figure`` beside its aim in :data:`JUDGED`; the text printed beside it."""
    a = Aim(figure, float(value), shown, op, float(limit), limit_shown, kind)
    JUDGED.append(a)
    return a.text()


def _median_per_call(fn: Callable[[], object], calls: int, repeats: int) -> float:
    fn()  # warm up
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        samples.append((time.perf_counter() - t0) / calls)
    return statistics.median(samples)


#: The revision the whole-run time is compared with (``--baseline``): main before the plant's cost
#: was halved (two plant RK4 steps per period, the metrics folded by CasADi's VM).
BASELINE = "b60397d"


def revision_cflags(rev: str) -> tuple[str, ...]:
    """The library flags (``CFLAGS`` of ``codegen/build.py``) of revision ``rev``, read from git: the
    module's constant assignments evaluated in order, none of its code run."""
    import ast
    import subprocess

    from runtime import paths

    src = subprocess.run(["git", "show", f"{rev}:codegen/build.py"], cwd=paths.ROOT, capture_output=True,
                         check=True, text=True).stdout
    consts: dict[str, object] = {}
    for node in ast.parse(src).body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
            try:
                consts[node.targets[0].id] = eval(compile(ast.Expression(node.value), "<build.py>", "eval"),
                                                  {"__builtins__": {}}, dict(consts))
            except Exception:  # a value that is not a constant expression of the constants before it
                continue
    flags = consts.get("CFLAGS")
    if not (isinstance(flags, tuple) and all(isinstance(f, str) for f in flags)):
        raise ValueError(f"no CFLAGS tuple of strings in {rev}:codegen/build.py")
    return flags


def baseline_library(rev: str, tmp: Path, own_flags: bool) -> binding.Library:
    """The library of revision ``rev``'s committed ``generated/`` (git), built here with that
    revision's flags (``own_flags``: the library as it shipped) or with today's (the code alone)."""
    import subprocess

    from codegen import build as cb
    from runtime import paths

    gen = tmp / "generated"
    gen.mkdir(parents=True, exist_ok=True)
    for name in ("hgv.c", "hgv.h", "hgv_layout.h", "MANIFEST.json", "golden_nominal.txt"):
        blob = subprocess.run(["git", "show", f"{rev}:generated/{name}"], cwd=paths.ROOT, capture_output=True,
                              check=True).stdout
        (gen / name).write_bytes(blob)
    flags = revision_cflags(rev) if own_flags else cb.CFLAGS
    return binding.Library(cb.build_library(gen, tmp / f"libhgv_{'own' if own_flags else 'today'}.so", flags=flags),
                           gen)


def whole_run_against_baseline(lib: binding.Library, rev: str) -> None:
    """The nominal whole run, one C call, against the same call of revision ``rev``'s library, built
    with its own flags (as it shipped: the aim's comparison) and with today's (the generated code's
    share alone): rounds of 5 calls alternated, medians (the same machine for both)."""
    import tempfile

    new = lib["hgv_closed_loop_run"]
    for own_flags in (True, False):
        label = "its own flags" if own_flags else "today's flags"
        with tempfile.TemporaryDirectory() as tmp:
            try:
                old_lib = baseline_library(rev, Path(tmp), own_flags)
            except Exception as exc:  # no git, or no such revision: say so, measure the rest
                print(f"  whole run against {rev}: not measured ({type(exc).__name__}: {exc})")
                return
            old = old_lib["hgv_closed_loop_run"]
            for name, buf in old.inp.items():  # the same nominal run: its inputs where the layouts agree
                if name in new.inp and new.inp[name].shape == buf.shape:
                    buf[...] = new.inp[name]
            golden = (Path(tmp) / "generated" / "golden_nominal.txt").read_text().splitlines()
            old.inp["param"][:] = np.array(golden[2].split(), dtype=np.float64)  # that revision's defaults
            init = old_lib["hgv_controller_init"](attitude=new.inp["x0"][6:9], rates=new.inp["x0"][9:12])
            old.inp["state0"][:] = init["state"]
            t_new, t_old = [], []
            for _ in range(11):
                t_old.append(_median_per_call(old.call, 5, 1))
                t_new.append(_median_per_call(new.call, 5, 1))
            a, b = statistics.median(t_new), statistics.median(t_old)
            ratio = _paired(list(zip(t_new, t_old)), 0, 1)
            aim = (", " + judged(f"whole run in one C call against {rev}'s (its own flags)", round(ratio, 2),
                                 f"{ratio:.2f}", "<=", 0.5, "0.5")) if own_flags else ""
            print(f"  whole run against {rev}      {a * 1e3:9.2f} ms vs {b * 1e3:.2f} ms ({label}; alternated rounds "
                  f"of 5; ratio {ratio:.2f}, the median of the rounds' own{aim})")


def closed_loop_bench(lib: binding.Library, baseline: str = BASELINE) -> None:
    """The nominal 30 s run: one C call, stepped through ctypes, stepped through CasADi's VM."""
    import tempfile

    import runtime
    from runtime.sim.closed_loop_run import _chunks, flight_inputs, simulate
    from runtime.sim.metrics import compute
    from runtime.sim.scenario import load

    sc = load("nominal")
    whole = lib["hgv_closed_loop_run"]

    def fly() -> None:
        compute(simulate(sc, lib, "run"))

    fly()
    flight = lib["hgv_closed_loop_flight"]  # what simulate calls: its inputs are the nominal run's
    for name, buf in whole.inp.items():
        buf[...] = flight.inp[name]
    given = flight_inputs(sc, lib)

    def least() -> None:
        """What any flight from Python does at the least: its per-period inputs (made before) written
        into the call's buffers, the call into the result's arrays, its summary kept."""
        for _ in _chunks(flight, sc.steps, given.sequences):
            flight.call_into(x=np.empty(flight.out["x"].shape[::-1]),
                             telemetry=np.empty(flight.out["telemetry"].shape[::-1]))
        flight.out["summary"].copy()

    # alternately, so that all see the same machine: rounds of 5 bare calls, 5 of the flight's own C
    # call (the summary folded in), 5 flights with metrics and 5 of the least a flight does
    calls, own, flights, floor = [], [], [], []
    for _ in range(11):
        t0 = time.perf_counter()
        for _ in range(5):
            whole.call()
        t1 = time.perf_counter()
        for _ in range(5):
            flight.call()
        t2 = time.perf_counter()
        for _ in range(5):
            fly()
        t3 = time.perf_counter()
        for _ in range(5):
            least()
        floor.append((time.perf_counter() - t3) / 5)
        flights.append((t3 - t2) / 5)
        own.append((t2 - t1) / 5)
        calls.append((t1 - t0) / 5)
    t_call, t_own, t_fly = statistics.median(calls), statistics.median(own), statistics.median(flights)
    rounds = list(zip(calls, own, flights, floor))
    fly_call, own_call, fly_own = _paired(rounds, 2, 0), _paired(rounds, 1, 0), _paired(rounds, 2, 1)
    least_call = _paired(rounds, 3, 0)
    after_whole, after_small, swept = _python_after_the_call(lib, sc)
    phases = flight_phases(lib, sc)
    runtime.fly("nominal")
    t_api = _median_of(lambda: runtime.fly("nominal"), 11)
    t_step = _median_of(lambda: simulate(sc, lib, "step"), 3)
    vm, vm4 = (lambda: simulate(sc, None, "casadi")), (lambda: simulate(sc, None, "casadi", plant_substeps=4))
    vm(), vm4()  # each builds its CasADi Function on first use: not what a run costs
    # alternately with the whole-run call, so that a slow spell of the machine moves each ratio's
    # both sides alike (the VM's run takes 0.3 s: one spell can span it)
    vm_rounds = [(_median_per_call(whole.call, 5, 1), _median_of(vm, 1), _median_of(vm4, 1)) for _ in range(5)]
    t_vm, t_vm4 = (statistics.median(r[i] for r in vm_rounds) for i in (1, 2))
    fly_aim = judged("flight with its metrics against the bare whole-run C call", round(fly_call, 2),
                     f"{fly_call:.2f} x", "<=", 1.2, "1.2 x")
    print("nominal 30 s closed-loop run (1500 periods)")
    print(f"  whole run, one C call       {t_call * 1e3:9.2f} ms (hgv_closed_loop_run alone; median of 11 rounds of 5)")
    print(f"  flight with its metrics     {t_fly * 1e3:9.2f} ms (simulate + metrics as run and runtime.fly, the "
          f"fold in C; rounds of 5 alternating with the call's: {fly_call:.2f} x the C call, {fly_aim}; the "
          f"rounds' own {_spread(rounds, 2, 0, 100)} % of it)")
    print(f"    of which the C flight     {t_own * 1e3:9.2f} ms (hgv_closed_loop_flight alone, its summary folded in: "
          f"{own_call:.2f} x the bare call; the flight with metrics {fly_own:.2f} x it; each ratio the median "
          "of the 11 rounds' own)")
    print(f"    the least a flight does   {statistics.median(floor) * 1e3:9.2f} ms (its inputs written into the call's "
          f"buffers, the call, its summary kept; no other Python: {least_call:.2f} x the bare call, so the rest of a "
          f"flight with metrics has {max(0.0, 1.2 - least_call) * t_call * 1e6:.0f} us within the aim; it takes "
          f"{(t_fly - statistics.median(floor)) * 1e6:.0f} us)")
    with tempfile.TemporaryDirectory() as tmp:
        ins = whole_run_instructions(Path(tmp))
    if ins is None:
        print("    the calls' instructions   valgrind not found")
    else:
        run, smy, fl = (ins[f] for f in WHOLE_RUN_FUNCTIONS)
        print(f"    the calls' instructions   {fl / 1e6:9.2f} M per flight call, {run / 1e6:.2f} M per bare call "
              f"(flight {(fl / run - 1) * 100:+.1f} %: the fold beside the histories), {smy / 1e6:.2f} M per summary "
              f"call ({(smy / run - 1) * 100:+.1f} %: the fold instead of them); per period {fl / sc.steps:,.0f}, "
              f"{run / sc.steps:,.0f} and {smy / sc.steps:,.0f} (callgrind inside the C calls, exact)")
    print(f"    the Python around it      {after_whole * 1e6:9.0f} us right after the whole-run call for its part "
          f"before the call (the scenario's per-period inputs, the fold's settings), {after_small * 1e6:.0f} us "
          f"after a small C call (medians of 31 alternated rounds): the flight's {swept / 1e6:.1f} MB of inputs, "
          "histories and work sweep the caches the Python runs from")
    us = {k: v * 1e6 for k, v in phases.items()}
    py = us["inputs"] + us["rest"] + us["result"] + us["metrics"]
    colder = us["call"] - t_own * 1e6
    print(f"    a flight's phases         {us['call']:9.0f} us its C call ({colder:+.0f} us over the C flight's own "
          f"rounds: the caches the Python leaves), {py:.0f} us of Python: its inputs {us['inputs']:.0f}, "
          f"writing them into the call's buffers and the rest {us['rest']:.0f}, the result {us['result']:.0f}, the "
          f"metrics {us['metrics']:.0f} (medians of 15 rounds of 5 flights, each round after 5 bare calls)")
    print(f"  runtime.fly('nominal')      {t_api * 1e3:9.2f} ms (the same flight from the Python API: its scenario "
          "file read and checked, this thread's library, the flight, its metrics; median of 11)")
    print(f"  stepped via ctypes          {t_step * 1e3:9.2f} ms (median of 3)")
    print(f"  stepped via CasADi VM       {t_vm * 1e3:9.2f} ms (median of 5, alternating with the whole-run call; with "
          f"4 plant RK4 steps per period {t_vm4 * 1e3:.2f} ms, {(_paired(vm_rounds, 2, 1) - 1) * 100:+.0f} %: the "
          "VM's run costs its calls more than the plant's arithmetic)")
    vm_ratio = _paired(vm_rounds, 1, 0)
    vm_aim = judged("CasADi VM-stepped run against the whole-run C call", round(vm_ratio, 1), f"{vm_ratio:.1f} x",
                    ">=", 200.0, "200 x", "goal")
    print(f"  ratio VM-stepped / whole    {vm_ratio:9.1f} x (the median of the 5 rounds' own; {vm_aim}, set when a "
          "period flew 4 plant RK4 steps: one step made the C run faster by more than the VM's)")
    whole_run_against_baseline(lib, baseline)
    embedded_bench()


#: The whole-run functions whose machine instructions per call :func:`whole_run_instructions` counts:
#: the bare run, the run with its summary instead of its histories, the histories and the summary.
WHOLE_RUN_FUNCTIONS = ("hgv_closed_loop_run", "hgv_closed_loop_summary", "hgv_closed_loop_flight")


def _drive(name: str, calls: int) -> None:
    """Make ``calls`` calls of the whole-run function ``name`` with the nominal run's inputs, after
    one flight (what :func:`whole_run_instructions` runs under callgrind)."""
    from runtime.sim.closed_loop_run import simulate
    from runtime.sim.scenario import load

    lib = binding.load()
    simulate(load("nominal"), lib, "run")  # leaves the nominal run's inputs in the flight's buffers
    flight, f = lib["hgv_closed_loop_flight"], lib[name]
    for k, buf in f.inp.items():
        buf[...] = flight.inp[k]
    for _ in range(calls):
        f.call()


def whole_run_instructions(workdir: Path, calls: tuple[int, int] = (1, 2)) -> dict[str, float] | None:
    """Machine instructions per call of each of :data:`WHOLE_RUN_FUNCTIONS` on the nominal run:
    callgrind collecting only inside ctypes' foreign calls (``--toggle-collect=ffi_call``), in a
    process making ``calls[1]`` calls less one making ``calls[0]``, over the difference (the flight
    and the small calls both processes make cancel). Exact: the C code's path does not depend on
    the machine or its load. None without valgrind."""
    import shutil
    import subprocess

    from runtime.embedded.gates import callgrind_total
    from runtime.errors import HGVError

    if shutil.which("valgrind") is None:
        return None
    out: dict[str, float] = {}
    for name in WHOLE_RUN_FUNCTIONS:
        totals = []
        for n in calls:
            profile = workdir / f"{name}-{n}.callgrind"
            cmd = ["valgrind", "--tool=callgrind", "--toggle-collect=ffi_call", f"--callgrind-out-file={profile}",
                   sys.executable, "-c", f"from runtime.tools.bench import _drive; _drive({name!r}, {n})"]
            proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
            if proc.returncode != 0:
                raise HGVError(f"callgrind of {name} failed ({proc.returncode}): {proc.stderr[-2000:]}")
            totals.append(callgrind_total(profile))
        out[name] = (totals[1] - totals[0]) / (calls[1] - calls[0])
    return out


def _python_after_the_call(lib: binding.Library, sc: Any, name: str = "hgv_closed_loop_run"
                           ) -> tuple[float, float, int]:
    """Why the Python around a whole-run C call costs what it does: the Python a run flies right
    before its call, timed right after the call of ``name`` and right after a small C call, from
    warm caches [s]; and the bytes the call that ``name`` stands for reads and writes: its inputs,
    outputs and work. For a flight (``hgv_closed_loop_flight``) that Python makes the scenario's
    per-period inputs and the fold's settings; for a campaign's run (``name`` the summary) it
    writes the run's per-period inputs, made before its batch's calls, into the call's buffers."""
    from runtime.sim import run_summary
    from runtime.sim.closed_loop_run import _chunks, flight_inputs

    whole, small = lib[name], lib["hgv_controller_init"]
    given = flight_inputs(sc, lib)
    summary = lib["hgv_closed_loop_summary"]

    def flight() -> None:
        sc.commands(), sc.disturbances(), sc.plant_params_sequence(), sc.noise_sequence()
        run_summary.settings(sc)

    def campaign_run() -> None:
        next(_chunks(summary, sc.steps, given.sequences))  # writes the first (here the only) call's

    python = campaign_run if name == "hgv_closed_loop_summary" else flight
    rounds = []
    for _ in range(31):  # alternately, so that a slower spell of the machine falls on both
        times = []
        for call in (whole.call, small.call):
            call()
            t0 = time.perf_counter()
            python()
            times.append(time.perf_counter() - t0)
        rounds.append(times)

    measured = name if name == "hgv_closed_loop_summary" else "hgv_closed_loop_flight"
    spec = next(s for s in lib.manifest["functions"] if s["name"] == measured)
    values = sum(int(np.prod(io["shape"])) for io in spec["inputs"] + spec["outputs"]) + spec["sz_w"]
    return statistics.median(r[0] for r in rounds), statistics.median(r[1] for r in rounds), 8 * values


def flight_phases(lib: binding.Library, sc: Any, rounds: int = 15) -> dict[str, float]:
    """Where a flight with its metrics (``simulate`` with backend ``run``, then ``metrics.compute``)
    spends its time [s], by phase: the flight's inputs (``flight_inputs``), its C call
    (``hgv_closed_loop_flight``'s ``call_into``), the result (``_finish``), the metrics, and the
    rest of ``simulate`` (the inputs written into the call's buffers, the arrays). Each phase timed
    by wrapping the function ``simulate`` calls, restored after; medians over ``rounds`` rounds of
    5 flights, each round right after 5 bare whole-run calls, as the bench's own flights fly."""
    from runtime.sim import closed_loop_run as clr
    from runtime.sim.metrics import compute

    flight, whole = lib["hgv_closed_loop_flight"], lib["hgv_closed_loop_run"]
    spent = {"inputs": 0.0, "call": 0.0, "result": 0.0}

    def timed(fn: Callable[..., Any], phase: str) -> Callable[..., Any]:
        def wrapped(*args: Any, **kwargs: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                spent[phase] += time.perf_counter() - t0
        return wrapped

    samples: dict[str, list[float]] = {k: [] for k in ("inputs", "call", "result", "metrics", "rest")}
    inputs, finish = clr.flight_inputs, clr._finish
    try:
        clr.flight_inputs, clr._finish = timed(inputs, "inputs"), timed(finish, "result")
        flight.call_into = timed(flight.call_into, "call")  # type: ignore[method-assign]
        for _ in range(rounds):
            for _ in range(5):
                whole.call()
            for _ in range(5):
                for k in spent:
                    spent[k] = 0.0
                t0 = time.perf_counter()
                r = clr.simulate(sc, lib, "run")
                t1 = time.perf_counter()
                compute(r)
                t2 = time.perf_counter()
                for k, v in spent.items():
                    samples[k].append(v)
                samples["metrics"].append(t2 - t1)
                samples["rest"].append(t1 - t0 - sum(spent.values()))
    finally:
        clr.flight_inputs, clr._finish = inputs, finish
        del flight.call_into  # the class's method again
    return {k: statistics.median(v) for k, v in samples.items()}


def embedded_bench() -> None:
    """The embeddable build's text + rodata and the controller step's instructions (callgrind)."""
    import shutil
    import tempfile
    from pathlib import Path

    from runtime.embedded import gates as harness
    from runtime.sim.scenario import load

    with tempfile.TemporaryDirectory() as tmp:
        fp = harness.footprint(Path(tmp))
        print("embeddable build (footprint.c: controller init/step, parameter and input checks, wrapper; "
              "section garbage collection)")
        for tag in ("Os", "O2"):
            r = fp[tag]
            # the aim is the -Os build's (the flight build); the -O2 one is shown against the same size
            verdict = (judged("embeddable build's text + rodata at -Os", r["total_bytes"], f"{r['total_bytes']} B",
                              "<=", fp["aim_bytes"], f"{fp['aim_bytes']} B") if tag == "Os" else
                       f"{'within' if r['within_aim'] else 'over'} the -Os build's aim of {fp['aim_bytes']} B")
            print(f"  -{tag}: text {r['text_bytes']:7d} B + rodata {r['rodata_bytes']:6d} B = {r['total_bytes']:7d} B "
                  f"({verdict})")
        print(f"  plant or whole-run code in it: {fp['not_embedded_present'] or 'none'}")
        if shutil.which("valgrind") is None:
            print("  instructions per controller step: valgrind not found")
            return
        ins = harness.controller_instructions(load("nominal"), Path(tmp) / "cg")
        n_step = ins["instructions_per_step"]
        step_aim = judged("instructions per controller step", round(n_step), f"{n_step:,.0f}", "<=", 10_000, "10,000")
        print(f"  instructions per hgv_controller_step (callgrind --toggle-collect, inclusive, mean of the "
              f"{ins['calls']} nominal SIL steps) {n_step:9.0f} ({step_aim})")
        for name, share in ins["breakdown"]:
            print(f"    {share * 100:5.1f} %  {name}")
        per = harness.instructions(load("nominal"), Path(tmp) / "period", harness.PERIOD_FUNCTIONS)
        shares = ", ".join(f"{f} {v * 100:.1f} %" for f, v in per["inclusive_share"].items())
        n_period = per["instructions_per_step"]
        period_aim = judged("instructions per closed-loop period", round(n_period), f"{n_period:,.0f}", "<=", 17_000,
                            "17,000")
        print(f"  instructions per closed-loop period (the functions the whole run loops over: {shares}) "
              f"{n_period:9.0f} ({period_aim})")
        for name, share in per["breakdown"]:
            print(f"    {share * 100:5.1f} %  {name}")


#: Alternated pairs of campaigns per comparison of :func:`campaign_bench` (1 process against every
#: core's, the local pools against the Dask cluster): one campaign can fall in a slow spell.
PAIRS = 5


def campaign_bench(runs: int = 2000) -> None:
    """Campaign throughput: ``runs`` NESO runs of standard.toml on 1 process, on every core and on a
    Dask LocalCluster of as many worker processes; the per-run Python overhead over the bare C call."""
    import dataclasses
    import tempfile
    from pathlib import Path

    from distributed import LocalCluster

    from model import interface
    from runtime.campaign import engine, runner, sampling
    from runtime.sim import run_summary
    from runtime.sim.scenario import parse

    spec = dataclasses.replace(runner.load("standard"), runs=runs, controllers=("neso",))
    cores = os.cpu_count() or 1
    with tempfile.TemporaryDirectory() as tmp:
        def campaign(**engine_args: Any) -> Callable[[], object]:
            return lambda: engine.run_campaign(spec, Path(tempfile.mkdtemp(dir=tmp)), **engine_args)

        campaign(workers=1)()  # this process's own first-use costs (imports, the library), untimed
        # the first pool of a process starts the workers' fork server; later ones fork from it. It
        # is timed right after 1 process, its efficiency against that campaign
        first = (_median_of(campaign(workers=1), 1), _median_of(campaign(workers=cores), 1))
        # then 1 process and the later pools alternately, so that a slower spell of the machine
        # falls on both (one campaign each took 10-20 % more or less than the next)
        work = [(_cpu_of(campaign(workers=1)), _cpu_of(campaign(workers=cores))) for _ in range(PAIRS)]
        pairs = [(one[0], many[0]) for one, many in work]
        t1, tn = (statistics.median(p[i] for p in pairs) for i in range(2))
        cold = first[1]
        with LocalCluster(n_workers=cores, threads_per_worker=1, processes=True, dashboard_address=":0") as cl:
            campaign(scheduler=cl.scheduler_address)()  # its workers import the engine
            duo = [(_median_of(campaign(scheduler=cl.scheduler_address), 1), _median_of(campaign(workers=cores), 1))
                   for _ in range(PAIRS)]
            td, tn_beside = (statistics.median(p[i] for p in duo) for i in range(2))
    lib = binding.load()
    vals, base = sampling.samples(spec), runner.base_document(spec)
    idx = list(range(spec.batch_size))
    scenarios = [parse(runner.document_for(spec, base, vals[i], i, "neso"), f"run {i}") for i in idx]
    g, f = lib["hgv_closed_loop_summary"], lib["hgv_closed_loop_run"]
    bare_args = []
    for sc in scenarios:
        ls = np.asarray(interface.loop_init_function()(sc.x0, sc.loop_params)).ravel()
        s0 = lib["hgv_controller_init"](attitude=sc.x0[6:9], rates=sc.x0[9:12])["state"]
        bare_args.append(dict(x0=sc.x0, loop_state0=ls, state0=s0, command=sc.commands(), Md=sc.disturbances(),
                              param=sc.params, p=sc.plant_params_sequence(), loop=sc.loop_params,
                              noise=sc.noise_sequence()))
    summary0 = np.asarray(interface.RUN_SUMMARY_INITIAL)
    settings = [run_summary.settings(sc) for sc in scenarios]

    def bare_summary() -> None:
        for a, st in zip(bare_args, settings):
            g(**a, summary0=summary0, setting=st)

    def bare_run() -> None:
        for a in bare_args:
            f(**a)

    # one batch of the campaign (its batch_size runs, as one task flies them) against the same runs'
    # bare C calls, alternated, so that a slower or faster spell of a shared machine falls on all alike
    triples = [(_median_of(bare_summary, 1), _median_of(bare_run, 1),
                _median_of(lambda: runner.run_batch(spec, vals[idx], idx, "neso"), 1)) for _ in range(15)]
    bare, whole, one = (statistics.median(p[i] for p in triples) / len(idx) for i in range(3))
    over = _paired(triples, 2, 0) - 1.0
    eff_first, eff_later = round(first[0] / cold / cores * 100), round(_paired(pairs, 0, 1) / cores * 100)
    first_aim, later_aim = (judged(f"scaling efficiency of {cores} processes over 1 ({which})", e, f"{e} %", ">=", 90,
                                   "90 %") for which, e in (("first pool", eff_first), ("later pools", eff_later)))
    dask = round((_paired(duo, 0, 1) - 1) * 100)
    dask_aim = judged("Dask LocalCluster's overhead over local processes", dask, f"{dask:+d} %", "<=", 10, "+10 %")
    over_pc = round(over * 100)
    over_aim = judged("a campaign run's Python overhead over its bare C call", over_pc, f"{over_pc} %", "<=", 20,
                      "20 %", "goal")
    print(f"campaign throughput ({runs} NESO runs of standard.toml, wall time incl. start-up and the table)")
    print(f"  1 process                   {runs / t1:9.1f} runs/s (median of {PAIRS}, alternating with the later "
          "pools)")
    print(f"  {cores} processes, first pool     {runs / cold:9.1f} runs/s "
          f"(scaling efficiency {eff_first} %, {first_aim}; the workers' fork server "
          "started; against the 1-process campaign flown just before)")
    print(f"  {cores} processes, later pools    {runs / tn:9.1f} runs/s "
          f"(scaling efficiency {eff_later} %, {later_aim}; median of {PAIRS} pairs' own, "
          f"the pairs' own {_spread(pairs, 0, 1, 100 / cores)} %)")
    c_pairs = concurrent_c_calls(cores)
    alone, together = (statistics.median(p[i] for p in c_pairs) for i in range(2))
    ceilings = sorted(a / b * 100 for a, b in c_pairs)
    print(f"    the bare summary C call, back to back in {cores} processes at once: {together * 1e3:.2f} ms per call "
          f"against {alone * 1e3:.2f} ms in 1 process (medians of {len(c_pairs)} alternated rounds): the same C "
          f"code alone, no Python, ran at {_paired(c_pairs, 0, 1) * 100:.0f} % of its 1-process speed per process "
          f"(the rounds' own {ceilings[0]:.0f}-{ceilings[-1]:.0f} %: what the machine itself gives a further process)")
    cpu = [(one[1], many[1]) for one, many in work if one[1] is not None and many[1] is not None]
    if cpu:
        busy = statistics.median(many[0] / one[0] for one, many in cpu)
        idle = statistics.median(many[1] for _, many in cpu)
        print(f"    the machine's CPU (every process, /proc/stat): {cores} processes used {(busy - 1) * 100:+.0f} % of "
              f"the core-seconds of 1 process and left {idle:.2f} core-s idle (medians of the {len(cpu)} pairs)")
    print(f"  Dask LocalCluster, {cores} workers {runs / td:9.1f} runs/s (overhead over local pools flown alternately "
          f"beside the cluster, {runs / tn_beside:.1f} runs/s: {dask:+d} %, {dask_aim}; "
          f"median of {PAIRS} pairs' own, the pairs' own {_spread(duo, 0, 1, 100, -100)} %)")
    print(f"  one run, in a batch of {len(idx)}: the bare whole-run summary C call {bare * 1e3:.2f} ms, the "
          f"campaign's run {one * 1e3:.2f} ms (Python overhead {over_pc} %, {over_aim}; median of 15 "
          "rounds' own); "
          f"the bare whole-run call with histories {whole * 1e3:.2f} ms")
    after_call, after_small, swept = _python_after_the_call(lib, scenarios[0], "hgv_closed_loop_summary")
    print(f"    the run's Python between its batch's C calls (its per-period inputs written into the call's buffers) "
          f"took {after_call * 1e6:.0f} us right after the summary call, "
          f"{after_small * 1e6:.0f} us after a small C call (medians of 31 alternated rounds): the summary's "
          f"{swept / 1e6:.2f} MB of inputs, outputs and work sweep the caches the Python runs from")


#: The bench's own vehicle: B1 lighter, with 20 % more control effectiveness and another m_z^α
#: table (each entry 10 % larger), a file the committed C was not generated for.
OWN_VEHICLE_CHANGES = (("mass_kg = 907.185", "mass_kg = 880.0"), ('name = "B1"', 'name = "B1-bench"'),
                       ("control_effectiveness = 2.0", "control_effectiveness = 2.4"))


def own_vehicle_file(folder: Path) -> Path:
    """:data:`OWN_VEHICLE_CHANGES` applied to B1's file, and its m_z^α table scaled by 1.1, in ``folder``."""
    import re

    from model.vehicle import VEHICLE_DIR

    text = (VEHICLE_DIR / "b1.toml").read_text()
    for old, new in OWN_VEHICLE_CHANGES:
        text = text.replace(old, new)
    head, rest = text.split("mz_a = [", 1)
    table, tail = rest.split("\n]", 1)
    table = re.sub(r"-?\d+\.\d+", lambda m: f"{float(m.group()) * 1.1:.6f}", table)
    path = folder / "b1_bench.toml"
    path.write_text(f"{head}mz_a = [{table}\n]{tail}")
    return path


def own_vehicle_bench(rounds: int = 15) -> None:
    """A vehicle file of one's own (:func:`own_vehicle_file`): the one-time cost of its C (generated
    and compiled into a fresh cache folder), and a campaign batch's per-run cost on it beside B1's,
    flown alternately (aim: within 1.2 x)."""
    import dataclasses
    import tempfile

    from codegen import vehicle_library
    from runtime.campaign import runner, sampling

    with tempfile.TemporaryDirectory() as tmp:
        veh_path = own_vehicle_file(Path(tmp))
        veh = load_vehicle(veh_path)
        model = binding.load(auto_build=True).manifest["model_sha256"]
        t0 = time.perf_counter()
        vehicle_library.library_for(veh_path, veh.digest, veh.name, model, Path(tmp) / "cache")
        once = time.perf_counter() - t0
        from runtime.sim.scenario import SCENARIO_DIR

        base = Path(tmp) / "own.toml"
        nominal = (SCENARIO_DIR / "nominal.toml").read_text()
        base.write_text(nominal.replace('vehicle = "b1"', f'vehicle = "{veh_path}"'))
        b1 = dataclasses.replace(runner.load("standard"), controllers=("neso",))
        own = dataclasses.replace(b1, scenario=str(base))
        runner.check_spec(own)  # its library for the runs (build/vehicles), untimed
        vals = sampling.samples(b1)
        idx = list(range(b1.batch_size))
        pairs = [(_median_of(lambda: runner.run_batch(b1, vals[idx], idx, "neso"), 1),
                  _median_of(lambda: runner.run_batch(own, vals[idx], idx, "neso"), 1)) for _ in range(rounds)]
    t_b1, t_own = (statistics.median(p[i] for p in pairs) / len(idx) for i in range(2))
    ratio = statistics.median(o / b for b, o in pairs)
    aim = judged("a run of one's own vehicle against a B1 run", round(ratio, 2), f"{ratio:.2f} x", "<=", 1.2, "1.2 x")
    print("your own vehicle (B1 lighter, control effectiveness x 1.2, another m_z^alpha table)")
    print(f"  one-time cost of its C      {once:9.2f} s (generated and compiled once, then cached by content)")
    print(f"  a campaign run, B1          {t_b1 * 1e3:9.2f} ms (standard, a batch of {len(idx)}; median of {rounds} "
          "rounds, alternating)")
    print(f"  a campaign run, own vehicle {t_own * 1e3:9.2f} ms ({ratio:.2f} x B1's, the median of the rounds' own; "
          f"{aim})")


def _c_loop(calls: int, folder: str) -> None:
    """Make ``calls`` back-to-back calls of the nominal whole-run summary (no Python between them
    besides ctypes') once the file ``go`` is in ``folder``, and print the wall-clock times at which
    they began and ended [s since the epoch] and their seconds per call. The process says it is
    warm by a file ``ready-<pid>`` there. What :func:`concurrent_c_calls` runs in each process."""
    from runtime.sim.closed_loop_run import summarise
    from runtime.sim.scenario import load

    lib = binding.load()
    summarise(load("nominal"), lib)  # leaves the nominal run's inputs in the call's buffers
    g = lib["hgv_closed_loop_summary"]
    g.call()
    where = Path(folder)
    (where / f"ready-{os.getpid()}").touch()
    while not (where / "go").exists():
        time.sleep(0.0005)
    w0, t0 = time.time(), time.perf_counter()
    for _ in range(calls):
        g.call()
    print(w0, time.time(), (time.perf_counter() - t0) / calls)


def concurrent_c_calls(processes: int, calls: int = 1500, rounds: int = 5) -> list[tuple[float, float]]:
    """The nominal whole-run summary C call in 1 process alone and in ``processes`` processes at
    once, each process ``calls`` calls begun at the same moment, once all are warm: per alternated
    round, (seconds per call alone, the median of the concurrent processes' own); raises
    RuntimeError where a process failed or the processes' calls did not overlap. A round's ratio
    is what the machine itself gave each further process then, the same C code without Python,
    pool or table: the ceiling on a campaign's scaling efficiency, and how much it swings."""
    import subprocess
    import tempfile

    def fly(n: int) -> list[float]:
        with tempfile.TemporaryDirectory() as folder:
            code = f"from runtime.tools.bench import _c_loop; _c_loop({calls}, {folder!r})"
            procs = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
                     for _ in range(n)]
            while len(list(Path(folder).glob("ready-*"))) < n and all(pr.poll() is None for pr in procs):
                time.sleep(0.01)
            (Path(folder) / "go").touch()
            outs = [pr.communicate()[0] for pr in procs]
        if any(pr.returncode != 0 for pr in procs):
            raise RuntimeError(f"a process of the concurrent C calls failed: {[pr.returncode for pr in procs]}")
        begun, ended, per_call = zip(*([float(v) for v in o.split()[-3:]] for o in outs))
        if max(begun) >= min(ended):
            raise RuntimeError(f"the {n} processes' calls did not overlap: begun {begun}, ended {ended}")
        return list(per_call)

    return [(fly(1)[0], statistics.median(fly(processes))) for _ in range(rounds)]


def _spread(pairs: Sequence[Sequence[float]], i: int, j: int, scale: float = 1.0, offset: float = 0.0) -> str:
    """The range of the rounds' own ratios ``pairs[k][i] / pairs[k][j] * scale + offset``, as
    "lo to hi" with no decimals: how far one round's ratio swings on this machine."""
    own = sorted(p[i] / p[j] * scale + offset for p in pairs)
    return f"{own[0]:.0f} to {own[-1]:.0f}"


def _paired(pairs: Sequence[Sequence[float]], i: int, j: int) -> float:
    """The median over alternated rounds of each round's own ratio ``pairs[k][i] / pairs[k][j]``:
    a slow spell of the machine that spans some rounds then moves both sides of a ratio alike,
    where a ratio of the two sides' medians would mix rounds of different speeds."""
    return statistics.median(p[i] / p[j] for p in pairs)


def _cpu_of(fn: Callable[[], object]) -> tuple[float, tuple[float, float] | None]:
    """The wall time of one call of ``fn`` [s] and the machine's busy and idle core-seconds over it
    (every process: a campaign's client, its workers and any scheduler), None without /proc/stat."""
    def ticks() -> tuple[int, int] | None:
        try:
            with open("/proc/stat") as f:
                v = [int(x) for x in f.readline().split()[1:]]
        except OSError:
            return None
        return sum(v), v[3] + v[4]  # all, idle + iowait

    a, t0 = ticks(), time.perf_counter()
    fn()
    wall, b = time.perf_counter() - t0, ticks()
    if a is None or b is None:
        return wall, None
    hz = float(os.sysconf("SC_CLK_TCK"))
    return wall, ((b[0] - a[0] - (b[1] - a[1])) / hz, (b[1] - a[1]) / hz)


def _median_of(fn: Callable[[], object], n: int) -> float:
    samples = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples)


def main(argv: list[str] | None = None) -> int:
    """Print every benchmark; nothing is asserted."""
    import argparse

    ap = argparse.ArgumentParser(prog="python -m runtime.tools.bench", description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default=BASELINE, metavar="REV",
                    help=f"the git revision whose whole-run call is timed beside today's (default {BASELINE})")
    opts = ap.parse_args(argv)
    JUDGED.clear()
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

    closed_loop_bench(lib, opts.baseline)
    campaign_bench()
    own_vehicle_bench()

    from runtime.stability.report import check_group, paper_specs

    t0 = time.perf_counter()
    groups = [check_group(s) for s in paper_specs()]
    t_verify = time.perf_counter() - t0
    print("verify --paper (both NESO groups: rigorous engine, sampler, dynamic cross-check)")
    verify_aim = judged("verify --paper's wall time", round(t_verify, 2), f"{t_verify:.2f} s", "<", 30.0, "30 s",
                        "goal")
    print(f"  wall time                   {t_verify:9.2f} s ({verify_aim}); verdicts "
          f"{[g['verdict'] for g in groups]}")
    print("aims at a glance")
    for a in JUDGED:
        print(f"  {a.verdict:12s}  {a.figure}: {a.shown} ({a.kind} {a.op} {a.limit_shown})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
