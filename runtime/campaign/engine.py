"""Executing a campaign: batches of runs on local processes or a Dask cluster, the results kept.

A batch is ``batch_size`` runs of one controller; a task loads the library once and flies each run
with the whole-run C call. Locally the tasks go to ``--workers`` processes (default: every core; 1
runs them in this process), each with numpy's BLAS pinned to one thread. With ``--scheduler
tcp://HOST:PORT`` they go to an existing Dask distributed cluster instead (its workers' thread
pools are the cluster's to set: ``OMP_NUM_THREADS=1`` in their environment). A task flies up to
:data:`TASK_BATCHES` consecutive batches and :data:`TASK_RUNS` runs of one controller
(:func:`tasks`), and a finished task is written at once as a Parquet part (``parts/``); a rerun into
the same folder flies only the runs no part holds, so an interrupted campaign resumed gives the
table an uninterrupted one gives. The table ``campaign.parquet`` is every part, sorted by
controller and run. The results never depend on the workers or the engine: the samples and every
run's seeds depend only on the spec and its root seed.

One campaign writes a folder at a time (:func:`folder_lock`, held by the ``campaign`` command
through its report too), and every run counts once: a part whose runs another part holds, that
holds a run outside ``0..runs-1`` or of a controller the spec does not fly, whose columns cannot be
read as runs (:func:`_damage`), or that belongs to this spec's campaign at a number of runs this
one cannot use (:func:`_other_runs`) is set aside (``.bad``) and its runs flown again. Every file
is written whole or not at all (:mod:`runtime.atomic_files`); the temporary files a killed writer
left are removed when a campaign next runs into the folder (:func:`_remove_leftovers`). A campaign
of a sampler whose first runs do not depend on ``runs`` (:data:`EXTENSIBLE_SAMPLERS`) is extended
by a larger ``runs`` into its folder.
"""

from __future__ import annotations

import contextlib
import dataclasses
import importlib.metadata
import json
import math
import os
import platform
import re
import sys
import threading
import time
import warnings
from collections import deque
from collections.abc import Callable, Container, Generator, Iterator
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from contextlib import ExitStack, contextmanager
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from runtime import atomic_files, strict_json
from runtime.backend import binding
from runtime.campaign import spec as cs
from runtime.campaign import theorem1_bound, worker
from runtime.campaign.runner import (
    Batch,
    Designs,
    Part,
    SeedIndex,
    base_document,
    check_spec,
    designs,
    evaluate_task,
    flown_dispersions,
    raised,
    seed_indices,
    spec_library,
    task,
)
from runtime.campaign.sampling import samples
from runtime.campaign.spec import CampaignSpec
from runtime.campaign.statistics import CONFIDENCE, clopper_pearson
from runtime.errors import HGVError, InputError, OutputWriteError
from runtime.figure_format import SUFFIXES
from runtime.result_folders import FolderBusyError, folder_lock  # noqa: F401 (engine.FolderBusyError)

TABLE = "campaign.parquet"
MANIFEST = "manifest.json"
#: The running count a user reads while the campaign flies (:class:`Tally`).
PROGRESS = "progress.json"
PARTS = "parts"
#: The runs' signals (tracking errors, sideslip, deflections every 0.1 s), one file per part.
SERIES = "series"
#: numpy's BLAS and OpenMP pools, pinned to one thread in every worker (they spun beside the C call).
THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS")

#: How long a campaign waits for ``--scheduler`` to answer [s] (Dask retries a refused connection
#: meanwhile: a scheduler still starting is found).
SCHEDULER_TIMEOUT_S = 10.0


def batches(spec: CampaignSpec, done: Container[tuple[str, int]]) -> list[Batch]:
    """The batches still to fly: fixed chunks of ``batch_size`` indices per controller, each
    without the runs already done."""
    out: list[Batch] = []
    for ctrl in spec.controllers:
        for start in range(0, spec.runs, spec.batch_size):
            todo = [i for i in range(start, min(start + spec.batch_size, spec.runs)) if (ctrl, i) not in done]
            if todo:
                out.append((ctrl, todo))
    return out


def manifest(spec: CampaignSpec, lib: binding.Library) -> dict[str, Any]:
    """What the table was computed from: the spec and its hash, the seed, the model and library."""
    versions: dict[str, str | None] = {}
    for pkg in ("casadi", "numpy", "scipy", "pyarrow", "dask", "distributed"):
        try:
            versions[pkg] = importlib.metadata.version(pkg)
        except importlib.metadata.PackageNotFoundError:
            versions[pkg] = None
    document = cs.to_document(spec)
    # the file's text only while it still says what flies: a spec changed in Python after loading is
    # recorded by its document alone
    text = spec.text if _file_says(spec) else None
    return {"spec": spec.source, "spec_sha256": spec.digest, "spec_document": document, "spec_text": text,
            "name": spec.name, "scenario": spec.scenario, "set": dict(spec.overrides),
            "dispersions_flown": flown_dispersions(spec, base_document(spec)),
            "root_seed": spec.seed, "runs": spec.runs, "sampler": spec.sampler,
            "controllers": list(spec.controllers),
            "model_sha256": lib.manifest["model_sha256"], "hgv_c_sha256": lib.manifest["files"]["hgv.c"],
            "python": platform.python_version(), "packages": versions}


def _file_says(spec: CampaignSpec) -> bool:
    """Whether the spec's file text (``spec.text``) parses to ``spec`` as it flies (a spec changed in
    Python after loading does not)."""
    import tomllib

    try:
        return bool(spec.text) and cs.to_document(cs.parse(tomllib.loads(spec.text), spec.source)) == \
            cs.to_document(spec)
    except (tomllib.TOMLDecodeError, InputError):
        return False


#: The campaign a Parquet part belongs to, in its schema metadata: checked on every resume, so that a
#: folder cannot hold two campaigns whatever happened to its manifest.
IDENTITY_KEYS = ("spec_sha256", "model_sha256")
_META_PREFIX = "hgv."
#: The samplers whose first N samples are the same for every larger number of runs (numpy's
#: uniforms drawn row after row; the first points of one scrambled Sobol sequence): a campaign of
#: them is extended by a larger ``runs`` into its folder. A Latin hypercube of N points is not the
#: start of one of more points.
EXTENSIBLE_SAMPLERS = ("random", "sobol")


class CampaignWriteError(OutputWriteError):
    """A file of the campaign folder could not be written (a full disk, a read-only folder); the
    parts written before it are kept and the same command resumes."""

    def __init__(self, path: Path, exc: OSError) -> None:
        super().__init__(path, exc, "the parts written so far are kept: make room (or make the folder writable) "
                                    "and run the same command again to resume")


def _replace_with(path: Path, write: Callable[[Path], None]) -> None:
    """``write`` a temporary file and rename it to ``path``: the file is there whole or not at all
    (:func:`runtime.atomic_files.replace_with`: the temporary file is removed when anything fails);
    an OSError (a full disk) is :class:`CampaignWriteError` naming ``path``."""
    try:
        atomic_files.replace_with(path, write)
    except OSError as exc:
        raise CampaignWriteError(path, exc) from None


