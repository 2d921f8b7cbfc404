"""The continuous-time reference closed loop of a scenario (:mod:`model.reference`), flown in CasADi's VM.

The plant and the controller's continuous parts as one ODE, integrated with ``substeps`` RK4 steps
per controller period; the law sampled at the period, its deflection held. :func:`fine_substeps`
picks the sub-steps for a period so that the RK4 step is at most :data:`FINE_STEP`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from model import interface
from model.layout import ATTITUDE, NX, RATES
from model.vehicle import load_vehicle
from runtime.errors import InputError
from runtime.sim.scenario import Scenario

Array = npt.NDArray[np.float64]
#: The largest RK4 step of the reference [s]: 16 steps per period at T = 0.02 s.
FINE_STEP = 0.02 / 16


@dataclass
class ReferenceResult:
    """The reference's samples: plant state at each sample (n + 1, 12), deflection held over each period (n, 3)."""

    t: Array
    x: Array
    delta: Array
    substeps: int
    finite: bool


def fine_substeps(period: float, step: float = FINE_STEP) -> int:
    """RK4 steps per period so that each is at most ``step`` [s]."""
    return max(1, math.ceil(period / step - 1e-9))


def simulate_reference(sc: Scenario, substeps: int | None = None) -> ReferenceResult:
    """Fly ``sc`` in the continuous-time reference; stops (``finite`` False) at a non-finite state."""
    m = fine_substeps(sc.period) if substeps is None else substeps
    if not (isinstance(m, int) and m >= 1):
        raise InputError(f"substeps must be an integer >= 1, got {m!r}")
    veh = load_vehicle(sc.vehicle)
    f = interface.reference_period_function(veh, m)
    n = sc.steps
    cmds, mds = sc.commands(), sc.disturbances()
    xs = np.full((n + 1, NX), np.nan)
    ds = np.full((n, 3), np.nan)
    xs[0] = sc.x0
    s = np.asarray(interface.reference_init_function()(sc.x0[ATTITUDE], sc.x0[RATES]), dtype=np.float64).ravel()
    finite = True
    for k in range(n):
        xn, s_next, d, _ = f(xs[k], s, cmds[:, k], mds[:, k], sc.params, sc.plant_params)
        ds[k] = np.asarray(d, dtype=np.float64).ravel()
        xs[k + 1] = np.asarray(xn, dtype=np.float64).ravel()
        s = np.asarray(s_next, dtype=np.float64).ravel()
        if not (np.isfinite(xs[k + 1]).all() and np.isfinite(s).all()):
            finite = False
            break
    return ReferenceResult(np.arange(n + 1, dtype=np.float64) * sc.period, xs, ds, m, finite)
