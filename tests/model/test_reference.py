"""The continuous-time reference: its plant part is the plant's, and its own RK4 converges."""

from __future__ import annotations

import casadi as ca
import numpy as np

from model import interface, reference
from model.layout import NP, NX
from model.vehicle import load_vehicle
from runtime.sim.scenario import load
from tests.conftest import random_inputs


def test_plant_part_of_the_joint_ode_is_the_plants_dynamics() -> None:
    """Ẋ[:12] of the joint ODE is hgv_dynamics, bit for bit, at random states and deflections."""
    veh = load_vehicle("b1")
    xj, t = ca.SX.sym("X", reference.NJOINT), ca.SX.sym("t")
    held = reference.Held(*(ca.SX.sym(n, 3) for n in ("delta", "trusted1", "x1r", "x1r_dot")))
    md, p, pp = ca.SX.sym("Md", 3), ca.SX.sym("param", len(load("nominal").params)), ca.SX.sym("p", NP)
    rhs = ca.Function("rhs", [xj, t, held.delta, held.trusted1, held.x1r, held.x1r_dot, md, p, pp],
                      [reference.joint_rhs(veh, xj, t, held, md, p, pp)[:NX]])
    dyn = interface.dynamics_function(veh)
    rng = np.random.default_rng(11)
    prm = load("nominal").params
    x = random_inputs("x", (NX, 1), 50, rng)
    for i in range(50):
        delta, mdv = rng.uniform(-0.4, 0.4, 3), rng.uniform(-200, 200, 3)
        pp_i = random_inputs("p", (NP, 1), 1, rng)[0]
        rest = np.concatenate([x[i], rng.uniform(-0.1, 0.1, reference.NJOINT - NX)])
        got = np.asarray(rhs(rest, 0.01, delta, np.ones(3), x[i, 6:9], np.zeros(3), mdv, prm, pp_i)).ravel()
        want = np.asarray(dyn(x[i], delta, mdv, pp_i)).ravel()
        np.testing.assert_array_equal(got, want)


def test_reference_period_converges_at_fourth_order_under_step_halving() -> None:
    """One period from a state mid-reversal (3 s in) with 1, 2 and 4 RK4 steps: the differences of
    consecutive halvings shrink by at least 8 (classical RK4: 16)."""
    veh, sc = load_vehicle("b1"), load("nominal")
    f = interface.reference_period_function(veh, 8)
    s = np.asarray(interface.reference_init_function()(sc.x0[6:9], sc.x0[9:12])).ravel()
    x = sc.x0.copy()
    cm, md = sc.commands(), sc.disturbances()
    for k in range(150):
        a, b, _, _ = f(x, s, cm[:, k], md[:, k], sc.params, sc.plant_params)
        x, s = np.asarray(a).ravel(), np.asarray(b).ravel()
    out = {}
    for m in (1, 2, 4):
        a, b, _, _ = interface.reference_period_function(veh, m)(x, s, cm[:, 150], md[:, 150], sc.params,
                                                                  sc.plant_params)
        out[m] = np.concatenate([np.asarray(a).ravel(), np.asarray(b).ravel()])
    e12, e24 = np.max(np.abs(out[1] - out[2])), np.max(np.abs(out[2] - out[4]))
    assert e24 > 0 and e12 / e24 >= 8.0, (e12, e24)
