"""Time series of open- and closed-loop runs as CSV: units in the column names, nothing lost (NaN is 'nan')."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import numpy.typing as npt

from model.layout import ATTITUDE_NAMES, DEFLECTION, RATE_NAMES, STATE, STATE_UNITS, TELEMETRY_CHANNELS
from runtime import atomic_files
from runtime.sim.closed_loop_run import ClosedLoopResult
from runtime.sim.open_loop_run import Result

Array = npt.NDArray[np.float64]


def _unit(u: str) -> str:
    return u.replace("/", "_")


def state_columns() -> list[str]:
    """Column names of the plant state, units in the names (``H_m``, ``alpha_rad``, ...)."""
    return [f"{name}_{_unit(unit)}" for name, unit in zip(STATE, STATE_UNITS)]


def result_columns(r: Result) -> dict[str, Array]:
    """Columns of an open-loop result: time, states, commanded and applied deflections, outputs."""
    cols: dict[str, Array] = {"t_s": r.t}
    for i, name in enumerate(state_columns()):
        cols[name] = r.x[:, i]
    for i, name in enumerate(DEFLECTION):
        cols[f"{name}_cmd_rad"] = r.delta_cmd[:, i]
    for i, name in enumerate(DEFLECTION):
        cols[f"{name}_applied_rad"] = r.out["delta_applied"][:, i]
    cols["mach"] = r.out["mach"][:, 0]
    cols["qbar_Pa"] = r.out["qbar"][:, 0]
    for i, name in enumerate(("pitch", "yaw", "roll")):
        cols[f"{name}_rad"] = r.out["euler"][:, i]
    for i, name in enumerate(ATTITUDE_NAMES):
        cols[f"d1_{name}_rad_s"] = r.out["d1"][:, i]
    for i, name in enumerate(RATE_NAMES):
        cols[f"d2_{name}_rad_s2"] = r.out["d2"][:, i]
    return cols


def write_csv(path: Path, columns: dict[str, Array]) -> Path:
    """Write equal-length columns with a header row; floats in repr precision (round-trip exact).
    The file is written whole or not at all (:func:`runtime.atomic_files.replace_with`: a full disk
    raises :class:`runtime.atomic_files.NotWritten` naming it, never leaves a truncated table)."""
    names = list(columns)
    n = {len(v) for v in columns.values()}
    if len(n) != 1:
        raise ValueError(f"columns differ in length: { {k: len(v) for k, v in columns.items()} }")
    path.parent.mkdir(parents=True, exist_ok=True)

    def write(tmp: Path) -> None:
        with tmp.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(names)
            for row in zip(*(columns[k] for k in names)):
                w.writerow([repr(float(v)) for v in row])

    atomic_files.replace_with(path, write)
    return path


def read_csv(path: Path) -> dict[str, Array]:
    """Read a file written by :func:`write_csv` back into columns."""
    with path.open(newline="") as fh:
        rows = list(csv.reader(fh))
    names, data = rows[0], np.array([[float(v) for v in r] for r in rows[1:]], dtype=np.float64)
    return {k: data[:, i] for i, k in enumerate(names)}


def closed_loop_columns(r: ClosedLoopResult) -> dict[str, Array]:
    """Columns of a closed-loop run: time, plant states, commands, Md, then every telemetry signal,
    each column named signal_channel_unit (:data:`model.layout.TELEMETRY_CHANNELS`: ``x1r_gammaV_rad``,
    ``delta_x_rad``, ``d2_true_wz1_rad_s2``, ``mode_beta_flag``)."""
    n = r.t.size
    cols: dict[str, Array] = {"t_s": r.t}
    for i, name in enumerate(state_columns()):
        cols[name] = r.x[:n, i]
    for i, name in enumerate(ATTITUDE_NAMES):
        cols[f"command_{name}_rad"] = r.command[:, i]
    for i, name in enumerate("xyz"):
        cols[f"Md_{name}_N_m"] = r.md[:, i]
    for key, val in r.telemetry.items():
        chans, units = TELEMETRY_CHANNELS[key]
        for i in range(val.shape[1]):
            cols["_".join(p for p in (key, chans[i], _unit(units[i])) if p)] = val[:, i]
    return cols
