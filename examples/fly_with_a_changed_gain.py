"""The paper's nominal case with one changed gain, as a table and a figure.

    python examples/fly_with_a_changed_gain.py [OUT]

The command filter's γV acceleration bound r_γV (``controller_params.cmd_accel_rad_s2[0]``, rad/s², the
unit of the scenario file) goes from the paper's 5 deg/s² to 4 deg/s²; both flights' metrics are
printed side by side, the changed flight's time series is written as CSV with pandas, and its
overview figure as PNG.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import runtime


def main(out: Path) -> None:
    paper = runtime.fly("nominal")
    changed = runtime.fly("nominal", overrides={"controller_params.cmd_accel_rad_s2[0]": math.radians(4.0)})
    for name in ("bank_rise_time_s", "bank_settling_time_s", "sideslip_peak_deg"):
        print(f"{name:24s} paper {paper.metrics[name]:8.4f}   r_gammaV = 4 deg/s^2 {changed.metrics[name]:8.4f}")
    out.mkdir(parents=True, exist_ok=True)
    table = changed.to_pandas()
    table.to_csv(out / "changed_gain.csv", index=False)
    changed.plot().savefig(out / "changed_gain.png", dpi=100)
    print(f"{len(table)} samples x {len(table.columns)} columns in {out / 'changed_gain.csv'}; "
          f"figure {out / 'changed_gain.png'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("results/examples"))
