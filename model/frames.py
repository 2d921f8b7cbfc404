"""Frame transformations and body Euler angles (docs/plant.md §1, Chinese GB/T 14410 axes).

Elementary matrices are passive: components in the new frame = L · components in the old one.
Frames: ground A (x north, y up, z east), trajectory T, velocity V, body B (x1 forward, y1 up,
z1 right). With ψV the trajectory deflection angle (this project's state ``sigma``, the paper's
σ of Table 2):

    L_TA = Lz(θ)·Ly(ψV),   L_VT = Lx(γV),   L_BV = Lz(α)·Ly(β),
    L_BA = Lz(α)·Ly(β)·Lx(γV)·Lz(θ)·Ly(ψV) = Lx(γ)·Lz(ϑ)·Ly(ψ)

with the body yaw ψ, pitch ϑ and roll γ.
"""

from __future__ import annotations

import casadi as ca


def rot_x(t: ca.SX) -> ca.SX:
    """Lx(t) = [1 0 0; 0 c s; 0 -s c]."""
    c, s = ca.cos(t), ca.sin(t)
    return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, s), ca.horzcat(0, -s, c))


def rot_y(t: ca.SX) -> ca.SX:
    """Ly(t) = [c 0 -s; 0 1 0; s 0 c]."""
    c, s = ca.cos(t), ca.sin(t)
    return ca.vertcat(ca.horzcat(c, 0, -s), ca.horzcat(0, 1, 0), ca.horzcat(s, 0, c))


def rot_z(t: ca.SX) -> ca.SX:
    """Lz(t) = [c s 0; -s c 0; 0 0 1]."""
    c, s = ca.cos(t), ca.sin(t)
    return ca.vertcat(ca.horzcat(c, s, 0), ca.horzcat(-s, c, 0), ca.horzcat(0, 0, 1))


def body_from_trajectory(gamma_v: ca.SX, beta: ca.SX, alpha: ca.SX) -> ca.SX:
    """L_BT = Lz(α)·Ly(β)·Lx(γV)."""
    return rot_z(alpha) @ rot_y(beta) @ rot_x(gamma_v)


def trajectory_from_ground(theta: ca.SX, psi_v: ca.SX) -> ca.SX:
    """L_TA = Lz(θ)·Ly(ψV)."""
    return rot_z(theta) @ rot_y(psi_v)


def body_from_ground(theta: ca.SX, psi_v: ca.SX, gamma_v: ca.SX, beta: ca.SX, alpha: ca.SX) -> ca.SX:
    """L_BA from the trajectory angles and the aerodynamic attitude."""
    return body_from_trajectory(gamma_v, beta, alpha) @ trajectory_from_ground(theta, psi_v)


def euler_from_dcm(l_ba: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
    """Body (pitch ϑ, yaw ψ, roll γ) [rad] of L_BA = Lx(γ)·Lz(ϑ)·Ly(ψ).

    Row 0 of that product is [cϑcψ, sϑ, −cϑsψ] and column 1 is [sϑ, cγcϑ, −sγcϑ], so
    ϑ = atan2(L01, √(L00² + L02²)) ∈ [−90°, 90°], ψ = atan2(−L02, L00), γ = atan2(−L21, L11);
    ψ and γ are undefined at ϑ = ±90° (gimbal lock), as for any Euler sequence.
    """
    pitch = ca.atan2(l_ba[0, 1], ca.sqrt(l_ba[0, 0] ** 2 + l_ba[0, 2] ** 2))
    yaw = ca.atan2(-l_ba[0, 2], l_ba[0, 0])
    roll = ca.atan2(-l_ba[2, 1], l_ba[1, 1])
    return pitch, yaw, roll