#: The files a campaign writes in its folder (the report's included), by folder: a temporary file
#: of one of them (:data:`runtime.atomic_files.TEMPORARY`) that is there when a campaign starts was
#: left by a killed writer (the folder is held: no one else writes it) and is removed.
_WRITTEN: dict[str, Callable[[str], bool]] = {
    "": lambda n: n in (TABLE, MANIFEST, PROGRESS, "summary.json", "report.md", theorem1_bound.FILE)
    or n.endswith(SUFFIXES),
    PARTS: lambda n: n.endswith(".parquet"),
    SERIES: lambda n: n.endswith(".parquet"),
    "worst": lambda n: n.endswith(".toml"),
}


def _remove_leftovers(out: Path) -> None:
    """Remove the temporary files a killed writer left in the campaign folder ``out`` (:data:`_WRITTEN`):
    only those of the files a campaign writes, by their name; any other file is left as it is."""
    for sub, written in _WRITTEN.items():
        for p in atomic_files.leftovers(out / sub if sub else out, written):
            try:
                p.unlink(missing_ok=True)
            except OSError as exc:
                raise CampaignWriteError(p, exc) from None


class WorkerStartError(HGVError, RuntimeError):
    """The worker processes could not start, most often a script without a ``__main__`` guard, or a
    script read from standard input."""


GUARD_HINT = ("the campaign's worker processes import the calling script again (Python's forkserver and spawn "
              "start methods): "
              "put the call under `if __name__ == \"__main__\":` in your script, or pass workers=1 to run in "
              "this process")


STDIN_HINT = ("the calling script was read from standard input (`python - < script`), which the campaign's worker "
              "processes cannot import again: save the script to a file and run that file, or pass workers=1 to "
              "run in this process")


def stop_if_a_worker_imports_the_script() -> None:
    """In a worker process that runs the parent's script as ``__mp_main__`` (a script without a
    ``__main__`` guard), end the worker at once and quietly: it would start a campaign of its own.
    The parent then raises :class:`WorkerStartError` with :data:`GUARD_HINT`."""
    import multiprocessing

    # a starting worker imports the script while multiprocessing prepares it (``_inheriting``),
    # before it knows its parent process: the condition multiprocessing itself refuses to start a
    # process under
    if getattr(multiprocessing.current_process(), "_inheriting", False) or (
            multiprocessing.parent_process() is not None
            and getattr(sys.modules.get("__main__"), "__name__", "") == "__mp_main__"):
        os._exit(3)


def _check_main_importable() -> None:
    """Refuse (:class:`WorkerStartError`, :data:`STDIN_HINT`) a main module the workers cannot import
    again: one that names a file that is not there (``<stdin>``). A main module without a file
    (an interactive session, ``python -c``) is not imported by the workers and is fine."""
    main = sys.modules.get("__main__")
    name = getattr(getattr(main, "__spec__", None), "name", None)
    path = getattr(main, "__file__", None)
    if name in (None, "__main__") and isinstance(path, str) and not os.path.isfile(path):
        raise WorkerStartError(f"the main module's file {path!r} is not a file; {STDIN_HINT}")


class RecoveredPartWarning(UserWarning):
    """A part of a campaign folder that could not be used (named with the reason), set aside and flown again."""


def identity(man: dict[str, Any]) -> dict[str, str]:
    """The keys that say which campaign a part belongs to (a subset of the manifest)."""
    return {k: str(man[k]) for k in IDENTITY_KEYS}


def _part_identity(schema: pa.Schema) -> dict[str, str]:
    meta = schema.metadata or {}
    return {k: meta.get(f"{_META_PREFIX}{k}".encode(), b"").decode() for k in (*IDENTITY_KEYS, "runs")}


def identity_runs(text: object) -> int | None:
    """The ``runs`` an identity gives (a part's metadata, a manifest), None when it gives none."""
    if isinstance(text, bool):
        return None
    if isinstance(text, int):
        return text
    return int(text) if isinstance(text, str) and text.isdigit() else None


def check_identity(spec: CampaignSpec, ident: dict[str, str], got: dict[str, Any], where: str, item: str,
                   flag: str = "--out", runs_flag: str = "--runs") -> None:
    """Refuse (:class:`InputError`) data of another campaign: ``got`` (a part's or a manifest's
    ``spec_sha256``, ``model_sha256`` and ``runs``) must be this campaign's (``ident``), or this
    campaign at fewer runs when its sampler is extensible (:data:`EXTENSIBLE_SAMPLERS`): then its
    runs are the first of this one's. ``where`` is the folder (or file) given as ``flag``, ``item`` the
    file that holds ``got``; ``runs_flag`` names the runs (``runs`` in Python)."""
    what, rf = f"{flag} {where}", runs_flag
    if got.get("spec_sha256") == ident["spec_sha256"] and got.get("model_sha256") == ident["model_sha256"]:
        return
    runs = identity_runs(got.get("runs"))
    if (got.get("model_sha256") == ident["model_sha256"] and runs is not None and runs != spec.runs
            and got.get("spec_sha256") == dataclasses.replace(spec, runs=runs).digest):
        if runs > spec.runs:
            raise InputError(f"{rf} {spec.runs}: {what} holds this campaign at {runs} runs per controller "
                             f"({item}), more than {rf}: pass {rf} {runs} (or more), or use another folder")
        if spec.sampler not in EXTENSIBLE_SAMPLERS:
            raise InputError(f"{rf} {spec.runs}: {what} holds this campaign at {runs} runs per controller, and the "
                             f"'{spec.sampler}' sampler's samples change with the number of runs (its first {runs} "
                             f"runs of {spec.runs} are not those of {runs}), so it cannot be extended: fly "
                             f"{rf} {spec.runs} into another folder, or use a spec with sampler \"random\" or "
                             "\"sobol\", whose first runs stay the same")
        return
    sha, model = str(got.get("spec_sha256") or "?"), str(got.get("model_sha256") or "?")
    raise InputError(f"{what} holds another campaign: {item} belongs to spec {sha[:12]}, model {model[:12]} (this "
                     f"campaign: spec {ident['spec_sha256'][:12]}, model {ident['model_sha256'][:12]}); use another "
                     "folder")


def _set_aside(path: Path, reason: str) -> None:
    """Rename an unusable part to ``<name>.bad`` (kept, never deleted) and say so; the campaign then
    flies whichever of its runs no other part holds."""
    bad = path.with_name(path.name + ".bad")
    k = 1
    while bad.exists():  # a part set aside before under this name stays as it was
        bad, k = path.with_name(f"{path.name}.bad.{k}"), k + 1
    os.replace(path, bad)
    warnings.warn(f"{path}: {reason}; kept as {bad.name}, and the campaign flies whichever of its runs no part "
                  "holds", RecoveredPartWarning, stacklevel=3)


def _other_runs(spec: CampaignSpec, ident: dict[str, str], got: dict[str, str]) -> int | None:
    """The runs per controller of this spec's campaign at another number of runs when ``got`` (a
    part's identity) is that campaign's and its runs cannot be this one's: more runs than ``spec``
    (a larger campaign's part), or fewer of a sampler whose samples change with the runs (a Latin
    hypercube of fewer points is another design); None when ``got`` is this campaign, this campaign
    at fewer runs of an extensible sampler (:data:`EXTENSIBLE_SAMPLERS`), or another campaign."""
    if got.get("model_sha256") != ident["model_sha256"] or got.get("spec_sha256") == ident["spec_sha256"]:
        return None
    runs = identity_runs(got.get("runs"))
    if runs is None or runs == spec.runs or (runs < spec.runs and spec.sampler in EXTENSIBLE_SAMPLERS):
        return None
    return runs if got.get("spec_sha256") == dataclasses.replace(spec, runs=runs).digest else None


