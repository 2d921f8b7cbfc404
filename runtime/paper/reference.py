"""The paper's reported numbers (Section 4), the yardstick of the comparison report.

The paper's initial state (its Table 2) and its nominal maneuver are not repeated here: they are
the shipped scenario ``nominal`` (``runtime/sim/scenarios/nominal.toml``), whose ``[initial]``
table is Table 2; :func:`table2_state` reads it from there.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from runtime.sim import scenario

#: The paper's nominal-case results (50 km, 5000 m/s): rise and settling times [s], overshoots and
#: the sideslip peak [deg], the peak body rates [roll, yaw, pitch] [rad/s].
PAPER = {
    "alpha_rise_time_s": 1.4, "alpha_settling_time_s": 4.0, "alpha_overshoot_deg": 0.148,
    "bank_rise_time_s": 7.5, "bank_settling_time_s": 8.47, "bank_overshoot_deg": 2.6, "sideslip_peak_deg": 2.33,
    "max_body_rate_rad_s": [-0.31, 0.1, 0.29],
}
#: The paper's steady-state accuracy claim: every attitude channel within this [deg].
STEADY_STATE_BOUND_DEG = 0.05
#: The scenarios of the comparison: the nominal case, its plain-backstepping baseline, the second condition.
SCENARIOS = ("nominal", "backstepping", "low-fast")


def table2_state() -> npt.NDArray[np.float64]:
    """The paper's Table 2 initial plant state (12, SI and rad): the nominal scenario's."""
    return scenario.load("nominal").x0.copy()
