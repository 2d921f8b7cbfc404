"""How many RK4 steps of the plant a controller period needs: the closed loop against the reference.

For the nominal scenario and its four single changes (:data:`CHANGES`), the closed loop with 1, 2
and 4 plant RK4 steps per period (:data:`SUBSTEPS`; CasADi's evaluation of the same closed-loop
step the generated code is made of), each against the continuous-time reference
(:mod:`runtime.sim.reference_run`): the largest attitude and deflection differences over the run
[deg]. The controller's own discrete realisation is in every one of them; what changes between
the rows is the plant's integration alone. ``python -m runtime.sim.substep_study`` prints the table.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from typing import Any

import numpy as np

from model import controller_params as cp
from model.interface import PLANT_SUBSTEPS
from model.layout import ATTITUDE, PLANT_PARAM
from model.units import RAD2DEG
from runtime import strict_json
from runtime.sim.closed_loop_run import simulate
from runtime.sim.reference_run import simulate_reference
from runtime.sim.scenario import Scenario, load

#: The single changes of the nominal scenario the controller must fly (and the tests fly).
CHANGES = ("none", "moments x1.2", "control effectiveness x0.8", "disturbance x2", "window N = 10")
#: The plant RK4 steps per period compared.
SUBSTEPS = (1, 2, 4)


def single_change(change: str, sc: Scenario | None = None) -> Scenario:
    """The nominal scenario (or ``sc``) with one change of :data:`CHANGES`."""
    sc = load("nominal") if sc is None else sc
    p, pp = sc.params.copy(), sc.plant_params.copy()
    if change == "moments x1.2":
        pp[PLANT_PARAM.index("moment_scale")] = 1.2
    elif change == "control effectiveness x0.8":
        pp[PLANT_PARAM.index("control_scale")] = 0.8
    elif change == "disturbance x2":
        sc = dataclasses.replace(sc, md=2.0 * sc.md)
    elif change == "window N = 10":
        p[cp.OFFSET["window"]] = 10.0
    elif change != "none":
        raise ValueError(f"change must be one of {CHANGES}, got {change!r}")
    return dataclasses.replace(sc, params=p, plant_params=pp)


def _max_abs(a: np.ndarray) -> float:
    return float(np.max(np.abs(a))) if a.size and np.isfinite(a).all() else math.nan


def study(changes: tuple[str, ...] = CHANGES, substeps: tuple[int, ...] = SUBSTEPS) -> dict[str, Any]:
    """The differences to the reference for each change and each number of plant steps."""
    rows = []
    for change in changes:
        sc = single_change(change)
        ref = simulate_reference(sc)
        row: dict[str, Any] = {"change": change, "reference_finite": ref.finite}
        runs = {m: simulate(sc, None, "casadi", plant_substeps=m) for m in substeps}
        finest = runs[max(substeps)]
        for m, r in runs.items():
            n = min(r.x.shape[0], ref.delta.shape[0])
            k = min(r.x.shape[0], finest.x.shape[0])
            row[str(m)] = {"status": r.status,
                           "attitude_deg": _max_abs((r.x[:n, ATTITUDE] - ref.x[:n, ATTITUDE]) * RAD2DEG),
                           "deflection_deg": _max_abs((r.telemetry["delta"][:n] - ref.delta[:n]) * RAD2DEG),
                           # the plant's own integration error: against the loop with the most steps
                           "attitude_to_finest_deg": _max_abs((r.x[:k, ATTITUDE] - finest.x[:k, ATTITUDE]) * RAD2DEG),
                           "deflection_to_finest_deg": _max_abs(
                               (r.telemetry["delta"][:k] - finest.telemetry["delta"][:k]) * RAD2DEG)}
        rows.append(row)
    return {"generated": PLANT_SUBSTEPS, "substeps": list(substeps), "rows": rows}


def table(res: dict[str, Any]) -> str:
    """The study as a Markdown table: attitude / deflection difference [deg] to the reference, and
    to the loop with the most plant steps (the plant's integration error alone)."""
    finest = max(res["substeps"])
    head = " | ".join(f"{m} step{'s' if m > 1 else ''}: to the reference; to {finest} steps" for m in res["substeps"]
                      if m != finest) + f" | {finest} steps: to the reference"
    lines = [f"| case | {head} |", "|---|" + "---|" * len(res["substeps"])]
    for r in res["rows"]:
        cells = []
        for m in res["substeps"]:
            c = r[str(m)]
            cell = f"{c['attitude_deg']:.2g} / {c['deflection_deg']:.2g}"
            if m != finest:
                cell += f"; {c['attitude_to_finest_deg']:.2g} / {c['deflection_to_finest_deg']:.2g}"
            cells.append(cell + ("" if c["status"] == "ok" else f" ({c['status'].split(':')[0]})"))
        lines.append(f"| {r['change']} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m runtime.sim.substep_study", description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print the result as JSON")
    args = ap.parse_args(argv)
    res = study()
    print(strict_json.dumps(res) if args.json else table(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