def _other_runs_reason(spec: CampaignSpec, runs: int) -> str:
    """Why a part of this spec's campaign at ``runs`` runs per controller (:func:`_other_runs`) is set aside."""
    why = (f"its '{spec.sampler}' samples are not those of {spec.runs} runs" if spec.sampler not in
           EXTENSIBLE_SAMPLERS else f"more than this campaign's {spec.runs}")
    return f"it belongs to this spec's campaign at {runs} runs per controller ({why}), not to this one"


def _read_part(path: Path, columns: list[str] | None, spec: CampaignSpec, ident: dict[str, str], out: Path,
               runs: int | None = None, ours: bool = False,
               flags: tuple[str, str] = ("--out", "--runs")) -> tuple[pa.Table, pa.Schema] | None:
    """A part's table (those of ``columns`` it has, with the part's schema metadata) and its whole
    schema, or None after setting aside an unreadable or empty one. A part of another campaign (or
    without an identity) is refused (:func:`check_identity`): it is that campaign's data. With
    ``ours`` (the folder is known to be this campaign's), a part of this spec's campaign at a number
    of runs this one cannot use (:func:`_other_runs`: a stray part of a larger campaign, or of a
    Latin hypercube of other points) is set aside instead. ``runs``: the campaign's runs a part
    without its own (written before parts carried them) belongs to, from the manifest."""
    try:
        pf = pq.ParquetFile(path)
        names = set(pf.schema_arrow.names)
        table = pf.read(columns=None if columns is None else [c for c in columns if c in names]
                        ).replace_schema_metadata(pf.schema_arrow.metadata)
    except (pa.ArrowException, OSError) as exc:
        _set_aside(path, f"unreadable Parquet ({str(exc).splitlines()[0]})")
        return None
    got = _part_identity(pf.schema_arrow)
    if not got["runs"] and runs is not None:
        got["runs"] = str(runs)
    other = _other_runs(spec, ident, got) if ours else None
    if other is not None:
        _set_aside(path, _other_runs_reason(spec, other))
        return None
    check_identity(spec, ident, got, str(out), str(path), *flags)
    if table.num_rows == 0:
        _set_aside(path, "holds no rows")
        return None
    return table, pf.schema_arrow


#: A part's name as the engine writes it: controller, first and last run.
_PART_NAME = re.compile(r"^[A-Za-z0-9_]+-\d{7}-\d{7}\.parquet$")


def _required(spec: CampaignSpec) -> list[tuple[str, Callable[[pa.DataType], bool], str]]:
    """The columns every part of ``spec`` holds, each with the test of its type and the type's name:
    the key (``controller``, ``run``), the outcome (``passed``, ``status``), ``robustness``, every
    criterion's ``pass_<name>`` and every dispersion's column. A null type (a column whose values are
    all null: the results of runs that raised) is allowed where a value may be null."""
    def null_or(test: Callable[[pa.DataType], bool]) -> Callable[[pa.DataType], bool]:
        return lambda t: pa.types.is_null(t) or test(t)

    def number(t: pa.DataType) -> bool:
        return pa.types.is_floating(t) or pa.types.is_integer(t)

    return [("controller", pa.types.is_string, "strings"), ("run", pa.types.is_integer, "integers"),
            ("passed", pa.types.is_boolean, "booleans"), ("status", pa.types.is_string, "strings"),
            ("robustness", null_or(number), "numbers"),
            *((f"pass_{n}", null_or(pa.types.is_boolean), "booleans") for n in spec.criteria),
            *((d.column, null_or(number), "numbers") for d in spec.dispersions)]


#: The required columns (:func:`_required`) that may hold no null: a run's key and its outcome.
_NEVER_NULL = ("controller", "run", "passed", "status")


def _damage(t: pa.Table, spec: CampaignSpec, schema: pa.Schema | None = None) -> str | None:
    """Why a readable part's rows cannot be counted as runs of ``spec``, None when they can: a
    required column (:func:`_required`) missing from the part's ``schema`` (default: ``t``'s) or of
    another type, a null in a column of the key or the outcome (:data:`_NEVER_NULL`, read in ``t``),
    a controller the spec does not fly, a run outside 0..runs-1, a run twice."""
    schema = t.schema if schema is None else schema
    for name, ok, kind in _required(spec):
        if name not in schema.names:
            return f"no column '{name}'"
        typ = schema.field(name).type
        if not ok(typ):
            return f"its column '{name}' holds {typ}, not {kind}"
        if name in _NEVER_NULL and t.column(name).null_count:
            return f"its column '{name}' has {t.column(name).null_count} null value(s)"
    ctrls = set(t.column("controller").to_pylist())
    if ctrls - set(spec.controllers):
        return f"a run of controller {sorted(ctrls - set(spec.controllers))[0]!r}, which the spec does not fly"
    runs = t.column("run").to_numpy()
    if runs.min() < 0 or runs.max() >= spec.runs:
        bad = int(runs.min() if runs.min() < 0 else runs.max())
        return f"run {bad} is outside 0..{spec.runs - 1}"
    keys = list(zip(t.column("controller").to_pylist(), runs.tolist()))
    if len(set(keys)) != len(keys):
        return "it holds a run twice"
    return None


def _errors(t: pa.Table) -> list[bool]:
    """Which rows are runs that raised (:func:`runtime.campaign.runner.raised`)."""
    return [raised(v) for v in t.column("status").to_pylist()]


#: A run's outcome as counted: True passed, False failed, None raised (counted apart: no pass, no fail).
Outcome = bool | None


def _outcomes(passed: list[Any], errors: list[bool]) -> list[Outcome]:
    return [None if e else bool(p) for p, e in zip(passed, errors)]


def part_outcomes(part: Part) -> list[Outcome]:
    """The outcomes of a task's runs (:data:`Outcome`)."""
    status = part.columns.get("status", [None] * len(part.columns["run"]))
    return _outcomes(part.columns["passed"], [raised(v) for v in status])


def _folder_is_ours(parts: list[Path], spec: CampaignSpec, ident: dict[str, str], runs: int | None) -> bool:
    """Whether a part of ``parts`` belongs to this campaign (:func:`check_identity` passes on its
    identity; ``runs``: the manifest's, for a part without its own): the folder is then this
    campaign's, and a part of this spec at other runs in it is a stray (:func:`_read_part`). An
    unreadable part tells nothing."""
    for p in parts:
        try:
            got = _part_identity(pq.read_schema(p))
        except (pa.ArrowException, OSError):
            continue
        if not got["runs"] and runs is not None:
            got["runs"] = str(runs)
        try:
            check_identity(spec, ident, got, "", "")
        except InputError:
            continue
        return True
    return False


