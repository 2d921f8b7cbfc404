"""The one validation layer: every entry point (scenario files, CLI flags, NESO design arguments,
simulations) checks user-supplied values here; each failure names the value and the condition."""

from __future__ import annotations

import math
import os
import reprlib
from pathlib import Path

import casadi as ca
import numpy as np
import numpy.typing as npt

from model import controller_params as cp
from model import interface
from model.layout import NP, NX, PLANT_PARAM, PLANT_PARAM_RANGE, STATE, STATE_UNITS
from runtime.errors import InputError

#: The top of the atmosphere model (US76) [m, geometric]: the highest altitude the plant accepts.
Z_TOP = interface.Z_TOP



#: How a setting shared by a command and its Python function is named in their messages: the command
#: line's flag (the default of every such function) ...
FLAGS = {"trials": "--trials", "controller": "--controller", "campaign": "--campaign", "runs": "--runs",
         "altitude": "--altitude", "speed": "--speed", "parameters": "--parameters", "scenarios": "--scenario",
         "candidates": "--candidates", "budget": "--budget", "per_level": "--per-level", "p0": "--p0",
         "repeats": "--repeats", "requirement": "--requirement", "confidence": "--confidence",
         "until_bound": "--until-bound", "durations": "--durations", "start": "--start", "params": "--param",
         "out": "--out", "overrides": "--set", "scenario": "--scenario", "beta1": "--beta1", "beta2": "--beta2",
         "dv": "--dv", "a": "--a", "delta": "--delta", "r0": "--r0", "paper": "--paper", "periods": "--period",
         "vehicle": "--vehicle", "backend": "--backend", "start_state": "--start", "initial": "--set",
         "deflections": "--deflection", "about_trim": "--about-trim", "disturbance": "--disturbance",
         "duration": "--duration", "dt": "--dt", "substeps": "--substeps", "figure_format": "--format",
         "dpi": "--dpi", "fixed_noise": "--fixed-noise", "period": "--period", "noise": "--noise",
         "invariant": "--invariant", "largest_period": "--no-largest-period"}
#: ... or the Python API's argument (:mod:`runtime.api`).
ARGUMENTS = {**{k: k for k in FLAGS}, "campaign": "campaign_dir", "start_state": "start"}


def count(name: str, value: object, lo: int, hi: int, what: str = "") -> int:
    """An integer (not a bool, not a float) with lo <= value <= hi; InputError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not lo <= int(value) <= hi:
        raise InputError(f"{name} must satisfy {lo} <= {name} <= {hi} (an integer{what}), got {value!r}")
    return int(value)


def finite(name: str, value: float) -> float:
    """A finite number (a real number: not a bool, not a string, not None)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{name} must be a number, got {reprlib.repr(value)}")
    v = float(value)
    if not math.isfinite(v):
        raise InputError(f"{name} must be finite, got {v}")
    return v


def positive(name: str, value: float) -> float:
    """A finite number > 0."""
    v = finite(name, value)
    if v <= 0.0:
        raise InputError(f"{name} must be > 0, got {v}")
    return v


def altitude(name: str, value: float) -> float:
    """An altitude inside the US76 model: 0 ≤ z ≤ Z_TOP (geometric)."""
    v = finite(name, value)
    if not 0.0 <= v <= Z_TOP:
        raise InputError(f"{name} = {v} m is outside the atmosphere model (US76): it must satisfy "
                         f"0 <= {name} <= {Z_TOP:.2f} m (geopotential 84852 m)")
    return v


