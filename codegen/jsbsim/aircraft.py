"""A vehicle file as a JSBSim aircraft (``fdm_config``): the same mass, inertia, reference geometry,
lift and drag fits, moment and control tables, on the same planet, for an engine written by others.

The aerodynamics are those of :mod:`model.aerodynamics` (docs/plant.md §5) in JSBSim's function
language, term for term; the round-trip test (``tests/codegen/test_jsbsim_aircraft.py``) holds the
two equal at grid and off-grid points, so that the equations keep one meaning.

Axes. JSBSim's body axes are x forward, y right, z down; the model's (GB/T 14410) x1 forward, y1
up, z1 right. So p = ωx1, q = ωz1, r = −ωy1, and the moments L = Mx1, M = Mz1, N = −My1; α and β
have the same signs in both (docs/plant.md §1). The lift and drag act in JSBSim's wind axes
(``LIFT`` up, ``DRAG`` aft), the side force Z along +z3 (``SIDE``, right). The inertia's
principal moments map Jx1 → Ixx, Jz1 → Iyy, Jy1 → Izz.

Deflections. The model's δx, δy, δz (aileron, rudder, elevator; its signs, docs/plant.md §5) are
the properties ``fcs/hgv-delta-x-rad``, ``-y-``, ``-z-``: the driver writes them, saturated at the
vehicle's limits as the model saturates them (no JSBSim FCS). The disturbance moment Md [N·m,
body axes] enters through ``hgv/md-x-nm``, ``-y-``, ``-z-``.

Dispersions. The plant's aerodynamic dispersions (:data:`model.aerodynamics.SCALES`) and its
density scale are properties of the aircraft, ``hgv/plant/<name>`` (1 unless written), multiplying
the same terms as in :func:`model.aerodynamics.aero_loads`; the density's multiplies q̄ in every
aerodynamic load (not in Md: the model scales the density, and Md is a moment). JSBSim reads the
mass and the inertia from the file only, so their scales (:data:`FILE_PARAMS`) are written into a
run's own file (:func:`aircraft_xml`'s ``scales``).

Planet. Spherical (R0 = 6371 km, :data:`model.plant.R_EARTH`), not rotating, μ of
:data:`model.plant.MU_EARTH`, no J2, so that JSBSim's GM/r² gravity (``simulation/gravity-model``
0) is the model's; JSBSim's US 1976 atmosphere stands for :mod:`model.atmosphere`.

Units: JSBSim reads ``unit=`` attributes (M, M2, KG, KG*M2, M3/SEC2) and works in feet, slugs and
pounds inside; the aerodynamic functions give pounds and foot-pounds from ``aero/qbar-psf`` and
the ``metrics/`` areas and lengths, so no conversion constant is written but the areas' ratio and
the newton-metre to foot-pound factor of Md.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Mapping
from xml.sax.saxutils import escape

from model.aerodynamics import SCALES
from model.plant import MU_EARTH, R_EARTH
from model.vehicle import Vehicle

#: The deflection properties the driver writes [rad], in the model's signs: aileron, rudder, elevator.
DEFLECTIONS = ("fcs/hgv-delta-x-rad", "fcs/hgv-delta-y-rad", "fcs/hgv-delta-z-rad")
#: The disturbance moment's properties [N·m], the model's body axes x1, y1, z1.
DISTURBANCE = ("hgv/md-x-nm", "hgv/md-y-nm", "hgv/md-z-nm")
#: A vehicle's name that is a JSBSim aircraft's folder and file name as it is (lower case; no separator,
#: no ".."): another would put the aircraft's file outside the folder it is written into.
AIRCRAFT_NAME = re.compile(r"[a-z0-9_][a-z0-9_-]*")
#: The plant dispersions JSBSim reads from the aircraft's properties, by plant parameter
#: (:data:`model.layout.PLANT_PARAM`): each 1 unless written.
PLANT_PROPERTIES = {name: f"hgv/plant/{name}" for name in (*SCALES, "density_scale")}
#: The plant dispersions an aircraft file carries (JSBSim reads the mass and inertia from the file only).
FILE_PARAMS = ("inertia_scale_x", "inertia_scale_y", "inertia_scale_z", "mass_scale")
#: One newton-metre in foot-pounds (JSBSim's own factor, ``convert["N*M"]["FT*LBS"]``).
FTLB_PER_NM = 1.0 / 1.35581795
#: One slug·ft² in kg·m², exact (a slug is 1 lbf·s²/ft: 0.45359237 kg × 9.80665 m/s² / 0.3048 m/s²·ft, times
#: 0.3048² m²/ft²). JSBSim's own ``KG*M2`` factor is 1.35594, 9e-5 too large: the inertia is written in
#: slug·ft² so that JSBSim's vehicle turns as the model's does.
KG_M2_PER_SLUG_FT2 = 0.45359237 * 9.80665 / 0.3048 * 0.3048**2


def _n(x: float) -> str:
    """A number written so that JSBSim reads back the same double (Python's shortest repr)."""
    return repr(float(x))


def _table(name: str, veh: Vehicle) -> str:
    """The coefficient table ``name`` (rows α [rad], columns Mach), JSBSim's 2-D table, read at the
    clamped edge outside the grid as the model reads it."""
    rows = veh.tables[name]
    head = "        " + "".join(f" {_n(m):>22}" for m in veh.table_mach)
    body = "\n".join(f"        {_n(a):>22}" + "".join(f" {_n(v):>22}" for v in row)
                     for a, row in zip(veh.table_alpha, rows))
    return (f'<table name="hgv/table/{name}">\n'
            '      <independentVar lookup="row">aero/alpha-rad</independentVar>\n'
            '      <independentVar lookup="column">velocities/mach</independentVar>\n'
            f"      <tableData>\n{head}\n{body}\n      </tableData>\n    </table>")


def _product(*terms: str) -> str:
    return "<product>" + "".join(terms) + "</product>"


def _p(name: str) -> str:
    return f"<property>{name}</property>"


def _v(x: float) -> str:
    return f"<value>{_n(x)}</value>"


def _function(name: str, description: str, body: str) -> str:
    return (f'    <function name="hgv/{name}">\n      <description>{escape(description)}</description>\n'
            f"      {body}\n    </function>")


def _scaled(veh: Vehicle, scales: Mapping[str, float]) -> Vehicle:
    """``veh`` with its inertia and mass multiplied by ``scales``' :data:`FILE_PARAMS` (1 if missing)."""
    unknown = sorted(set(scales) - set(FILE_PARAMS))
    if unknown:
        raise ValueError(f"scales: {unknown[0]!r} is not a plant parameter of the file; use {list(FILE_PARAMS)}")
    k = {name: float(scales.get(name, 1.0)) for name in FILE_PARAMS}
    if all(v == 1.0 for v in k.values()):
        return veh
    jx, jy, jz = veh.inertia
    inertia = (jx * k["inertia_scale_x"], jy * k["inertia_scale_y"], jz * k["inertia_scale_z"])
    return dataclasses.replace(veh, inertia=inertia, mass=veh.mass * k["mass_scale"])


def aircraft_xml(veh: Vehicle, scales: Mapping[str, float] | None = None) -> str:
    """The JSBSim aircraft of ``veh``, as text (the same vehicle, the same bytes); ``scales``: the
    mass and inertia scales of a dispersed run (:data:`FILE_PARAMS`; none: the vehicle's own)."""
    veh = _scaled(veh, scales or {})
    ce = veh.control_effectiveness
    b, c = "metrics/bw-ft", "metrics/cbarw-ft"
    q_s = (_p("aero/qbar-psf"), _p(PLANT_PROPERTIES["density_scale"]), _p("metrics/Sw-sqft"))  # S_m
    area_ratio = veh.force_area / veh.moment_area  # S / S_m: lift and drag use S
    tables = {name: _table(name, veh) for name in veh.tables}
    wbx = _product(_p("velocities/p-aero-rad_sec"), _p("aero/bi2vel"))  # ω̄x = ωx1 b/(2V)
    wby = _product(_v(-1.0), _p("velocities/r-aero-rad_sec"), _p("aero/bi2vel"))  # ω̄y = ωy1 b/(2V), ωy1 = −r
    wbz = _product(_p("velocities/q-aero-rad_sec"), _p("aero/ci2vel"))  # ω̄z = ωz1 c/(2V)
    dx, dy, dz = (_p(d) for d in DEFLECTIONS)

    def k(name: str) -> str:
        return _p(PLANT_PROPERTIES[name])

    km, cc = k("moment_scale"), k("cross_coupling_scale")
    kc = (_v(ce), k("control_scale"))  # the vehicle's control effectiveness, then the dispersion's

    def term(table: str, *factors: str) -> str:
        return _product(tables[table], *factors)

    # the terms and scales of model.aerodynamics.aero_loads and control_matrix, one for one
    mx1 = "<sum>" + "".join((term("mx_b", km, k("static_scale_x"), _p("aero/beta-rad")),
                             term("mx_wx", km, k("damping_scale_x"), wbx), term("mx_wy", km, cc, wby),
                             term("mx_dx", dx, *kc, k("control_scale_x"), k("aileron_scale")),
                             term("mx_dy", dy, *kc, k("control_scale_x"), k("rudder_scale"), cc))) + "</sum>"
    my1 = "<sum>" + "".join((term("my_b", km, k("static_scale_y"), _p("aero/beta-rad")),
                             term("my_wy", km, k("damping_scale_y"), wby), term("my_wx", km, cc, wbx),
                             term("my_dx", dx, *kc, k("control_scale_y"), k("aileron_scale"), cc),
                             term("my_dy", dy, *kc, k("control_scale_y"), k("rudder_scale")))) + "</sum>"
    mz1 = "<sum>" + "".join((term("mz_a", km, k("static_scale_z"),
                                  f"<difference>{_p('aero/alpha-rad')}{_v(veh.balance_alpha)}</difference>"),
                             term("mz_wz", km, k("damping_scale_z"), wbz),
                             term("mz_dz", dz, *kc, k("control_scale_z"), k("elevator_scale")))) + "</sum>"
    side = "<sum>" + term("cz_b", km, _p("aero/beta-rad")) + term("cz_dy", dy, *kc, k("rudder_scale")) + "</sum>"
    mach, a_deg = _p("velocities/mach"), _p("aero/alpha-deg")
    cl = _product(k("lift_scale"), "<sum>" + "".join((
        _v(veh.lift.c0), _product(_v(veh.lift.c_alpha), a_deg),
        _product(_v(veh.lift.c_mach), "<exp>" + _product(_v(veh.lift.k_mach), mach) + "</exp>"))) + "</sum>")
    cd = _product(k("drag_scale"), "<sum>" + "".join((
        _v(veh.drag.c0), _product(_v(veh.drag.c_alpha2), a_deg, a_deg),
        _product(_v(veh.drag.c_mach), "<exp>" + _product(_v(veh.drag.k_mach), mach) + "</exp>"))) + "</sum>")
    md = [_product(_p(DISTURBANCE[i]), _v(FTLB_PER_NM)) for i in range(3)]
    j = veh.inertia
    out = [
        '<?xml version="1.0"?>',
        f'<fdm_config name="{escape(veh.name, {chr(34): "&quot;"})}" version="2.0" release="ALPHA">',  # an attribute
        "  <fileheader>",
        "    <author>written by codegen.jsbsim from the vehicle file; do not edit</author>",
        f"    <description>{escape(veh.description)}</description>",
        f"    <note>vehicle file sha256 {veh.digest}</note>",
        "  </fileheader>",
        "  <planet name=\"spherical, non-rotating Earth of the model\">",
        f'    <equatorial_radius unit="M">{_n(R_EARTH)}</equatorial_radius>',
        f'    <polar_radius unit="M">{_n(R_EARTH)}</polar_radius>',
        '    <rotation_rate unit="RAD/SEC">0.0</rotation_rate>',
        f'    <GM unit="M3/SEC2">{_n(MU_EARTH)}</GM>',
        "    <J2>0.0</J2>",
        "  </planet>",
        "  <metrics>",
        f'    <wingarea unit="M2">{_n(veh.moment_area)}</wingarea>',
        f'    <wingspan unit="M">{_n(veh.span)}</wingspan>',
        f'    <chord unit="M">{_n(veh.chord)}</chord>',
        '    <htailarea unit="M2">0.0</htailarea>',
        '    <htailarm unit="M">0.0</htailarm>',
        '    <vtailarea unit="M2">0.0</vtailarea>',
        '    <vtailarm unit="M">0.0</vtailarm>',
        *(f'    <location name="{n}" unit="M"><x>0.0</x><y>0.0</y><z>0.0</z></location>'
          for n in ("AERORP", "EYEPOINT", "VRP")),
        "  </metrics>",
        "  <mass_balance>",
        f'    <ixx unit="SLUG*FT2">{_n(j[0] / KG_M2_PER_SLUG_FT2)}</ixx>',
        f'    <iyy unit="SLUG*FT2">{_n(j[2] / KG_M2_PER_SLUG_FT2)}</iyy>',
        f'    <izz unit="SLUG*FT2">{_n(j[1] / KG_M2_PER_SLUG_FT2)}</izz>',
        '    <ixy unit="SLUG*FT2">0.0</ixy>',
        '    <ixz unit="SLUG*FT2">0.0</ixz>',
        '    <iyz unit="SLUG*FT2">0.0</iyz>',
        f'    <emptywt unit="KG">{_n(veh.mass)}</emptywt>',
        '    <location name="CG" unit="M"><x>0.0</x><y>0.0</y><z>0.0</z></location>',
        "  </mass_balance>",
        "  <ground_reactions/>",
        "  <propulsion/>",
        '  <flight_control name="none"/>',
        '  <aerodynamics name="the model\'s (docs/plant.md 5)">',
        *(f"    <property>{name}</property>" for name in (*DEFLECTIONS, *DISTURBANCE)),
        *(f'    <property value="1.0">{name}</property>' for name in PLANT_PROPERTIES.values()),
        _function("CL", "the lift coefficient (the CAV-H fit, alpha in degrees)", cl),
        _function("CD", "the drag coefficient (the CAV-H fit)", cd),
        _function("mx1", "the roll moment coefficient mx1 (model axes)", mx1),
        _function("my1", "the yaw moment coefficient my1 (model axes, y1 up)", my1),
        _function("mz1", "the pitch moment coefficient mz1", mz1),
        _function("cz", "the side-force coefficient (per S_m, along +z3)", side),
        '    <axis name="LIFT">',
        _function("lift_lbs", "L = q S CL", _product(*q_s, _v(area_ratio), _p("hgv/CL"))),
        "    </axis>",
        '    <axis name="DRAG">',
        _function("drag_lbs", "D = q S CD", _product(*q_s, _v(area_ratio), _p("hgv/CD"))),
        "    </axis>",
        '    <axis name="SIDE">',
        _function("side_lbs", "Z = q S_m cz", _product(*q_s, _p("hgv/cz"))),
        "    </axis>",
        '    <axis name="ROLL">',
        _function("roll_ftlbs", "L = Mx1 = q S_m b mx1 + Mdx",
                  f"<sum>{_product(*q_s, _p(b), _p('hgv/mx1'))}{md[0]}</sum>"),
        "    </axis>",
        '    <axis name="PITCH">',
        _function("pitch_ftlbs", "M = Mz1 = q S_m c mz1 + Mdz",
                  f"<sum>{_product(*q_s, _p(c), _p('hgv/mz1'))}{md[2]}</sum>"),
        "    </axis>",
        '    <axis name="YAW">',
        _function("yaw_ftlbs", "N = -My1 = -(q S_m b my1 + Mdy)",
                  f"<sum>{_product(_v(-1.0), *q_s, _p(b), _p('hgv/my1'))}{_product(_v(-1.0), md[1])}</sum>"),
        "    </axis>",
        "  </aerodynamics>",
        "</fdm_config>",
        "",
    ]
    return "\n".join(out)