def _done_runs(out: Path, spec: CampaignSpec, ident: dict[str, str], runs: int | None = None,
               ours: bool = False, flags: tuple[str, str] = ("--out", "--runs")) -> dict[tuple[str, int], Outcome]:
    """The (controller, run) pairs the folder's parts hold, each with its outcome. Each part is
    checked: its identity (another campaign's is refused), readable, non-empty, its rows runs of
    this spec (:func:`_damage`), none of them held by a part read before it (the engine's own names
    first, so that a stray copy is the one set aside), and its signals' part there and whole when
    it has signals; an unusable part is set aside (:func:`_set_aside`) and its runs flown again.
    ``ours``: the folder's manifest is this campaign's; without it, the folder is this campaign's
    when one of its parts is (:func:`_folder_is_ours`). In a folder of this campaign a part of this
    spec at other runs (:func:`_other_runs`) is set aside too; in any other it is refused with what
    to pass. ``runs``: the manifest's (:func:`_read_part`)."""
    parts = sorted((out / PARTS).glob("*.parquet"), key=lambda p: (not _PART_NAME.match(p.name), p.name)) \
        if (out / PARTS).exists() else []
    ours = ours or _folder_is_ours(parts, spec, ident, runs)
    done: dict[tuple[str, int], Outcome] = {}
    owner: dict[tuple[str, int], str] = {}
    for p in parts:
        read = _read_part(p, ["controller", "run", "passed", "status"], spec, ident, out, runs, ours, flags)
        if read is None:
            continue
        t, schema = read
        why = _damage(t, spec, schema)
        if why is not None:
            _set_aside(p, why)
            continue
        keys = list(zip(t.column("controller").to_pylist(), t.column("run").to_pylist()))
        named = part_name(keys[0][0], keys[0][1], keys[-1][1])
        if _PART_NAME.match(p.name) and (p.name != named or len({c for c, _ in keys}) != 1):
            # the engine writes the runs of its name under that name: a part named for other runs
            # would be replaced when those are flown, and the runs it holds lost with it
            _set_aside(p, f"its name says other runs than it holds ({named[:-len('.parquet')]})")
            continue
        held = next((k for k in keys if k in done), None)
        if held is not None:
            _set_aside(p, f"its run {held[0]} {held[1]} is also in {owner[held]} (a run counts once)")
            continue
        meta = t.schema.metadata or {}
        if meta.get(f"{_META_PREFIX}series".encode()) == b"1":
            sp = out / SERIES / p.name
            if not sp.exists():
                _set_aside(p, f"its signals {SERIES}/{p.name} are missing")
                continue
            sig = _read_part(sp, ["controller", "run"], spec, ident, out, runs, ours, flags)
            if sig is None or sig[0].num_rows != t.num_rows:
                if p.exists():
                    _set_aside(p, f"its signals {SERIES}/{p.name} are unusable")
                continue
        done.update(zip(keys, _outcomes(t.column("passed").to_pylist(), _errors(t))))
        owner.update((k, p.name) for k in keys)
    return done


def series_table(part: Part) -> pa.Table | None:
    """The signals of the ``part``'s runs that have them: ``controller``, ``run`` and a
    ``list<double>`` column per signal (:func:`runtime.campaign.runner.series`), made from the
    part's flat arrays without a copy; None when no run has any."""
    if not part.signals:
        return None
    offsets = pa.array(part.offsets)
    cols: dict[str, pa.Array] = {"controller": pa.array([part.controller] * len(part.signal_runs), pa.string()),
                                 "run": pa.array(part.signal_runs)}
    for name, values in part.signals.items():
        cols[name] = pa.ListArray.from_arrays(offsets, pa.array(values))
    return pa.table(cols)


def part_name(controller: str, first: int, last: int) -> str:
    """The file name of a part of ``controller``'s runs ``first`` to ``last``."""
    return f"{controller}-{first:07d}-{last:07d}.parquet"


def _write_part(out: Path, part: Part, ident: dict[str, str], runs_per_controller: int | None = None) -> None:
    runs = part.runs
    name = part_name(part.controller, runs[0], runs[-1])
    sig = series_table(part)
    meta = {f"{_META_PREFIX}{k}": v for k, v in ident.items()}
    if runs_per_controller is not None:  # the campaign's: an extension recognises its parts
        meta[f"{_META_PREFIX}runs"] = str(runs_per_controller)
    meta[f"{_META_PREFIX}series"] = "1" if sig is not None else "0"
    if sig is not None:  # the signals first: a part whose table is there always has its signals
        _atomic(sig.replace_schema_metadata(meta), out / SERIES / name)
    _atomic(pa.table(part.columns).replace_schema_metadata(meta), out / PARTS / name)


def _atomic(table: pa.Table, path: Path) -> None:
    # a part is read whole, once, by assemble and the report: no dictionary pages (trying them on
    # every column of doubles was most of the write) and no column statistics
    _replace_with(path, lambda tmp: pq.write_table(table, tmp, use_dictionary=False, write_statistics=False))


def _start_context() -> Any:
    """How the local workers start: forked from Python's fork server where the platform has one, else
    spawned. The fork server is a fresh, single-threaded interpreter started once per process with
    the campaign runner imported; a worker forked from it starts without a fresh interpreter's
    imports (about 0.6 s of CPU each, a tenth of a 2,000-run campaign on 2 cores). It preloads the
    runner, not the engine: pyarrow starts a thread at import, and a process with threads is not
    safe to fork. Either way a worker imports the calling script again (:data:`GUARD_HINT`)."""
    import multiprocessing

    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = get_context("forkserver")
        ctx.set_forkserver_preload(["runtime.campaign.worker"])  # the runner, and the workers' start
        return ctx
    return get_context("spawn")


@contextmanager
def _threads_pinned() -> Iterator[None]:
    """numpy's BLAS/OpenMP pinned to one thread (:data:`THREAD_VARS`) in this process's environment
    while inside, for the processes started meanwhile; this process's values restored after."""
    saved = {v: os.environ.get(v) for v in THREAD_VARS}
    for v in THREAD_VARS:
        os.environ[v] = "1"
    try:
        yield
    finally:
        for v, old in saved.items():
            if old is None:
                os.environ.pop(v, None)
            else:
                os.environ[v] = old


def start_fork_server() -> None:
    """Start the local workers' fork server (:func:`_start_context`) now, where the platform has
    one: it imports the runner (0.24 s) while this process prepares the campaign (a fresh process
    imports the samplers' scipy.stats meanwhile, 0.7 s), instead of when the first task is
    submitted. A server already running is kept."""
    from multiprocessing import forkserver

    if _start_context().get_start_method() == "forkserver":
        with _threads_pinned():  # the server's numpy, and every worker forked from it
            forkserver.ensure_running()


@contextmanager
def _process_pool(workers: int) -> Iterator[ProcessPoolExecutor]:
    """Worker processes (:func:`_start_context`) with numpy's BLAS/OpenMP pinned to one thread. The
    variables are set for the pool's whole life (its workers, and the fork server the first pool
    starts, read them as they import numpy), and this process's values are restored after."""
    _check_main_importable()
    with _threads_pinned():
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=_start_context(), initializer=worker.start)
        try:
            yield pool
        except BrokenProcessPool as exc:
            pool.shutdown(wait=False, cancel_futures=True)
            raise WorkerStartError(f"a worker process stopped before it could fly ({exc}); {GUARD_HINT}") from None
        except BaseException:
            pool.shutdown(wait=True, cancel_futures=True)  # Ctrl-C: the running batches end, no new one starts
            raise
        else:
            pool.shutdown(wait=True)


