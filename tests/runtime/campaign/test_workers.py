"""How the local engine's workers start and how the batches are shared while they do."""

from __future__ import annotations

import dataclasses
import multiprocessing
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from runtime.campaign import engine


class _Future:
    def __init__(self) -> None:
        self.finished = False

    def done(self) -> bool:
        return self.finished


def test_this_process_flies_batches_until_the_first_worker_answers() -> None:
    todo: list[engine.Batch] = [("neso", [i]) for i in range(8)]
    submitted: list[tuple[_Future, engine.Batch]] = []
    here: list[engine.Batch] = []

    def submit(b: engine.Batch) -> _Future:
        f = _Future()
        submitted.append((f, b))
        return f

    def meanwhile(b: engine.Batch) -> list[int]:
        here.append(b)
        if len(here) == 2:  # the workers are up: the first batch sent to them comes back
            submitted[0][0].finished = True
        return b[1]

    def wait(fs: set[Any]) -> Any:
        f = next(f for f, _ in submitted if f in fs and f.finished) if any(f.finished for f in fs) else None
        if f is None:
            f = next(f for f, _ in submitted if f in fs)
            f.finished = True
        return f

    got = list(engine._windowed(submit, wait, todo, 2, lambda c: False, meanwhile))
    assert [b for b, _ in got[:2]] == [todo[2], todo[3]]  # the two after the window's, flown here
    assert here == [todo[2], todo[3]]  # and no more once a worker had answered
    assert sorted(b[1][0] for b, _ in got) == list(range(8))  # every batch once
    assert [b for _, b in submitted] == [t for t in todo if t not in here]


def test_dask_tasks_group_consecutive_batches_of_one_controller() -> None:
    todo = engine._interleaved([("neso", [2 * i, 2 * i + 1]) for i in range(10)]
                               + [("backstepping", [2 * i, 2 * i + 1]) for i in range(7)])
    groups = engine._task_groups(todo, threads=1)  # 17 batches: 2 per task leaves 8 tasks per thread
    assert [len(g[2]) for g in groups] == [2, 2, 2, 2, 2, 2, 2, 1, 2]
    assert [g[0] for g in groups] == ["neso", "backstepping"] * 4 + ["neso"]
    for ctrl, runs, batches in groups:
        assert {b[0] for b in batches} == {ctrl} and runs == [i for b in batches for i in b[1]]
        assert runs == list(range(runs[0], runs[0] + len(runs)))  # one controller's runs in order
    assert sorted(b for g in groups for b in g[2]) == sorted(todo)  # every batch once
    assert [len(g[2]) for g in engine._task_groups(todo, threads=4)] == [1] * 17  # too few to group
    assert max(len(g[2]) for g in engine._task_groups(todo * 8, threads=1)) == engine.DASK_TASK_BATCHES


def _parent(_: int) -> tuple[int, int]:
    return os.getpid(), os.getppid()


@pytest.mark.skipif("forkserver" not in multiprocessing.get_all_start_methods() or not os.path.isdir("/proc/self/task"),
                    reason="needs a fork server and /proc to count its threads")
def test_workers_are_forked_from_one_single_threaded_server() -> None:
    with engine._process_pool(2) as pool:
        first = set(pool.map(_parent, range(4)))
    with engine._process_pool(2) as pool:
        second = set(pool.map(_parent, range(4)))
    parents = {ppid for _, ppid in first | second}
    assert len(parents) == 1 and os.getpid() not in parents  # one server, not this process, for both pools
    server = parents.pop()
    assert len(os.listdir(f"/proc/{server}/task")) == 1  # no thread to be caught by a fork


def test_a_fresh_worker_imports_no_root_finder() -> None:
    # what a worker does: import the campaign runner (the fork server's preload), then fly a batch
    # of the client's samples with the controllers' design values the client gives it
    code = ("import sys, dataclasses\n"
            "import numpy as np\n"
            "from runtime.campaign import engine, runner\n"
            "assert 'scipy.optimize' not in sys.modules, 'imported with the runner'\n"
            "spec = dataclasses.replace(runner.load('standard'), runs=2, controllers=('neso',))\n"
            "vals, known = np.array(eval(sys.argv[1])), eval(sys.argv[2])\n"
            "rows = engine._task(spec, vals, ('neso', [0, 1]), known)\n"
            "assert all(r['status'] == 'ok' for r in rows), [r['status'] for r in rows]\n"
            "print('scipy.optimize' in sys.modules, rows[0]['design_dv_d1'], rows[0]['design_dv_d2'])\n")
    from runtime.campaign import runner

    spec = dataclasses.replace(runner.load("standard"), runs=2, controllers=("neso",))
    vals = engine.samples(spec)[:2]
    known = runner.designs(spec, vals[0])
    assert len(known) == 2 and all(v > 0 for v in known.values())  # the paper's two groups, (9) holds

    def worker(given: dict[Any, float]) -> list[str]:
        out = subprocess.run([sys.executable, "-c", code, repr(vals.tolist()), repr(given)], capture_output=True,
                             text=True, check=True, cwd=Path(__file__).resolve().parents[3])
        return out.stdout.split()

    given, alone = worker(known), worker({})
    assert given[0] == "False" and alone[0] == "True"  # the root finder only for values not given
    assert given[1:] == alone[1:]  # the same design values either way
