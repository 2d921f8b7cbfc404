"""Vector layouts shared by the model, the generated C and the runtime.

Every vector that crosses the model/C/Python boundary is defined here once, by name and order.
Units are SI, angles in radians.

Plant state ``x`` (12), following hgv_model.md's quick spec:

====  ========  ==========================================================  =====
idx   name      meaning                                                     unit
====  ========  ==========================================================  =====
0     H         altitude above the spherical Earth (R0 = 6371 km)           m
1     V         speed relative to the Earth                                 m/s
2     theta     flight-path angle θ, positive up                            rad
3     sigma     trajectory deflection angle σ (Chinese ψV: the paper's σ,   rad
                Table 2); σ > 0 turns the velocity from north toward WEST
4     lambda    longitude λ, positive east                                  rad
5     phi       latitude φ, positive north                                  rad
6     gammaV    velocity roll (bank) angle γV                               rad
7     beta      sideslip angle β                                            rad
8     alpha     angle of attack α                                           rad
9     wx1       body roll rate ωx1 (x1 forward)                             rad/s
10    wy1       body yaw rate ωy1 (y1 up)                                   rad/s
11    wz1       body pitch rate ωz1 (z1 right)                              rad/s
====  ========  ==========================================================  =====

The attitude Ω = [γV, β, α] = x[6:9] and the body rates ω = x[9:12] are the paper's x1 and x2
(eq. 32).
"""

from __future__ import annotations

STATE = ("H", "V", "theta", "sigma", "lambda", "phi", "gammaV", "beta", "alpha", "wx1", "wy1", "wz1")
STATE_UNITS = ("m", "m/s", "rad", "rad", "rad", "rad", "rad", "rad", "rad", "rad/s", "rad/s", "rad/s")
NX = len(STATE)
IDX = {name: i for i, name in enumerate(STATE)}

#: Slices of the attitude Ω = [γV, β, α] and body rates ω = [ωx1, ωy1, ωz1] inside ``x``.
ATTITUDE = slice(6, 9)
RATES = slice(9, 12)

#: Control deflections δ = [δx (aileron), δy (rudder), δz (elevator)] [rad]; see hgv_model.md §5.
DEFLECTION = ("delta_x", "delta_y", "delta_z")
NU = len(DEFLECTION)

#: Disturbance moments Md in body axes [N·m], added to the aerodynamic moments.
DISTURBANCE = ("Mdx", "Mdy", "Mdz")
ND = len(DISTURBANCE)

#: Plant parameters: run-time dispersions of the truth plant and the Earth's rotation rate.
#: Each scale multiplies the vehicle-file value (1 = nominal); the controller's nominal model
#: (B̄ = J̄⁻¹C̄δ) never sees them. ``earth_rate`` 0 is the non-rotating Earth of hgv_model.md §2.
PLANT_PARAM = (
    "inertia_scale_x",
    "inertia_scale_y",
    "inertia_scale_z",
    "mass_scale",
    "density_scale",
    "lift_scale",
    "drag_scale",
    "moment_scale",
    "control_scale",
    "earth_rate",
)
NP = len(PLANT_PARAM)
PLANT_PARAM_DEFAULT = (1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0)
#: Valid closed ranges of each plant parameter (lower, upper); one source for Python and tests.
PLANT_PARAM_RANGE = (
    (0.1, 10.0),
    (0.1, 10.0),
    (0.1, 10.0),
    (0.1, 10.0),
    (0.0, 10.0),
    (0.0, 10.0),
    (0.0, 10.0),
    (0.0, 10.0),
    (0.0, 10.0),
    (-1e-3, 1e-3),
)
PLANT_PARAM_DOC = (
    "multiplies Jx1",
    "multiplies Jy1",
    "multiplies Jz1",
    "multiplies the mass",
    "multiplies the US76 density (0 switches all aerodynamics off)",
    "multiplies CL",
    "multiplies CD",
    "multiplies the static and damping moment and side-force coefficients",
    "multiplies the six control-derivative tables (on top of the vehicle's factor)",
    "Earth rotation rate [rad/s]; 7.292115e-5 for the rotating Earth, 0 non-rotating",
)
EARTH_RATE = 7.292115e-5

def slices(layout: tuple[tuple[str, int], ...]) -> dict[str, slice]:
    """Where each named block of a concatenated (name, size) layout sits."""
    out, o = {}, 0
    for name, size in layout:
        out[name] = slice(o, o + size)
        o += size
    return out


#: Body Euler angles (hgv_model.md §1: L_BA = Lx(γ)·Lz(ϑ)·Ly(ψ)).
EULER = ("pitch", "yaw", "roll")
