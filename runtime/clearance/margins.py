"""Linear stability margins of the sampled-data loop at a trim point, broken at each actuator input.

The operating point: the level-glide trim at the point's altitude and speed (θ = 0, wings level,
the trim α), the controller commanded to hold that attitude against the scenario's disturbance,
and the closed-loop step (:func:`model.interface.closed_loop_step_function`, the function the
generated C is made from) iterated for :data:`SETTLE_S` until the controller has converged. The
flight condition keeps changing slowly (the glide decelerates), so it is a quasi-equilibrium; its
residual, the largest change of the linearised states over the last period, is reported.

The linearisation is CasADi's exact Jacobian of that step at the point, with the translational
states (H, V, θ, σ, λ, φ) frozen as the flight condition:

    z(k+1) = A z(k) + B w(k),   δc(k) = C z(k),

z = [attitude and body rates (6), the loop's actuator and delay states (9), the controller's
state without the sliding window's run lengths (55)], w the additive input at each actuator (the
loop's ``act_bias`` parameters, added to the command before the actuator), δc the controller's
commanded deflections. At a converged point the observers' errors sit in fal's linear zone and the
variable structure's decisions are locally constant (their Jacobian is zero), so this is the linear
loop of the point.

Broken at actuator i (the other channels closed): the plant's input i is u, not δc_i + w_i, i.e.
w_i = u − δc_i, so A_i = A − B_i C_i, and the loop transfer (negative-feedback convention) is
L_i(z) = −C_i (zI − A_i)⁻¹ B_i: closing u = δc_i again gives 1 + L_i = 0. From L_i, in discrete
time (python-control): the gain margin and the phase margin with their crossover frequencies, and
the balanced disk margin (skew 0) with its gain and phase ranges. A gain k at the actuator makes
the loop A_i + k B_i C_i (k = 1: A); at k = the gain margin its spectral radius is 1, which
:func:`spectral_radius_with_gain` checks in the time domain.

The Nichols exclusion region: the diamond around the critical point (−180°, 0 dB) with corners at
±:data:`EXCLUSION_DB` dB and ±:data:`EXCLUSION_DEG`° (the 6 dB / 45° margins of common flight-control
practice); each channel reports whether its Nichols locus enters it.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import casadi as ca
import control
import numpy as np
import numpy.typing as npt
from scipy.optimize import brentq

from model import interface
from model.layout import (
    ATTITUDE,
    CLOSED_LOOP_TELEMETRY_SLICES,
    CONTROLLER_STATE_SLICES,
    LOOP_PARAM_NAMES,
    NCONTROLLER_STATE,
    NLOOP_STATE,
    RATES,
)
from model.vehicle import load_vehicle
from runtime import atomic_files, strict_json, validation
from runtime.errors import InputError
from runtime.sim import scenario as scn
from runtime.sim.trim import NoTrimError, level_glide

Array = npt.NDArray[np.float64]
#: How long the controller holds the trim attitude before the loop is linearised [s].
SETTLE_S = 10.0
#: A point counts as settled when no linearised state changes by more than this over its last
#: period (rad, rad/s, and the controller's states in their units): the margins of a point that
#: has not settled are those of a linearisation along a moving trajectory, and are flagged so.
SETTLED_TOL = 1e-4
#: The Nichols exclusion region's half-widths: gain [dB] and phase [deg].
EXCLUSION_DB, EXCLUSION_DEG = 6.0, 45.0
#: The rotational states of the plant in the linearised vector (the rest of x is frozen).
ROTATION = list(range(ATTITUDE.start, ATTITUDE.stop)) + list(range(RATES.start, RATES.stop))
BIAS = [LOOP_PARAM_NAMES.index(f"act_bias_{a}") for a in "xyz"]
#: The controller's states in the linearised vector: all but the run lengths of the sliding window
#: (integer counters whose only effect is through the mode decisions, locally constant; a counter
#: below its cap would add an eigenvalue 1 of its own).
CONTINUOUS = [i for i in range(NCONTROLLER_STATE)
              if not CONTROLLER_STATE_SLICES["below"].start <= i < CONTROLLER_STATE_SLICES["below"].stop]
CHANNELS = ("aileron (x)", "rudder (y)", "elevator (z)")


@dataclass
class Linearisation:
    """The loop linearised at a point: z(k+1) = A z(k) + B w(k), δc(k) = C z(k) (T: the period [s])."""

    name: str
    altitude: float
    speed: float
    trim_alpha_deg: float
    period: float
    A: Array
    B: Array
    C: Array
    residual: float
    delta_cmd: Array
    saturated: bool

    def broken(self, i: int) -> tuple[Array, Array, Array]:
        """(A_i, B_i, C_i): the loop broken at actuator i, the others closed."""
        b, c = self.B[:, [i]], self.C[[i], :]
        return self.A - b @ c, b, c

    def loop(self, i: int) -> control.StateSpace:
        """L_i(z) = −C_i (zI − A_i)⁻¹ B_i, discrete with the period."""
        a, b, c = self.broken(i)
        return control.ss(a, b, -c, np.zeros((1, 1)), self.period)


def spectral_radius_with_gain(lin: Linearisation, i: int, k: float) -> float:
    """The closed loop's spectral radius with gain k inserted at actuator i (k = 1: the loop as is)."""
    a, b, c = lin.broken(i)
    return float(np.max(np.abs(np.linalg.eigvals(a + k * b @ c))))


