"""``make scale``: a 100,000-run campaign on local processes and on a Dask LocalCluster, with the peak
resident memory of every process, written as the documentation's scale page.

``python -m runtime.tools.scale [--runs N] [--out docs/scale.md]`` flies ``standard`` with one
controller (NESO) and ``batch_size`` 100, first with the local engine on every core, then on a Dask
``LocalCluster`` of as many single-threaded worker processes, each in a child process of its own
session. Every process of that session is polled once a second for its peak resident memory
(``VmHWM`` in ``/proc``: the kernel's own high-water mark, so a peak between two polls is not
missed; a process that lives less than a second may be). The page gives the wall times, the
throughput, the success rate and its interval, each process's peak beside the 1 GB aim, whether
the two campaigns' tables are the same, and the machine's speed before, between and after them.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from runtime.campaign import runner
from runtime.campaign.spec import with_runs
from runtime.tools.results import machine

#: The aim for every process's peak resident memory [MB].
AIM_MB = 1024.0
#: Runs per task in these campaigns (the spec's own is for small ones).
BATCH = 100

CHILD = """
import dataclasses, json, os, sys, time
if __name__ == "__main__":
    import runtime
    from runtime.campaign import runner
    spec = dataclasses.replace(runner.load("standard"), runs=int(sys.argv[1]), controllers=("neso",),
                               batch_size=int(sys.argv[2]))
    t0 = time.perf_counter()
    if sys.argv[4] == "local":
        res = runtime.run_campaign(spec, out=sys.argv[3])
    else:
        from distributed import LocalCluster
        with LocalCluster(n_workers=os.cpu_count(), threads_per_worker=1, processes=True,
                          dashboard_address=":0") as cl:
            t0 = time.perf_counter()
            res = runtime.run_campaign(spec, scheduler=cl.scheduler_address, out=sys.argv[3])
    r = res.summary["controllers"]["neso"]
    print(json.dumps({"wall_s": time.perf_counter() - t0, "passed": r["passed"], "runs": r["runs"],
                      "clopper_pearson": r["clopper_pearson"]}))
"""


def _peak_kb(pid: str) -> tuple[int, str] | None:
    try:
        status = Path(f"/proc/{pid}/status").read_text()
        cmd = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return None
    hwm = next((int(ln.split()[1]) for ln in status.splitlines() if ln.startswith("VmHWM:")), 0)
    return hwm, cmd


def _role(cmd: str, client: bool, engine: str, parent_is_client: bool = False) -> str:
    if client:
        return "campaign (client) process" + (" with the Dask scheduler" if engine == "dask" else "")
    if "forkserver" in cmd and parent_is_client:  # the server the local workers are forked from
        return "fork server process"
    if "spawn_main" in cmd or "forkserver" in cmd:
        return "worker process"
    return "helper process"


def _parent(pid: str) -> int:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return -1
    return int(stat.rsplit(")", 1)[1].split()[1])  # after the command's name: state, then ppid


def fly(runs: int, out: Path, engine: str) -> dict[str, Any]:
    """One campaign in a child process of its own session, its processes' peaks polled."""
    env = dict(os.environ, OMP_NUM_THREADS="1")
    proc = subprocess.Popen([sys.executable, "-c", CHILD, str(runs), str(BATCH), str(out), engine],
                            stdout=subprocess.PIPE, text=True, start_new_session=True, env=env)
    peaks: dict[str, tuple[int, str]] = {}
    while proc.poll() is None:
        for pid in os.listdir("/proc"):
            if not pid.isdigit():
                continue
            try:
                if os.getsid(int(pid)) != proc.pid:
                    continue
            except OSError:
                continue
            got = _peak_kb(pid)
            if got and got[0] > peaks.get(pid, (0, ""))[0]:
                peaks[pid] = (got[0], _role(got[1], int(pid) == proc.pid, engine, _parent(pid) == proc.pid))
        time.sleep(1.0)
    stdout = proc.stdout.read() if proc.stdout else ""
    if proc.returncode != 0:
        raise RuntimeError(f"the {engine} campaign exited {proc.returncode}")
    res = json.loads(stdout.strip().splitlines()[-1])
    procs = sorted(((kb / 1024.0, role) for kb, role in peaks.values()), reverse=True)
    res["processes"] = [{"role": role, "peak_rss_mb": mb} for mb, role in procs]
    return res