#: The most local worker processes a campaign starts.
MAX_WORKERS = 1024
#: The Dask scheduler addresses' schemes.
SCHEDULER_SCHEMES = ("tcp://", "tls://", "inproc://")


def check_engine(workers: object, scheduler: object, prefix: str = "") -> None:
    """Where the runs fly, checked: ``workers`` None (every core) or an integer with 1 <= workers
    <= :data:`MAX_WORKERS`, ``scheduler`` None or a Dask scheduler address; raises
    :class:`InputError` naming ``{prefix}workers`` or ``{prefix}scheduler`` (the command line's
    ``--``)."""
    w, d = f"{prefix}workers", f"{prefix}scheduler"
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or not 1 <= workers <= MAX_WORKERS):
        raise InputError(f"{w} must satisfy 1 <= {w} <= {MAX_WORKERS} (an integer), got {workers!r}")
    if scheduler is not None and not (isinstance(scheduler, str) and scheduler.startswith(SCHEDULER_SCHEMES)):
        raise InputError(f"{d} must be a Dask scheduler address (tcp://HOST:PORT), got {scheduler!r}")


@contextmanager
def _dask_client(address: str) -> Iterator[Any]:
    """A client of the Dask scheduler at ``address``, closed after."""
    from distributed import Client

    try:
        client = Client(address, timeout=f"{SCHEDULER_TIMEOUT_S}s")
    except (OSError, TimeoutError) as exc:
        raise InputError(f"--scheduler {address}: cannot reach the Dask scheduler ({exc})") from None
    try:
        yield client
    finally:
        client.close()


def _interleaved(todo: list[Batch]) -> list[Batch]:
    """The batches alternating between the controllers (each controller's in run order), so that a
    sequential campaign sees every controller's evidence grow together."""
    by: dict[str, list[Batch]] = {}
    for b in todo:
        by.setdefault(b[0], []).append(b)
    out: list[Batch] = []
    for i in range(max((len(v) for v in by.values()), default=0)):
        out += [v[i] for v in by.values() if i < len(v)]
    return out


def _windowed(submit: Callable[[Any], Any], wait: Callable[[set[Any]], Any], todo: list[Any], window: int,
              skip: Callable[[str], bool], meanwhile: Callable[[Any], Any] | None = None,
              up: Callable[[], bool] | None = None, first_batch: int | None = None) -> Iterator[tuple[Any, Any]]:
    """Keep at most ``window`` batches (or tasks of them: (controller, runs)) in flight; a
    controller ``skip`` says is decided gets no new one. ``wait`` returns one finished future of
    the set.

    With ``meanwhile``, the first window is submitted from a thread: a process pool's first submit
    waits for its workers to start (the first pool of a process starts their fork server, which
    imports the runner: 0.24 s). Until ``up()`` says they have (without ``up``: until that thread
    has submitted the window), this process flies the next tasks itself with ``meanwhile``, each
    yielded with its result in place of a future; with ``first_batch``, only that many runs of a
    task at a time (the rest stays the next task), so that it stops within a batch of the
    workers being up rather than flying beside them."""
    pending = deque(todo)
    flying: dict[Any, Any] = {}
    if meanwhile is not None:
        head: list[Any] = []
        while pending and len(head) < window:
            b = pending.popleft()
            if not skip(b[0]):
                head.append(b)
        submitted = threading.Event()
        failed: list[BaseException] = []

        def start() -> None:
            try:
                for b in head:
                    flying[submit(b)] = b  # this process reads ``flying`` only after the join below
            except BaseException as exc:  # raised again in this process, below
                failed.append(exc)
            finally:
                submitted.set()

        starter = threading.Thread(target=start, name="campaign-start", daemon=True)
        starter.start()
        try:
            while pending and not (up() if up is not None else submitted.is_set()):
                b = pending.popleft()
                if skip(b[0]):
                    continue
                if first_batch is not None and len(b[1]) > first_batch:
                    pending.appendleft((b[0], b[1][first_batch:]))  # consecutive runs still: one part
                    b = (b[0], b[1][:first_batch])
                yield b, meanwhile(b)
        finally:
            starter.join()
        if failed:
            raise failed[0]
    while pending or flying:
        while pending and len(flying) < window:
            b = pending.popleft()
            if not skip(b[0]):
                flying[submit(b)] = b
        if not flying:
            break
        f = wait(set(flying))
        yield flying.pop(f), f


def _local(spec: CampaignSpec, values: np.ndarray, todo: list[Batch], workers: int, known: Designs,
           skip: Callable[[str], bool] = lambda c: False, sequential: bool = False
           ) -> Generator[tuple[Batch, Part], None, None]:
    work = tasks(todo, workers, 1 if sequential else None)
    if workers == 1:
        for b in work:
            if not skip(b[0]):
                yield b, task(spec, values[b[1]], b, known)
        return
    from concurrent.futures import FIRST_COMPLETED, wait

    def here(b: Batch) -> Part:
        return task(spec, values[b[1]], b, known)

    # while the workers start (the first pool of a process starts the fork server, or spawns fresh
    # interpreters, and they import the runner), this process, which has everything imported,
    # flies tasks itself, until the first window is submitted: a worker has started then, and this
    # process stops flying (its flights beside the workers' would oversubscribe the cores)
    with _process_pool(workers) as pool:
        for b, f in _windowed(lambda b: pool.submit(task, spec, values[b[1]], b, known),
                              lambda fs: next(iter(wait(fs, return_when=FIRST_COMPLETED).done)), work,
                              _window(workers, sequential), skip, here, first_batch=spec.batch_size):
            yield b, (f if isinstance(f, Part) else f.result())


#: A task flies up to this many consecutive batches of one controller, and its runs are one part:
#: the cost of a task apart from its flights (a part's two Parquet files, about 5 ms of the client's
#: CPU, and on Dask the scheduler's and the worker's bookkeeping, about 7 ms more) was a tenth of a
#: 20-run batch's 50-70 ms; 8 batches halve the parts of 4 (and the table's reads of them).
TASK_BATCHES = 8
#: ... and up to this many runs (one batch at least): a task's rows and signals, about 20 kB a run,
#: are held by its worker and by the client until its part is written (a 100,000-run campaign of
#: 100-run batches in tasks of 800 runs peaked at 151 MB per worker, against 105 MB with 400).
TASK_RUNS = 400
#: ... as long as this many batches per worker remain after it: the tasks shrink towards the end,
#: the last ones a batch each, so that the workers finish together.
TASKS_PER_WORKER = 2


def _window(workers: int, sequential: bool) -> int:
    """The tasks kept in flight: two per worker, so that none waits for its next; one per worker in
    a sequential campaign, whose runs in flight when a controller's verdict falls are flown past it."""
    return workers if sequential else 2 * workers


