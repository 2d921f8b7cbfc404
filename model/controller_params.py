"""The controller's parameter vector: layout, defaults (paper Section 4) and valid ranges.

One table, the single source for the symbolic model (slices by name), the generated defaults
(``hgv_layout.h``), the generated ``hgv_param_check`` (:mod:`model.interface`), the runtime's
validation and the scenario files' ``[controller_params]`` keys.
Channels: attitude Ω = [γV, β, α] (the paper's x1), body rates ω = [ωx1, ωy1, ωz1] (x2).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import casadi as ca

from model.units import DEG2RAD

#: Largest sliding-window length accepted (the run-length form of the test has no storage limit).
WINDOW_MAX = 10_000
#: Classical RK4 sub-steps per controller period of each continuous part of the controller
#: (:mod:`model.controller`). Few are enough at the defaults (:func:`observer_step`,
#: :func:`filter_step`; the controller page gives the values), and the parameter check refuses any
#: vector whose |hλ| exceeds :data:`RK4_STEP_BOUND`.
SUBSTEPS = {"neso1": 1, "neso2": 2, "pf": 1}
#: The largest |hλ| accepted for an RK4 sub-step (its stability region reaches 2.78 on the real
#: axis and 2.83 on the imaginary one; 2 keeps a margin for every direction in between).
RK4_STEP_BOUND = 2.0
#: Upper bound of every NESO entry. Every parameter has a finite upper bound so that no accepted
#: vector can overflow the arithmetic; the gains are bounded much more tightly by the sub-step
#: conditions (β1·T ≤ 2 per sub-step), δ (a width in rad or rad/s) and a < 1 by this one.
NESO_MAX = 1e6


#: A scenario key's suffix for each unit of the table: a ``[controller_params]`` key says its unit, as
#: the scenario's other keys do (``cmd_accel_rad_s2``); a dimensionless entry keeps its name. The NESO
#: gain vectors ``neso1`` and ``neso2`` ([beta1, beta2, a, delta]) are taken as the paper gives them.
UNIT_SUFFIX = {"s": "_s", "rad": "_rad", "rad/s": "_rad_s", "rad/s^2": "_rad_s2", "1/s": "_per_s",
               "samples": "_samples", "-": ""}


@dataclass(frozen=True)
class Entry:
    """One named block of the parameter vector: its defaults, closed range [lo, hi], unit and meaning."""

    name: str
    default: tuple[float, ...]
    lo: float
    hi: float
    unit: str
    doc: str

    @property
    def size(self) -> int:
        """Number of entries of the block."""
        return len(self.default)

    @property
    def key(self) -> str:
        """Its key in a scenario's ``[controller_params]`` table, in a campaign's dispersions and in an
        override: the name with its unit's suffix (:data:`UNIT_SUFFIX`)."""
        return self.name + UNIT_SUFFIX[self.unit]


