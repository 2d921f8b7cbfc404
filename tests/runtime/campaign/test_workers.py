"""How the local engine's workers start and how the batches are shared while they do."""

from __future__ import annotations

import dataclasses
import multiprocessing
import os
import subprocess
import sys
import threading
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from runtime.campaign import engine


class _Future:
    def __init__(self) -> None:
        self.finished = False

    def done(self) -> bool:
        return self.finished


def test_this_process_flies_batches_while_the_first_window_is_submitted() -> None:
    # a first pool's first submit waits for the workers' fork server: here it waits until this
    # process has flown two batches itself
    todo: list[engine.Batch] = [("neso", [i]) for i in range(8)]
    submitted: list[engine.Batch] = []
    here: list[engine.Batch] = []
    server_up = threading.Event()

    def submit(b: engine.Batch) -> _Future:
        assert server_up.wait(10.0)
        submitted.append(b)
        f = _Future()
        f.finished = True
        return f

    def meanwhile(b: engine.Batch) -> list[int]:
        here.append(b)
        if len(here) == 2:
            server_up.set()
        return b[1]

    got = list(engine._windowed(submit, lambda fs: next(iter(fs)), todo, 2, lambda c: False, meanwhile))
    assert len(here) >= 2 and here == todo[2:2 + len(here)]  # the tasks after the window's, flown here
    assert submitted[:2] == todo[:2] and not [b for b in here if b in submitted]
    assert sorted(i for b, _ in got for i in b[1]) == list(range(8))  # every batch once


def test_a_failed_submit_while_this_process_flies_is_raised() -> None:
    def submit(b: engine.Batch) -> _Future:
        raise RuntimeError("the workers did not start")

    with pytest.raises(RuntimeError, match="did not start"):
        list(engine._windowed(submit, lambda fs: next(iter(fs)), [("neso", [i]) for i in range(4)], 2,
                              lambda c: False, lambda b: b[1]))


def test_this_process_stops_flying_once_a_worker_is_up() -> None:
    todo: list[engine.Batch] = [("neso", [i]) for i in range(6)]
    here: list[engine.Batch] = []
    futures: list[_Future] = []

    def submit(b: engine.Batch) -> _Future:
        futures.append(_Future())
        return futures[-1]

    def wait(fs: set[Any]) -> Any:
        f = next(f for f in futures if f in fs)
        f.finished = True
        return f

    got = list(engine._windowed(submit, wait, todo, 2, lambda c: False, lambda b: here.append(b) or [],
                                lambda: len(here) >= 1))  # a worker is up after this process's first batch
    assert here == [todo[2]]  # one batch here, though no worker had answered yet
    assert sorted(b[1][0] for b, _ in got) == list(range(6))


def test_this_process_flies_a_task_a_batch_at_a_time_while_the_workers_start() -> None:
    todo: list[engine.Batch] = [("neso", list(range(4 * i, 4 * i + 4))) for i in range(4)]  # tasks of 2 batches
    here: list[engine.Batch] = []
    submitted: list[engine.Batch] = []

    def submit(b: engine.Batch) -> _Future:
        submitted.append(b)
        f = _Future()
        f.finished = True
        return f

    got = list(engine._windowed(submit, lambda fs: next(iter(fs)), todo, 1, lambda c: False,
                                lambda b: here.append(b) or [], lambda: len(here) >= 1, 2))
    assert here == [("neso", [4, 5])]  # the first batch of the task after the window's, then a worker was up
    assert submitted[:2] == [todo[0], ("neso", [6, 7])]  # the rest of that task is the next task, one part
    assert sorted(i for b, _ in got for i in b[1]) == list(range(16))  # every run once


