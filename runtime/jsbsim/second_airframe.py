"""A second airframe that nobody here wrote: JSBSim's X-15, flown by the controller whose nominal
model is the vehicle file built from JSBSim's own aerodynamics (:mod:`codegen.jsbsim.from_aircraft`,
``runtime/jsbsim/airframes/x15.toml``).

The scenario (``runtime/jsbsim/airframes/x15-manoeuvre.toml``) is the paper's kind of manoeuvre
scaled to the airframe: from 28 km, Mach 5 (1502.5 m/s), α 0 (a trim: the X-15's pitch moment is
zero there with the surfaces at 0), γV 0, rates zero, an α step to 3° and a velocity-roll (γV) step
to 30° at 1 s with β held at 0, unpowered, no disturbance moment, 25 s, the paper's controller
parameters (the defaults: the model's own plant flies them within 0.03°, so none was changed). It is
flown twice:

- on the model's plant of the vehicle file (the nominal model: what the controller believes),
  through the vehicle's generated whole-run C (:func:`runtime.run_files.fly_scenario`);
- in JSBSim's X-15 (its shipped aerodynamics, mass and inertia, the product of inertia Ixz
  included; :func:`codegen.jsbsim.from_aircraft.bare_aircraft`: the FCS and autopilot removed, the
  surfaces written directly, the model's spherical non-rotating planet, GM/r² gravity, US 1976
  atmosphere, JSBSim's AB5 integrators at 1/1200 s), the flight-software wrapper's C
  (``runtime/embedded/c/hgv_fsw.c``, built with the X-15's generated C) closing the loop each 0.02 s
  period on JSBSim's state, as :mod:`runtime.jsbsim.closed_loop` does for B1. The mass is the
  file's (14 560 lb empty and its 6 lb of fuel; the engine is not lit).

Metrics (:func:`tracking`) follow :mod:`runtime.sim.metrics`' definitions and are computed the same
way from both runs' samples (a test holds them equal to the runtime's on the model's run). The
model error is measured along JSBSim's flight (:func:`model_error`): the moments JSBSim computes
against the vehicle file's at the same state and deflection, the angular acceleration that JSBSim's
product of inertia adds, the lift, and the NESO's estimate of the rate-loop uncertainty d2 against
the d2 JSBSim's flight really has (eq. 32: ω̇ − B̄(Ω)δ).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np
import numpy.typing as npt

from model.layout import ATTITUDE, IDX, NX, PLANT_PARAM, PLANT_PARAM_DEFAULT, RATES
from model.units import RAD2DEG
from model.vehicle import Vehicle, load_vehicle
from runtime.backend.selection import library_for
from runtime.errors import HGVError, InputError
from runtime.jsbsim.engine import FT, LBF, JSBSimPlant
from runtime.paths import build_dir
from runtime.sim import values

Array = npt.NDArray[np.float64]

#: The airframes' folder: the generated vehicle files and their scenarios.
AIRFRAMES = Path(__file__).resolve().parent / "airframes"
#: The aircraft flown and its vehicle file.
AIRCRAFT = ("X15",)
VEHICLE_FILE = {"X15": AIRFRAMES / "x15.toml"}
#: The cases flown per aircraft: (name, scenario file, controller). The manoeuvre within the
#: elevator's trim authority with the NESO-assisted controller and with plain backstepping (what the
#: NESO adds), and an α command beyond what the elevator can trim (0 -> 6 deg: 4.45 deg at most at
#: Mach 5 with |δz| <= 14.9 deg).
CASES = {"X15": (("manoeuvre", AIRFRAMES / "x15-manoeuvre.toml", "neso"),
                 ("manoeuvre-backstepping", AIRFRAMES / "x15-manoeuvre.toml", "backstepping"),
                 ("beyond-authority", AIRFRAMES / "x15-beyond-authority.toml", "neso"))}
#: JSBSim's step [s] (24 per controller period) and integrators.
JSBSIM_DT = 1.0 / 1200.0
INTEGRATORS = "ab5"


def bare_root() -> Path:
    """The folder of the bare shipped aircraft (:func:`codegen.jsbsim.from_aircraft.bare_aircraft`), in the
    build folder."""
    from codegen.jsbsim.from_aircraft import bare_aircraft

    return bare_aircraft(AIRCRAFT[0], build_dir() / "jsbsim" / "airframes")


@dataclass(frozen=True)
class Flight:
    """One closed-loop flight's samples (one per 0.02 s period, n of them): time [s], the model's
    12 states (SI, rad), the command [γV, β, α] [rad], the controller's deflection command before
    saturation and the applied deflection [rad], and the NESO's estimate of d2 [rad/s²] (model axes)."""

    __eq__ = values.fields_equal  # its arrays compared by their elements

    t: Array
    x: Array
    command: Array
    delta_cmd: Array
    delta: Array
    d2_hat: Array