def operating_point(base: str | Path | scn.Scenario, altitude: float, speed: float, controller: str = "neso"
                    ) -> tuple[scn.Scenario, Array, Array, Array, float]:
    """The scenario (a name, a file or a checked Scenario: its vehicle, plant parameters, loop and
    gains) holding the trim at (altitude, speed) and the converged (x, loop state, controller state)
    after :data:`SETTLE_S`, with the trim α [deg]. Raises NoTrimError where there is none."""
    sc = (base if isinstance(base, scn.Scenario) else scn.load(base)).with_controller(controller)
    trim = level_glide(load_vehicle(sc.vehicle), altitude, speed)
    x = trim.state()
    sc = dataclasses.replace(sc, x0=x, command=x[ATTITUDE].copy(), step_time=0.0, md_form="constant",
                             noise_sigma=np.zeros_like(sc.noise_sigma), plant_ramps=[])
    f = interface.closed_loop_step_function(load_vehicle(sc.vehicle))
    ls = np.asarray(interface.loop_init_function()(x, sc.loop_params), dtype=np.float64).ravel()
    s = np.asarray(interface.controller_init_function()(x[ATTITUDE], x[RATES]), dtype=np.float64).ravel()
    args = (sc.command, sc.md, sc.params, sc.plant_params, sc.loop_params, np.zeros(6))
    for _ in range(int(round(SETTLE_S / sc.period))):
        xn, lsn, sn, _tel = f(x, ls, s, *args)
        x, ls, s = (np.asarray(v, dtype=np.float64).ravel() for v in (xn, lsn, sn))
        if not np.isfinite(x).all():
            raise InputError(f"the loop left its model while settling at altitude {altitude} m, speed {speed} m/s")
    return sc, x, ls, s, math.degrees(trim.alpha)


def linearise(base: str | Path | scn.Scenario, altitude: float, speed: float, controller: str = "neso",
              name: str = "") -> Linearisation:
    """The loop linearised at the trim of (altitude, speed) (see the module docstring)."""
    sc, x, ls, s, alpha = operating_point(base, altitude, speed, controller)
    f = interface.closed_loop_step_function(load_vehicle(sc.vehicle))
    zr, zl, zc = ca.SX.sym("rot", 6), ca.SX.sym("loop", NLOOP_STATE), ca.SX.sym("ctrl", len(CONTINUOUS))
    w = ca.SX.sym("w", 3)
    xs = ca.SX(ca.DM(x))
    xs[ROTATION] = zr
    cs = ca.SX(ca.DM(s))
    cs[CONTINUOUS] = zc
    u = ca.SX(ca.DM(sc.loop_params))
    u[BIAS] = u[BIAS] + w
    xn, lsn, sn, tel = f(xs, zl, cs, sc.command, sc.md, sc.params, sc.plant_params, u, np.zeros(6))
    z = ca.vertcat(zr, zl, zc)
    zn = ca.vertcat(xn[ROTATION], lsn, sn[CONTINUOUS])
    dcmd = tel[CLOSED_LOOP_TELEMETRY_SLICES["delta_cmd"]]
    jac = ca.Function("loop_linearisation", [z, w], [ca.jacobian(zn, z), ca.jacobian(zn, w), ca.jacobian(dcmd, z),
                                      ca.jacobian(dcmd, w), zn, dcmd])
    z0 = np.concatenate((x[ROTATION], ls, s[CONTINUOUS]))
    a, b, c, d, z1, dc = (np.asarray(v, dtype=np.float64) for v in jac(z0, np.zeros(3)))
    if np.any(d != 0.0):  # the controller's command at k does not see the actuator input of period k
        raise AssertionError("the commanded deflection depends on the actuator input directly")
    veh = load_vehicle(sc.vehicle)
    dc = dc.ravel()
    return Linearisation(name or f"{altitude:g} m, {speed:g} m/s", altitude, speed, alpha, sc.period, a, b, c,
                         float(np.max(np.abs(z1.ravel() - z0))), dc,
                         bool(np.any(np.abs(dc) >= np.asarray(veh.deflection_max))))