def test_tasks_group_consecutive_batches_of_one_controller(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(engine, "TASK_BATCHES", 4)  # several tasks per controller on these few batches
    todo = engine._interleaved([("neso", [2 * i, 2 * i + 1]) for i in range(10)]
                               + [("backstepping", [2 * i, 2 * i + 1]) for i in range(7)])
    tasks = engine.tasks(todo, workers=1)
    for _, runs in tasks:
        assert runs == list(range(runs[0], runs[0] + len(runs)))  # one controller's runs in order
    assert sorted((c, i) for c, runs in tasks for i in runs) == sorted((c, i) for c, r in todo for i in r)
    assert [t[0] for t in tasks][:4] == ["neso", "backstepping"] * 2  # in the order of their first batches
    many = [("neso", list(range(2 * i, 2 * i + 2))) for i in range(200)]
    sizes = [len(t[1]) // 2 for t in engine.tasks(many, workers=2)]
    assert sizes[0] == engine.TASK_BATCHES and sizes == sorted(sizes, reverse=True)  # shrinking to the end
    assert sizes[-2 * engine.TASKS_PER_WORKER:] == [1] * (2 * engine.TASKS_PER_WORKER)  # a batch each at the end
    assert len(sizes) < len(many) / 3  # a third of the parts, or fewer
    assert engine.tasks(todo[:2], workers=4) == todo[:2]  # too few to group


@pytest.mark.parametrize("batch", [20, 100, 500])
def test_a_task_holds_up_to_task_runs_runs_and_one_batch_at_least(batch: int) -> None:
    many = [("neso", list(range(batch * i, batch * (i + 1)))) for i in range(200)]
    sizes = [len(t[1]) for t in engine.tasks(many, workers=2)]
    assert max(sizes) == max(batch, min(engine.TASK_BATCHES * batch, engine.TASK_RUNS // batch * batch))
    assert sum(sizes) == 200 * batch


def test_a_task_holds_no_gap_of_runs_a_part_already_has(monkeypatch: pytest.MonkeyPatch) -> None:
    # a resumed campaign: runs 4-5 are in a part, so the batches before and after them are two tasks
    monkeypatch.setattr(engine, "TASKS_PER_WORKER", 1)  # up to 4 batches per task on these few
    monkeypatch.setattr(engine, "TASK_BATCHES", 4)
    todo = [("neso", [0, 1]), ("neso", [2, 3])] + [("neso", [i, i + 1]) for i in range(6, 18, 2)]
    assert engine.tasks(todo, workers=1)[:2] == [("neso", [0, 1, 2, 3]), ("neso", list(range(6, 14)))]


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
    with engine._process_pool(1) as pool:  # a started worker has the runner, not the engine or pyarrow
        loaded = pool.submit(eval, "[m in __import__('sys').modules for m in ('runtime.campaign.runner', "
                                   "'runtime.campaign.engine', 'pyarrow', 'scipy.optimize')]").result()
    assert loaded == [True, False, False, False]


@pytest.mark.skipif("forkserver" not in multiprocessing.get_all_start_methods() or not os.path.isdir("/proc/self/task"),
                    reason="needs a fork server and /proc to read its environment")
def test_the_fork_server_starts_ahead_of_the_pool_with_the_threads_pinned(monkeypatch: pytest.MonkeyPatch) -> None:
    from multiprocessing import forkserver

    monkeypatch.setenv("OMP_NUM_THREADS", "7")
    engine.start_fork_server()
    server = forkserver._forkserver._forkserver_pid  # type: ignore[attr-defined]
    assert server is not None and os.environ["OMP_NUM_THREADS"] == "7"  # this process's own value kept
    env = dict(v.split("=", 1) for v in Path(f"/proc/{server}/environ").read_text().split("\0") if "=" in v)
    assert all(env[v] == "1" for v in engine.THREAD_VARS)
    with engine._process_pool(1) as pool:  # the pool's workers are forked from that server
        assert pool.submit(_parent, 0).result()[1] == server


def test_a_fresh_worker_imports_no_root_finder() -> None:
    # what a worker does: import the campaign runner (the fork server's preload), then fly a batch
    # of the client's samples with the controllers' design values the client gives it
    code = ("import sys, dataclasses\n"
            "import numpy as np\n"
            "from runtime.campaign import runner\n"
            "assert 'scipy.optimize' not in sys.modules, 'imported with the runner'\n"
            "spec = dataclasses.replace(runner.load('standard'), runs=2, controllers=('neso',))\n"
            "vals, known = np.array(eval(sys.argv[1])), eval(sys.argv[2])\n"
            "cols = runner.task(spec, vals, ('neso', [0, 1]), known).columns\n"
            "assert 'pyarrow' not in sys.modules, 'a task needs no engine'\n"
            "assert cols['status'] == ['ok', 'ok'], cols['status']\n"
            "print('scipy.optimize' in sys.modules, cols['design_dv_d1'][0], cols['design_dv_d2'][0])\n")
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


def test_batches_flown_in_threads_at_once_give_the_rows_they_give_one_after_another() -> None:
    # a Dask worker runs a task per thread, and a C call runs without the GIL: each thread flies
    # through its own library (one library's buffers and work memory serve one thread's calls)
    from concurrent.futures import ThreadPoolExecutor

    from runtime.campaign import runner, sampling

    spec = dataclasses.replace(runner.load("standard"), runs=24, controllers=("neso",))
    vals = sampling.samples(spec)
    batches = [list(range(k, k + 4)) for k in range(0, 24, 4)]
    alone = [runner.run_batch(spec, vals[b], b, "neso") for b in batches]
    with ThreadPoolExecutor(3) as pool:
        together = list(pool.map(lambda b: runner.run_batch(spec, vals[b], b, "neso"), batches))
    for a, t in zip(alone, together):
        for ra, rt in zip(a, t):
            assert not str(rt["status"]).startswith("error"), rt["status"]
            sa, st = ra.pop(runner.SERIES_KEY), rt.pop(runner.SERIES_KEY)
            assert rt == ra and sa.keys() == st.keys()
            assert all(np.array_equal(sa[k], st[k], equal_nan=True) for k in sa)
