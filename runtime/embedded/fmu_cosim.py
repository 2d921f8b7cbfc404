"""fmpy as the co-simulation master of the two FMUs (:mod:`runtime.embedded.fmu_build`).

:class:`Slave` is one FMU instance through fmpy's ``FMU2Slave`` with its variables by name;
:func:`co_simulate` closes the loop of the controller FMU and the plant FMU over a scenario the way
the C software-in-the-loop run does (``runtime/embedded/c/sil.c``): at each period start t_k the
controller samples the plant's state and its step gives the deflection δ_k, which the plant holds
over [t_k, t_k + T] (Gauss-Seidel: the controller steps before the plant). :func:`replay_golden` feeds
the golden vectors' inputs (``generated/golden_nominal.txt``) through the controller FMU and
compares its deflections and status with theirs. Needs the ``fmu`` extra (fmpy).
"""

from __future__ import annotations

import ctypes
import tempfile
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
import numpy.typing as npt

from model import controller_params as cp
from model import interface
from model.layout import DEFLECTION, DISTURBANCE, PLANT_PARAM, STATE
from runtime.sim.scenario import Scenario

Array = npt.NDArray[np.float64]

#: The controller FMU's inputs in the order of ``HGV_IN_*`` (attitude, rates, flight, command).
CONTROLLER_INPUTS = tuple(name for name, _, _ in interface.INPUTS)
#: Its Integer status outputs.
STATUS = ("status.code", "status.param_code", "status.input_mask", "status.consecutive_faults")


@dataclass
class Log:
    """The callbacks an importer gives an FMU, recording: the messages the FMU logged (status,
    category, message; fmpy's logger proxy expands the printf-style message the FMU passes) and its
    calls of allocateMemory and freeMemory (each allocation's byte count, the number of frees)."""

    messages: list[tuple[int, str, str]] = field(default_factory=list)
    allocations: list[int] = field(default_factory=list)
    frees: int = 0
    callbacks: Any = None

    def __post_init__(self) -> None:
        from fmpy.fmi2 import (
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
        )
        from fmpy.logging import addLoggerProxy

        libc = ctypes.CDLL(None)
        libc.calloc.restype, libc.calloc.argtypes = ctypes.c_void_p, [ctypes.c_size_t, ctypes.c_size_t]
        libc.free.argtypes = [ctypes.c_void_p]
        self._libc = libc

        def allocate(nobj: int, size: int) -> int | None:
            self.allocations.append(int(nobj) * int(size))
            return libc.calloc(nobj, size)

        def free(obj: int | None) -> None:
            self.frees += 1
            libc.free(obj)

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(self._log)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(allocate)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(ctypes.byref(cb))
        self.callbacks = cb

    def _log(self, env: object, name: bytes, status: int, category: bytes, message: bytes) -> None:
        self.messages.append((int(status), category.decode(), message.decode()))

    def text(self) -> str:
        """Every message, one per line."""
        return "\n".join(m for _, _, m in self.messages)


