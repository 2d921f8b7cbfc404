"""Vector layouts shared by the model, the generated C and the runtime.

Every vector that crosses the model/C/Python boundary is defined here once, by name and order.
Units are SI, angles in radians.

Plant state ``x`` (12), following docs/plant.md:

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
#: Slice of the flight condition [H, V] inside ``x``: what the controller reads as ``flight``.
FLIGHT = slice(0, 2)

#: Control deflections δ = [δx (aileron), δy (rudder), δz (elevator)] [rad]; see docs/plant.md §5.
DEFLECTION = ("delta_x", "delta_y", "delta_z")
NU = len(DEFLECTION)

#: Disturbance moments Md in body axes [N·m], added to the aerodynamic moments.
DISTURBANCE = ("Mdx", "Mdy", "Mdz")
ND = len(DISTURBANCE)

#: Plant parameters: run-time dispersions of the truth plant and the Earth's rotation rate.
#: Each scale multiplies the vehicle-file value (1 = nominal); the controller's nominal model
#: (B̄ = J̄⁻¹C̄δ) never sees them. ``earth_rate`` 0 is the non-rotating Earth of docs/plant.md §2.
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
    "static_scale_x",
    "static_scale_y",
    "static_scale_z",
    "damping_scale_x",
    "damping_scale_y",
    "damping_scale_z",
    "control_scale_x",
    "control_scale_y",
    "control_scale_z",
    "cross_coupling_scale",
    "aileron_scale",
    "rudder_scale",
    "elevator_scale",
)
NP = len(PLANT_PARAM)
PLANT_PARAM_DEFAULT = (1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0) + (1.0,) * 13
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
) + ((-10.0, 10.0),) * 13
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
    "multiplies the roll static derivative m_x^beta",
    "multiplies the yaw static derivative m_y^beta",
    "multiplies the pitch static derivative m_z^alpha",
    "multiplies the roll damping m_x^wx",
    "multiplies the yaw damping m_y^wy",
    "multiplies the pitch damping m_z^wz",
    "multiplies the roll row of the control matrix (m_x^dx, m_x^dy)",
    "multiplies the yaw row of the control matrix (m_y^dy, m_y^dx)",
    "multiplies the pitch control derivative m_z^dz",
    "multiplies the roll-yaw cross terms m_x^wy, m_y^wx, m_x^dy, m_y^dx (a sign flip is allowed)",
    "multiplies everything the aileron makes: its column of the control matrix (m_x^dx, m_y^dx)",
    "multiplies everything the rudder makes: its column of the control matrix (m_x^dy, m_y^dy) and "
    "its side force (c_z^dy)",
    "multiplies everything the elevator makes: its column of the control matrix (m_z^dz)",
)
EARTH_RATE = 7.292115e-5

#: Parameters of the loop around the plant (:mod:`model.actuator_sensor`): actuators and sensors.
#: (name, default, lo, hi, doc). All defaults give the ideal loop of the paper: deflections applied
#: at once, the measurement exact and current.
LOOP_PARAM: tuple[tuple[str, float, float, float, str], ...] = (
    *((f"act_tau_{a}", 0.0, 0.0, 1.0, f"actuator {a} first-order time constant [s] (0: ideal)") for a in "xyz"),
    *((f"act_rate_{a}", 0.0, 0.0, 100.0, f"actuator {a} rate limit [rad/s] (0: none; with tau = 0 a pure rate limiter)")
      for a in "xyz"),
    *((f"act_bias_{a}", 0.0, -0.1, 0.1, f"actuator {a} bias [rad], added to the command before the lag")
      for a in "xyz"),
    *((f"sensor_bias_{q}", 0.0, -0.1, 0.1, f"measurement bias of {q} [rad]") for q in ("gammaV", "beta", "alpha")),
    *((f"sensor_bias_{q}", 0.0, -1.0, 1.0, f"measurement bias of {q} [rad/s]") for q in ("wx1", "wy1", "wz1")),
    ("sensor_delay", 0.0, 0.0, 1.0, "1: the controller sees the previous period's measurement (0 or 1)"),
)
NLOOP_PARAM = len(LOOP_PARAM)
LOOP_PARAM_NAMES = tuple(e[0] for e in LOOP_PARAM)
LOOP_PARAM_DEFAULT = tuple(e[1] for e in LOOP_PARAM)
#: The loop's own state, carried from period to period beside the plant's.
LOOP_STATE: tuple[tuple[str, int], ...] = (
    ("delta_actual", 3),  # the actuators' deflections [rad] (with a lag; else the last command)
    ("y_delayed", 6),  # the previous period's measurement [Ω, ω] (for the one-period transport delay)
)
NLOOP_STATE = sum(size for _, size in LOOP_STATE)
#: The per-period sensor noise, added to the measurement [Ω (rad), ω (rad/s)].
NNOISE = 6

def slices(layout: tuple[tuple[str, int], ...]) -> dict[str, slice]:
    """Where each named block of a concatenated (name, size) layout sits."""
    out, o = {}, 0
    for name, size in layout:
        out[name] = slice(o, o + size)
        o += size
    return out


#: The three attitude channels Ω = [γV, β, α] and the three rate channels ω = [ωx1, ωy1, ωz1],
#: by name, for column labels and figures.
ATTITUDE_NAMES = ("gammaV", "beta", "alpha")
RATE_NAMES = ("wx1", "wy1", "wz1")

#: The controller's state (:mod:`model.controller`): (name, size), concatenated in this order.
CONTROLLER_STATE: tuple[tuple[str, int], ...] = (
    ("td_x", 3),  # command filter position x1r [rad]
    ("td_v", 3),  # command filter rate ẋ1r [rad/s]
    ("pf_q1", 3),  # pseudo-control filter output x2r [rad/s]
    ("pf_q2", 3),  # its rate ẋ2r [rad/s²]
    ("gamma1", 3),  # γ1 of eq. (38) [rad]
    ("z1", 3),  # NESO 1 attitude estimate [rad]
    ("z2", 3),  # NESO 1 estimate of d1 [rad/s]
    ("z3", 3),  # NESO 2 rate estimate [rad/s]
    ("z4", 3),  # NESO 2 estimate of d2 [rad/s²]
    ("below", 6),  # consecutive samples with |x̃| < Th, per state [x̃11..x̃13, x̃21..x̃23] (capped)
    # what the delay-free realisation needs of the previous sample k−1 to bring the continuous
    # parts from t(k−1) to t(k) (docs/controller.md):
    ("y_prev", 6),  # the measurement [Ω, ω] at k−1 [rad, rad/s]
    ("known_prev", 6),  # the observers' known parts at k−1: N(Ω)·ω [rad/s], B̄·δ [rad/s²]
    ("delta_prev", 3),  # the deflection applied over the period that ends now (saturated) [rad]
    ("x2c_prev", 3),  # the ideal pseudo-control x2c at k−1 [rad/s]
    ("forcing_prev", 3),  # γ1's forcing N·(x2r − x2c) at k−1 [rad/s]
    ("td_v_prev", 3),  # the command filter's rate ẋ1r at k−1 [rad/s]
    ("trusted1_prev", 3),  # the group-1 modes of k−1 (1 trusted), which held over the past period
    ("started", 1),  # 0 until the first step: no period to bring the continuous parts over yet
)
#: The continuous-time reference's controller state (:mod:`model.reference`): the first blocks
#: of :data:`CONTROLLER_STATE` (the discrete filter, the continuous parts at t(k), the run lengths).
REFERENCE_STATE = CONTROLLER_STATE[:10]
NREFERENCE_STATE = sum(size for _, size in REFERENCE_STATE)
NCONTROLLER_STATE = sum(size for _, size in CONTROLLER_STATE)

#: Telemetry of one controller step: (name, size), concatenated in this order.
CONTROLLER_TELEMETRY: tuple[tuple[str, int], ...] = (
    ("x1r", 3), ("x1r_dot", 3), ("x2c", 3), ("x2r", 3), ("x2r_dot", 3),
    ("d1_hat", 3), ("d2_hat", 3), ("d1_used", 3), ("d2_used", 3), ("mode", 6),
    ("e1", 3), ("e1_corrected", 3), ("e2", 3), ("gamma1", 3), ("obs_error", 6),
    ("delta_cmd", 3), ("k1", 3), ("k2", 3),
)
NCONTROLLER_TELEMETRY = sum(s for _, s in CONTROLLER_TELEMETRY)

#: Telemetry of one closed-loop period (:func:`model.interface.closed_loop_step_function`): the controller's, then the
#: applied deflection, the true lumped uncertainties d1, d2 (eq. 32) and the plant's ``ok`` flag;
#: ``aero_outside`` = [Mach, α] each 1 when the sample's value lies outside the aerodynamic tables' grid
#: (the tables are then read at the clamped edge: held flat, not modelled).
#: ``delta_actual`` the actuators' deflections at the sample, ``measurement`` what the controller was
#: given (noise, bias and delay included).
CLOSED_LOOP_TELEMETRY = CONTROLLER_TELEMETRY + (("delta", 3), ("d1_true", 3), ("d2_true", 3), ("ok", 1),
                                                ("aero_outside", 2), ("delta_actual", 3), ("measurement", 6))
NCLOSED_LOOP_TELEMETRY = sum(s for _, s in CLOSED_LOOP_TELEMETRY)

_DEF = ("x", "y", "z")
_R, _RS, _RS2 = ("rad",) * 3, ("rad/s",) * 3, ("rad/s2",) * 3
#: Each closed-loop telemetry signal's channels and their units, for column labels: attitude signals
#: follow [γV, β, α], rate signals [ωx1, ωy1, ωz1], deflections [δx, δy, δz]; a flag is 0 or 1
#: (``mode``: 1 where the channel's variable structure trusts its NESO).
TELEMETRY_CHANNELS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "x1r": (ATTITUDE_NAMES, _R), "x1r_dot": (ATTITUDE_NAMES, _RS), "x2c": (RATE_NAMES, _RS),
    "x2r": (RATE_NAMES, _RS), "x2r_dot": (RATE_NAMES, _RS2), "d1_hat": (ATTITUDE_NAMES, _RS),
    "d2_hat": (RATE_NAMES, _RS2), "d1_used": (ATTITUDE_NAMES, _RS), "d2_used": (RATE_NAMES, _RS2),
    "mode": (ATTITUDE_NAMES + RATE_NAMES, ("flag",) * 6), "e1": (ATTITUDE_NAMES, _R),
    "e1_corrected": (ATTITUDE_NAMES, _R), "e2": (RATE_NAMES, _RS), "gamma1": (ATTITUDE_NAMES, _R),
    "obs_error": (ATTITUDE_NAMES + RATE_NAMES, _R + _RS), "delta_cmd": (_DEF, _R),
    "k1": (ATTITUDE_NAMES, ("1/s",) * 3), "k2": (RATE_NAMES, ("1/s",) * 3), "delta": (_DEF, _R),
    "d1_true": (ATTITUDE_NAMES, _RS), "d2_true": (RATE_NAMES, _RS2), "ok": (("",), ("flag",)),
    "aero_outside": (("mach", "alpha"), ("flag", "flag")), "delta_actual": (_DEF, _R),
    "measurement": (ATTITUDE_NAMES + RATE_NAMES, _R + _RS),
}

CONTROLLER_STATE_SLICES = slices(CONTROLLER_STATE)
LOOP_STATE_SLICES = slices(LOOP_STATE)
REFERENCE_STATE_SLICES = slices(REFERENCE_STATE)
CONTROLLER_TELEMETRY_SLICES = slices(CONTROLLER_TELEMETRY)
CLOSED_LOOP_TELEMETRY_SLICES = slices(CLOSED_LOOP_TELEMETRY)

#: A run's reductions, carried from period to period (:mod:`model.run_summary`): (name, size). An
#: index is a sample number k (−1: none yet), a peak starts at −inf, a count at 0. Samples count
#: only while the run is inside its model and before its last period (``steps``); the period in
#: which the plant left its model is the last counted (its sample is kept, none after).
RUN_SUMMARY: tuple[tuple[str, int], ...] = (
    ("k", 1),  # the number of the period this fold reaches next
    ("alive", 1),  # 1 until the plant leaves its model
    ("samples", 1),  # samples counted
    ("left_at", 1),  # the period in which the plant left its model
    ("x_left", 12),  # the state at its start
    ("x_left_next", 12),  # the state it ended in (non-finite allowed)
    ("departed_at", 1),  # the first sample with an attitude error beyond 90 deg from x1r
    ("step_alpha", 4),  # α's step response: first sample at 10 %, at 90 %, last outside the band, overshoot [rad]
    ("step_bank", 4),  # the same for γV
    ("beta_peak", 1),  # max |β| [rad]
    ("steady_error", 3),  # max |Ω − x1c| from the sample ``k_steady`` on [rad]
    ("steady_error_measured", 3),  # max |Ω + bias − x1c| from ``k_steady`` on: what the controller tracks [rad]
    ("rate_peak_abs", 3),  # max |ω| [rad/s] (starts at −1)
    ("rate_peak", 3),  # ω at its first largest magnitude [rad/s]
    ("delta_peak", 3),  # max |δ| [rad]
    ("saturated", 3),  # samples with |δ_cmd| at the limit
    ("mode_prev", 6),  # the modes at the previous counted sample
    ("switches", 2),  # samples at which any mode of the group changed [attitude, rates]
    ("trusted", 2),  # samples at which all three modes of the group trusted the NESO
    ("d_error_peak", 6),  # max |d̂ − d| [d1 (rad/s), d2 (rad/s²)]
    ("d_true_prev", 6),  # d at the previous counted sample
    ("d_step_peak", 6),  # max |d(k) − d(k−1)| (over the period: the rate ḋ times T)
    ("obs_error_peak", 6),  # max |x̃1| from the sample ``k_converged`` on
    ("d_error_peak_converged", 6),  # max |d̂ − d| from the sample ``k_converged`` on
    ("aero_outside", 2),  # samples outside the aerodynamic tables' grid [Mach, α]
    ("aero_first", 2),  # the first of them
)
NRUN_SUMMARY = sum(s for _, s in RUN_SUMMARY)
RUN_SUMMARY_SLICES = slices(RUN_SUMMARY)
#: What the reductions of a run need to know of it: (name, size).
RUN_SUMMARY_SETTING: tuple[tuple[str, int], ...] = (
    ("step_alpha", 5),  # α's step: [y0, yc − y0 (1 when 0), yc, sign of the change, band half-width] [rad]
    ("step_bank", 5),  # the same for γV
    ("k_steady", 1),  # the first sample of the steady-state window
    ("k_converged", 1),  # the first sample of the observers' converged window
    ("steps", 1),  # the run's number of periods: later periods (a padded chunk) are not counted
    ("deflection_max", 3),  # the surfaces' limits [rad]
    ("sensor_bias", 3),  # the attitude sensors' biases [γV, β, α] [rad]: the measured attitude without its noise
)
NRUN_SUMMARY_SETTING = sum(s for _, s in RUN_SUMMARY_SETTING)
RUN_SUMMARY_SETTING_SLICES = slices(RUN_SUMMARY_SETTING)
#: The signals a run reports per sample beside its summary (for a campaign's percentile envelopes):
#: the tracking errors |Ω − x1c| wrapped [rad], the sideslip β [rad], the deflections δ [rad].
RUN_SERIES = ("tracking_error_gammaV", "tracking_error_beta", "tracking_error_alpha", "sideslip",
              "deflection_x", "deflection_y", "deflection_z")