TABLE: tuple[Entry, ...] = (
    Entry("period", (0.02,), 1e-4, 0.1, "s", "controller period T (paper: h = 0.02 s)"),
    Entry("cmd_accel", (5 * DEG2RAD, 20 * DEG2RAD, 20 * DEG2RAD), 1e-4, 10.0, "rad/s^2",
          "command-filter acceleration bound r per channel [gammaV, beta, alpha] (paper: r_gammaV = 5, "
          "r_alpha = 20 deg/s^2; r_beta not given, 20 deg/s^2)"),
    Entry("cmd_h0", (0.04,), 1e-4, 1.0, "s",
          "filter factor h0 of Han's tracking differentiator (not given by the paper; h0 >= period; "
          "2T: at h0 = T its acceleration chatters every period at the target, see docs/controller.md)"),
    Entry("cmd_governor", (0.8, 0.0), 0.0, 1.0, "-",
          "authority-aware command filter (not in the paper): [onset, span]; while the reference is faster "
          "than the floor speed the filter brakes it with the weight clip((rho - onset) / span, 0, 1), rho the "
          "largest unsaturated deflection demand |u_cmd_i| / delta_max_i; span = 0: off, the paper's filter"),
    Entry("cmd_governor_floor", (0.1,), 0.0, 1.0, "rad/s",
          "the authority-aware command filter's floor speed v0: it brakes no reference slower than this"),
    Entry("cmd_governor_scale", (1.0, 1.0, 1.0), 0.1, 10.0, "-",
          "the authority-aware command filter's demand scale per deflection [x, y, z] (not in the paper): its "
          "demand is rho = max_i |u_cmd_i| / (scale_i * delta_max_i); 1: the vehicle's limits"),
    Entry("cmd_governor_relief", (0.0, 0.0, 0.0), 0.0, 0.95, "-",
          "authority relief of the command filter (not in the paper), per channel [gammaV, beta, alpha]: at the "
          "governor's weight w a reference that speeds up does so at (1 - relief * w) times Han's acceleration; "
          "braking is untouched; 0: the paper's filter"),
    Entry("k1_small", (1.0, 1.0, 1.0), 1e-3, 100.0, "1/s", "K1 while the NESO estimate is trusted"),
    Entry("k1_large", (1.5, 1.5, 1.5), 1e-3, 100.0, "1/s", "K1 while it is not (and in plain backstepping)"),
    Entry("k2_small", (1.0, 1.0, 1.0), 1e-3, 100.0, "1/s", "K2 while the NESO estimate is trusted"),
    Entry("k2_large", (5.0, 5.0, 5.0), 1e-3, 100.0, "1/s", "K2 while it is not (and in plain backstepping)"),
    Entry("pf_zeta", (1.0, 1.0, 1.0), 0.1, 10.0, "-", "pseudo-control filter damping ratio (eq. 36)"),
    Entry("pf_omega", (5.0, 5.0, 5.0), 0.1, 200.0, "rad/s", "pseudo-control filter natural frequency (eq. 36)"),
    Entry("pf_rate", (0.5, 0.5, 2.0), 1e-3, 100.0, "rad/s^2", "rate limits SR of the body-rate commands (eq. 36)"),
    Entry("pf_amp", (0.3, 0.1, 0.5), 1e-3, 10.0, "rad/s", "amplitude limits SM of the body-rate commands (eq. 36)"),
    Entry("neso1", (30.0, 50.0, 0.75, 1.5e-4), 0.0, NESO_MAX, "-",
          "NESO group 1 (attitude, eq. 44): [beta1, beta2, a, delta]"),
    Entry("neso2", (100.0, 500.0, 0.65, 0.015), 0.0, NESO_MAX, "-",
          "NESO group 2 (body rates, eq. 45): [beta3, beta4, a, delta]"),
    Entry("th1", (0.001, 0.001, 0.001), 0.0, 10.0, "rad",
          "thresholds Th1j on the attitude observation errors (eq. 51)"),
    Entry("th2", (0.005, 0.005, 0.005), 0.0, 10.0, "rad/s", "thresholds Th2j on the rate observation errors (eq. 51)"),
    Entry("window", (20.0,), 1.0, float(WINDOW_MAX), "samples",
          "sliding-window length N (integer; the paper leaves it open: see docs/controller.md)"),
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
#: The scenario keys, in the table's order, and each key's entry.
KEYS = tuple(e.key for e in TABLE)
BY_KEY = {e.key: e for e in TABLE}
#: An entry's name where it is not its key: a scenario that writes the name is told the key.
RENAMED = {e.name: e.key for e in TABLE if e.name != e.key}


def slice_of(name: str) -> slice:
    """Where parameter ``name`` sits in the flat vector."""
    e = ENTRY[name]
    return slice(OFFSET[name], OFFSET[name] + e.size)


@dataclass(frozen=True)
class Condition:
    """One condition a parameter vector must meet: ``label = value must satisfy text``."""

    label: str
    index: int  # the entry the condition is about
    text: str
    predicate: Callable[[Any], Any]  # p (SX or DM) -> 1 when met
    #: the quantity the condition bounds, p -> value, where it is not the entry itself (a sub-step's |h·λ|)
    quantity: Callable[[Any], Any] | None = None

    def value(self, p: Any) -> Any:
        """What a message quotes for ``p``: the bounded quantity, else the entry ``p[index]``."""
        return p[self.index] if self.quantity is None else self.quantity(p)


def _range(lo: float, hi: float, i: int) -> Callable[[Any], Any]:
    return lambda p: ca.logic_and(p[i] >= lo, p[i] <= hi)  # false for NaN


def _positive(i: int) -> Callable[[Any], Any]:
    return lambda p: p[i] > 0


def _open_unit(i: int) -> Callable[[Any], Any]:
    return lambda p: ca.logic_and(p[i] > 0, p[i] < 1)


def conditions() -> list[Condition]:
    """Every condition, in the order of the codes ``hgv_param_check`` returns (code = position + 1)."""
    out = []
    for e in TABLE:
        for k in range(e.size):
            i = OFFSET[e.name] + k
            label = e.key if e.size == 1 else f"{e.key}[{k}]"
            out.append(Condition(label, i, f"{e.lo:g} <= {label} <= {e.hi:g} [{e.unit}]", _range(e.lo, e.hi, i)))
    per, h0, win, use = OFFSET["period"], OFFSET["cmd_h0"], OFFSET["window"], OFFSET["use_neso"]
    out.append(Condition("cmd_h0_s", h0, "cmd_h0_s >= period_s (Han's tracking differentiator needs h0 >= h)",
                         lambda p: p[h0] >= p[per]))
    out.append(Condition("window_samples", win, "window_samples is an integer",
                         lambda p: ca.floor(p[win]) == p[win]))
    out.append(Condition("use_neso", use, "use_neso is 0 or 1", lambda p: ca.logic_or(p[use] == 0, p[use] == 1)))
    for g in ("neso1", "neso2"):
        o = OFFSET[g]
        out.append(Condition(f"{g} gain beta1", o, "beta1 > 0", _positive(o)))
        out.append(Condition(f"{g} gain beta2", o + 1, "beta2 > 0", _positive(o + 1)))
        out.append(Condition(f"{g} exponent a", o + 2, "0 < a < 1", _open_unit(o + 2)))
        out.append(Condition(f"{g} delta", o + 3, "delta > 0", _positive(o + 3)))
    for g in ("neso1", "neso2"):
        out.append(Condition(f"{g} observer sub-step", OFFSET["period"],
                             f"|lambda| * period / {SUBSTEPS[g]} <= {RK4_STEP_BOUND:g}, lambda the fastest mode of the "
                             f"linear zone, s^2 + beta1 s + beta2 / delta^(1 - a) (RK4 stability)",
                             _observer_step_stable(g), _observer_step_of(g)))
    for k in range(3):
        out.append(Condition(f"pf_omega_rad_s[{k}] filter sub-step", OFFSET["pf_omega"] + k,
                             f"|lambda| * period / {SUBSTEPS['pf']} <= {RK4_STEP_BOUND:g}, lambda the fastest mode of "
                             f"s^2 + 2 zeta omega s + omega^2 (RK4 stability)", _filter_step_stable(k),
                             _filter_step_of(k)))
    return out


def fastest_mode(c1: Any, c0: Any) -> Any:
    """The largest |λ| of λ² + c1·λ + c0 = 0 for c1, c0 > 0 (SX or DM)."""
    disc = c1 * c1 - 4.0 * c0
    return ca.if_else(disc >= 0, (c1 + ca.sqrt(ca.fmax(disc, 0.0))) / 2.0, ca.sqrt(c0))


def observer_step(p: Any, group: str) -> Any:
    """|hλ| of one RK4 sub-step of NESO ``group`` ("neso1" or "neso2") for the parameter vector
    ``p``: λ the fastest mode of its linear zone, s² + β1·s + β2/δ^(1−a) (fal's slope there times
    β2), h the period over the group's :data:`SUBSTEPS`."""
    o, per = OFFSET[group], OFFSET["period"]
    gain = p[o + 1] / p[o + 3] ** (1.0 - p[o + 2])
    return fastest_mode(p[o], gain) * p[per] / SUBSTEPS[group]


def filter_step(p: Any, k: int) -> Any:
    """|hλ| of one RK4 sub-step of the pseudo-control filter's channel ``k`` (0-2) for ``p``: λ the
    fastest mode of s² + 2ζω·s + ω², h the period over the filter's :data:`SUBSTEPS`."""
    zeta, omega, per = OFFSET["pf_zeta"] + k, OFFSET["pf_omega"] + k, OFFSET["period"]
    return fastest_mode(2.0 * p[zeta] * p[omega], p[omega] ** 2) * p[per] / SUBSTEPS["pf"]


def _observer_step_of(group: str) -> Callable[[Any], Any]:
    return lambda p: observer_step(p, group)


def _filter_step_of(k: int) -> Callable[[Any], Any]:
    return lambda p: filter_step(p, k)


def _observer_step_stable(group: str) -> Callable[[Any], Any]:
    return lambda p: observer_step(p, group) <= RK4_STEP_BOUND  # false for NaN


def _filter_step_stable(k: int) -> Callable[[Any], Any]:
    return lambda p: filter_step(p, k) <= RK4_STEP_BOUND


CONDITIONS = conditions()