class Slave:
    """One co-simulation instance of an extracted FMU, its variables by name.

    ``unzipped`` is the FMU extracted (:func:`extract`); several instances may share it (they share
    the loaded library, never its state). ``log``: collect the FMU's messages (else fmpy prints them);
    ``logging_on``: its debug logging (errors are logged either way).
    """

    def __init__(self, unzipped: Path, instance_name: str, log: Log | None = None, logging_on: bool = False) -> None:
        from fmpy import read_model_description
        from fmpy.fmi2 import FMU2Slave

        md = read_model_description(str(unzipped))
        self.model_description = md
        self.vr: dict[str, int] = {v.name: v.valueReference for v in md.modelVariables}
        self.log = log
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(unzipped),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=instance_name)
        self.fmu.instantiate(callbacks=None if log is None else log.callbacks, loggingOn=logging_on)

    def refs(self, names: Sequence[str]) -> list[int]:
        """The value references of ``names``."""
        return [self.vr[n] for n in names]

    def set(self, names: Sequence[str], values: Sequence[float] | Array) -> None:
        """fmi2SetReal of ``names``."""
        self.fmu.setReal(self.refs(names), [float(v) for v in values])

    def get(self, names: Sequence[str]) -> Array:
        """fmi2GetReal of ``names``."""
        return np.array(self.fmu.getReal(self.refs(names)))

    def get_int(self, names: Sequence[str]) -> list[int]:
        """fmi2GetInteger of ``names``."""
        return list(self.fmu.getInteger(self.refs(names)))

    def get_bool(self, names: Sequence[str]) -> list[bool]:
        """fmi2GetBoolean of ``names``."""
        return [bool(b) for b in self.fmu.getBoolean(self.refs(names))]

    def start(self, values: dict[str, float] | None = None, inputs: dict[str, float] | None = None) -> None:
        """Set up (start time 0), set the parameters ``values`` and the inputs ``inputs``, and
        initialise (fmi2EnterInitializationMode, fmi2ExitInitializationMode)."""
        self.fmu.setupExperiment(startTime=0.0)
        for group in (values or {}, inputs or {}):
            if group:
                self.set(list(group), list(group.values()))
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def close(self) -> None:
        """fmi2FreeInstance (and the library's handle)."""
        self.fmu.freeInstance()

    def __enter__(self) -> Slave:
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        self.close()


def extract(fmu: Path, into: Path) -> Path:
    """Unzip ``fmu`` into the folder ``into`` (created); returns it."""
    into.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(fmu) as z:
        z.extractall(into)
    return into


def controller_parameters(params: Array) -> dict[str, float]:
    """The controller FMU's parameter names → the values of the flat table ``params`` (HGV_CP_*)."""
    out = {}
    for e in cp.TABLE:
        for k in range(e.size):
            out[f"controller_params.{e.key}" + (f"[{k}]" if e.size > 1 else "")] = float(params[cp.OFFSET[e.name] + k])
    return out


def plant_parameters(sc: Scenario) -> dict[str, float]:
    """The plant FMU's parameters for ``sc``: its plant parameters, initial state, max_step = T."""
    out = {f"plant.{n}": float(v) for n, v in zip(PLANT_PARAM, sc.plant_params)}
    out.update({f"x0.{n}": float(v) for n, v in zip(STATE, sc.x0)})
    out["max_step"] = sc.period / interface.PLANT_SUBSTEPS
    return out


@dataclass
class CoSimulation:
    """A closed-loop co-simulation, one row per period start t_k = k·T."""

    t: Array  # [s]
    x: Array  # (N, 12) the plant's state at t_k (model.layout.STATE)
    delta: Array  # (N, 3) the controller's deflections from its step at t_k [rad]
    status: npt.NDArray[np.int64]  # (N,) the wrapper's status code of that step


def co_simulate(controller_dir: Path, plant_dir: Path, sc: Scenario, steps: int | None = None,
                log: Log | None = None) -> CoSimulation:
    """Fly ``sc`` with the controller FMU against the plant FMU (both extracted): its parameter
    table, plant parameters, initial state, commands and disturbance moments, ``steps`` periods
    (default: all). The controller steps first at each period (see the module's docstring)."""
    if sc.plant_ramps or sc.loop_params.any() or sc.noise_sigma.any():
        raise ValueError(f"scenario {sc.name}: the FMU loop is the ideal loop of fixed plant parameters "
                         "(no ramps, actuators, sensor noise or biases)")
    n = sc.steps if steps is None else steps
    T = sc.period
    cmds, mds = sc.commands(), sc.disturbances()
    x = np.empty((n, len(STATE)))
    delta = np.empty((n, 3))
    status = np.empty(n, dtype=np.int64)
    with Slave(controller_dir, "controller", log) as ctrl, Slave(plant_dir, "plant", log) as plant:
        plant.start(plant_parameters(sc))
        xk = plant.get(STATE)
        ctrl.start(controller_parameters(sc.params),
                   dict(zip(CONTROLLER_INPUTS, [*xk[6:12], xk[0], xk[1], *cmds[:, 0]])))
        c_in, c_out, c_status = ctrl.refs(CONTROLLER_INPUTS), ctrl.refs(DEFLECTION), ctrl.refs(STATUS[:1])
        p_in, p_out = plant.refs([*DEFLECTION, *DISTURBANCE]), plant.refs(STATE)
        for k in range(n):
            t = k * T
            x[k] = xk
            ctrl.fmu.setReal(c_in, [*xk[6:12], xk[0], xk[1], *cmds[:, k]])
            ctrl.fmu.doStep(t, T)
            dk = ctrl.fmu.getReal(c_out)
            delta[k] = dk
            status[k] = ctrl.fmu.getInteger(c_status)[0]
            plant.fmu.setReal(p_in, [*dk, *mds[:, k]])
            plant.fmu.doStep(t, T)
            xk = np.array(plant.fmu.getReal(p_out))
    return CoSimulation(np.arange(n, dtype=np.float64) * T, x, delta, status)


