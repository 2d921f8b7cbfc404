"""What the API's functions share: the argument types (``SpecLike``, ``ScenarioName``), the checks of
``overrides``, of a campaign spec and of the figures' format and resolution, the output folder (given or
temporary) and a typed result from a command's JSON document."""

from __future__ import annotations

import copy
import dataclasses
import shutil
import tempfile
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from runtime import figure_format as ff
from runtime import result_folders, validation
from runtime.campaign.spec import CampaignSpec
from runtime.errors import InputError, RunsRaisedWarning
from runtime.sim import scenario as scn

#: A campaign spec: a shipped spec's name, a spec file, or a :class:`runtime.campaign.spec.CampaignSpec`.
SpecLike = str | Path | CampaignSpec
#: A scenario: a shipped scenario's name or a scenario file.
ScenarioName = str | Path

T = TypeVar("T")


def _typed(cls: type[T], d: Mapping[str, Any], **given: Any) -> T:
    """A ``cls`` (a dataclass) from the JSON document ``d``: each field from ``given`` or a copy of the
    key of its name (a field with a default may be missing from ``d``), so that changing a field's
    list or dict leaves the document (a result's ``raw``, ``summary``) as it was written."""
    kw: dict[str, Any] = {}
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        if f.name in given:
            kw[f.name] = given[f.name]
        elif f.name in d:
            kw[f.name] = copy.deepcopy(d[f.name])
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise KeyError(f"{cls.__name__}: the result has no {f.name!r}")
    return cls(**kw)


def _plain(value: Any) -> Any:
    """An argument with numpy's numbers as Python's (``np.float32(0.9)`` the float it holds,
    ``np.int64(2)`` the int 2, ``np.bool_`` a bool), inside lists, tuples and mappings too, and an array
    as a list, so that every check takes a number as a number whatever made it; anything else (a
    generator, a string, a Scenario) as it is, for its check to judge."""
    if isinstance(value, np.generic) or (isinstance(value, np.ndarray) and value.ndim == 0):
        return value.item()
    if isinstance(value, np.ndarray):
        return [_plain(v) for v in value]
    if isinstance(value, (list, tuple)):
        return type(value)(_plain(v) for v in value) if type(value) in (list, tuple) else value
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    return value


def _numbers(*values: Any) -> Any:
    """The arguments ``values``, each :func:`_plain` (one value: itself, several: a tuple)."""
    out = tuple(_plain(v) for v in values)
    return out[0] if len(out) == 1 else out


def _overrides(overrides: object) -> dict[str, Any]:
    """``overrides`` as a dict of scenario keys to values; InputError naming it when it is not a mapping
    or a key is not of a key's form (:func:`runtime.sim.document.parse_key`)."""
    from runtime.sim import document

    if overrides is None:
        return {}
    if not isinstance(overrides, Mapping):
        raise InputError(f"overrides must be a mapping of scenario keys to values, e.g. {{\"duration_s\": 10.0}}, "
                         f"got {overrides!r}")
    for key in overrides:
        document.parse_key(key, "overrides key")
    return dict(overrides)


def _spec(spec: object, runs: int | None, scenario: str | Path | None = None, overrides: object = None,
          seed: int | None = None) -> CampaignSpec:
    """The spec (a name, a file or a checked :class:`CampaignSpec`) on another base ``scenario``, with
    ``overrides`` changing it and another root ``seed``, each refused by its argument's name."""
    from runtime.campaign import runner
    from runtime.campaign import spec as cs

    if isinstance(spec, cs.CampaignSpec):  # a dataclass: what the caller changed in it meets a file's rules
        spec = cs.check(spec)
        runner.check_spec(spec)
    else:
        spec = runner.load(spec)  # type: ignore[arg-type]  # refused by name when it is no name or path
    if scenario is not None:
        if isinstance(scenario, scn.Scenario):  # its repr is kilobytes of arrays: name it
            raise InputError(f"scenario must be a shipped scenario's name or a file's path, got the Scenario object "
                             f"{scenario.name!r}: give its name or file, and its changes as overrides")
        scenario = validation.name_or_path("scenario", scenario)
        scn.load(scenario)  # refused by name when it cannot be loaded
        spec = dataclasses.replace(spec, scenario=str(scenario))
    if overrides is not None:
        spec = cs.with_overrides(spec, _overrides(overrides), "overrides")
    spec = cs.with_seed(spec, seed, "seed")
    given = [n for n, v in (("scenario", scenario), ("overrides", overrides), ("seed", seed)) if v is not None]
    if given:
        try:
            runner.check_spec(spec)
        except InputError as exc:  # the spec's own check says "the spec's [set]": say what the caller gave
            raise type(exc)(f"{' and '.join(given)} refused: {exc}") from None
    out = cs.with_runs(spec, runs, "runs")
    assert isinstance(out, cs.CampaignSpec)
    return out


def _figures(figure_format: object, dpi: object) -> ff.FigureFormat:
    """The figures' format and resolution (``figure_format``: "png", "svg" or "pdf"; ``dpi``: None,
    each figure's own, or an integer 1 to 1200) checked, InputError naming ``figure_format`` or
    ``dpi``: the function writes its figures inside :func:`runtime.figure_format.writing_as` it."""
    return ff.check(figure_format, _plain(dpi), validation.ARGUMENTS)


def _say_errors(summary: dict[str, Any]) -> None:
    """A :class:`runtime.errors.RunsRaisedWarning` per controller whose runs raised (the command
    line's exit status 1)."""
    import warnings

    from runtime.campaign import report

    for line in report.raised_lines(summary, "summary['controllers'][{ctrl!r}]['error_runs'] lists them"):
        warnings.warn(line, RunsRaisedWarning, stacklevel=3)


@contextmanager
def _folder(out: str | Path | None, command: str) -> Iterator[Path]:
    """``out`` checked (:func:`runtime.validation.output_dir`: created where missing, and removed
    again while empty if the call is refused; refused when it holds another command's results,
    :func:`runtime.result_folders.check`), or a temporary folder removed after the call;
    ``command``: the command line's command the call is."""
    with _given_folder(out, "out", command) as given:
        if given is not None:
            yield given
            return
    tmp = Path(tempfile.mkdtemp(prefix="hgv-"))
    try:
        yield tmp
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


@contextmanager
def _given_folder(out: str | Path | None, name: str, command: str) -> Iterator[Path | None]:
    """``out`` checked as :func:`_folder` checks it (the argument called ``name``), or None when
    none was given (a call that then writes nothing); once the call has written into it, the
    folder names ``command`` as its writer (:mod:`runtime.result_folders`)."""
    if out is not None:
        from runtime.campaign.engine import stop_if_a_worker_imports_the_script

        # a worker re-running a script without a main guard ends here, before it takes the folder
        # its parent holds; the parent then says to add the guard (WorkerStartError)
        stop_if_a_worker_imports_the_script()
        result_folders.check(name, out, command)
        created = validation.missing_folders(out)
        path = validation.output_dir(name, out)
        try:
            claimed = result_folders.claim(name, path, command)
        except InputError:
            validation.remove_if_empty(created)
            raise
        try:
            with result_folders.folder_lock(path, command):  # no second writer while the call writes
                yield path
        except BaseException:  # a refusal (one mid-run too), Ctrl-C, a full disk: what was written is this command's
            result_folders.release(claimed)
            validation.remove_if_empty(created)
            raise
        result_folders.release(claimed)
        return
    yield None


def _kept(path: str | None, out: str | Path | None) -> Path | None:
    """A file of the result: its path when ``out`` was given, None when it was in a temporary folder."""
    return Path(path) if out is not None and path is not None else None
