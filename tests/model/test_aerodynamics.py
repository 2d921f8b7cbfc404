"""Aerodynamics against docs/plant.md §5, §7.1 and Appendix A."""

from __future__ import annotations

import dataclasses
import math

import casadi as ca
import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

from model.aerodynamics import LOOKUPS, coefficients
from model.layout import PLANT_PARAM, PLANT_PARAM_DEFAULT
from model.vehicle import TABLES, Vehicle
from runtime.backend.binding import Library

DEG = math.pi / 180.0


def _coef_function(veh: Vehicle, lookup: str = "cells") -> ca.Function:
    a, m = ca.SX.sym("a"), ca.SX.sym("m")
    c = coefficients(veh, a, m, lookup)
    return ca.Function("c", [a, m], [ca.vertcat(*(c[t] for t in TABLES))])


def test_tables_interpolate_bilinearly_with_clamping(b1: Vehicle) -> None:
    f = _coef_function(b1)
    ga, gm = np.array(b1.table_alpha), np.array(b1.table_mach)
    mid_a, mid_m = 0.5 * (ga[1:] + ga[:-1]), 0.5 * (gm[1:] + gm[:-1])
    rng = np.random.default_rng(11)
    pts = [(a, m) for a in ga for m in gm] + [(a, m) for a in mid_a for m in mid_m]
    pts += [(rng.uniform(-5, 35) * DEG, rng.uniform(2, 30)) for _ in range(300)]  # outside too: clamped
    for k, name in enumerate(TABLES):
        ref = RegularGridInterpolator((ga, gm), np.array(b1.tables[name]), method="linear")
        for a, m in pts:
            want = ref([[np.clip(a, ga[0], ga[-1]), np.clip(m, gm[0], gm[-1])]])[0]
            got = float(f(a, m)[k])
            assert got == pytest.approx(want, rel=1e-12, abs=1e-15), (name, a / DEG, m)



def _casadi_interpolant(veh: Vehicle) -> ca.Function:
    """CasADi's generic linear interpolant over the same tables: the reference of the cell lookup."""
    values = np.empty((len(veh.table_mach), len(veh.table_alpha), len(TABLES)))
    for k, name in enumerate(TABLES):
        values[:, :, k] = np.asarray(veh.tables[name]).T
    return ca.interpolant("ref", "linear", [list(veh.table_alpha), list(veh.table_mach)], values.ravel().tolist())


@pytest.mark.parametrize("lookup", LOOKUPS)
def test_each_lookup_gives_casadi_interpolants_doubles_and_derivatives(b1: Vehicle, lookup: str) -> None:
    """Each way of reading the tables against a ca.interpolant('linear') of the test's own: the same
    doubles (up to a zero's sign) on the grid's nodes, just below them, inside every cell and
    clamped outside it; the same Jacobian in (α, Ma) inside the cells, to rounding."""
    f = _coef_function(b1, lookup)
    ref = _casadi_interpolant(b1)
    ga, gm = np.array(b1.table_alpha), np.array(b1.table_mach)
    rng = np.random.default_rng(7)
    pts = np.array([(a, m) for a in ga for m in gm]
                   + [(a, m) for a in np.nextafter(ga, -1.0) for m in np.nextafter(gm, 99.0)]
                   + list(zip(rng.uniform(ga[0] - 0.1, ga[-1] + 0.1, 4000), rng.uniform(gm[0] - 2, gm[-1] + 2, 4000))))
    got = np.array(f.map(len(pts))(pts[:, 0], pts[:, 1]))
    clamped = np.c_[np.clip(pts[:, 0], ga[0], ga[-1]), np.clip(pts[:, 1], gm[0], gm[-1])]
    want = np.array(ref.map(len(pts))(clamped.T))
    assert np.array_equal(got, want)
    a, m = ca.SX.sym("a"), ca.SX.sym("m")
    jac = ca.Function("j", [a, m], [ca.jacobian(f(a, m), ca.vertcat(a, m))])
    jref = ca.Function("jr", [a, m], [ca.jacobian(ref(ca.vertcat(a, m)), ca.vertcat(a, m))])
    for am in zip(0.5 * (ga[1:] + ga[:-1]), 0.5 * (gm[1:5] + gm[:4])):
        np.testing.assert_allclose(np.array(jac(*am)), np.array(jref(*am)), rtol=1e-12, atol=1e-12)

# docs/plant.md §7.1 check values: (H m, V m/s, [CL at 10/15/20 deg], [CD at 10/15/20 deg])
CHECK = [
    (50_000.0, 5000.0, (0.3433, 0.5998, 0.8563), (0.0994, 0.1899, 0.3166)),
    (35_000.0, 2600.0, (0.4051, 0.6616, 0.9181), (0.1230, 0.2135, 0.3402)),
]


@pytest.mark.parametrize("h,v,cls,cds", CHECK)
def test_lift_and_drag_match_the_cav_h_check_values(lib: Library, b1: Vehicle, h: float, v: float,
                                                     cls: tuple[float, ...], cds: tuple[float, ...]) -> None:
    aero = lib["hgv_aero"]
    for a, cl, cd in zip((10.0, 15.0, 20.0), cls, cds):
        x = np.zeros(12)
        x[0], x[1], x[8] = h, v, a * DEG
        res = aero(x=x, delta=np.zeros(3), p=PLANT_PARAM_DEFAULT)
        q = 0.5 * float(lib["hgv_atmosphere"](altitude=h)["density"][0]) * v * v
        drag, lift, side = res["forces"]
        assert lift / (q * b1.force_area) == pytest.approx(cl, abs=6e-5)
        assert drag / (q * b1.force_area) == pytest.approx(cd, abs=6e-5)
        assert side == 0.0