@dataclass
class Golden:
    """The golden vectors (``generated/golden_nominal.txt``): the parameter table, the initial
    measurement, per step the controller's inputs [attitude, rates, flight, command], its deflections
    and status."""

    param: Array
    attitude0: Array
    rates0: Array
    inputs: Array  # (N, 11)
    delta: Array  # (N, 3)
    status: npt.NDArray[np.int64]


def read_golden(path: Path) -> Golden:
    """Parse a golden file (its layout: ``runtime/embedded/c/golden_replay.c``)."""
    text = path.read_text()
    if not text.startswith("# hgv golden "):
        raise ValueError(f"{path} is not a golden file")
    v = np.array([float(t) for t in text.split("\n", 1)[1].split()])
    n = int(v[0])
    o = 1
    param = v[o:o + cp.NPARAM]
    o += cp.NPARAM
    a0, w0 = v[o:o + 3], v[o + 3:o + 6]
    o += 6
    rows = v[o:o + 15 * n].reshape(n, 15)
    return Golden(param, a0, w0, rows[:, :11], rows[:, 11:14], rows[:, 14].astype(np.int64))


@dataclass
class Replay:
    """The golden vectors through the controller FMU."""

    steps: int
    delta: Array  # (N, 3) the FMU's deflections
    status: npt.NDArray[np.int64]  # (N,) its status codes


def replay_golden(controller_dir: Path, golden: Golden) -> Replay:
    """Feed ``golden``'s inputs through a controller FMU instance initialised with its parameter
    table and initial measurement; returns the FMU's deflections and status codes, step by step."""
    n = golden.inputs.shape[0]
    delta = np.empty((n, 3))
    status = np.empty(n, dtype=np.int64)
    with Slave(controller_dir, "golden") as ctrl:
        first = [*golden.attitude0, *golden.rates0, *golden.inputs[0, 6:]]
        ctrl.start(controller_parameters(golden.param), dict(zip(CONTROLLER_INPUTS, first)))
        c_in, c_out, c_status = ctrl.refs(CONTROLLER_INPUTS), ctrl.refs(DEFLECTION), ctrl.refs(STATUS[:1])
        T = float(golden.param[cp.OFFSET["period"]])
        for k in range(n):
            ctrl.fmu.setReal(c_in, list(golden.inputs[k]))
            ctrl.fmu.doStep(k * T, T)
            delta[k] = ctrl.fmu.getReal(c_out)
            status[k] = ctrl.fmu.getInteger(c_status)[0]
    return Replay(n, delta, status)


def extracted(fmus: dict[str, Path]) -> tuple[tempfile.TemporaryDirectory[str], dict[str, Path]]:
    """Both FMUs extracted into one temporary folder: the folder's handle (keep it while the FMUs are
    in use) and model identifier → extracted folder."""
    tmp = tempfile.TemporaryDirectory(prefix="hgv_fmus_")
    return tmp, {m: extract(p, Path(tmp.name) / m) for m, p in fmus.items()}