#: The runtime's metrics (:mod:`runtime.sim.metrics`, the same fold for both plants) a case reports.
METRICS = ("alpha_rise_time_s", "alpha_settling_time_s", "alpha_overshoot_deg", "bank_rise_time_s",
           "bank_settling_time_s", "bank_overshoot_deg", "sideslip_peak_deg", "steady_state_error_deg",
           "max_deflection_deg", "saturated_fraction")


def _flight(res: Any) -> Flight:
    """A recorded run's samples (:class:`runtime.sim.closed_loop_run.ClosedLoopResult`) as a :class:`Flight`."""
    tel, n = res.telemetry, len(res.t)
    return Flight(np.asarray(res.t, dtype=float), np.asarray(res.x[:n], dtype=float),
                  np.asarray(res.command[:n], dtype=float), np.asarray(tel["delta_cmd"], dtype=float),
                  np.asarray(tel["delta"], dtype=float), np.asarray(tel["d2_hat"], dtype=float))


def fly_model(scenario: Path, controller: str) -> tuple[Any, Any, dict[str, Any]]:
    """The scenario on the model's plant of the vehicle file: (scenario, result, the runtime's metrics)."""
    from runtime.run_files import fly_scenario

    return fly_scenario(scenario, controller)


#: What :func:`fly_jsbsim` records of JSBSim after each period: its aerodynamic moments [ft·lbf],
#: Mach, q [Pa], lift [N] and ω̇ [rad/s²] (model axes), computed in the period's last step, with
#: the period's deflection.
RECORDED = ("l", "m", "n", "mach", "qbar_pa", "lift_n", "wdot_x", "wdot_y", "wdot_z")


def fly_jsbsim(sc: Any, veh: Vehicle) -> tuple[Any, Array]:
    """The scenario in JSBSim's bare aircraft, the wrapper closing the loop each period
    (:func:`runtime.jsbsim.closed_loop.fly`): the result and, per period, what JSBSim computed in its
    last step (:data:`RECORDED`; row k: the period from sample k to k + 1, with deflection k, at a
    state 1/1200 s before sample k + 1)."""
    from runtime.jsbsim.closed_loop import fly

    js = JSBSimPlant(AIRCRAFT[0], veh.deflection_max, dt=JSBSIM_DT, integrators=INTEGRATORS, root=bare_root(),
                     deflections=_surfaces(), disturbance=None)
    rec = np.full((sc.steps, len(RECORDED)), np.nan)

    def record(k: int, plant: JSBSimPlant) -> None:
        fdm = plant.fdm
        rec[k] = (fdm["moments/l-aero-lbsft"], fdm["moments/m-aero-lbsft"], fdm["moments/n-aero-lbsft"],
                  fdm["velocities/mach"], fdm["aero/qbar-psf"] * LBF / FT**2, fdm["forces/fwz-aero-lbs"] * LBF,
                  fdm["accelerations/pdot-rad_sec2"], -fdm["accelerations/rdot-rad_sec2"],
                  fdm["accelerations/qdot-rad_sec2"])

    res = fly(sc, library_for(veh), plant=js, after_period=record)
    return res, rec[:len(res.t)]


def _surfaces() -> tuple[str, str, str]:
    from codegen.jsbsim.from_aircraft import AIRCRAFT as KNOWN

    return KNOWN[AIRCRAFT[0]].surfaces