def _grid(L: control.StateSpace, omega: Array | None) -> Array:
    nyq = math.pi / L.dt * (1.0 - 1e-9)  # up to the Nyquist frequency, not past it
    return np.logspace(math.log10(nyq) - 6, math.log10(nyq), 4000) if omega is None else omega


def _db(factor: float) -> float:
    """A gain factor in dB (20 log10; +inf for an infinite factor)."""
    return 20.0 * math.log10(factor) if math.isfinite(factor) else math.inf


def margins_of(L: control.StateSpace, omega: Array | None = None) -> dict[str, Any]:
    """The margins of a discrete loop L (negative feedback), from python-control.

    The crossings are found by python-control on the frequency response over ``omega`` (default
    4,000 log-spaced points over six decades up to the Nyquist frequency) and each refined on L's
    exact response by Brent's method. Returned: ``gain_margin`` (the factor closest to 1 in log, the
    first a gain change reaches; in dB too), ``gain_margin_up`` (the smallest factor > 1, positive
    dB) and ``gain_margin_down`` (the largest < 1, negative dB, for a conditionally stable loop; None
    when there is none), each also in dB,
    ``phase_margin_deg`` (the smallest), their frequencies [rad/s], the balanced disk margin
    (skew 0) with its gain range [dB] and phase [deg], and ``enters_exclusion_region``."""
    om = _grid(L, omega)
    resp = control.frd(L, om)  # the frequency response, once for the crossings and the Nichols region
    gms, pms, _sms, wpcs, wgcs, _wms = control.stability_margins(resp, returnall=True)

    def h(w: float) -> complex:
        return complex(np.asarray(L(np.exp(1j * w * L.dt))).ravel()[0])

    def refine(fn: Any, w: float) -> float:
        k = int(np.clip(np.searchsorted(om, w), 1, om.size - 1))
        lo, hi = om[k - 1], om[k]
        if fn(lo) * fn(hi) > 0:
            return float(w)
        return float(brentq(fn, lo, hi, xtol=1e-12 * hi, rtol=1e-14))

    wpc = [refine(lambda w: h(w).imag, float(w)) for w in np.atleast_1d(wpcs)]
    factors = [1.0 / abs(h(w)) for w in wpc]
    wgc = [refine(lambda w: math.log(abs(h(w))), float(w)) for w in np.atleast_1d(wgcs)]
    phases = [(180.0 + math.degrees(np.angle(h(w)))) % 360.0 for w in wgc]
    phases = [p - 360.0 if p > 180.0 else p for p in phases]
    dm, dgm, dpm = control.disk_margins(L, om, skew=0.0)
    first = int(np.argmin(np.abs(np.log(factors)))) if factors else -1
    up = [f for f in factors if f > 1.0]
    down = [f for f in factors if f < 1.0]
    ip = int(np.argmin(np.abs(phases))) if phases else -1
    gm = factors[first] if factors else math.inf
    gm_up, gm_down = (min(up) if up else None), (max(down) if down else None)
    return {"gain_margin": gm, "gain_margin_dB": _db(gm),
            "gain_margin_up": gm_up, "gain_margin_up_dB": None if gm_up is None else _db(gm_up),
            "gain_margin_down": gm_down, "gain_margin_down_dB": None if gm_down is None else _db(gm_down),
            "phase_crossover_rad_s": wpc[first] if factors else None,
            "phase_margin_deg": phases[ip] if phases else math.inf,
            "gain_crossover_rad_s": wgc[ip] if phases else None,
            "disk_margin": float(dm), "disk_gain_margin_dB": float(dgm), "disk_phase_margin_deg": float(dpm),
            "enters_exclusion_region": enters_exclusion(np.asarray(resp.complex).ravel())}


def enters_exclusion(h: Array) -> bool:
    """Whether the Nichols locus of the frequency response ``h`` enters the diamond
    |gain dB|/EXCLUSION_DB + |phase + 180°|/EXCLUSION_DEG < 1."""
    db = 20 * np.log10(np.abs(h))
    ph = np.degrees(np.angle(h))  # (−180, 180]; −180° is the critical phase either way
    dist = np.minimum(np.abs(ph + 180.0), np.abs(ph - 180.0))
    return bool(np.any(np.abs(db) / EXCLUSION_DB + dist / EXCLUSION_DEG < 1.0))


