"""The controller's parameter vector: layout, defaults (paper Section 4) and valid ranges.

One table, the single source for the symbolic model (slices by name), the generated defaults
(``hgv_layout.h``), the runtime's validation and the scenario files' ``[controller]`` keys.
Channels: attitude Ω = [γV, β, α] (the paper's x1), body rates ω = [ωx1, ωy1, ωz1] (x2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

DEG = math.pi / 180.0

#: Largest sliding-window length accepted (the run-length form of the test has no storage limit).
WINDOW_MAX = 10_000


@dataclass(frozen=True)
class Entry:
    name: str
    default: tuple[float, ...]
    lo: float
    hi: float
    unit: str
    doc: str

    @property
    def size(self) -> int:
        return len(self.default)


TABLE: tuple[Entry, ...] = (
    Entry("period", (0.02,), 1e-4, 0.1, "s", "controller period T (paper: h = 0.02 s)"),
    Entry("cmd_accel", (5 * DEG, 20 * DEG, 20 * DEG), 1e-4, 10.0, "rad/s^2",
          "command-filter acceleration bound r per channel [gammaV, beta, alpha] (paper: r_gammaV = 5, "
          "r_alpha = 20 deg/s^2; r_beta not given, 20 deg/s^2)"),
    Entry("cmd_h0", (0.02,), 1e-4, 1.0, "s",
          "filter factor h0 of Han's tracking differentiator (not given by the paper; h0 >= period)"),
    Entry("k1_small", (1.0, 1.0, 1.0), 1e-3, 100.0, "1/s", "K1 while the NESO estimate is trusted"),
    Entry("k1_large", (1.5, 1.5, 1.5), 1e-3, 100.0, "1/s", "K1 while it is not (and in plain backstepping)"),
    Entry("k2_small", (1.0, 1.0, 1.0), 1e-3, 100.0, "1/s", "K2 while the NESO estimate is trusted"),
    Entry("k2_large", (5.0, 5.0, 5.0), 1e-3, 100.0, "1/s", "K2 while it is not (and in plain backstepping)"),
    Entry("pf_zeta", (1.0, 1.0, 1.0), 0.1, 10.0, "-", "pseudo-control filter damping ratio (eq. 36)"),
    Entry("pf_omega", (5.0, 5.0, 5.0), 0.1, 200.0, "rad/s", "pseudo-control filter natural frequency (eq. 36)"),
    Entry("pf_rate", (0.5, 0.5, 2.0), 1e-3, 100.0, "rad/s^2", "rate limits SR of the body-rate commands (eq. 36)"),
    Entry("pf_amp", (0.3, 0.1, 0.5), 1e-3, 10.0, "rad/s", "amplitude limits SM of the body-rate commands (eq. 36)"),
    Entry("neso1", (30.0, 50.0, 0.75, 1.5e-4), 0.0, math.inf, "-",
          "NESO group 1 (attitude, eq. 44): [beta1, beta2, a, delta]"),
    Entry("neso2", (100.0, 500.0, 0.65, 0.015), 0.0, math.inf, "-",
          "NESO group 2 (body rates, eq. 45): [beta3, beta4, a, delta]"),
    Entry("th1", (0.001, 0.001, 0.001), 0.0, 10.0, "rad",
          "thresholds Th1j on the attitude observation errors (eq. 51)"),
    Entry("th2", (0.005, 0.005, 0.005), 0.0, 10.0, "rad/s", "thresholds Th2j on the rate observation errors (eq. 51)"),
    Entry("window", (30.0,), 1.0, float(WINDOW_MAX), "samples",
          "sliding-window length N (integer; the paper leaves it open: see the README)"),
    Entry("use_neso", (1.0,), 0.0, 1.0, "-",
          "1: NESO-assisted variable structure; 0: plain backstepping (large gains)"),
)

NAMES = tuple(e.name for e in TABLE)
OFFSET: dict[str, int] = {}
_o = 0
for _e in TABLE:
    OFFSET[_e.name] = _o
    _o += _e.size
NPARAM = _o
DEFAULT = tuple(v for e in TABLE for v in e.default)
ENTRY = {e.name: e for e in TABLE}


def slice_of(name: str) -> slice:
    """Where parameter ``name`` sits in the flat vector."""
    e = ENTRY[name]
    return slice(OFFSET[name], OFFSET[name] + e.size)


def violations(p: list[float] | tuple[float, ...]) -> list[str]:
    """Every violated condition of a parameter vector, each naming the parameter (empty: valid)."""
    out: list[str] = []
    if len(p) != NPARAM:
        return [f"controller parameter vector must have {NPARAM} entries, got {len(p)}"]
    for e in TABLE:
        vals = p[slice_of(e.name)]
        for i, v in enumerate(vals):
            label = e.name if e.size == 1 else f"{e.name}[{i}]"
            if not math.isfinite(v):
                out.append(f"{label} must be finite, got {v}")
            elif not e.lo <= v <= e.hi:
                out.append(f"{label} = {v} must satisfy {e.lo:g} <= {label} <= {e.hi:g} [{e.unit}]")
    if out:
        return out
    per = p[OFFSET["period"]]
    if p[OFFSET["cmd_h0"]] < per:
        out.append(f"cmd_h0 = {p[OFFSET['cmd_h0']]} must be >= period = {per} (Han's TD needs h0 >= h)")
    w = p[OFFSET["window"]]
    if w != int(w):
        out.append(f"window = {w} must be an integer")
    if p[OFFSET["use_neso"]] not in (0.0, 1.0):
        out.append(f"use_neso = {p[OFFSET['use_neso']]} must be 0 or 1")
    for g in ("neso1", "neso2"):
        b1, b2, a, d = p[slice_of(g)]
        if not (b1 > 0 and b2 > 0):
            out.append(f"{g} gains must be > 0, got beta = {b1}, {b2}")
        if not 0.0 < a < 1.0:
            out.append(f"{g} exponent a = {a} must satisfy 0 < a < 1")
        if not d > 0.0:
            out.append(f"{g} delta = {d} must be > 0")
    return out
