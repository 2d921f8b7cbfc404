"""U.S. Standard Atmosphere 1976, symbolic (docs/plant.md §6).

All seven layers up to the model's top at geopotential altitude 84 852 m (geometric
:data:`Z_TOP` ≈ 86 000 m). Inputs are geometric altitudes z [m]; outputs SI: temperature [K],
pressure [Pa], density [kg/m³], speed of sound [m/s].

Outside the model (z < 0 or z > :data:`Z_TOP`) the model does **not** extrapolate: every
output is NaN and the ``in_range`` flag is 0, so that a value from outside can never be used
unnoticed; the plant step propagates the flag (``ok``) and the runtime turns it into an error
naming the altitude.

The layer that holds the altitude is found first and its base values (Hb, lapse, Tb, pb) are
selected as constants; the pressure is then one exponential of one logarithm,

    p = pb·exp(−g0/(R·L)·ln(T/Tb))   (lapse L ≠ 0),    p = pb·exp(−g0·(Hg − Hb)/(R·Tb))   (L = 0),

written as pb·exp(c·ln(T/Tb) + k·(Hg − Hb)) with (c, k) = (−g0/(R·L), 0) or (0, −g0/(R·Tb)), so
that the isothermal layers take ln 1 = 0. Evaluating every layer's formula and selecting one
cost five ``pow`` and two ``exp`` in every plant stage and controller step; this costs one ``log``
and one ``exp``. The geopotential altitude is clamped into [0, Hg_top] before the selection, so
the logarithm never sees a non-positive temperature ratio, even for the NaN-flagged outside.
"""

from __future__ import annotations

import math

import casadi as ca

R0_GEOPOTENTIAL = 6_356_766.0  # R0' [m], geopotential radius of US76
G0 = 9.80665  # [m/s²]
R_AIR = 287.05287  # [J/(kg·K)]
GAMMA_AIR = 1.4
T0 = 288.15  # [K]
P0 = 101_325.0  # [Pa]

#: (base geopotential altitude [m], lapse rate [K/m]) of the seven layers.
LAYERS = (
    (0.0, -0.0065),
    (11_000.0, 0.0),
    (20_000.0, 0.001),
    (32_000.0, 0.0028),
    (47_000.0, 0.0),
    (51_000.0, -0.0028),
    (71_000.0, -0.002),
)
HG_TOP = 84_852.0  # [m] geopotential top of the model
Z_TOP = R0_GEOPOTENTIAL * HG_TOP / (R0_GEOPOTENTIAL - HG_TOP)  # [m] geometric top (≈ 86 000)


def _layer_bases() -> list[tuple[float, float, float, float, float]]:
    """(Hb, Ht, lapse, Tb, pb) of each layer, chained from sea level (plain floats)."""
    out = []
    tb, pb = T0, P0
    for i, (hb, lapse) in enumerate(LAYERS):
        ht = LAYERS[i + 1][0] if i + 1 < len(LAYERS) else HG_TOP
        out.append((hb, ht, lapse, tb, pb))
        dh = ht - hb
        if lapse == 0.0:
            pb = pb * math.exp(-G0 * dh / (R_AIR * tb))
        else:
            tt = tb + lapse * dh
            pb = pb * (tt / tb) ** (-G0 / (R_AIR * lapse))
        tb = tb + lapse * dh
    return out


BASES = _layer_bases()


def _layer_constants(base: tuple[float, float, float, float, float]
                     ) -> tuple[float, float, float, float, float, float]:
    """(Hb, lapse, Tb, pb, c, k) of a layer: ln(p/pb) = c·ln(T/Tb) + k·(Hg − Hb) inside it."""
    hb, _, lapse, tb, pb = base
    if lapse == 0.0:
        return hb, lapse, tb, pb, 0.0, -G0 / (R_AIR * tb)
    return hb, lapse, tb, pb, -G0 / (R_AIR * lapse), 0.0


def geopotential(z: ca.SX) -> ca.SX:
    """Geopotential altitude Hg = R0'·z/(R0' + z) [m] of a geometric altitude z [m]."""
    return R0_GEOPOTENTIAL * z / (R0_GEOPOTENTIAL + z)


def us76(z: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX, ca.SX]:
    """US76 at geometric altitude ``z`` [m].

    Returns (temperature [K], pressure [Pa], density [kg/m³], speed of sound [m/s], in_range),
    with in_range = 1 for 0 ≤ z ≤ Z_TOP and NaN outputs otherwise.
    """
    hg = ca.fmin(ca.fmax(geopotential(z), 0.0), HG_TOP)
    # base values of the layer holding hg: from the top down, a lower layer wins below its top
    sel: list[ca.SX | float] = list(_layer_constants(BASES[-1]))
    for base in reversed(BASES[:-1]):
        below_top = hg < base[1]
        sel = [ca.if_else(below_top, new, old) for new, old in zip(_layer_constants(base), sel)]
    hb, lapse, tb, pb, c, k = sel
    dh = hg - hb
    temp = tb + lapse * dh
    pres = pb * ca.exp(c * ca.log(temp / tb) + k * dh)
    in_range = ca.logic_and(z >= 0.0, z <= Z_TOP)
    nan = ca.SX(float("nan"))
    temp = ca.if_else(in_range, temp, nan)
    pres = ca.if_else(in_range, pres, nan)
    rho = pres / (R_AIR * temp)
    sound = ca.sqrt(GAMMA_AIR * R_AIR * temp)
    return temp, pres, rho, sound, in_range
