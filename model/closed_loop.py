"""The closed loop as generated functions: one period, and a whole run in one call.

``hgv_closed_loop_step``: the controller (:mod:`model.controller`) on the exact plant state
(Ω and ω measured without error, altitude and speed as the flight condition), then the plant
over one period with its deflection held, :data:`PLANT_SUBSTEPS` RK4 steps; it also returns the
true lumped uncertainties d1, d2 at the sample (eq. 32) beside the estimates.

``hgv_closed_loop_run``: :data:`RUN_STEPS` periods of that step in one call (CasADi
``mapaccum``), with per-step commands and disturbance moments; a 30 s run at 0.02 s is one call.
"""

from __future__ import annotations

import casadi as ca

from model import controller as ctl
from model import controller_params as cp
from model.functions import plant_step_function
from model.layout import NP, NX, slices
from model.plant import lumped_uncertainties
from model.vehicle import Vehicle

PLANT_SUBSTEPS = 2
RUN_STEPS = 1500
#: Telemetry of a closed-loop step: the controller's, then these.
EXTRA = (("delta", 3), ("d1_true", 3), ("d2_true", 3), ("ok", 1))
TELEMETRY = ctl.TELEMETRY + EXTRA
NTELEMETRY = sum(s for _, s in TELEMETRY)


def telemetry_slices() -> dict[str, slice]:
    return slices(TELEMETRY)


def closed_loop_step_function(veh: Vehicle) -> ca.Function:
    """``hgv_closed_loop_step(x, state, command, Md, param, p) -> (x_next, state_next, telemetry)``."""
    x = ca.SX.sym("x", NX)
    s = ca.SX.sym("state", ctl.NSTATE)
    cmd = ca.SX.sym("command", 3)
    md = ca.SX.sym("Md", 3)
    prm = ca.SX.sym("param", cp.NPARAM)
    pp = ca.SX.sym("p", NP)
    r = ctl.controller_step(veh, x[6:9], x[9:12], ca.vertcat(x[0], x[1]), cmd, s, prm)
    d1, d2 = lumped_uncertainties(veh, x, r.delta, md, pp)
    step = plant_step_function(veh)
    h = prm[cp.slice_of("period")][0] / PLANT_SUBSTEPS
    xn, ok = x, ca.SX(1.0)
    for _ in range(PLANT_SUBSTEPS):
        xn, ok_i = step(xn, r.delta, md, pp, h)
        ok = ok * ok_i
    tel = ca.vertcat(r.telemetry, r.delta, d1, d2, ok)
    return ca.Function("hgv_closed_loop_step", [x, s, cmd, md, prm, pp], [xn, r.state_next, tel],
                       ["x", "state", "command", "Md", "param", "p"], ["x_next", "state_next", "telemetry"])


def closed_loop_run_function(step: ca.Function, n: int = RUN_STEPS) -> ca.Function:
    """``hgv_closed_loop_run(x0, state0, command[3×n], Md[3×n], param, p) -> (x[12×n], state_final, telemetry[·×n])``.

    Column k of ``x`` is the plant state after period k (column k of telemetry is at its start).
    """
    x0 = ca.MX.sym("x0", NX)
    s0 = ca.MX.sym("state0", ctl.NSTATE)
    cmd = ca.MX.sym("command", 3, n)
    md = ca.MX.sym("Md", 3, n)
    prm = ca.MX.sym("param", cp.NPARAM)
    pp = ca.MX.sym("p", NP)
    acc = step.mapaccum("hgv_closed_loop_acc", n, 2)
    xs, ss, tel = acc(x0, s0, cmd, md, ca.repmat(prm, 1, n), ca.repmat(pp, 1, n))
    return ca.Function("hgv_closed_loop_run", [x0, s0, cmd, md, prm, pp], [xs, ss[:, n - 1], tel],
                       ["x0", "state0", "command", "Md", "param", "p"], ["x", "state_final", "telemetry"])