@pytest.mark.parametrize("h,v,alpha_deg,diag,offdiag", [
    (50_000.0, 5000.0, 19.7486, (-311, -214, -921), (-49, -74)),
    (35_000.0, 2600.0, 13.1648, (-679, -719, -2291), (-164, -125)),
])
def test_control_effectiveness_at_trim_matches_the_documented_values(
        lib: Library, h: float, v: float, alpha_deg: float, diag: tuple[int, ...], offdiag: tuple[int, int]) -> None:
    c = lib["hgv_control_effectiveness"](attitude=[0.0, 0.0, alpha_deg * DEG], altitude=h, speed=v)["C_delta"]
    c1 = c / 2.0  # docs/plant.md quotes factor-1 values; B1 flies with control_effectiveness = 2
    np.testing.assert_allclose(np.diag(c1), diag, rtol=0.012)
    np.testing.assert_allclose([c1[0, 1], c1[1, 0]], offdiag, rtol=0.02)
    assert c1[0, 2] == c1[1, 2] == c1[2, 0] == c1[2, 1] == 0.0


def test_control_effectiveness_factor_scales_only_the_control_tables(b1: Vehicle) -> None:
    from model.interface import aero_function

    rng = np.random.default_rng(5)
    f2, f1 = aero_function(b1), aero_function(dataclasses.replace(b1, control_effectiveness=1.0))
    for _ in range(50):
        x = np.zeros(12)
        x[0], x[1] = rng.uniform(30e3, 60e3), rng.uniform(2000, 6000)
        x[7], x[8], x[9:12] = rng.uniform(-5, 5) * DEG, rng.uniform(0, 20) * DEG, rng.uniform(-0.3, 0.3, 3)
        d = rng.uniform(-10, 10, 3) * DEG
        r2, r1 = f2(x, d, PLANT_PARAM_DEFAULT), f1(x, d, PLANT_PARAM_DEFAULT)
        np.testing.assert_array_equal(np.asarray(r2[1]), np.asarray(r1[1]))  # M0: static + damping
        np.testing.assert_allclose(np.asarray(r2[2]), 2.0 * np.asarray(r1[2]), rtol=1e-14)  # C_delta
        np.testing.assert_array_equal(np.asarray(r2[0])[:2], np.asarray(r1[0])[:2])  # D, L


def test_density_scale_zero_switches_all_aerodynamics_off(lib: Library) -> None:
    p = list(PLANT_PARAM_DEFAULT)
    p[PLANT_PARAM.index("density_scale")] = 0.0
    x = np.zeros(12)
    x[0], x[1], x[7], x[8], x[9:12] = 40e3, 4000.0, 0.05, 0.2, [0.1, 0.2, 0.3]
    res = lib["hgv_aero"](x=x, delta=[0.1, 0.1, 0.1], p=p)
    assert not np.any(res["forces"]) and not np.any(res["moment_free"]) and not np.any(res["C_delta"])


def test_an_unknown_lookup_is_refused_by_name(b1: Vehicle) -> None:
    with pytest.raises(ValueError, match="lookup must be one of"):
        coefficients(b1, ca.SX.sym("a"), ca.SX.sym("m"), "nearest")


@pytest.mark.parametrize("surface,column", [("aileron_scale", 0), ("rudder_scale", 1), ("elevator_scale", 2)])
def test_a_surface_scale_scales_everything_that_surface_makes_and_nothing_else(
        lib: Library, b1: Vehicle, surface: str, column: int) -> None:
    """Per control surface: its column of Cδ and, for the rudder, its side force, times the scale
    (the side force's rudder term by hand: side(δ) = side(δy = 0) + s · [side(δ) − side(δy = 0)] at s = 1);
    every other entry, force and moment as it is. CasADi's evaluation and the generated C alike."""
    from model.interface import aero_function

    f = aero_function(b1)
    rng = np.random.default_rng(11 + column)
    for _ in range(20):
        x = np.zeros(12)
        x[0], x[1] = rng.uniform(30e3, 60e3), rng.uniform(2000, 6000)
        x[7], x[8], x[9:12] = rng.uniform(-5, 5) * DEG, rng.uniform(0, 20) * DEG, rng.uniform(-0.3, 0.3, 3)
        d = rng.uniform(-10, 10, 3) * DEG
        s = rng.uniform(0.2, 1.8)
        p = list(PLANT_PARAM_DEFAULT)
        p[PLANT_PARAM.index(surface)] = s
        nominal, scaled = f(x, d, PLANT_PARAM_DEFAULT), f(x, d, p)
        c1, cs = np.asarray(nominal[2]), np.asarray(scaled[2])
        want = c1.copy()
        want[:, column] *= s
        np.testing.assert_allclose(cs, want, rtol=1e-14, atol=0.0)
        np.testing.assert_array_equal(np.asarray(scaled[1]), np.asarray(nominal[1]))  # M0: static + damping
        forces1, forces_s = np.asarray(nominal[0]).ravel(), np.asarray(scaled[0]).ravel()
        np.testing.assert_array_equal(forces_s[:2], forces1[:2])  # drag, lift
        no_rudder = np.asarray(f(x, [d[0], 0.0, d[2]], PLANT_PARAM_DEFAULT)[0]).ravel()[2]
        side = no_rudder + (s if surface == "rudder_scale" else 1.0) * (forces1[2] - no_rudder)
        np.testing.assert_allclose(forces_s[2], side, rtol=1e-12)
        c = lib["hgv_aero"](x=x, delta=d, p=p)  # the generated C: the same numbers
        np.testing.assert_allclose(c["C_delta"], cs, rtol=1e-13, atol=0.0)
        np.testing.assert_allclose(np.asarray(c["forces"]).ravel(), forces_s, rtol=1e-13)