def table_difference(a: Path, b: Path) -> str | None:
    """Where the campaign tables (:data:`runtime.campaign.engine.TABLE`) in the folders ``a`` and
    ``b`` differ: None when every column holds the same values in the same rows (a NaN equal to a
    NaN; the files' metadata aside), else the first difference found."""
    import pyarrow.parquet as pq

    from runtime.campaign.engine import TABLE

    ta, tb = (pq.read_table(d / TABLE) for d in (a, b))
    if ta.num_rows != tb.num_rows:
        return f"{ta.num_rows:,} rows against {tb.num_rows:,}"
    if ta.column_names != tb.column_names:
        return f"columns {sorted(set(ta.column_names) ^ set(tb.column_names))} in one table only, or in another order"
    for name in ta.column_names:
        ca_, cb_ = ta.column(name), tb.column(name)
        if ca_.type != cb_.type:
            return f"column {name!r}: {ca_.type} against {cb_.type}"
        if ca_.equals(cb_):  # Arrow's own comparison, whatever the row groups (a NaN unequal to itself)
            continue
        va, vb = ca_.to_pylist(), cb_.to_pylist()
        for i, (x, y) in enumerate(zip(va, vb)):
            if x != y and not (x != x and y != y):  # x != x: NaN (also in a list column's items below)
                if isinstance(x, list) and isinstance(y, list) and len(x) == len(y) and all(
                        u == v or (u != u and v != v) for u, v in zip(x, y)):
                    continue
                return f"column {name!r}, row {i:,}: {x!r} against {y!r}"
    return None


def summary_call_s(calls: int = 200) -> float:
    """The machine's speed at the moment: the nominal whole-run summary C call (what a campaign's
    run is mostly), the median of ``calls`` calls [s]. A shared machine's speed changes from one
    campaign to the next: the page gives it before, between and after them."""
    from runtime.backend import binding
    from runtime.sim.closed_loop_run import summarise
    from runtime.sim.scenario import load
    from runtime.tools.bench import _median_per_call

    lib = binding.load()
    summarise(load("nominal"), lib)  # leaves the nominal run's inputs in the summary's buffers
    return _median_per_call(lib["hgv_closed_loop_summary"].call, 1, calls)


def run(runs: int) -> dict[str, Any]:
    """Both campaigns of ``runs`` runs; the results, where their tables differ (None: nowhere) and
    :func:`summary_call_s` before, between and after them."""
    with_runs(runner.load("standard"), runs)  # refused by name when out of range
    out: dict[str, Any] = {"runs": runs, "batch_size": BATCH, "cores": os.cpu_count(), "summary_call_s": []}
    with tempfile.TemporaryDirectory() as tmp:
        for engine in ("local", "dask"):
            out["summary_call_s"].append(summary_call_s())
            out[engine] = fly(runs, Path(tmp) / engine, engine)
        out["summary_call_s"].append(summary_call_s())
        out["tables_differ"] = table_difference(Path(tmp) / "local", Path(tmp) / "dask")
    return out


def markdown(res: dict[str, Any]) -> str:
    """The scale page."""
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    lines = ["# Campaigns at scale", "",
             f"Written by `make scale` (`python -m runtime.tools.scale`) on {stamp}, on {machine()}.", "",
             f"`standard` with NESO alone, {res['runs']:,} runs, `batch_size` {res['batch_size']}, on "
             f"{res['cores']} cores: the local engine, then a Dask `LocalCluster` of {res['cores']} single-threaded "
             "worker processes. Wall time from the call to the table and the report written. Peak resident memory: "
             f"each process's high-water mark (`VmHWM`), against the aim of {AIM_MB:.0f} MB each.", "",
             "| engine | wall time | runs/s | passed | 90 % interval | largest peak | within the aim |",
             "|---|---|---|---|---|---|---|"]
    for engine in ("local", "dask"):
        r = res[engine]
        lo, hi = r["clopper_pearson"]
        top = max(p["peak_rss_mb"] for p in r["processes"])
        lines.append(f"| {engine} | {r['wall_s']:.0f} s | {r['runs'] / r['wall_s']:.0f} | "
                     f"{r['passed']:,}/{r['runs']:,} | [{lo * 100:.2f}, {hi * 100:.2f}] % | {top:.0f} MB | "
                     f"{'yes' if top <= AIM_MB else 'no'} |")
    before, between, after = (t * 1e3 for t in res["summary_call_s"])
    lines += ["", f"The machine's speed: the nominal whole-run summary C call, a campaign's run without its Python, "
              f"took {before:.2f} ms before the local campaign, {between:.2f} ms between the two and {after:.2f} ms "
              "after them (median of 200 calls each); the wall times move with it."]
    differ = res["tables_differ"]
    lines += ["", "The two campaigns' tables: " + (
        "identical, every column of every row." if differ is None else f"they differ ({differ}).")]
    for engine in ("local", "dask"):
        lines += ["", f"Processes of the {engine} campaign (peak resident memory):", "",
                  "| process | peak [MB] |", "|---|---|"]
        lines += [f"| {p['role']} | {p['peak_rss_mb']:.0f} |" for p in res[engine]["processes"]
                  if p["peak_rss_mb"] > 20]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m runtime.tools.scale", description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100_000)
    ap.add_argument("--out", default="docs/scale.md", metavar="FILE")
    args = ap.parse_args(argv)
    res = run(args.runs)
    Path(args.out).write_text(markdown(res))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