def tasks(todo: list[Batch], workers: int, most_batches: int | None = None) -> list[Batch]:
    """The tasks of ``todo`` (controller, its runs): each up to ``most_batches`` (default
    :data:`TASK_BATCHES`) batches and
    :data:`TASK_RUNS` runs of one controller that follow one another in that controller's order
    with no run between them (a resumed campaign's parts do not overlap), as many as leaves
    :data:`TASKS_PER_WORKER` batches per worker after the task's first; the tasks in the order of
    their first batches."""
    open_: dict[str, tuple[list[Batch], int]] = {}
    groups: list[list[Batch]] = []
    most = max(1, min(TASK_BATCHES if most_batches is None else most_batches,
                      TASK_RUNS // max((len(b[1]) for b in todo), default=1)))
    for k, b in enumerate(todo):
        g, per = open_.get(b[0], (None, 0))
        if g is None or len(g) == per or g[-1][1][-1] + 1 != b[1][0]:
            left = len(todo) - k - 1
            g, per = [], max(1, min(most, left // (TASKS_PER_WORKER * max(1, workers))))
            open_[b[0]] = (g, per)
            groups.append(g)
        g.append(b)
    return [(g[0][0], [i for b in g for i in b[1]]) for g in groups]


def _dask(spec: CampaignSpec, values: np.ndarray, todo: list[Batch], client: Any, known: Designs,
          skip: Callable[[str], bool] = lambda c: False, sequential: bool = False
           ) -> Generator[tuple[Batch, Part], None, None]:
    from distributed import as_completed

    threads = max(1, sum(client.nthreads().values()))
    flying: set[Any] = set()  # only the futures in flight: a held future keeps its result on a worker
    finished = as_completed(loop=client.loop)  # one iterator over every task submitted (a wait per task cost more)

    def submit(g: Batch) -> Any:
        f = client.submit(task, spec, values[g[1]], g, known, pure=False)
        flying.add(f)
        finished.add(f)
        return f

    try:
        work = tasks(todo, threads, 1 if sequential else None)
        for g, f in _windowed(submit, lambda fs: next(finished), work, _window(threads, sequential), skip):
            part = f.result()
            flying.discard(f)
            f.release()
            yield g, part
    finally:
        client.cancel(list(flying))


class Evaluator:
    """Flies any samples of a spec (not only its campaign's) in batches, on local processes or a Dask
    cluster, with one pool kept open for many calls (the worst-case search, the envelope, the tuning).

    Use as a context manager; :meth:`rows` returns the rows in the order of the samples.
    """

    def __init__(self, spec: CampaignSpec, workers: int | None = None, scheduler: str | None = None) -> None:
        stop_if_a_worker_imports_the_script()
        check_engine(workers, scheduler)
        check_spec(spec)  # the vehicle's library built here, before any worker needs it
        # every batch flies these files' content or none (runner.check_unchanged)
        self.spec = dataclasses.replace(spec, pinned=spec.digest)
        self.workers, self.scheduler = workers or os.cpu_count() or 1, scheduler
        self._stack = ExitStack()
        self._pool: ProcessPoolExecutor | None = None
        self._client: Any = None

    def __enter__(self) -> Evaluator:
        if self.scheduler:
            self._client = self._stack.enter_context(_dask_client(self.scheduler))
            self.workers = max(1, sum(self._client.nthreads().values()))  # the cluster's, for the chunking
        elif self.workers > 1:
            self._pool = self._stack.enter_context(_process_pool(self.workers))
        return self

    def __exit__(self, *exc: Any) -> bool:
        # the exception goes through the pool's context (:func:`_process_pool`), which shuts the pool
        # down after it and names a broken pool
        return bool(self._stack.__exit__(*exc))

    def rows(self, values: np.ndarray, controller: str, first_index: int = 0, seed_index: SeedIndex = None,
             spec: CampaignSpec | None = None) -> list[dict[str, Any]]:
        """The rows of the samples ``values`` (one per row), numbered from ``first_index``;
        ``seed_index``: whose random streams each flies (:data:`runtime.campaign.runner.SeedIndex`:
        its own run's, one run's for all, or one per sample). ``spec``: another spec flown on the
        same pool (default the evaluator's), already checked by the caller
        (:func:`runtime.campaign.runner.check_spec`) and on the same base scenario, e.g. the
        evaluator's spec with its dispersion box scaled (:mod:`runtime.clearance.region`)."""
        n = len(values)
        idx = list(range(first_index, first_index + n))
        if n == 0:
            return []
        seeds = seed_indices(seed_index, idx)  # a list of the wrong length refused here, before any flight
        flown = self.spec if spec is None else dataclasses.replace(spec, pinned=spec.digest)
        known = designs(flown, values[0], (controller,))
        if self._pool is None and self._client is None:
            return evaluate_task(flown, values, idx, controller, seeds, known)
        size = max(1, min(flown.batch_size, -(-n // (2 * self.workers))))  # two tasks per worker at least
        chunks = [(values[i:i + size], idx[i:i + size], seeds[i:i + size]) for i in range(0, n, size)]
        if self._client is not None:
            parts = self._client.gather([self._client.submit(evaluate_task, flown, v, i, controller,
                                                             k, known, pure=False) for v, i, k in chunks])
        else:
            assert self._pool is not None
            try:
                parts = [f.result() for f in [self._pool.submit(evaluate_task, flown, v, i, controller,
                                                                k, known) for v, i, k in chunks]]
            except BrokenProcessPool as exc:  # named here too: rows() may be called outside the with block
                raise WorkerStartError(f"a worker process stopped before it could fly ({exc}); {GUARD_HINT}") from None
        return [r for part in parts for r in part]


class Sequential:
    """The state of a sequential campaign (``--until-bound P``): per controller the runs and the
    successes so far and its verdict (:func:`runtime.campaign.statistics.sequential_verdict`)."""

    def __init__(self, spec: CampaignSpec, p: float, done: list[tuple[str, Outcome]],
                 confidence: float = CONFIDENCE) -> None:
        self.p, self.confidence = p, confidence
        self.counts = {c: [0, 0] for c in spec.controllers}
        self.errors = {c: 0 for c in spec.controllers}
        for ctrl, passed in done:
            self.add(ctrl, passed)

    def add(self, ctrl: str, passed: Outcome) -> None:
        """One run's outcome; a run that raised (None) is counted apart, not as a success or a failure."""
        if passed is None:
            self.errors[ctrl] += 1
            return
        self.counts[ctrl][0] += int(passed)
        self.counts[ctrl][1] += 1

    def verdicts(self) -> dict[str, str | None]:
        from runtime.campaign.statistics import sequential_verdict

        return {c: sequential_verdict(k, n, self.p, self.confidence) for c, (k, n) in self.counts.items()}

    def decided(self) -> bool:
        return all(v is not None for v in self.verdicts().values())


def run_campaign(spec: CampaignSpec, out: Path, workers: int | None = None, scheduler: str | None = None,
                 progress: Callable[[int, int, str], None] | None = None, until_bound: float | None = None,
                 confidence: float = CONFIDENCE, flags: tuple[str, str] = ("--out", "--runs")) -> pa.Table:
    """Fly every run of ``spec`` not yet in ``out`` and write the table; returns it.

    The folder is held for this campaign throughout (:func:`folder_lock`: another running campaign's
    folder is refused). Nothing is written into it before it is known to be this campaign's, or
    this campaign at fewer runs of an extensible sampler (the manifest's and every part's identity,
    :func:`check_identity`, :func:`_done_runs`), and the scheduler, if any, answers. A manifest that
    is unreadable or not a JSON object is named and written again from the spec (the identity lives
    in the parts). With ``until_bound`` = P the campaign stops once every controller has a verdict on
    the requirement P at one-sided ``confidence`` (:class:`Sequential`), the runs flown so far kept
    (resumable like any); each
    controller flies its tasks a batch each with at most one task per worker in flight, so it flies
    at most that many batches past the batch in which its verdict falls. A file that cannot be
    written raises :class:`CampaignWriteError` naming it, the parts written before it kept. Once
    the folder is known to be this campaign's, the temporary files a killed writer left in it are
    removed (:func:`_remove_leftovers`). ``flags``: how refusals name the folder and the runs (the
    command line's ``--out``, ``--runs``; the Python API's ``out``, ``runs``).
    """
    stop_if_a_worker_imports_the_script()
    check_engine(workers, scheduler)
    check_spec(spec)
    if until_bound is not None and not 0.0 < until_bound < 1.0:
        raise InputError(f"--until-bound must satisfy 0 < --until-bound < 1 (a success rate), got {until_bound!r}")
    spec = dataclasses.replace(spec, pinned=spec.digest)  # every batch flies these files' content or none
    lib = spec_library(spec)  # built once here (check_spec), before any worker needs it; the manifest's C
    if scheduler is None and (workers or os.cpu_count() or 1) > 1:
        _check_main_importable()
        start_fork_server()
    man = manifest(spec, lib)
    ident = identity(man)
    man_path = out / MANIFEST
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"--out {out} cannot be created: {exc.strerror}") from None
    with folder_lock(out, "campaign"), ExitStack() as stack:
        old = _read_json(man_path) if man_path.exists() else None
        if man_path.exists() and old is None:
            warnings.warn(f"{man_path}: unreadable or not a JSON object; written again from the spec",
                          RecoveredPartWarning, stacklevel=2)
        elif old is not None:
            check_identity(spec, ident, old, str(out), str(man_path), *flags)
        done_runs = _done_runs(out, spec, ident, identity_runs(old.get("runs")) if old is not None else None,
                               ours=old is not None, flags=flags)
        _remove_leftovers(out)  # the folder is this campaign's: what a killed writer left is removed
        seq = Sequential(spec, until_bound, [(c, ok) for (c, _), ok in done_runs.items()], confidence) \
            if until_bound is not None else None
        client = stack.enter_context(_dask_client(scheduler)) if scheduler else None
        try:
            (out / PARTS).mkdir(parents=True, exist_ok=True)
            (out / SERIES).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise CampaignWriteError(out / PARTS, exc) from None
        _write_json(man_path, man)
        values = samples(spec)
        todo = _interleaved(batches(spec, done_runs))
        total = spec.runs * len(spec.controllers)
        done = len(done_runs)

        def decided(ctrl: str) -> bool:  # a decided controller flies no further task
            return seq is not None and seq.verdicts()[ctrl] is not None

        known = designs(spec, values[0])
        sequential = seq is not None
        engine = _dask(spec, values, todo, client, known, decided, sequential) if client is not None else _local(
            spec, values, todo, workers or os.cpu_count() or 1, known, decided, sequential)
        stack.callback(engine.close)  # on an error: the pool shut down here, not when the generator is collected
        tally = Tally(spec, done_runs, total, decided if sequential else None, confidence)
        tally.write(out)

        def stopped() -> None:  # however the loop ends (Ctrl-C, a full disk): progress.json says so
            tally.stopped = True
            with contextlib.suppress(OSError):
                tally.write(out)

        stack.callback(stopped)
        for (ctrl, _), part in engine:
            _write_part(out, part, ident, spec.runs)
            outcomes = part_outcomes(part)
            done += len(outcomes)
            tally.add(ctrl, outcomes)
            if seq is not None:
                for ok in outcomes:
                    seq.add(ctrl, ok)
            tally.write(out)
            if progress is not None:
                progress(done, total, tally.line())
        stopped()
        return assemble(out)


class Tally:
    """A campaign's running count, for a user to read while it flies: per controller the runs and
    passes so far (resumed ones included) with the Clopper-Pearson interval of the rate at
    ``confidence`` (90 % by default; stated beside the counts), and
    apart the runs that raised (``errors``: in no rate, its n or its interval); the throughput of
    this session and the time left at it (null once the campaign has stopped, or when every
    controller still to fly is decided). Written as ``progress.json`` after every task
    (atomically), and as one line beside the progress bar."""

    def __init__(self, spec: CampaignSpec, done: dict[tuple[str, int], Outcome], total: int,
                 decided: Callable[[str], bool] | None = None, confidence: float = CONFIDENCE) -> None:
        self.confidence = confidence
        self.counts = {c: [0, 0] for c in spec.controllers}  # [passed, runs counted]
        self.errors = {c: 0 for c in spec.controllers}
        for (c, _), ok in done.items():
            self._one(c, ok)
        self.total, self.start, self.resumed = total, time.monotonic(), len(done)
        self.runs = spec.runs
        self.decided = decided or (lambda c: False)
        #: Set once the campaign flies no more: the time left is null then.
        self.stopped = False

    def _one(self, ctrl: str, ok: Outcome) -> None:
        if ok is None:
            self.errors[ctrl] += 1
        else:
            self.counts[ctrl][0] += int(ok)
            self.counts[ctrl][1] += 1

    def add(self, ctrl: str, outcomes: list[Outcome]) -> None:
        """One task's outcomes (:data:`Outcome`)."""
        for ok in outcomes:
            self._one(ctrl, ok)

    def state(self) -> dict[str, Any]:
        """The running count as strict-JSON-ready numbers (``eta_s`` None: no time left to tell)."""
        flown = sum(n for _, n in self.counts.values()) + sum(self.errors.values())
        elapsed = time.monotonic() - self.start
        rate = (flown - self.resumed) / elapsed if elapsed > 0 else 0.0
        left = sum(self.runs - n - self.errors[c] for c, (_, n) in self.counts.items() if not self.decided(c))
        eta: float | None = None
        if not self.stopped and left > 0:
            eta = left / rate if rate > 0 else math.nan
        ctrls = {}
        for c, (k, n) in self.counts.items():
            lo, hi = clopper_pearson(k, n, self.confidence) if n else (math.nan, math.nan)
            ctrls[c] = {"runs": n, "passed": k, "errors": self.errors[c], "rate": k / n if n else math.nan,
                        "clopper_pearson": [lo, hi]}
        return {"runs_done": flown, "runs_total": self.total, "elapsed_s": elapsed, "runs_per_s": rate,
                "eta_s": eta, "stopped": self.stopped, "confidence": self.confidence, "controllers": ctrls}

    def line(self) -> str:
        """The count in one line, e.g. ``neso 965/1000 (90 %: 95.4-97.4 %)``, with ``, 2 raised``
        after a controller with runs that raised."""
        parts = []
        for c, r in self.state()["controllers"].items():
            lo, hi = r["clopper_pearson"]
            parts.append(f"{c} {r['passed']}/{r['runs']}" + (f" ({self.confidence * 100:g} %: "
                                                             f"{lo * 100:.1f}-{hi * 100:.1f} %)"
                                                             if r["runs"] else "")
                         + (f", {r['errors']} raised" if r["errors"] else ""))
        return ", ".join(parts)

    def write(self, out: Path) -> None:
        """``out/progress.json``, replaced atomically."""
        _write_json(out / PROGRESS, self.state())


def _write_json(path: Path, doc: Any) -> None:
    """``doc`` as strict JSON at ``path``, replaced atomically (:func:`runtime.strict_json.write`); an
    OSError (a full disk) is :class:`CampaignWriteError` naming ``path``."""
    try:
        strict_json.write(path, doc)
    except OSError as exc:
        raise CampaignWriteError(path, exc) from None


def _read_json(path: Path) -> dict[str, Any] | None:
    """A manifest read back; None when it is not a readable JSON object."""
    try:
        doc = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    return doc if isinstance(doc, dict) else None


#: The rows of a row group of the table (about 8 MB of a campaign's columns).
ROW_GROUP_ROWS = 10_000


def assemble(out: Path) -> pa.Table:
    """Every part, sorted by controller and run, written as ``campaign.parquet``: row groups of
    :data:`ROW_GROUP_ROWS` rows, streamed, so that the parts of a large campaign are never held
    twice. The parts' names
    order them by controller and first run and their runs do not overlap (checked): their order is
    the table's; any other set of parts is concatenated and sorted in memory, and a run two parts
    hold is refused (:class:`InputError` naming them: a run counts once; a campaign run into the
    folder sets one of them aside). The table's schema metadata is the campaign's identity, from
    the folder's manifest (:func:`table_identity`)."""
    parts = sorted((out / PARTS).glob("*.parquet"))
    if not parts:
        raise InputError(f"{out}: no results yet")
    man = _read_json(out / MANIFEST) or {}
    meta = {f"{_META_PREFIX}{k}": str(man[k]) for k in (*IDENTITY_KEYS, "runs") if k in man} or None

    def write(tmp: Path) -> None:
        if not _stream_in_order(parts, tmp, meta):
            _assemble_any(parts, tmp, meta)

    _replace_with(out / TABLE, write)
    # read back on one thread: reading its row groups in parallel took 2.5 times the memory at 100,000 runs
    return pq.read_table(out / TABLE, use_threads=False, pre_buffer=False)


def table_identity(path: Path, flag: str = "--campaign") -> tuple[pa.Table, dict[str, str] | None]:
    """A campaign table (a file, or a folder's :data:`TABLE`) and the identity it carries (its schema
    metadata, written by :func:`assemble`; else the manifest beside it; None when neither gives
    one). A missing or unreadable file is refused (:class:`InputError` naming ``flag``)."""
    file = path / TABLE if path.is_dir() else path
    if not file.is_file():
        raise InputError(f"{flag} {path}: no campaign table ({TABLE}) there")
    try:
        table = pq.read_table(file)
    except (pa.ArrowException, OSError) as exc:
        raise InputError(f"{flag} {path}: {file} is not a readable Parquet table ({str(exc).splitlines()[0]})"
                         ) from None
    got = _part_identity(table.schema)
    if all(got[k] for k in IDENTITY_KEYS):
        return table, got
    man = _read_json(file.parent / MANIFEST)
    if man is not None and all(isinstance(man.get(k), str) for k in IDENTITY_KEYS):
        return table, {k: str(man.get(k, "")) for k in (*IDENTITY_KEYS, "runs")}
    return table, None


def _keys(table: pa.Table) -> tuple[np.ndarray, np.ndarray]:
    return table.column("controller").to_numpy(zero_copy_only=False), table.column("run").to_numpy()


def _in_order(ctrl: np.ndarray, runs: np.ndarray) -> bool:
    """In (controller, run) order with no run twice: each step to a greater controller, or to a greater run."""
    return bool(np.all((ctrl[1:] > ctrl[:-1]) | ((ctrl[1:] == ctrl[:-1]) & (runs[1:] > runs[:-1]))))


def _stream_in_order(parts: list[Path], tmp: Path, meta: dict[str, str] | None) -> bool:
    """The common case of :func:`assemble` in one read of each part: every part with the first's
    schema and the parts in order, each written as a row group as it is read. False (``tmp`` to be
    written again) at the first part that is not."""
    def read(p: Path) -> pa.Table:  # a file's own reader: half the time of read_table's dataset path
        return pq.ParquetFile(p).read(use_threads=False).replace_schema_metadata(None)

    first = read(parts[0])
    schema, last = first.schema, None
    group: list[pa.Table] = []
    with pq.ParquetWriter(tmp, schema if meta is None else schema.with_metadata(meta)) as writer:
        for i, p in enumerate(parts):
            t = first if i == 0 else read(p)
            if t.num_rows == 0 or not t.schema.equals(schema, check_metadata=False):
                return False
            ctrl, runs = _keys(t)
            if last is not None:
                ctrl, runs = np.concatenate(([last[0]], ctrl)), np.concatenate(([last[1]], runs))
            if not _in_order(ctrl, runs):
                return False
            last = (ctrl[-1], runs[-1])
            group.append(t)
            if sum(g.num_rows for g in group) >= ROW_GROUP_ROWS:
                writer.write_table(pa.concat_tables(group))
                group = []
        if group:
            writer.write_table(pa.concat_tables(group))
    return True


def _conform(table: pa.Table, schema: pa.Schema) -> pa.Table:
    """``table`` with the columns of ``schema`` in its order and types (null where it has none: a part
    of failed runs only has not the columns of their results)."""
    cols = [table.column(f.name) if f.name in table.column_names else pa.nulls(table.num_rows, f.type)
            for f in schema]
    return pa.Table.from_arrays(cols, names=schema.names).cast(schema)


def _assemble_any(parts: list[Path], tmp: Path, meta: dict[str, str] | None) -> None:
    """:func:`assemble` for parts of differing schemas (unified, a column missing from a part is
    null there) or out of order (sorted in memory); a run two parts hold is refused."""
    schema = pa.unify_schemas([pq.read_schema(p).remove_metadata() for p in parts], promote_options="permissive")
    keys = [_keys(pq.read_table(p, columns=["controller", "run"])) for p in parts]
    ctrl, runs = np.concatenate([k[0] for k in keys]), np.concatenate([k[1] for k in keys])
    if _in_order(ctrl, runs):
        with pq.ParquetWriter(tmp, schema if meta is None else schema.with_metadata(meta)) as writer:
            for p in parts:
                writer.write_table(_conform(pq.read_table(p), schema))
        return
    owner = np.repeat(np.arange(len(parts)), [len(k[1]) for k in keys])
    order = np.lexsort((runs, ctrl))
    same = np.flatnonzero((ctrl[order][1:] == ctrl[order][:-1]) & (runs[order][1:] == runs[order][:-1]))
    if len(same):
        i, j = order[same[0]], order[same[0] + 1]
        raise InputError(f"{parts[owner[i]]} and {parts[owner[j]]} both hold run {ctrl[i]} {runs[i]}: a run counts "
                         "once; run the campaign into the folder again, which sets the part that repeats runs aside")
    table = pa.concat_tables([pq.read_table(p) for p in parts], promote_options="permissive")
    pq.write_table(table.sort_by([("controller", "ascending"), ("run", "ascending")]).replace_schema_metadata(meta),
                   tmp)
    del table