def _model_functions(veh: Vehicle) -> tuple[ca.Function, ca.Function]:
    """(the model's aerodynamic moments [N·m] and lift [N] at a state x, the deflections and JSBSim's q
    [Pa]; B̄(Ω) at the state): the model's Functions (:mod:`model.interface`), the density scaled so that
    the model's q is JSBSim's (the two US 1976 atmospheres' speeds of sound, and so Mach, differ by 1.4e-6)."""
    from model.interface import aero_function, atmosphere_function, control_matrix_function

    aero, atm = aero_function(veh), atmosphere_function()
    x, d, qbar = ca.SX.sym("x", NX), ca.SX.sym("d", 3), ca.SX.sym("qbar")
    rho = atm(x[IDX["H"]])[2]
    p = ca.DM(PLANT_PARAM_DEFAULT)
    k = PLANT_PARAM.index("density_scale")
    pp = ca.vertcat(p[:k], qbar / (0.5 * rho * x[IDX["V"]] ** 2), p[k + 1:])
    forces, m0, c_delta = aero(x, d, pp)
    sat = ca.fmin(ca.fmax(d, -ca.DM(veh.deflection_max)), ca.DM(veh.deflection_max))
    loads = ca.Function("loads", [x, d, qbar], [m0 + c_delta @ sat, forces[1]])
    return loads, control_matrix_function(veh)


def model_error(veh: Vehicle, f: Flight, rec: Array) -> dict[str, Any]:
    """The nominal model against JSBSim along JSBSim's flight (``rec``: :func:`fly_jsbsim`'s), per
    axis (model axes x1, y1, z1), each period's JSBSim loads paired with the sample that ends it:

    - ``moment_error_N_m``: the largest |JSBSim's aerodynamic moment − the vehicle file's| at the
      same α, β, rates, Mach, q and applied deflection, and ``moment_peak_N_m`` JSBSim's largest;
    - ``inertia_coupling_rad_s2``: the largest |ω̇ JSBSim − J⁻¹(M − ω×Jω)| with JSBSim's own moment
      and the diagonal inertia: what JSBSim's product of inertia Ixz adds;
    - ``lift_error``: the largest |JSBSim's lift − the model's| over JSBSim's lift's largest;
    - ``d2_true_peak_rad_s2`` and ``d2_estimate_error_*``: d2 = ω̇ − B̄(Ω)δ of JSBSim's flight and
      the NESO's estimate's error, its largest and its RMS after the first second (the command's
      step and the NESO's start excluded)."""
    loads, b_nom = _model_functions(veh)
    nm = LBF * FT
    j = np.array(veh.inertia)
    n = f.t.size - 1
    m_err, m_peak, coupling = np.zeros(3), np.zeros(3), np.zeros(3)
    lift_err, lift_peak = 0.0, 0.0
    d2_true = np.full((f.t.size, 3), np.nan)
    for k in range(n):
        x, d, r = f.x[k + 1], f.delta[k], rec[k]
        w = x[RATES]
        ours, lift = loads(x, d, r[4])
        theirs = np.array([r[0], -r[2], r[1]]) * nm
        m_err = np.maximum(m_err, np.abs(np.asarray(ours).ravel() - theirs))
        m_peak = np.maximum(m_peak, np.abs(theirs))
        wdot = r[6:9]
        coupling = np.maximum(coupling, np.abs(wdot - (theirs - np.cross(w, j * w)) / j))
        lift_err = max(lift_err, abs(float(lift) - r[5]))
        lift_peak = max(lift_peak, abs(r[5]))
        d2_true[k + 1] = wdot - np.asarray(b_nom(x[ATTITUDE], x[IDX["H"]], x[IDX["V"]])) @ d
    late = f.t >= 1.0
    e = (f.d2_hat - d2_true)[late]
    return {"moment_error_N_m": m_err.tolist(), "moment_peak_N_m": m_peak.tolist(),
            "inertia_coupling_rad_s2": coupling.tolist(), "lift_error": lift_err / lift_peak,
            "d2_true_peak_rad_s2": np.nanmax(np.abs(d2_true), axis=0).tolist(),
            "d2_estimate_error_peak_rad_s2": np.max(np.abs(e), axis=0).tolist(),
            "d2_estimate_error_rms_rad_s2": np.sqrt(np.mean(e**2, axis=0)).tolist(),
            "d2_true": d2_true}


