"""Aerodynamic forces and moments of a vehicle (docs/plant.md §5, §7).

Flight condition: Mach Ma = V/a(H), dynamic pressure q = ½ρV² (US76, :mod:`model.atmosphere`).
Forces in the velocity frame: drag D along −x3, lift L along +y3, side force Z along +z3 [N]:

    D = q S CD(Ma, α),  L = q S CL(Ma, α),  Z = q S_m (C_z^β β + C_z^δy δy)

Moments in body axes [N·m], split as M = M0(Ω, ω, Ma) + Cδ(Ω, Ma)·δ (the paper's Cδ(Ω),
Section 3.1), with ω̄x,y = ω·b/(2V), ω̄z = ωz1·c/(2V):

    mx1 = m_x^β β + m_x^ω̄x ω̄x + m_x^ω̄y ω̄y + m_x^δx δx + m_x^δy δy          (× q S_m b)
    my1 = m_y^β β + m_y^ω̄y ω̄y + m_y^ω̄x ω̄x + m_y^δx δx + m_y^δy δy          (× q S_m b)
    mz1 = m_z^α (α − α_b) + m_z^ω̄z ω̄z + m_z^δz δz                          (× q S_m c)

The 15 coefficient tables are interpolated bilinearly in (α, Ma) with both arguments clamped
to the table's grid (docs/plant.md §7.3): the cell found by comparisons, its bilinear formula by a
switch (:func:`table_lookup`), the same doubles as CasADi's linear interpolant. The
six control tables are multiplied by the vehicle's ``control_effectiveness``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca

from model.atmosphere import us76
from model.units import RAD2DEG
from model.vehicle import TABLES, Vehicle

#: The plant dispersions :func:`aero_loads` reads (each 1 when not given).
SCALES = ("lift_scale", "drag_scale", "moment_scale", "control_scale",
          *(f"{q}_scale_{a}" for q in ("static", "damping", "control") for a in "xyz"), "cross_coupling_scale",
          "aileron_scale", "rudder_scale", "elevator_scale")


#: The cell lookups built so far, by table grid and data: one Function object per vehicle, so that
#: every generated function that reads the tables calls the same C (CasADi emits a Function once).
_LOOKUPS: dict[tuple[Any, ...], ca.Function] = {}


def _cell_function(veh: Vehicle, i: int, j: int) -> ca.Function:
    """The 15 table values on the cell α_i ≤ α ≤ α_i+1, Ma_j ≤ Ma ≤ Ma_j+1, its corners as constants.

    The arithmetic is CasADi's ``casadi_interpn``'s, operation for operation (the fractions
    t = (α − α_i)/(α_i+1 − α_i) and s likewise, the corner weights (1−t)(1−s), t(1−s), (1−t)s, ts
    summed in that order), so the result is the same double, up to the sign of a zero.
    """
    a, m = ca.SX.sym("alpha"), ca.SX.sym("mach")
    ga, gm = veh.table_alpha, veh.table_mach
    t = (a - ga[i]) / (ga[i + 1] - ga[i])
    s = (m - gm[j]) / (gm[j + 1] - gm[j])
    corners = (((0, 0), (1 - t) * (1 - s)), ((1, 0), t * (1 - s)), ((0, 1), (1 - t) * s), ((1, 1), t * s))
    out: list[ca.SX | float] = []
    for name in TABLES:
        acc: ca.SX | float = 0.0
        for (di, dj), weight in corners:
            acc = acc + weight * float(veh.tables[name][i + di][j + dj])
        out.append(acc)
    return ca.Function(f"hgv_aero_cell_{i}_{j}", [a, m], [ca.vertcat(*out)])


def table_lookup(veh: Vehicle) -> ca.Function:
    """(cell, α [rad], Ma) → the 15 table values in :data:`model.vehicle.TABLES` order.

    ``cell`` = i + (nα − 1)·j numbers the grid cell holding (α, Ma) (:func:`table_cell`). A CasADi
    switch over one :func:`_cell_function` per cell: the generated C jumps to the cell's bilinear
    formula, where a generic N-D interpolation would search the grid and loop over corners and
    tables. Wrapped in a function that is never inlined, so that the SX functions calling it keep
    one call (an inlined switch would evaluate every cell). The caller clamps the arguments.
    """
    key = (veh.table_alpha, veh.table_mach, tuple(veh.tables[n] for n in TABLES))
    if key not in _LOOKUPS:
        na, nm = len(veh.table_alpha), len(veh.table_mach)
        cells = [_cell_function(veh, i, j) for j in range(nm - 1) for i in range(na - 1)]
        switch = ca.Function.conditional("hgv_aero_cells", cells, cells[-1])
        k, a, m = ca.MX.sym("cell"), ca.MX.sym("alpha"), ca.MX.sym("mach")
        _LOOKUPS[key] = ca.Function("hgv_aero_tables", [k, a, m], [switch(k, a, m)], {"never_inline": True})
    return _LOOKUPS[key]


def table_cell(veh: Vehicle, alpha: ca.SX, mach: ca.SX) -> ca.SX:
    """The cell number i + (nα − 1)·j of a clamped (α, Ma): i counts the interior α breakpoints
    at or below α, j the interior Mach ones (the last cell holds the grid's far edges), as the
    atmosphere chooses its layer, by comparisons."""
    ga, gm = veh.table_alpha, veh.table_mach
    i = sum((alpha >= ga[k] for k in range(1, len(ga) - 1)), ca.SX(0))
    j = sum((mach >= gm[k] for k in range(1, len(gm) - 1)), ca.SX(0))
    return i + (len(ga) - 1) * j


def table_interpolant(veh: Vehicle) -> ca.Function:
    """CasADi's linear interpolant (α [rad], Ma) → the 15 table values, in :data:`TABLES` order.

    Values are flattened as CasADi expects: per grid point the 15 values, grid points with α
    varying fastest. The caller clamps the arguments.
    """
    values = [float(veh.tables[name][i][j]) for j in range(len(veh.table_mach))
              for i in range(len(veh.table_alpha)) for name in TABLES]
    return ca.interpolant("hgv_aero_interpolant", "linear", [list(veh.table_alpha), list(veh.table_mach)], values)


#: How :func:`coefficients` reads the tables; both give the same doubles (tested). ``"cells"``: the
#: switch over the cells' formulas (:func:`table_lookup`), about 250 x86-64 instructions a call in
#: the SIL (callgrind) and about 30 KB of code at -Os. ``"interpolant"``: CasADi's generic N-D
#: routine, about 700 instructions a call. The plant, which only the simulation runs, uses the
#: first; the embedded controller the second, so that the flight code stays within its footprint aim.
LOOKUPS = ("cells", "interpolant")


def coefficients(veh: Vehicle, alpha: ca.SX, mach: ca.SX, lookup: str = "cells") -> dict[str, ca.SX]:
    """The 15 table coefficients at clamp(α) and clamp(Ma) (docs/plant.md §7.3), by table name,
    read by ``lookup`` (:data:`LOOKUPS`)."""
    a = ca.fmin(ca.fmax(alpha, veh.table_alpha[0]), veh.table_alpha[-1])
    m = ca.fmin(ca.fmax(mach, veh.table_mach[0]), veh.table_mach[-1])
    if lookup == "cells":
        vals = table_lookup(veh)(table_cell(veh, a, m), a, m)
    elif lookup == "interpolant":
        vals = table_interpolant(veh)(ca.vertcat(a, m))
    else:
        raise ValueError(f"lookup must be one of {LOOKUPS}, got {lookup!r}")
    return {name: vals[k] for k, name in enumerate(TABLES)}


@dataclass
class FlightCondition:
    """Atmosphere and flight condition at (H, V): all symbolic."""

    density: ca.SX  # ρ [kg/m³], already multiplied by a density dispersion if any
    speed_of_sound: ca.SX  # [m/s]
    mach: ca.SX  # [-]
    qbar: ca.SX  # [Pa]
    in_range: ca.SX  # 1 inside the atmosphere model


def flight_condition(altitude: ca.SX, speed: ca.SX, density_scale: ca.SX | float = 1.0) -> FlightCondition:
    """Mach and dynamic pressure from US76 at altitude [m] and speed [m/s]."""
    _, _, rho, a, ok = us76(altitude)
    rho = rho * density_scale
    return FlightCondition(rho, a, speed / a, 0.5 * rho * speed**2, ok)


def lift_drag_coefficients(veh: Vehicle, alpha: ca.SX, mach: ca.SX) -> tuple[ca.SX, ca.SX]:
    """(CL, CD) of the CAV-H fits, α converted to degrees as the fits expect (docs/plant.md §7.1)."""
    a_deg = alpha * RAD2DEG
    cl = veh.lift.c0 + veh.lift.c_alpha * a_deg + veh.lift.c_mach * ca.exp(veh.lift.k_mach * mach)
    cd = veh.drag.c0 + veh.drag.c_alpha2 * a_deg**2 + veh.drag.c_mach * ca.exp(veh.drag.k_mach * mach)
    return cl, cd


@dataclass
class AeroLoads:
    """Aerodynamic forces [N] (velocity frame) and body moments [N·m] at one state."""

    drag: ca.SX
    lift: ca.SX
    side: ca.SX
    m0: ca.SX  # moments without the deflections, 3-vector
    c_delta: ca.SX  # Cδ, 3×3, so that the moment is m0 + c_delta·δ


def control_matrix(veh: Vehicle, c: dict[str, ca.SX], qbar: ca.SX, gain: ca.SX | float,
                   rows: tuple[Any, Any, Any] = (1.0, 1.0, 1.0), cross: Any = 1.0,
                   columns: tuple[Any, Any, Any] = (1.0, 1.0, 1.0)) -> ca.SX:
    """Cδ = q S_m · [[m_x^δx b, m_x^δy b, 0], [m_y^δx b, m_y^δy b, 0], [0, 0, m_z^δz c]] · gain,
    row i multiplied by ``rows[i]`` (a per-axis control-effectiveness scale), column j by
    ``columns[j]`` (a per-surface scale: aileron, rudder, elevator) and the roll-yaw cross terms
    m_x^δy, m_y^δx by ``cross`` (the cross-coupling scale)."""
    b, ch = veh.span, veh.chord
    return (qbar * veh.moment_area * gain) * ca.vertcat(
        ca.horzcat(rows[0] * columns[0] * c["mx_dx"] * b, rows[0] * columns[1] * cross * c["mx_dy"] * b, 0),
        ca.horzcat(rows[1] * columns[0] * cross * c["my_dx"] * b, rows[1] * columns[1] * c["my_dy"] * b, 0),
        ca.horzcat(0, 0, rows[2] * columns[2] * c["mz_dz"] * ch),
    )


def aero_loads(
    veh: Vehicle,
    alpha: ca.SX,
    beta: ca.SX,
    rates: ca.SX,
    speed: ca.SX,
    fc: FlightCondition,
    delta_y: ca.SX,
    scales: dict[str, ca.SX] | None = None,
) -> AeroLoads:
    """Forces and moments of docs/plant.md §5 at (α, β, ω, V) and the flight condition ``fc``.

    ``delta_y`` [rad] is the (saturated) rudder deflection, needed for the side force.
    ``scales`` holds the plant dispersions (:data:`model.layout.PLANT_PARAM`; missing ones are 1):
    ``lift_scale``, ``drag_scale``, ``moment_scale`` (all static and damping tables and the side
    force's β term) and ``control_scale`` (the control tables, on top of the vehicle's
    ``control_effectiveness``), then per moment axis x, y, z: ``static_scale_*`` (m_x^β, m_y^β,
    m_z^α), ``damping_scale_*`` (the direct damping m_x^ω̄x, m_y^ω̄y, m_z^ω̄z) and ``control_scale_*``
    (that axis's row of Cδ), and ``cross_coupling_scale`` (the roll-yaw cross terms m_x^ω̄y, m_y^ω̄x,
    m_x^δy, m_y^δx), and per control surface ``aileron_scale``, ``rudder_scale``, ``elevator_scale``:
    everything that surface makes (its column of Cδ, and for the rudder its side force c_z^δy).
    Each multiplies, so 1 leaves the plant bit for bit as it was.
    """
    k: dict[str, Any] = {name: 1.0 for name in SCALES}
    k.update(scales or {})
    c = coefficients(veh, alpha, fc.mach)
    cl, cd = lift_drag_coefficients(veh, alpha, fc.mach)
    kc = veh.control_effectiveness * k["control_scale"]
    km = k["moment_scale"]
    b, ch = veh.span, veh.chord
    qsm = fc.qbar * veh.moment_area
    wbx = rates[0] * b / (2.0 * speed)
    wby = rates[1] * b / (2.0 * speed)
    wbz = rates[2] * ch / (2.0 * speed)
    st = [k[f"static_scale_{a}"] for a in "xyz"]
    dm = [k[f"damping_scale_{a}"] for a in "xyz"]
    cc = k["cross_coupling_scale"]
    m0 = (qsm * km) * ca.vertcat(
        b * (st[0] * c["mx_b"] * beta + dm[0] * c["mx_wx"] * wbx + cc * c["mx_wy"] * wby),
        b * (st[1] * c["my_b"] * beta + dm[1] * c["my_wy"] * wby + cc * c["my_wx"] * wbx),
        ch * (st[2] * c["mz_a"] * (alpha - veh.balance_alpha) + dm[2] * c["mz_wz"] * wbz),
    )
    side = qsm * (km * c["cz_b"] * beta + kc * k["rudder_scale"] * c["cz_dy"] * delta_y)
    drag = fc.qbar * veh.force_area * cd * k["drag_scale"]
    lift = fc.qbar * veh.force_area * cl * k["lift_scale"]
    rows = (k["control_scale_x"], k["control_scale_y"], k["control_scale_z"])
    cols = (k["aileron_scale"], k["rudder_scale"], k["elevator_scale"])
    return AeroLoads(drag, lift, side, m0, control_matrix(veh, c, fc.qbar, kc, rows, cc, cols))


def control_effectiveness(veh: Vehicle, alpha: ca.SX, altitude: ca.SX, speed: ca.SX, lookup: str = "cells"
                          ) -> ca.SX:
    """Nominal Cδ(Ω) [N·m/rad] at a flight condition (the paper's C̄δ, Section 3.1).

    Depends on Ω only through α, and on the flight condition through q and Ma.
    """
    fc = flight_condition(altitude, speed)
    c = coefficients(veh, alpha, fc.mach, lookup)
    return control_matrix(veh, c, fc.qbar, veh.control_effectiveness)
