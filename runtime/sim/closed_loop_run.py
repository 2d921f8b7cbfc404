"""Closed-loop runs of a scenario, three ways that must agree.

* ``run``: the generated whole-run function (``hgv_closed_loop_run``), ``RUN_STEPS``
  periods per C call (one call for the nominal 30 s);
* ``step``: the generated closed-loop step called once per period through ctypes;
* ``casadi``: CasADi's own evaluation of the same closed-loop step, once per period; the only
  backend that also flies the controller's non-default ``predictor`` realisation (``form``).

A run that leaves the model (the plant step's ``ok`` = 0: a non-finite state, or one outside
:data:`model.interface.STATE_LIMITS`; the samples up to there are kept, none after, and the status
names the condition) or departs (an error beyond 90° from the filtered reference x1r) is marked
diverged. A run that stays in the model but flies outside the aerodynamic tables' grid (Mach or
α beyond it: the tables are read at their edge) is not diverged; it carries a named warning per
quantity with the number of samples outside (``warnings``). B1's moment tables end at α = 12° while
the paper's maneuver flies at up to 20°, so its runs carry the α warning by design (docs/plant.md §7.3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np
import numpy.typing as npt

from model import interface
from model.interface import FORMS
from model.layout import ATTITUDE, CLOSED_LOOP_TELEMETRY_SLICES, LOOP_STATE_SLICES, NCLOSED_LOOP_TELEMETRY, NX
from model.vehicle import load_vehicle
from runtime import validation
from runtime.backend.binding import Library
from runtime.backend.selection import require_generated_for
from runtime.errors import InputError
from runtime.sim.scenario import Scenario

Array = npt.NDArray[np.float64]
BACKENDS = ("run", "step", "casadi")
DEPARTURE = math.radians(90.0)


@dataclass
class ClosedLoopResult:
    """The samples of a closed-loop run, up to where it stopped, and its status."""

    scenario: Scenario
    t: Array  # (n,) sample times [s]
    x: Array  # (n, 12) plant state at each sample
    command: Array  # (n, 3) x1c at each sample
    md: Array  # (n, 3)
    telemetry: dict[str, Array]  # each (n, k), at each sample (controller inputs = x at that sample)
    backend: str
    diverged: bool = False
    status: str = "ok"
    #: named warnings of a run that stayed in the model (see :func:`aero_warnings`)
    warnings: list[dict[str, Any]] = field(default_factory=list)


#: Loop states already computed, by (x0, loop parameters): the runs of a campaign mostly share both.
_LOOP_INIT: dict[bytes, Array] = {}


def _loop_init(x0: Array, u: Array) -> Array:
    """The loop's initial state (:func:`model.interface.loop_init_function`) for x0 and ``u``."""
    key = x0.tobytes() + u.tobytes()
    if key not in _LOOP_INIT:
        if len(_LOOP_INIT) >= 256:
            _LOOP_INIT.clear()
        _LOOP_INIT[key] = np.asarray(interface.loop_init_function()(x0, u), dtype=np.float64).ravel()
    return _LOOP_INIT[key].copy()


def _initial_state(lib: Library | None, y0: Array) -> Array:
    """The controller's initial state from the first measurement y0 = [Ω, ω] (its bias included)."""
    if lib is not None:
        return lib["hgv_controller_init"](attitude=y0[:3], rates=y0[3:])["state"]
    f = interface.controller_init_function()
    return np.asarray(f(y0[:3], y0[3:]), dtype=np.float64).ravel()


