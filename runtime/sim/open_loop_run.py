"""Open-loop plant simulation: a given initial state and a piecewise-constant deflection schedule.

Time is sampled every ``dt`` [s]; each sample interval is integrated with ``substeps`` RK4 steps
of the generated plant, the deflections and disturbance moments held. A run that leaves the
model (altitude outside US76, a NaN) stops there: the samples so far are kept and the result
says why and when, naming the quantity.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from model.layout import NU, STATE
from runtime import validation
from runtime.backend.evaluators import OUTPUTS, Plant
from runtime.errors import InputError
from runtime.sim import values

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Schedule:
    """Piecewise-constant deflections: ``values[k]`` [rad] from ``times[k]`` [s] on (times[0] = 0)."""

    times: tuple[float, ...]
    values: tuple[tuple[float, ...], ...]

    @staticmethod
    def build(segments: Sequence[tuple[float, npt.ArrayLike]],
              initial: npt.ArrayLike = (0.0, 0.0, 0.0)) -> Schedule:
        """From (start time [s], [δx, δy, δz] [rad]) pairs; before the first start, ``initial``."""
        times = [0.0]
        values: list[tuple[float, ...]] = [tuple(validation.vector("initial deflection", initial, NU))]
        for t, d in sorted(segments, key=lambda s: s[0]):
            t = validation.finite("deflection schedule time", t)
            if t < 0.0:
                raise InputError(f"deflection schedule time must be >= 0, got {t}")
            vec = tuple(validation.vector(f"deflection at t={t}", d, NU))
            if t == times[-1]:
                values[-1] = vec
            else:
                times.append(t)
                values.append(vec)
        return Schedule(tuple(times), tuple(values))

    def at(self, t: float) -> Array:
        """The deflections [rad] in force at time ``t`` [s]."""
        k = int(np.searchsorted(self.times, t, side="right")) - 1
        return np.asarray(self.values[max(k, 0)], dtype=np.float64)


@dataclass
class Result:
    """Samples of an open-loop run; ``status`` is "ok" or the reason the run stopped."""

    t: Array
    x: Array  # (n, 12)
    delta_cmd: Array  # (n, 3)
    out: dict[str, Array]  # each (n, k)
    backend: str
    vehicle: str
    status: str = "ok"
    stopped_at: float | None = None

    __eq__ = values.fields_equal  # its arrays compared by their elements

    @property
    def ok(self) -> bool:
        """True when the run reached its end inside the model."""
        return self.status == "ok"


def simulate(plant: Plant, x0: npt.ArrayLike, schedule: Schedule, md: npt.ArrayLike, p: npt.ArrayLike,
             duration: float, dt: float = 0.02, substeps: int = 1) -> Result:
    """Run the plant open loop from ``x0`` for ``duration`` [s], logging every ``dt`` [s]."""
    x = validation.state(x0)
    md_v = validation.vector("disturbance Md", md, 3)
    p_v = validation.plant_params(p)
    n = validation.sample_count("duration", duration, "dt", dt)
    substeps = validation.substep_count("substeps", substeps)
    h = dt / substeps

    ts = np.arange(n + 1, dtype=np.float64) * dt
    xs = np.full((n + 1, len(STATE)), np.nan)
    ds = np.full((n + 1, NU), np.nan)
    outs: dict[str, list[Array]] = {k: [] for k in OUTPUTS}
    status, stopped = "ok", None
    last = n
    for k in range(n + 1):
        d = schedule.at(ts[k])
        xs[k], ds[k] = x, d
        for key, val in plant.outputs(x, d, md_v, p_v).items():
            outs[key].append(val.reshape(-1))
        if k == n:
            break
        for s in range(substeps):
            x_next, ok = plant.step(x, d, md_v, p_v, h)
            if not ok:
                status = (f"the plant left its model in the step from t = {ts[k] + s * h:.6g} s: "
                          + validation.step_failure(x, x_next, h))
                stopped = float(ts[k] + s * h)
                break
            x = x_next
        if status != "ok":
            last = k
            break
    m = last + 1
    return Result(ts[:m], xs[:m], ds[:m], {k: np.vstack(v[:m]) for k, v in outs.items()},
                  plant.backend, plant.vehicle_name, status, stopped)
