"""A closed-loop run's summary (:data:`model.layout.RUN_SUMMARY`): the settings of its fold, the fold
over a recorded run (the generated ``hgv_recorded_summary``, or CasADi's evaluation of the same
Function), and what it says: the samples kept, the status and the named warnings.

Both the generated ``hgv_closed_loop_summary`` (a campaign's runs) and :func:`fold_recorded` (a run of
any backend, its metrics.json) fold the same :func:`model.run_summary.update`, so a campaign row and
the metrics of the same run flown and recorded agree (tested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from model import interface
from model.layout import (
    ATTITUDE,
    IDX,
    NRUN_SUMMARY_SETTING,
    RUN_SERIES,
    RUN_SUMMARY_SETTING_SLICES,
    RUN_SUMMARY_SLICES,
)
from model.vehicle import Vehicle, load_vehicle
from runtime import validation
from runtime.backend.binding import Library
from runtime.sim.scenario import Scenario, first_sample_at

Array = npt.NDArray[np.float64]
#: The steady-state window: the last STEADY_S seconds of a run [s].
STEADY_S = 5.0
#: The observers' converged window starts here [s]: after their start and the command step at 1 s.
CONVERGED_S = 5.0


@dataclass
class Summary:
    """A run's reductions by name (each an array of its block's size) and what they say."""

    values: dict[str, Array]
    samples: int  # samples kept (the run's length up to where it stopped)
    diverged: bool
    status: str
    warnings: list[dict[str, Any]] = field(default_factory=list)

    def peak(self, name: str, scale: float = 1.0) -> list[float]:
        """A maximum times ``scale``, as floats: NaN where no sample gave a finite value (as
        ``numpy.nanmax`` of none). Plain floats, the same IEEE products as numpy's, without its
        cost per call: a campaign row reads a dozen of them."""
        return [math.nan if e == -math.inf else e * scale for e in self.values[name].tolist()]


#: The summary's step-response blocks and the attitude channel each follows.
STEPS = {"step_alpha": "alpha", "step_bank": "gammaV"}


def step_ends(sc: Scenario, block: str) -> tuple[float, float]:
    """(initial value, command after the step) [rad] of the channel of step block ``block``."""
    i = IDX[STEPS[block]]
    return float(sc.x0[i]), float(sc.command[i - ATTITUDE.start])


def settings(sc: Scenario, veh: Vehicle | None = None) -> Array:
    """The fold's settings for scenario ``sc`` (:data:`model.layout.RUN_SUMMARY_SETTING`): its
    steps of α and γV to the command, its windows, its length, the surfaces' limits (of ``veh``,
    by default the scenario's vehicle) and the attitude sensors' biases."""
    n, T = sc.steps, sc.period
    k_steady = first_sample_at(n, T, (n - 1) * T - STEADY_S + 1e-9)  # the last STEADY_S seconds' first sample
    k_converged = first_sample_at(n, T, CONVERGED_S - 1e-9)
    out: list[float] = []
    for block in STEPS:
        y0, yc = step_ends(sc, block)
        dy = yc - y0
        out += [y0, dy if dy != 0.0 else 1.0, yc, math.copysign(1.0, dy), 0.02 * abs(dy)]
    limits = (veh or load_vehicle(sc.vehicle)).deflection_max
    out += [k_steady, k_converged, n, *limits, *sc.attitude_sensor_bias()]
    assert len(out) == NRUN_SUMMARY_SETTING
    return np.asarray(out, dtype=np.float64)


def fold_recorded(sc: Scenario, x: Array, x_next: Array, tel: Array, command: Array, steps: int,
                  lib: Library | None = None) -> tuple[Array, Array]:
    """The summary vector and the series (7 × len) of recorded samples: ``x``, ``x_next`` (n, 12),
    ``tel`` (n, ·), ``command`` (3, n); only the first ``steps`` samples count. In chunks of
    :data:`model.interface.RUN_STEPS` (a short last chunk padded), each one call of the generated
    ``hgv_recorded_summary`` when ``lib`` is given, else of the same Function evaluated by CasADi."""
    n = x.shape[0]
    chunk = interface.RUN_STEPS
    st = settings(sc)
    st[RUN_SUMMARY_SETTING_SLICES["steps"]] = steps
    acc = np.asarray(interface.RUN_SUMMARY_INITIAL, dtype=np.float64)
    series = np.empty((len(RUN_SERIES), n))
    if lib is not None:
        g = lib["hgv_recorded_summary"]
        g.inp["setting"][:] = st
    else:
        f = interface.recorded_summary_function(chunk)
    for k in range(0, n, chunk):
        m = min(chunk, n - k)
        # a short last chunk repeats its last sample; a whole one is a slice (no gathered copy)
        idx: slice | Array = slice(k, k + chunk) if m == chunk else np.minimum(np.arange(k, k + chunk), n - 1)
        if lib is not None:
            g.inp["summary0"][:] = acc
            g.inp["x"][:], g.inp["x_next"][:] = x[idx].T, x_next[idx].T
            g.inp["telemetry"][:], g.inp["command"][:] = tel[idx].T, command[:, idx]
            g.call()
            acc = g.out["summary"].ravel().copy()
            series[:, k:k + m] = g.out["series"][:, :m]
        else:
            a, s = f(acc, x[idx].T, x_next[idx].T, tel[idx].T, command[:, idx], st)
            acc = np.asarray(a, dtype=np.float64).ravel()
            series[:, k:k + m] = np.asarray(s)[:, :m]
    return acc, series


def read(acc: Array, period: float) -> Summary:
    """The summary vector ``acc`` by name, with its samples, status and warnings."""
    a = np.asarray(acc, dtype=np.float64)
    v = {name: a[s] for name, s in RUN_SUMMARY_SLICES.items()}
    m = int(v["samples"][0])
    status, diverged = "ok", False
    left, departed = int(v["left_at"][0]), int(v["departed_at"][0])
    if left >= 0:
        diverged = True
        status = (f"diverged: the plant left its model in the period from t = {left * period:.2f} s: "
                  + validation.step_failure(v["x_left"], v["x_left_next"], period))
    if departed >= 0:
        diverged = True
        status = f"diverged: attitude more than 90 deg from its reference from t = {departed * period:.2f} s" + (
            "" if status == "ok" else "; " + status.removeprefix("diverged: "))
    return Summary(v, m, diverged, status, aero_warnings(v["aero_outside"], v["aero_first"], m, period))


def aero_warnings(count: Array, first: Array, of: int, period: float) -> list[dict[str, Any]]:
    """A named warning per quantity (Mach, α) that left the aerodynamic tables' grid in ``count`` of
    ``of`` samples, first at sample ``first``. The plant reads the tables at their edge there; the
    run is not diverged by it."""
    out: list[dict[str, Any]] = []
    for j, (name, what) in enumerate((("mach_outside_aero_tables", "Mach"), ("alpha_outside_aero_tables", "alpha"))):
        hits = int(count[j])
        if hits:
            k = int(first[j])
            out.append({"name": name, "samples": hits, "of": of, "first_t_s": k * period,
                        "text": f"{what} outside the aerodynamic tables' grid (read at its edge) in "
                                f"{hits} of {of} samples, first at t = {k * period:.2f} s"})
    return out
