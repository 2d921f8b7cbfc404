"""B1's JSBSim aircraft: byte for byte what the writer makes from the vehicle file, and every
coefficient JSBSim computes from it equal to the model's (CasADi's evaluation at JSBSim's own
Mach, α, β and rates) at grid and off-grid points, inside and outside the tables."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from codegen.jsbsim.__main__ import OUT
from codegen.jsbsim.aircraft import aircraft_xml
from model import aerodynamics as aero
from model.vehicle import load_vehicle


def test_the_committed_aircraft_is_the_writer_s_from_the_vehicle_file() -> None:
    veh = load_vehicle("b1")
    assert (OUT / "b1" / "b1.xml").read_text(encoding="utf-8") == aircraft_xml(veh)
    assert aircraft_xml(veh) == aircraft_xml(load_vehicle("b1"))
    assert veh.digest in aircraft_xml(veh)  # the file names the vehicle file it was written from


def _model_loads() -> ca.Function:
    """The model's forces and moments at a flight condition given as Mach and q (JSBSim's), with
    the aerodynamic dispersions ``k`` (:data:`model.aerodynamics.SCALES`)."""
    veh = load_vehicle("b1")
    al, be, v, mach, qbar = (ca.SX.sym(n) for n in ("alpha", "beta", "V", "mach", "qbar"))
    w, d, md, k = ca.SX.sym("w", 3), ca.SX.sym("d", 3), ca.SX.sym("md", 3), ca.SX.sym("k", len(aero.SCALES))
    fc = aero.FlightCondition(ca.SX(0), ca.SX(0), mach, qbar, ca.SX(1))
    loads = aero.aero_loads(veh, al, be, w, v, fc, d[1], dict(zip(aero.SCALES, ca.vertsplit(k))))
    return ca.Function("loads", [al, be, v, mach, qbar, w, d, md, k],
                       [ca.vertcat(loads.drag, loads.lift, loads.side), loads.m0 + loads.c_delta @ d + md])


@pytest.mark.parametrize("dispersed", [False, True], ids=["nominal", "dispersed"])
def test_every_load_jsbsim_computes_is_the_model_s(dispersed: bool) -> None:
    """Nominal, and with every aerodynamic dispersion and the density's written to the aircraft's
    properties (each drawn apart, so that a scale on the wrong term shows)."""
    pytest.importorskip("jsbsim", reason="JSBSim is not installed (pip install '.[jsbsim]')")
    from codegen.jsbsim.aircraft import PLANT_PROPERTIES
    from runtime.jsbsim.engine import FT, LBF, JSBSimPlant

    veh = load_vehicle("b1")
    f = _model_loads()
    js = JSBSimPlant("b1", veh.deflection_max)
    rng = np.random.default_rng(7)
    k = rng.uniform(0.5, 1.5, len(aero.SCALES)) if dispersed else np.ones(len(aero.SCALES))
    density = 0.8 if dispersed else 1.0
    for name, value in zip(aero.SCALES, k):
        js.fdm[PLANT_PROPERTIES[name]] = float(value)
    js.fdm[PLANT_PROPERTIES["density_scale"]] = density
    grid_alpha = [math.degrees(a) for a in veh.table_alpha]
    # the grid's own points, points between them, and points outside the tables (clamped)
    alphas = [*grid_alpha, *rng.uniform(0.0, 20.0, 12)]
    worst = 0.0
    for a_deg in alphas:
        h = rng.uniform(25e3, 70e3)
        v = rng.uniform(1500.0, 7500.0)
        x = np.zeros(12)
        x[0], x[1], x[3] = h, v, -math.pi / 2
        x[8], x[7] = math.radians(a_deg), math.radians(rng.uniform(-4.0, 4.0))
        x[9:12] = rng.uniform(-0.5, 0.5, 3)
        d = np.radians(rng.uniform(-15.0, 15.0, 3))
        md = rng.uniform(-200.0, 200.0, 3)
        js.start(x, d, md)
        got = js.loads()
        fdm = js.fdm
        qbar = fdm["aero/qbar-psf"] * LBF / FT**2 * density  # the model scales the density, so q
        forces, moments = f(fdm["aero/alpha-rad"], fdm["aero/beta-rad"], fdm["velocities/vt-fps"] * FT,
                            fdm["velocities/mach"], qbar, x[9:12], d, md, k)
        want = np.r_[np.asarray(forces).ravel(), np.asarray(moments).ravel()]
        scale = fdm["aero/qbar-psf"] * LBF / FT**2 * veh.moment_area * max(veh.span, veh.chord)
        err = np.abs(np.r_[got["forces"], got["moments"]] - want)
        worst = max(worst, float(np.max(err / scale)))
    # what is left is the unit conversions' rounding (JSBSim's ft·lbf and its N·m factor, 1e-9)
    assert worst < 1e-8, worst