def point_report(lin: Linearisation) -> dict[str, Any]:
    """The eigenvalues' radius and every channel's margins at a linearised point."""
    eig = np.linalg.eigvals(lin.A)
    rows = []
    for i, ch in enumerate(CHANNELS):
        L = lin.loop(i)
        m = margins_of(L)
        rows.append({"channel": ch, **m,
                     # the time-domain check: the gain margin inserted at the actuator makes the loop marginal
                     "spectral_radius_at_gain_margin": spectral_radius_with_gain(lin, i, m["gain_margin"])
                     if math.isfinite(m["gain_margin"]) else None})
    return {"point": lin.name, "altitude_m": lin.altitude, "speed_m_s": lin.speed,
            "trim_alpha_deg": lin.trim_alpha_deg, "period_s": lin.period, "states": int(lin.A.shape[0]),
            "spectral_radius": float(np.max(np.abs(eig))), "stable": bool(np.max(np.abs(eig)) < 1.0),
            "residual": lin.residual, "settled": lin.residual <= SETTLED_TOL, "saturated_at_point": lin.saturated,
            "delta_cmd_deg": np.degrees(lin.delta_cmd).tolist(), "channels": rows}


#: The paper's two flight conditions (the nominal case and the second case).
PAPER_POINTS = (("nominal: 50 km, 5000 m/s", 50_000.0, 5_000.0), ("low-fast: 35 km, 2600 m/s", 35_000.0, 2_600.0))


def points_of(altitude: str | None, speed: str | None, names: Mapping[str, str] = validation.FLAGS
              ) -> list[tuple[str, float, float]]:
    """The paper's two flight conditions (neither axis given) or every point of an altitude x speed
    grid (``LO:HI:N`` each, :func:`runtime.clearance.envelope.grid`); ``names``: how the messages name
    the axes (:data:`runtime.validation.FLAGS` or ``ARGUMENTS``)."""
    from runtime.clearance.envelope import grid

    if (altitude is None) != (speed is None):
        raise InputError(f"{names['altitude']} and {names['speed']} go together (a grid), or neither (the paper's "
                         "two points)")
    if altitude is None or speed is None:
        return list(PAPER_POINTS)
    alt, spd = grid(altitude, speed, names)
    return [(f"{h:g} m, {v:g} m/s", float(h), float(v)) for h in alt for v in spd]


def margins_table(points: list[tuple[str, float, float]], out: Path, base: str | Path = "nominal",
                  controller: str = "neso", nichols: bool = True, overrides: dict[str, Any] | None = None,
                  overrides_name: str = "--set") -> dict[str, Any]:
    """Margins at each (name, altitude, speed) of the scenario ``base`` with ``overrides`` set
    (scenario keys in the file's units, :func:`runtime.sim.document.overridden`: a changed vehicle,
    ``plant.control_scale_x``, flies and is linearised as changed; ``overrides_name`` names them in
    the messages); a point without trim is kept and marked. Writes ``margins.csv``, ``margins.json``,
    ``margins.md`` and (``nichols``) a Nichols plot per point."""
    from runtime.sim import document

    # a scenario that cannot be loaded, or a change it refuses, is refused before anything is written
    try:
        sc = document.overridden(base, overrides) if overrides else scn.load(base)
    except InputError as exc:
        if not overrides:
            raise
        raise type(exc)(f"{overrides_name}: {exc}") from None
    out.mkdir(parents=True, exist_ok=True)
    reports: list[dict[str, Any]] = []
    figs: list[Path] = []
    for name, h, v in points:
        try:
            lin = linearise(sc, h, v, controller, name)
        except NoTrimError as exc:
            reports.append({"point": name, "altitude_m": h, "speed_m_s": v, "trim": False, "linearised": False,
                            "reason": str(exc)})
            continue
        except InputError as exc:  # the loop left its model while holding the trim: kept, marked
            reports.append({"point": name, "altitude_m": h, "speed_m_s": v, "trim": True, "linearised": False,
                            "reason": str(exc)})
            continue
        rep = {**point_report(lin), "trim": True, "linearised": True}
        reports.append(rep)
        if nichols:
            from runtime.plots.margin_figures import nichols_figure

            figs.append(nichols_figure([lin.loop(i) for i in range(3)], CHANNELS, name, EXCLUSION_DB, EXCLUSION_DEG,
                                       out / f"nichols_{h / 1000:g}km_{v:g}m_s.png"))
    res = {"controller": controller, "base_scenario": str(base), "set": dict(overrides or {}), "settle_s": SETTLE_S,
           "exclusion_region": {"gain_dB": EXCLUSION_DB, "phase_deg": EXCLUSION_DEG}, "points": reports}
    strict_json.write(out / "margins.json", res)
    _write_csv(out / "margins.csv", reports)
    _write_md(out / "margins.md", res, figs)
    return res


