"""ctypes access to the flight-software wrapper (``runtime/embedded/c/hgv_fsw.h``), for tests and tools.

Each :class:`Controller` owns one ``hgv_fsw_ctrl`` instance in caller memory, as a flight
scheduler would; two instances share nothing.
"""

from __future__ import annotations

import ctypes
from pathlib import Path

import numpy as np
import numpy.typing as npt

from model import controller_params as cp
from model.layout import NCONTROLLER_STATE, NCONTROLLER_TELEMETRY

_dp = ctypes.POINTER(ctypes.c_double)
Array = npt.NDArray[np.float64]

#: The return codes of ``hgv_fsw_init`` / ``hgv_fsw_step`` (``hgv_fsw.h``), in order.
OK, ERR_NULL, ERR_PARAM, ERR_NOT_INIT, FAULT_INPUT, FAULT_OUTPUT, ERR_INTERNAL, ERR_INIT_INPUT = range(8)


class Status(ctypes.Structure):
    """``hgv_fsw_status``: the code, the violated parameter condition, the input mask, the fault count."""

    _fields_ = [("code", ctypes.c_int), ("param_code", ctypes.c_int), ("input_mask", ctypes.c_ulong),
                ("consecutive_faults", ctypes.c_ulong)]


def _p(a: Array) -> ctypes._Pointer[ctypes.c_double]:
    return a.ctypes.data_as(_dp)


class Controller:
    """One controller instance driven through ``hgv_fsw_init`` / ``hgv_fsw_step``."""

    def __init__(self, lib_path: Path) -> None:
        self._lib = ctypes.CDLL(str(lib_path))
        self._lib.hgv_fsw_size.restype = ctypes.c_ulong
        self._mem = (ctypes.c_char * int(self._lib.hgv_fsw_size()))()
        self.status = Status()
        self.delta = np.zeros(3)
        self.telemetry = np.zeros(NCONTROLLER_TELEMETRY)
        for name in ("hgv_fsw_init", "hgv_fsw_step"):
            getattr(self._lib, name).restype = ctypes.c_int

    def init(self, param: npt.ArrayLike, attitude: npt.ArrayLike, rates: npt.ArrayLike) -> int:
        """``hgv_fsw_init``: validate ``param`` and start from the measured attitude and rates."""
        p = np.ascontiguousarray(param, dtype=np.float64)
        a = np.ascontiguousarray(attitude, dtype=np.float64)
        w = np.ascontiguousarray(rates, dtype=np.float64)
        assert p.size == cp.NPARAM
        return int(self._lib.hgv_fsw_init(self._mem, _p(p), _p(a), _p(w), ctypes.byref(self.status)))

    def step(self, attitude: npt.ArrayLike, rates: npt.ArrayLike, flight: npt.ArrayLike,
             command: npt.ArrayLike) -> int:
        """``hgv_fsw_step``: one period; the deflection lands in :attr:`delta`, the telemetry in :attr:`telemetry`."""
        a, w, f, c = (np.ascontiguousarray(v, dtype=np.float64) for v in (attitude, rates, flight, command))
        return int(self._lib.hgv_fsw_step(self._mem, _p(a), _p(w), _p(f), _p(c), _p(self.delta),
                                          _p(self.telemetry), ctypes.byref(self.status)))

    def fill(self, byte: int) -> None:
        """Fill the whole instance with one byte value (memory that was never initialised)."""
        ctypes.memset(self._mem, byte & 0xFF, len(self._mem))

    def poke_param(self, i: int, value: float) -> None:
        """Overwrite entry ``i`` of the parameter table held in the instance (memory corruption)."""
        ctypes.memmove(ctypes.addressof(self._mem) + 8 * i, np.array([value], dtype=np.float64).ctypes.data, 8)

    def state(self) -> Array:
        """The controller state inside the instance (it follows param at the start of the struct)."""
        off = cp.NPARAM * 8
        return np.frombuffer(bytes(self._mem)[off: off + NCONTROLLER_STATE * 8], dtype=np.float64).copy()