def simulate(sc: Scenario, lib: Library | None, backend: str = "run", form: str = FORMS[0]) -> ClosedLoopResult:
    """Fly ``sc`` with ``backend`` and the controller realisation ``form`` (see the module docstring)."""
    if backend not in BACKENDS:
        raise InputError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if form not in FORMS:
        raise InputError(f"form must be one of {FORMS}, got {form!r}")
    if form != FORMS[0] and backend != "casadi":
        raise InputError(f"form {form!r} is not generated: it needs backend 'casadi', got {backend!r}")
    if backend != "casadi" and lib is None:
        raise InputError(f"backend {backend!r} needs the generated library")
    if backend != "casadi" and lib is not None:
        require_generated_for(lib, load_vehicle(sc.vehicle), f"scenario vehicle {sc.vehicle!r}")
    n = sc.steps
    cmds, mds = sc.commands(), sc.disturbances()
    pps, noise, u = sc.plant_params_sequence(), sc.noise_sequence(), sc.loop_params
    xs = np.empty((n + 1, NX))
    tel = np.empty((n, NCLOSED_LOOP_TELEMETRY))
    xs[0] = sc.x0
    ls = _loop_init(sc.x0, u)
    s = _initial_state(lib, ls[LOOP_STATE_SLICES["y_delayed"]])
    if backend == "run":
        assert lib is not None
        f = lib["hgv_closed_loop_run"]
        chunk = interface.RUN_STEPS
        k = 0
        while k < n:
            m = min(chunk, n - k)
            # straight into the call's own buffers, and out of them (a run copies ~1.4 MB each way)
            for name, seq in (("command", cmds), ("Md", mds), ("p", pps), ("noise", noise)):
                buf = f.inp[name]
                buf[:, :m] = seq[:, k:k + m]
                buf[:, m:] = seq[:, k + m - 1:k + m]  # a short last chunk is padded with its last column
            f.inp["x0"][:], f.inp["loop_state0"][:], f.inp["state0"][:] = xs[k], ls, s
            f.inp["param"][:], f.inp["loop"][:] = sc.params, u
            f.call()
            xs[k + 1:k + 1 + m] = f.out["x"][:, :m].T
            tel[k:k + m] = f.out["telemetry"][:, :m].T
            s, ls = f.out["state_final"].copy(), f.out["loop_state_final"].copy()
            k += m
    else:
        if backend == "step":
            assert lib is not None
            g = lib["hgv_closed_loop_step"]

            def one(k: int, x: Array, lst: Array, st: Array) -> tuple[Array, Array, Array, Array]:
                o = g(x=x, loop_state=lst, state=st, command=cmds[:, k], Md=mds[:, k], param=sc.params,
                      p=pps[:, k], loop=u, noise=noise[:, k])
                return o["x_next"], o["loop_state_next"], o["state_next"], o["telemetry"]
        else:
            fv = interface.closed_loop_step_function(load_vehicle(sc.vehicle), form)
            prm, udm = ca.DM(sc.params), ca.DM(u)

            def one(k: int, x: Array, lst: Array, st: Array) -> tuple[Array, Array, Array, Array]:
                res = fv(x, lst, st, cmds[:, k], mds[:, k], prm, pps[:, k], udm, noise[:, k])
                a, b, c, t = (np.asarray(v, dtype=np.float64).ravel() for v in res)
                return a, b, c, t

        for k in range(n):
            xs[k + 1], ls, s, tel[k] = one(k, xs[k], ls, s)
            if not np.isfinite(xs[k + 1]).all():
                xs[k + 2:] = np.nan
                tel[k + 1:] = np.nan
                break
    return _finish(sc, xs, tel, cmds, mds, backend)


def angle_error(a: Array, b: Array) -> Array:
    """|a − b| with the difference wrapped into [−π, π) [rad] (a bank angle of ±180° is one attitude)."""
    return np.abs((a - b + math.pi) % (2 * math.pi) - math.pi)


def _finish(sc: Scenario, xs: Array, tel: Array, cmds: Array, mds: Array, backend: str) -> ClosedLoopResult:
    n = sc.steps
    sl = CLOSED_LOOP_TELEMETRY_SLICES
    ok = tel[:, sl["ok"]].ravel()
    ref = tel[:, sl["x1r"]]  # the filtered reference the controller tracks at each sample
    err = angle_error(xs[:n, ATTITUDE], ref)
    left = (~np.isfinite(xs[1:]).all(axis=1)) | (ok != 1.0)
    departed = err.max(axis=1) > DEPARTURE
    status, diverged, m = "ok", False, n
    if left.any():
        k = int(np.argmax(left))
        diverged, m = True, k + 1
        status = (f"diverged: the plant left its model in the period from t = {k * sc.period:.2f} s: "
                  + validation.step_failure(xs[k], xs[k + 1], sc.period))
    if departed[:m].any():
        k = int(np.argmax(departed[:m]))
        diverged = True
        status = f"diverged: attitude more than 90 deg from its reference from t = {k * sc.period:.2f} s" + (
            "" if status == "ok" else "; " + status.removeprefix("diverged: "))
    t = np.arange(m, dtype=np.float64) * sc.period
    return ClosedLoopResult(sc, t, xs[:m], cmds[:, :m].T, mds[:, :m].T,
                            {k: tel[:m, s] for k, s in sl.items()}, backend, diverged, status,
                            aero_warnings(tel[:m, sl["aero_outside"]], sc.period))


def aero_warnings(outside: Array, period: float) -> list[dict[str, Any]]:
    """A named warning per quantity (Mach, α) that left the aerodynamic tables' grid in some samples
    (``outside``: the telemetry's ``aero_outside``, one row per sample): how many, and from when.
    The plant reads the tables at their edge there; the run is not diverged by it."""
    out: list[dict[str, Any]] = []
    for j, (name, what) in enumerate((("mach_outside_aero_tables", "Mach"), ("alpha_outside_aero_tables", "alpha"))):
        hit = outside[:, j] == 1.0
        if hit.any():
            k = int(np.argmax(hit))
            out.append({"name": name, "samples": int(hit.sum()), "of": int(hit.size), "first_t_s": k * period,
                        "text": f"{what} outside the aerodynamic tables' grid (read at its edge) in "
                                f"{int(hit.sum())} of {hit.size} samples, first at t = {k * period:.2f} s"})
    return out