_COLS = ("gain_margin_dB", "gain_margin_up", "gain_margin_up_dB", "gain_margin_down", "gain_margin_down_dB",
         "phase_margin_deg", "disk_margin",
         "disk_gain_margin_dB", "disk_phase_margin_deg",
         "phase_crossover_rad_s", "gain_crossover_rad_s", "enters_exclusion_region")


def _write_csv(path: Path, reports: list[dict[str, Any]]) -> None:
    with atomic_files.writing(path) as fh:
        w = csv.writer(fh)
        w.writerow(["point", "altitude_m", "speed_m_s", "trim", "trim_alpha_deg", "spectral_radius", "residual",
                    "settled", "channel", *_COLS])
        for r in reports:
            if not r["linearised"]:
                w.writerow([r["point"], r["altitude_m"], r["speed_m_s"], r["trim"], "", "", "", "", "",
                            *[""] * len(_COLS)])
                continue
            for ch in r["channels"]:
                w.writerow([r["point"], r["altitude_m"], r["speed_m_s"], True, r["trim_alpha_deg"],
                            r["spectral_radius"], r["residual"], r["settled"], ch["channel"], *[ch[c] for c in _COLS]])


def _write_md(path: Path, res: dict[str, Any], figs: list[Path]) -> None:
    ex = res["exclusion_region"]
    changed = "" if not res.get("set") else "Scenario `{}` with {}.".format(
        res["base_scenario"], ", ".join(f"`{k} = {v!r}`" for k, v in res["set"].items()))
    lines = [f"# Linear margins ({res['controller']}, loop broken at each actuator input)", "",
             *([changed, ""] if changed else []),
             f"Trim held for {res['settle_s']:g} s, then CasADi's exact Jacobian of the closed-loop step; "
             f"Nichols exclusion region ±{ex['gain_dB']:g} dB / ±{ex['phase_deg']:g}° around (−180°, 0 dB).", "",
             f"A point is settled when no linearised state changed by more than {SETTLED_TOL:g} over the last "
             "period; an unsettled point's margins are those of a moving trajectory.", "",
             "Gain margins are factors on the loop gain at the broken actuator and the same in dB (20 log10): "
             "GM up is the smallest increase that destabilises the loop (> 1, positive dB), GM down the largest "
             "reduction that does (< 1, negative dB; '-' when the loop stays stable down to zero gain); "
             "the nearest is the one closer to 1.", "",
             "| point | trim α [deg] | settled | spectral radius | channel | GM up (factor, dB) | "
             "GM down (factor, dB) | nearest GM [dB] | PM [deg] | disk margin | disk GM [dB] | disk PM [deg] | "
             "enters region |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]

    def f(v: Any) -> str:
        return "-" if v is None else (f"{v:.4g}" if isinstance(v, float) else str(v))

    for r in res["points"]:
        if not r["linearised"]:
            lines.append(f"| {r['point']} | {'no trim' if not r['trim'] else 'left its model holding trim'}: "
                         f"{r['reason']} | | | | | | | | | | | |")
            continue
        for ch in r["channels"]:
            lines.append(f"| {r['point']} | {f(r['trim_alpha_deg'])} | {r['settled']} | {f(r['spectral_radius'])} | "
                         f"{ch['channel']} | "
                         f"{f(ch['gain_margin_up'])}, {f(ch['gain_margin_up_dB'])} | "
                         f"{f(ch['gain_margin_down'])}, {f(ch['gain_margin_down_dB'])} | {f(ch['gain_margin_dB'])} | "
                         f"{f(ch['phase_margin_deg'])} | {f(ch['disk_margin'])} | "
                         f"{f(ch['disk_gain_margin_dB'])} | {f(ch['disk_phase_margin_deg'])} | "
                         f"{ch['enters_exclusion_region']} |")
    if figs:
        lines += ["", "Nichols plots: " + ", ".join(p.name for p in figs) + "."]
    atomic_files.write_text(path, "\n".join(lines) + "\n")
