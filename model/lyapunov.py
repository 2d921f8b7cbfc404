"""Theorem 1's piecewise Lyapunov functions V1..V4 and regions G0..G4 (paper eq. 13, Fig. 1).

Everything is symbolic in the observer errors (x̃1, x̃2), the uncertainty rate ḋ, a placeholder
φ for the value of fal(x̃1) (so a checker can fix the branch of eq. 8), and the parameters
[β1, β2, a, δ, r0]. dVj/dt is ∇Vj · (eq. 12), formed by CasADi from the same error dynamics the
observer module defines.

A region is a list of affine constraints (g, strict): g > 0 when strict, g ≥ 0 otherwise:

    G1 = {x̃1 > r0, 0 ≤ x̃2 < β1x̃1}                      V1 = β1/2·(x̃1 − r0)
    G2 = {x̃2 > 0, x̃2 ≥ β1/2·(x̃1 + r0), x̃2 ≥ β1x̃1}       V2 = x̃2 − β1x̃1
    G3 = {x̃1 < −r0, 0 ≥ x̃2 > β1x̃1}                     V3 = −β1/2·(x̃1 + r0)
    G4 = {x̃2 < 0, x̃2 ≤ β1/2·(x̃1 − r0), x̃2 ≤ β1x̃1}      V4 = −x̃2 + β1x̃1
    G0 = {|x̃1| ≤ r0, |x̃2| ≤ β1·r0}                      (the claimed ultimate bound)
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from model.neso import error_dynamics, fal, fal_linear, fal_nonlinear

PARAMS = ("beta1", "beta2", "a", "delta", "r0")
REGIONS = ("G1", "G2", "G3", "G4")


@dataclass(frozen=True)
class Symbols:
    """The symbols of the Lyapunov analysis: x̃1, x̃2, ḋ, fal's placeholder φ, the parameters."""
    x1: ca.SX  # x̃1
    x2: ca.SX  # x̃2
    d_dot: ca.SX  # ḋ
    phi: ca.SX  # placeholder for fal(x̃1)
    p: ca.SX  # [β1, β2, a, δ, r0]

    def param(self, name: str) -> ca.SX:
        """The symbol of parameter ``name`` of :data:`PARAMS`."""
        return self.p[PARAMS.index(name)]


@dataclass(frozen=True)
class Region:
    """One region of eq. (13): its V, affine constraints, dV/dt and texts."""
    name: str
    V: ca.SX
    constraints: tuple[tuple[ca.SX, bool], ...]  # (g, strict)
    dVdt: ca.SX  # affine in x̃1, x̃2, ḋ, φ for fixed parameters
    description: str
    constraint_text: tuple[str, ...]  # one per constraint, in the same order


SYM = Symbols(ca.SX.sym("x1t"), ca.SX.sym("x2t"), ca.SX.sym("d_dot"), ca.SX.sym("phi"), ca.SX.sym("p", len(PARAMS)))


def _regions() -> dict[str, Region]:
    s = SYM
    x1, x2 = s.x1, s.x2
    b1, b2, r0 = s.param("beta1"), s.param("beta2"), s.param("r0")
    f = ca.vertcat(*error_dynamics(x1, x2, s.d_dot, b1, b2, s.phi))
    defs = {
        "G1": (b1 / 2 * (x1 - r0), ((x1 - r0, True), (x2, False), (b1 * x1 - x2, True)),
               ("x1 > r0", "x2 >= 0", "x2 < beta1*x1")),
        "G2": (x2 - b1 * x1, ((x2, True), (x2 - b1 / 2 * (x1 + r0), False), (x2 - b1 * x1, False)),
               ("x2 > 0", "x2 >= beta1/2*(x1 + r0)", "x2 >= beta1*x1")),
        "G3": (-b1 / 2 * (x1 + r0), ((-r0 - x1, True), (-x2, False), (x2 - b1 * x1, True)),
               ("x1 < -r0", "x2 <= 0", "x2 > beta1*x1")),
        "G4": (-x2 + b1 * x1, ((-x2, True), (b1 / 2 * (x1 - r0) - x2, False), (b1 * x1 - x2, False)),
               ("x2 < 0", "x2 <= beta1/2*(x1 - r0)", "x2 <= beta1*x1")),
    }
    out = {}
    for name, (v, cons, texts) in defs.items():
        grad = ca.jacobian(v, ca.vertcat(x1, x2))
        out[name] = Region(name, v, cons, ca.simplify(grad @ f), ", ".join(texts), texts)
    return out


REGION = _regions()

#: The branches of fal a checker distinguishes where dVj/dt involves it (G2, G4).
BRANCHES = {"nonlinear": "|x1| > delta", "linear": "|x1| <= delta"}


def fal_value(branch: str | None) -> ca.SX:
    """fal(x̃1) of the given branch (or the full eq. 8 for None) in the symbolic parameters."""
    a, dl = SYM.param("a"), SYM.param("delta")
    if branch is None:
        return fal(SYM.x1, a, dl)
    if branch == "nonlinear":
        return fal_nonlinear(SYM.x1, a)
    if branch == "linear":
        return fal_linear(SYM.x1, a, dl)
    raise ValueError(f"unknown fal branch '{branch}'; use one of {list(BRANCHES)} or None")


def affine_coefficients(expr: ca.SX) -> tuple[ca.Function, list[str]]:
    """Coefficients of ``expr`` = c0 + c_x1·x̃1 + c_x2·x̃2 + c_ddot·ḋ + c_phi·φ as a Function of p.

    Raises ValueError if ``expr`` is not affine in those variables (the checker's reduction
    relies on it, so it is verified rather than assumed).
    """
    v = ca.vertcat(SYM.x1, SYM.x2, SYM.d_dot, SYM.phi)
    jac = ca.jacobian(expr, v)
    if ca.depends_on(jac, v):
        raise ValueError(f"expression is not affine in (x1t, x2t, d_dot, phi): {expr}")
    zero = ca.substitute(expr, v, ca.DM.zeros(4))
    names = ["c0", "x1t", "x2t", "d_dot", "phi"]
    return ca.Function("coef", [SYM.p], [ca.densify(ca.vertcat(zero, jac.T))], ["p"], ["c"]), names