def state(x: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """A plant state of :data:`model.layout.STATE` that the equations can start from."""
    arr = np.asarray(x, dtype=np.float64).reshape(-1)
    if arr.size != NX:
        raise InputError(f"state must have {NX} entries {list(STATE)}, got {arr.size}")
    broken = state_violations(arr)  # the same conditions the plant step's ok checks
    if broken:
        raise InputError(f"the initial state is outside the plant model: {broken[0]}")
    return arr


#: The most samples one run may hold (a 30 s run at 0.02 s has 1,500; this is 4,000 s at 0.02 s,
#: about 120 MB of closed-loop telemetry): refused before anything is allocated.
MAX_SAMPLES = 200_000
#: The most integration sub-steps per sample (an open-loop run's ``substeps``).
MAX_SUBSTEPS = 1_000


def sample_count(name: str, duration: float, step_name: str, step: float) -> int:
    """The number of samples of ``step`` [s] in ``duration`` [s]: a positive whole number, at most
    :data:`MAX_SAMPLES`; the message names ``name`` (the duration) and the violated condition."""
    d, h = positive(name, duration), positive(step_name, step)
    ratio = d / h
    if not ratio <= MAX_SAMPLES + 0.5:  # also catches an overflow to inf
        raise InputError(f"{name} = {d:g} s holds {ratio:.4g} samples of {step_name} = {h:g} s; at most "
                         f"{MAX_SAMPLES} samples per run are allowed (a shorter run or a longer step)")
    n = int(round(ratio))
    if n < 1 or abs(n * h - d) > 1e-9 * max(d, 1.0):
        raise InputError(f"{name} = {d:g} s must be a positive whole multiple of {step_name} = {h:g} s")
    return n


def substep_count(name: str, value: object) -> int:
    """An integer number of sub-steps, 1 ≤ n ≤ :data:`MAX_SUBSTEPS`."""
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= MAX_SUBSTEPS:
        raise InputError(f"{name} must be an integer with 1 <= {name} <= {MAX_SUBSTEPS}, got {value!r}")
    return value


def name_or_path(kind: str, value: object, error: type[Exception] = InputError) -> str | Path:
    """``value`` (a path as a :class:`~pathlib.Path`) where it can name a shipped ``kind`` or a file
    (a non-empty string or a path); else raises ``error`` saying what it is."""
    if not isinstance(value, (str, os.PathLike)) or not os.fspath(value):
        raise error(f"{kind} must be a shipped name or a file path (a non-empty string or a path), got "
                    f"{type(value).__name__} {reprlib.repr(value)}")
    return value if isinstance(value, str) else Path(value)


def given_path(name: str, value: object, what: str) -> Path:
    """``value`` as a path to read ``what`` from (a non-empty string or a path); InputError naming ``name``."""
    if not isinstance(value, (str, os.PathLike)) or not os.fspath(value).strip():
        raise InputError(f"{name} must be {what}'s path (a non-empty string or a path), got "
                         f"{type(value).__name__} {reprlib.repr(value)}")
    return Path(os.fspath(value))


def output_dir(name: str, value: str | os.PathLike[str]) -> Path:
    """A folder results can be written into, checked before any run: not empty, not an existing file,
    not under a file, and writable (created when missing)."""
    if not isinstance(value, (str, os.PathLike)):
        raise InputError(f"{name} must be a folder's path (a string or a path), got {value!r}")
    text = os.fspath(value)
    if not text.strip():
        raise InputError(f"{name} must name a folder, got an empty path")
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise InputError(f"{name} '{path}' is an existing file, not a folder")
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise InputError(f"{name} '{path}' lies under '{parent}', which is a file, not a folder")
            break
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{name} '{path}' cannot be created: {exc.strerror}") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise InputError(f"{name} '{path}' is not writable")
    return path


def missing_folders(value: object) -> list[Path]:
    """The folders of the path ``value`` that do not exist yet, deepest first (what writing into it
    may create; none for what is not a non-empty path)."""
    if not isinstance(value, (str, os.PathLike)) or not os.fspath(value).strip():
        return []
    out: list[Path] = []
    p = Path(os.fspath(value)).absolute()
    while not p.exists() and p != p.parent:
        out.append(p)
        p = p.parent
    return out


def remove_if_empty(folders: list[Path]) -> None:
    """Remove the folders a refused call created and left empty (never one that holds anything)."""
    for p in folders:
        try:
            p.rmdir()
        except OSError:
            pass


def controller_input_violations(values: npt.ArrayLike, labels: list[str], in_degrees: list[bool]) -> list[str]:
    """Every value outside its range in :data:`model.interface.INPUTS` (attitude, rates, flight
    condition, command, in that order; the table the flight-software wrapper's generated input and
    init checks are made from), each named by its label (``in_degrees``: shown in degrees)."""
    arr = np.asarray(values, dtype=np.float64).reshape(-1)
    out = []
    for (name, lo, hi), v, label, deg in zip(interface.INPUTS, arr, labels, in_degrees):
        if not lo <= v <= hi:  # false for NaN too
            f = math.degrees if deg else float
            out.append(f"{label} = {f(v):.6g} must satisfy {f(lo):.6g} <= {label} <= {f(hi):.6g} (the controller's "
                       f"input range of {name})")
    return out


def neso_value(name: str, value: object) -> float:
    """An observer gain, a disturbance-rate bound or a linear-zone width: finite, > 0 and at most the
    parameter table's bound of every NESO entry (:data:`model.controller_params.NESO_MAX`), so that
    Theorem 1's arithmetic (β1², β2·dv, ...) cannot overflow."""
    v = finite_positive(name, value)
    if v > cp.NESO_MAX:
        raise InputError(f"{name} = {v:g} must satisfy 0 < {name} <= {cp.NESO_MAX:g}")
    return v


def state_violations(x: npt.ArrayLike) -> list[str]:
    """Every condition of the plant model (:data:`model.interface.STATE_LIMITS`, finiteness) that the
    state ``x`` breaks, each named with the offending value; empty when the model holds there."""
    arr = np.asarray(x, dtype=np.float64).reshape(-1)
    out = [f"state {STATE[i]} is not finite ({arr[i]})" for i in range(NX) if not math.isfinite(arr[i])]
    for label, i, lo, hi, closed in interface.STATE_LIMITS:
        v = float(arr[i])
        if math.isfinite(v) and not (lo <= v <= hi if closed else lo < v < hi):
            shown = f"{math.degrees(v):.6g} deg" if STATE_UNITS[i] == "rad" else f"{v:.6g} {STATE_UNITS[i]}"
            out.append(f"{label} does not hold: {STATE[i]} = {shown}")
    return out


def step_failure(x: npt.ArrayLike, x_next: npt.ArrayLike, h: float) -> str:
    """Why a plant step of ``h`` [s] from ``x`` left the model, given its end state ``x_next``: the
    conditions ``x_next`` breaks (:func:`state_violations`), with the altitude named when a NaN end
    state started within reach (|V|·h) of a boundary of the atmosphere model (an RK4 stage there is
    undefined and makes the whole step NaN)."""
    x0, x1 = np.asarray(x, dtype=np.float64).reshape(-1), np.asarray(x_next, dtype=np.float64).reshape(-1)
    broken = state_violations(x1)
    reach = abs(float(x0[1])) * h
    atmosphere = (f"altitude left the atmosphere model (0 <= H <= {Z_TOP:.0f} m) within the step "
                  f"(H = {x0[0]:.6g} m at its start)")
    if not np.isfinite(x1).all() and (x0[0] < reach or x0[0] > Z_TOP - reach):
        return atmosphere
    if not broken:  # every condition holds at the end: a stage between left the atmosphere
        return atmosphere
    return "; ".join(broken)


def plant_params(p: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Plant parameters inside :data:`model.layout.PLANT_PARAM_RANGE`."""
    arr = np.asarray(p, dtype=np.float64).reshape(-1)
    if arr.size != NP:
        raise InputError(f"plant parameters must have {NP} entries {list(PLANT_PARAM)}, got {arr.size}")
    for name, v, (lo, hi) in zip(PLANT_PARAM, arr, PLANT_PARAM_RANGE):
        in_range(f"plant parameter {name}", v, lo, hi, symbol=name)
    return arr


def vector(name: str, values: npt.ArrayLike, n: int) -> npt.NDArray[np.float64]:
    """A finite vector of length n (of numbers: not a string)."""
    try:
        if isinstance(values, (str, bytes)):
            raise ValueError
        arr = np.asarray(values, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be {n} numbers, got {reprlib.repr(values)}") from None
    if arr.size != n:
        raise InputError(f"{name} must have {n} entries, got {arr.size}")
    for i, v in enumerate(arr):
        finite(f"{name}[{i}]", v)
    return arr


def finite_positive(name: str, value: object) -> float:
    """A finite number > 0 (a real number, not a bool or a string)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise InputError(f"{name} must be a finite number > 0, got {value!r}")
    return float(value)


def open_unit(name: str, value: object) -> float:
    """A number strictly between 0 and 1."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 < float(value) < 1.0:
        raise InputError(f"{name} must satisfy 0 < {name.lstrip('-')} < 1, got {value!r}")
    return float(value)


def in_range(name: str, value: float, lo: float, hi: float, unit: str = "", symbol: str | None = None) -> float:
    """A finite number inside the closed range [lo, hi]; ``symbol`` names it in the inequality."""
    v = finite(name, value)
    if not lo <= v <= hi:
        sym = symbol or name
        raise InputError(f"{name} = {v} must satisfy {lo} <= {sym} <= {hi}{f' [{unit}]' if unit else ''}")
    return v


_PARAM_CHECK: ca.Function | None = None
#: Violations already found, by parameter vector: a campaign's runs mostly share one (CasADi's
#: evaluation of the check costs about 50 µs of every run's parsing).
_VIOLATIONS: dict[bytes, tuple[str, ...]] = {}


def _quoted(c: cp.Condition, arr: npt.NDArray[np.float64]) -> str:
    """The value a violated condition's message quotes: the entry as the vector holds it, or the
    bounded quantity (a sub-step's |h·λ|) to six digits."""
    return str(arr[c.index]) if c.quantity is None else f"{float(c.value(ca.DM(arr))):.6g}"


def controller_param_violations(p: npt.ArrayLike) -> list[str]:
    """Every violated condition of a controller parameter vector, each naming the parameter (empty: valid).

    Evaluated with the same symbolic conditions as the generated ``hgv_param_check``.
    """
    global _PARAM_CHECK
    arr = np.asarray(p, dtype=np.float64).reshape(-1)
    if arr.size != cp.NPARAM:
        return [f"controller parameter vector must have {cp.NPARAM} entries, got {arr.size}"]
    key = arr.tobytes()
    if key not in _VIOLATIONS:
        if _PARAM_CHECK is None:
            _PARAM_CHECK = interface.param_check_function()
        met = np.asarray(_PARAM_CHECK(ca.DM(arr))[1], dtype=np.float64).ravel()
        if len(_VIOLATIONS) >= 256:
            _VIOLATIONS.clear()
        _VIOLATIONS[key] = tuple(f"{c.label} = {_quoted(c, arr)} must satisfy {c.text}"
                                 for c, ok in zip(cp.CONDITIONS, met) if ok < 0.5)
    return list(_VIOLATIONS[key])