def fly_case(case: str, scenario: Path, controller: str) -> dict[str, Any]:
    """One case on the model's plant and in JSBSim (module docstring): both flights' metrics, their
    largest attitude difference [deg], the model error along JSBSim's flight, and the series."""
    from runtime.sim.metrics import compute

    sc, model_res, metrics = fly_model(scenario, controller)
    veh = load_vehicle(sc.vehicle)
    js_res, rec = fly_jsbsim(sc, veh)
    ours, theirs = _flight(model_res), _flight(js_res)
    js_metrics = compute(js_res)
    err = model_error(veh, theirs, rec)
    return {
        "case": case, "scenario": sc.name, "controller": sc.controller, "description": sc.description,
        "period_s": sc.period, "duration_s": sc.duration, "step_time_s": sc.step_time,
        "start": {"altitude_m": float(sc.x0[IDX["H"]]), "speed_m_s": float(sc.x0[IDX["V"]]),
                  "attitude_deg": (sc.x0[ATTITUDE] * RAD2DEG).tolist()},
        "command_deg": (ours.command[-1] * RAD2DEG).tolist(),
        "model": {k: metrics[k] for k in METRICS},
        "jsbsim": {k: js_metrics[k] for k in METRICS},
        "attitude_difference_deg": (np.max(np.abs(theirs.x[:, ATTITUDE] - ours.x[:, ATTITUDE]), axis=0)
                                    * RAD2DEG).tolist(),
        "end": {"model": {"altitude_m": float(ours.x[-1, IDX["H"]]), "speed_m_s": float(ours.x[-1, IDX["V"]])},
                "jsbsim": {"altitude_m": float(theirs.x[-1, IDX["H"]]),
                           "speed_m_s": float(theirs.x[-1, IDX["V"]])}},
        "model_error": {k: v for k, v in err.items() if k != "d2_true"},
        "series": {"model": ours, "jsbsim": theirs, "d2_true_jsbsim": err["d2_true"]},
    }


def check_source(name: str) -> None:
    """Raise :class:`runtime.errors.HGVError` when the installed JSBSim's aircraft ``name`` is not the
    file its vehicle file was built from (the sha256 its header records): JSBSim would fly another
    airframe than the controller's nominal model describes, and their difference would read as the
    model's error."""
    import hashlib
    import re

    from codegen.jsbsim.from_aircraft import jsbsim_module, shipped_file

    header = VEHICLE_FILE[name].read_text(encoding="utf-8")
    m = re.search(r"# Source: (jsbsim \S+) aircraft/\S+, sha256 ([0-9a-f]{64})", header)
    src = shipped_file(name)
    got = hashlib.sha256(src.read_bytes()).hexdigest() if src.is_file() else "(no such file)"
    if m is None or got != m.group(2):
        built = f"{m.group(1)}'s, sha256 {m.group(2)}" if m else "another"
        raise HGVError(f"the installed JSBSim {jsbsim_module().__version__}'s {src} (sha256 {got}) is not the aircraft "
                       f"{VEHICLE_FILE[name].name} was built from ({built}): install that JSBSim, or build the "
                       f"vehicle file again (python -m codegen.jsbsim.from_aircraft {name} --out FILE)")


def airframe_flight(name: str = "X15", cases: tuple[str, ...] | None = None) -> dict[str, Any]:
    """Every case of :data:`CASES` of aircraft ``name`` (or those named in ``cases``): per case
    :func:`fly_case`'s result; with the vehicle file's identity, its deflection limits and its
    header's residuals."""
    if name not in AIRCRAFT:
        raise InputError(f"aircraft must be one of {list(AIRCRAFT)}, got {name!r}")
    check_source(name)
    veh = load_vehicle(VEHICLE_FILE[name])
    header = [ln[1:].strip() for ln in VEHICLE_FILE[name].read_text(encoding="utf-8").splitlines()
              if ln.startswith("#   ")]
    rows = [fly_case(c, f, ctl) for c, f, ctl in CASES[name] if cases is None or c in cases]
    return {"aircraft": name, "vehicle_file": f"runtime/jsbsim/airframes/{VEHICLE_FILE[name].name}",
            "vehicle_sha256": veh.digest,
            "jsbsim": {"dt_s": JSBSIM_DT, "integrators": "Adams-Bashforth 5 for every state",
                       "planet": "spherical, non-rotating (the model's radius and GM), GM/r^2 gravity",
                       "fcs": "removed: the controller's deflections written to the surfaces' positions"},
            "deflection_max_deg": (np.array(veh.deflection_max) * RAD2DEG).tolist(),
            "fit_residuals": dict(ln.split(": ", 1) for ln in header), "cases": rows}
