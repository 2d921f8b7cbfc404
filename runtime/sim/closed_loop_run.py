"""Closed-loop runs of a scenario, three ways that must agree.

* ``run``: the generated whole-run flight (``hgv_closed_loop_flight``: ``hgv_closed_loop_run``'s
  histories and their summary in one call), ``RUN_STEPS``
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
Where a run stopped, its status and its warnings are read from its summary (:mod:`runtime.sim.run_summary`),
the fold the metrics and a campaign's rows come from.

:func:`summarise` flies the same run through the generated whole-run summary
(``hgv_closed_loop_summary``): the reductions in C, no histories. It is :func:`flight_inputs` (what
the whole-run functions are given besides the scenario's vectors) then :func:`fly_summary` (the C
calls), which a campaign's batch calls in separate passes over its runs.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np
import numpy.typing as npt

from model import interface
from model.interface import FORMS
from model.layout import CLOSED_LOOP_TELEMETRY_SLICES, LOOP_STATE_SLICES, NCLOSED_LOOP_TELEMETRY, NX, RUN_SERIES
from model.vehicle import load_vehicle
from runtime.backend.binding import CFunction, Library
from runtime.backend.selection import require_generated_for
from runtime.errors import InputError
from runtime.sim import run_summary, values
from runtime.sim.scenario import Scenario

Array = npt.NDArray[np.float64]
BACKENDS = ("run", "step", "casadi")


@dataclass
class ClosedLoopResult:
    """The samples of a closed-loop run, up to where it stopped, and its status."""

    scenario: Scenario
    t: Array  # (n,) sample times [s]
    x: Array  # (n, 12) plant state at each sample
    command: Array  # (n, 3) x1c at each sample
    md: Array  # (n, 3) the disturbance moment Md at each sample [N·m]
    telemetry: dict[str, Array]  # each (n, k), at each sample (controller inputs = x at that sample)
    backend: str
    diverged: bool = False
    status: str = "ok"
    #: named warnings of a run that stayed in the model (see :func:`runtime.sim.run_summary.aero_warnings`)
    warnings: list[dict[str, Any]] = field(default_factory=list)
    #: the generated library the run was flown with (None: CasADi's evaluation); its metrics are folded there
    library: Library | None = field(default=None, repr=False, compare=False)
    #: the fold of exactly these arrays, made when the run was recorded (:func:`summary_of` reuses it
    #: while ``x``, ``telemetry`` and ``command`` are the arrays it was made of, which are read-only)
    recorded: tuple[Array, dict[str, Array], Array, run_summary.Summary] | None = field(default=None, repr=False,
                                                                                         compare=False)

    __eq__ = values.fields_equal  # its arrays compared by their elements

    def __getstate__(self) -> dict[str, Any]:
        """What a pickle keeps: every field but the library, which is mapped into this process and
        serves its thread only; a copy folds its metrics again without it (by CasADi's evaluation)."""
        return {**self.__dict__, "library": None}


#: The loop's and the controller's initial states already computed, by (the code that computes the
#: controller's: the library's hgv.c digest, or CasADi's evaluation; x0; loop parameters): the runs
#: of a campaign mostly share all three. Read-only arrays: a flight writes them into its C call's
#: inputs and never changes them.
_INITIAL: dict[tuple[str, bytes], tuple[Array, Array]] = {}


def initial_states(x0: Array, u: Array, lib: Library | None) -> tuple[Array, Array]:
    """(the loop's initial state, :func:`model.interface.loop_init_function` of x0 and the loop
    parameters ``u``; the controller's, from the first measurement y0 = [Ω, ω] in it, its bias
    included: ``hgv_controller_init`` of ``lib``, or CasADi's evaluation when None), read-only."""
    key = ("casadi" if lib is None else lib.manifest["files"]["hgv.c"], x0.tobytes() + u.tobytes())
    got = _INITIAL.get(key)
    if got is None:
        ls = np.asarray(interface.loop_init_function()(x0, u), dtype=np.float64).ravel()
        y0 = ls[LOOP_STATE_SLICES["y_delayed"]]
        if lib is not None:
            s = lib["hgv_controller_init"](attitude=y0[:3], rates=y0[3:])["state"]
        else:
            s = np.asarray(interface.controller_init_function()(y0[:3], y0[3:]), dtype=np.float64).ravel()
        for a in (ls, s):
            a.setflags(write=False)
        if len(_INITIAL) >= 256:
            _INITIAL.clear()
        got = _INITIAL[key] = (ls, s)
    return got


def simulate(sc: Scenario, lib: Library | None, backend: str = "run", form: str = FORMS[0],
             plant_substeps: int = interface.PLANT_SUBSTEPS) -> ClosedLoopResult:
    """Fly ``sc`` with ``backend``, the controller realisation ``form`` and ``plant_substeps`` RK4
    steps of the plant per period (see the module docstring; other than the generated loop's
    :data:`model.interface.PLANT_SUBSTEPS` only with ``casadi``, like ``form``)."""
    if backend not in BACKENDS:
        raise InputError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if form not in FORMS:
        raise InputError(f"form must be one of {FORMS}, got {form!r}")
    if form != FORMS[0] and backend != "casadi":
        raise InputError(f"form {form!r} is not generated: it needs backend 'casadi', got {backend!r}")
    if isinstance(plant_substeps, bool) or not isinstance(plant_substeps, int) or not 1 <= plant_substeps <= 64:
        raise InputError(f"plant_substeps must be an integer with 1 <= plant_substeps <= 64, got {plant_substeps!r}")
    if plant_substeps != interface.PLANT_SUBSTEPS and backend != "casadi":
        raise InputError(f"plant_substeps = {plant_substeps!r} is not generated (the generated loop takes "
                         f"{interface.PLANT_SUBSTEPS}): it needs backend 'casadi', got {backend!r}")
    if backend != "casadi" and lib is None:
        raise InputError(f"backend {backend!r} needs the generated library")
    n = sc.steps
    given = flight_inputs(sc, lib if backend != "casadi" else None)
    seqs = given.sequences
    cmds, mds, pps, noise = (seqs[k] for k in interface.PER_PERIOD)
    u = sc.loop_params
    xs = np.empty((n + 1, NX))
    tel = np.empty((n, NCLOSED_LOOP_TELEMETRY))
    xs[0] = sc.x0
    ls, s = given.loop_state, given.state
    acc: Array | None = None
    if backend == "run":  # the histories and their summary in one call per chunk
        assert lib is not None
        f = lib["hgv_closed_loop_flight"]
        acc = np.asarray(interface.RUN_SUMMARY_INITIAL, dtype=np.float64)
        f.inp["param"][:], f.inp["loop"][:], f.inp["setting"][:] = sc.params, u, given.setting
        for k, m in _chunks(f, n, seqs):
            f.inp["x0"][:], f.inp["loop_state0"][:], f.inp["state0"][:], f.inp["summary0"][:] = xs[k], ls, s, acc
            if m == interface.RUN_STEPS:  # a whole chunk: its histories straight into the result's rows
                f.call_into(x=xs[k + 1:k + 1 + m], telemetry=tel[k:k + m])
            else:
                f.call()
                xs[k + 1:k + 1 + m] = f.out["x"][:, :m].T
                tel[k:k + m] = f.out["telemetry"][:, :m].T
            s, ls = f.out["state_final"].copy(), f.out["loop_state_final"].copy()
            acc = f.out["summary"].copy()
    else:
        if backend == "step":
            assert lib is not None
            g = lib["hgv_closed_loop_step"]

            def one(k: int, x: Array, lst: Array, st: Array) -> tuple[Array, Array, Array, Array]:
                o = g(x=x, loop_state=lst, state=st, command=cmds[:, k], Md=mds[:, k], param=sc.params,
                      p=pps[:, k], loop=u, noise=noise[:, k])
                return o["x_next"], o["loop_state_next"], o["state_next"], o["telemetry"]
        else:
            fv = interface.closed_loop_step_function(load_vehicle(sc.vehicle), form, plant_substeps)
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
    return _finish(sc, xs, tel, cmds, mds, backend, lib, acc)


def _sequences(sc: Scenario) -> dict[str, Array]:
    """The scenario's per-period inputs, by the whole-run functions' input names
    (:data:`model.interface.PER_PERIOD`)."""
    return dict(zip(interface.PER_PERIOD, (sc.commands(), sc.disturbances(), sc.plant_params_sequence(),
                                           sc.noise_sequence())))


def _chunks(f: CFunction, n: int, seqs: dict[str, Array]) -> Iterator[tuple[int, int]]:
    """The calls of a whole-run function ``f`` over ``n`` periods: for each, (its first period, its
    length), once its per-period inputs are written straight into its buffers (a short last chunk
    padded with its last column)."""
    chunk = interface.RUN_STEPS
    for k in range(0, n, chunk):
        m = min(chunk, n - k)
        for name, seq in seqs.items():
            buf = f.inp[name]
            buf[:, :m] = seq[:, k:k + m]
            if m < chunk:
                buf[:, m:] = seq[:, k + m - 1:k + m]
        yield k, m


@dataclass(frozen=True)
class FlightInputs:
    """What the whole-run functions are given for a scenario, besides its own vectors: its
    per-period inputs by input name (:data:`model.interface.PER_PERIOD`, each (rows, steps)), the
    loop's and the controller's initial states and the fold's settings
    (:func:`runtime.sim.run_summary.settings`)."""

    sequences: dict[str, Array]
    loop_state: Array
    state: Array
    setting: Array


def flight_inputs(sc: Scenario, lib: Library | None) -> FlightInputs:
    """:class:`FlightInputs` of ``sc``, the controller's initial state from ``lib`` (None: CasADi's
    evaluation); raises :class:`InputError` when ``lib`` was not generated for the scenario's vehicle.

    Apart from the flight, so that a campaign makes its batch's inputs before its C calls: the
    Python between two calls runs on caches the calls have swept (see :func:`summarise`)."""
    veh = load_vehicle(sc.vehicle)
    if lib is not None:
        require_generated_for(lib, veh, f"scenario vehicle {sc.vehicle!r}")
    ls, s = initial_states(sc.x0, sc.loop_params, lib)
    return FlightInputs(_sequences(sc), ls, s, run_summary.settings(sc, veh))


def summarise(sc: Scenario, lib: Library) -> tuple[run_summary.Summary, Array]:
    """Fly ``sc`` with the generated whole-run summary (``hgv_closed_loop_summary``): its summary and
    its :data:`model.layout.RUN_SERIES` at every sample (7, steps) (NaN-free up to the summary's
    ``samples``; what follows is the model's flight past where the run stopped, not to be used).

    The same flight as :func:`simulate` with backend ``run``, reduced in C: a campaign's runs read
    a few kilobytes instead of the state and telemetry histories. A campaign flies its batch in
    passes instead (:func:`flight_inputs` for every run, then :func:`fly_summary` for every run, then
    :func:`runtime.sim.run_summary.read` for every run): each C call sweeps the caches, and the
    Python pieces are slower right after one (``make bench`` measures by how much)."""
    acc, series = fly_summary(sc, lib, flight_inputs(sc, lib))
    return run_summary.read(acc, sc.period), series


def fly_summary(sc: Scenario, lib: Library, given: FlightInputs) -> tuple[Array, Array]:
    """:func:`summarise`'s flight from its inputs ``given`` (:func:`flight_inputs` of ``sc`` and
    ``lib``): the summary vector (:data:`model.layout.RUN_SUMMARY`) and the series (7, steps)."""
    f = lib["hgv_closed_loop_summary"]
    x, ls, s = sc.x0, given.loop_state, given.state
    acc = np.asarray(interface.RUN_SUMMARY_INITIAL, dtype=np.float64)
    f.inp["param"][:], f.inp["loop"][:], f.inp["setting"][:] = sc.params, sc.loop_params, given.setting
    series = np.empty((len(RUN_SERIES), sc.steps))
    for k, m in _chunks(f, sc.steps, given.sequences):
        f.inp["x0"][:], f.inp["loop_state0"][:], f.inp["state0"][:], f.inp["summary0"][:] = x, ls, s, acc
        f.call()
        x, ls, s = f.out["x_final"].copy(), f.out["loop_state_final"].copy(), f.out["state_final"].copy()
        acc = f.out["summary"].copy()
        series[:, k:k + m] = f.out["series"][:, :m]
    return acc, series


def summary_of(r: ClosedLoopResult) -> run_summary.Summary:
    """The summary of the recorded run ``r``: its samples folded (again, unless they are the arrays
    the run was recorded with: then that fold; a result with other arrays is folded anew), its
    status and divergence its own."""
    rec = r.recorded
    if (rec is not None and rec[0] is r.x and rec[2] is r.command and rec[1].keys() == r.telemetry.keys()
            and all(r.telemetry[k] is v for k, v in rec[1].items())):  # the same read-only arrays, each
        kept = rec[3]  # a copy of its containers: the caller may change the summary it gets
        return run_summary.Summary(dict(kept.values), kept.samples, r.diverged, r.status, list(kept.warnings))
    x = np.asarray(r.x, dtype=np.float64)
    tel = np.hstack([r.telemetry[k] for k in CLOSED_LOOP_TELEMETRY_SLICES])
    x_next = np.vstack((x[1:], x[-1:]))  # the last sample's own state: the run stopped there anyway
    acc, _ = run_summary.fold_recorded(r.scenario, x, x_next, tel, np.asarray(r.command, dtype=np.float64).T,
                                       x.shape[0], r.library)
    smy = run_summary.read(acc, r.scenario.period)
    # where and why the run stopped is the record's: its last period's end state is not recorded
    smy.diverged, smy.status = r.diverged, r.status
    return smy


def recorded_result(sc: Scenario, xs: Array, tel: Array, cmds: Array, mds: Array, backend: str,
                    lib: Library) -> ClosedLoopResult:
    """The result of ``sc`` flown by another engine (JSBSim's loop, :mod:`runtime.jsbsim.closed_loop`)
    from its record: ``xs`` (steps + 1, 12) the states at the samples, ``tel`` (steps, ·) the
    closed-loop telemetry (:data:`model.layout.CLOSED_LOOP_TELEMETRY`), ``cmds`` and ``mds`` (3,
    steps); its summary folded by ``lib``'s C exactly as a run's (the same metrics' definitions)."""
    return _finish(sc, xs, tel, cmds, mds, backend, lib, None)


def _finish(sc: Scenario, xs: Array, tel: Array, cmds: Array, mds: Array, backend: str,
            lib: Library | None, acc: Array | None) -> ClosedLoopResult:
    """The result of a recorded run with its summary: ``acc`` when the flight folded it (``run``),
    else the fold of the record, in C for ``step``, by CasADi for ``casadi`` (that backend's run
    uses no generated code at all)."""
    n = sc.steps
    folder = lib if backend != "casadi" else None
    if acc is None:
        acc, _ = run_summary.fold_recorded(sc, xs[:n], xs[1:n + 1], tel, cmds, n, folder)
    smy = run_summary.read(acc, sc.period)
    m = smy.samples
    t = np.arange(m, dtype=np.float64) * sc.period
    for a in (xs, tel, cmds, mds):
        a.setflags(write=False)  # and so every view below: the recorded fold stays the fold of these arrays
    x, command, kept = xs[:m], cmds[:, :m].T, tel[:m]
    telemetry = {k: kept[:, s] for k, s in CLOSED_LOOP_TELEMETRY_SLICES.items()}
    # the samples kept fold to the same values as the whole record (the periods after the plant
    # left its model are not counted in either); where and why the run stopped is the record's
    return ClosedLoopResult(sc, t, x, command, mds[:, :m].T, telemetry, backend, smy.diverged, smy.status,
                            smy.warnings, folder, (x, dict(telemetry), command, smy))
