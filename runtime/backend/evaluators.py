"""Plant evaluators with one interface: the generated C library, or CasADi's own evaluation.

Both step the same symbolic model (``hgv_plant_step``, ``hgv_plant_outputs``): the C one is the
product (fast, what flight software embeds); the CasADi one serves any vehicle file without
regeneration and is the reference the C one is tested against.
"""

from __future__ import annotations

from typing import Protocol

import casadi as ca
import numpy as np
import numpy.typing as npt

from model import interface
from model.vehicle import Vehicle
from runtime.backend.binding import Library

Array = npt.NDArray[np.float64]
OUTPUTS = ("delta_applied", "mach", "qbar", "euler", "d1", "d2", "in_range")


class Plant(Protocol):
    """What a simulation needs from a plant."""

    backend: str
    vehicle_name: str

    def step(self, x: Array, delta: Array, md: Array, p: Array, h: float) -> tuple[Array, bool]:
        """One RK4 step: (x_next, ok); ``ok`` False when it left the model or produced NaN."""
        ...

    def outputs(self, x: Array, delta: Array, md: Array, p: Array) -> dict[str, Array]:
        """Logged quantities at one sample (see ``hgv_plant_outputs``)."""
        ...


class CPlant:
    """The plant through the generated library; buffers are persistent, nothing is rebound."""

    backend = "c"

    def __init__(self, lib: Library) -> None:
        self.vehicle_name = str(lib.manifest["vehicle"]["name"])
        self.vehicle_sha256 = str(lib.manifest["vehicle"]["sha256"])
        self._step = lib["hgv_plant_step"]
        self._out = lib["hgv_plant_outputs"]
        self._si, self._so = self._step.inp, self._step.out
        self._oi = self._out.inp

    def step(self, x: Array, delta: Array, md: Array, p: Array, h: float) -> tuple[Array, bool]:
        """One RK4 step through ``hgv_plant_step``: (x_next, ok)."""
        si = self._si
        si["x"][:] = x
        si["delta"][:] = delta
        si["Md"][:] = md
        si["p"][:] = p
        si["h"][0] = h
        self._step.call()
        return self._so["x_next"].copy(), bool(self._so["ok"][0] == 1.0)

    def outputs(self, x: Array, delta: Array, md: Array, p: Array) -> dict[str, Array]:
        """The logged quantities through ``hgv_plant_outputs``."""
        oi = self._oi
        oi["x"][:] = x
        oi["delta"][:] = delta
        oi["Md"][:] = md
        oi["p"][:] = p
        self._out.call()
        return {k: v.copy() for k, v in self._out.out.items()}


class CasadiPlant:
    """The plant through CasADi's own evaluation of the same Functions (any vehicle)."""

    backend = "casadi"

    def __init__(self, veh: Vehicle) -> None:
        self.vehicle_name = veh.name
        self._step = interface.plant_step_function(veh)
        self._out = interface.plant_outputs_function(veh)

    def step(self, x: Array, delta: Array, md: Array, p: Array, h: float) -> tuple[Array, bool]:
        """One RK4 step through CasADi's VM: (x_next, ok)."""
        x_next, ok = self._step(x, delta, md, p, h)
        return np.asarray(x_next, dtype=np.float64).reshape(-1), bool(float(ok) == 1.0)

    def outputs(self, x: Array, delta: Array, md: Array, p: Array) -> dict[str, Array]:
        """The logged quantities through CasADi's VM."""
        res = self._out(x=ca.DM(x), delta=ca.DM(delta), Md=ca.DM(md), p=ca.DM(p))
        return {k: np.asarray(res[k], dtype=np.float64).reshape(-1) for k in OUTPUTS}
