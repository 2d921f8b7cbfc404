"""The controller and the plant as FMUs, in closed loop under fmpy, with one changed parameter.

    python examples/fmu_closed_loop.py [OUT]

Builds ``hgv_controller.fmu`` and ``hgv_plant.fmu`` into OUT (default ``results/examples/fmu``; needs
``pip install '.[fmu]'``), then flies the nominal scenario with fmpy as the master: the command filter's
γV acceleration bound r_γV, the controller FMU's parameter ``controller_params.cmd_accel_rad_s2[0]``
(rad/s²), goes from the paper's 5 deg/s² to 4 deg/s². The same change flown by ``runtime.fly`` gives
the same flight bit for bit; the slower bank reversal shows in the time to reach −55°.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

import runtime
from runtime.embedded.fmu_build import build
from runtime.embedded.fmu_cosim import co_simulate, extracted

KEY = "controller_params.cmd_accel_rad_s2[0]"


def bank_time(t: np.ndarray, bank: np.ndarray, level_deg: float = -55.0) -> float:
    """The first time [s] the bank angle γV [rad] is below ``level_deg``."""
    return float(t[np.argmax(bank < math.radians(level_deg))])


def main(out: Path) -> None:
    fmus = build(out)
    paper = runtime.load_scenario("nominal")
    changed = runtime.load_scenario("nominal", overrides={KEY: math.radians(4.0)})
    handle, dirs = extracted(fmus)
    with handle:
        loops = {name: co_simulate(dirs["hgv_controller"], dirs["hgv_plant"], sc)
                 for name, sc in (("paper", paper), ("changed", changed))}
    flown = runtime.fly(changed)
    fmu = loops["changed"]
    diff = max(float(np.abs(fmu.x - flown.result.x).max()),
               float(np.abs(fmu.delta - flown.result.telemetry["delta"]).max()))
    for name, r in loops.items():
        print(f"FMU closed loop, {name:7s}: bank below -55 deg at {bank_time(r.t, r.x[:, 6]):5.2f} s, "
              f"final alpha {math.degrees(r.x[-1, 8]):7.4f} deg, peak |delta| "
              f"{math.degrees(float(np.abs(r.delta).max())):6.3f} deg, worst status {int(r.status.max())}")
    print(f"FMU loop against runtime.fly with the same change: largest difference {diff:.3g} (state and deflections)")
    print(f"FMUs in {out}: {', '.join(p.name for p in fmus.values())}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("results/examples/fmu"))
