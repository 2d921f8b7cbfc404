"""``python -m codegen.jsbsim.from_aircraft X15 --out FILE``: a vehicle file (docs/howto/vehicle.md)
built from one of JSBSim's shipped aircraft, by evaluating JSBSim's own aerodynamic functions.

The aircraft is loaded from JSBSim's package (``jsbsim.get_default_root_dir()/aircraft/<name>``)
as a *bare* copy (:func:`bare_xml`): the same text with its flight-control system and autopilot
removed (so that the surface positions the aerodynamics read are the ones written, not the FCS's
outputs) and the model's planet added (spherical, not rotating, the model's radius and μ). The
aerodynamics, mass balance, metrics and propulsion are the shipped bytes, unchanged.

At one altitude (:data:`ALTITUDE_M`) and for every (α, Mach) point of the tables' grid
(:data:`ALPHA_DEG` × :data:`MACH`), JSBSim's forces and moments are evaluated (initial conditions
set, ``run_ic`` twice so that the induced drag's CL² is the current one) and turned into the
vehicle file's terms:

- the 15 coefficient tables by central differences [per rad] of JSBSim's total aerodynamic
  moment about the centre of gravity (``moments/{l,m,n}-aero-lbsft``, so the moment of the
  forces acting at the aerodynamic reference point is in them) and side force in β, the body
  rates (as ω̄ = ω·l/(2V)) and the three surfaces around zero;
- ``balance_alpha_deg``: the α at which the pitch moment at zero deflection and rate is zero, at
  the condition's Mach (:data:`MACH_CONDITION`);
- lift and drag: the model's laws CL = c0 + c_alpha·α[deg] + c_mach·exp(k_mach·Ma),
  CD = c0 + c_alpha2·α[deg]² + c_mach·exp(k_mach·Ma) fitted by least squares (k_mach by a scan,
  the others linear) to JSBSim's *trimmed* lift and drag (the elevator at which the pitch moment
  is zero: the model's lift has no elevator term, and the controller holds the elevator near trim)
  over α in :data:`FIT_ALPHA_DEG` and Mach in :data:`FIT_MACH`;
- the deflection limits from the FCS's clip of each surface's channel (the smaller side where the
  clip is not symmetric: the model's limits are symmetric);
- mass and principal inertia from ``inertia/*`` (the product Ixz is not in the model: reported),
  reference geometry from ``metrics/*``.

Axes and signs: JSBSim body x forward, y right, z down; the model's x1 forward, y1 up, z1 right:
p = ωx1, q = ωz1, r = −ωy1, L = Mx1, M = Mz1, N = −My1 (docs/jsbsim.md). The model's deflections
are JSBSim's surface positions as they are: δx = the aileron, δy = the rudder, δz = the elevator
(:data:`AIRCRAFT`), so the tables carry JSBSim's signs.

The file's header records the source file and its sha256, JSBSim's version, the condition, and
the residuals: per table the largest departure of JSBSim from the table's linear term at twice
the difference step, the lift and drag fits' largest errors, and the whole model's moments
(:mod:`model.aerodynamics`, CasADi) against JSBSim's at combined off-grid points. The same
JSBSim and aircraft give the same bytes (numbers written to 6 significant digits).
"""

from __future__ import annotations

import argparse
import hashlib
import math
import os
import re
import sys
import tempfile
import tomllib
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from codegen.jsbsim.aircraft import KG_M2_PER_SLUG_FT2
from model.plant import MU_EARTH, R_EARTH

Array = npt.NDArray[np.float64]

#: Metres in a foot, newtons in a pound-force, kilograms in a slug (exact).
FT = 0.3048
LBF = 4.4482216152605
SLUG = LBF / FT


@dataclass(frozen=True)
class Airframe:
    """A shipped JSBSim aircraft and the properties of its three surfaces [rad] the aerodynamics
    read: the model's δx (roll surface), δy (rudder), δz (elevator)."""

    name: str
    surfaces: tuple[str, str, str]


#: The aircraft this tool knows: their folder name under JSBSim's ``aircraft/`` and their surfaces.
AIRCRAFT = {"X15": Airframe("X15", ("fcs/left-aileron-pos-rad", "fcs/rudder-pos-rad", "fcs/elevator-pos-rad"))}
#: The altitude [m] the tables are evaluated at (above 80 000 ft, 24.4 km, the X-15's altitude
#: columns are all at their last value: its tables no longer depend on the altitude there).
ALTITUDE_M = 28000.0
#: The grid of the tables: α [deg] and Mach.
ALPHA_DEG = (-4.0, 0.0, 4.0, 8.0, 12.0)
MACH = (3.0, 4.0, 5.0, 6.0, 7.0)
#: The condition's Mach (``balance_alpha_deg`` is taken there) and the ranges of the lift and drag fits.
MACH_CONDITION = 5.0
FIT_ALPHA_DEG = (-2.0, -1.0, 0.0, 1.0, 2.0, 3.0, 4.0)
FIT_MACH = (4.75, 5.0, 5.25)
#: Central-difference steps: α and β [rad], ω̄ [-], deflections [rad].
STEP_ANGLE = math.radians(1.0)
STEP_RATE = 0.002
STEP_DEFLECTION = math.radians(2.0)
#: The trim search range of α written into the file [deg].
ALPHA_RANGE_DEG = (-4.0, 12.0)
#: Significant digits of every number written.
DIGITS = 6


class AircraftError(ValueError):
    """An aircraft this tool cannot read: the message names the aircraft and what is missing."""


def jsbsim_module() -> Any:
    """JSBSim's Python module (the ``jsbsim`` extra: ``pip install '.[jsbsim]'``)."""
    try:
        import jsbsim
    except ImportError:
        raise AircraftError("JSBSim is not installed: pip install '.[jsbsim]'") from None
    return jsbsim


def shipped_file(name: str) -> Path:
    """The aircraft file ``name`` as JSBSim's package ships it."""
    if name not in AIRCRAFT:
        raise AircraftError(f"aircraft must be one of {sorted(AIRCRAFT)}, got {name!r}")
    return Path(jsbsim_module().get_default_root_dir()) / "aircraft" / name / f"{name}.xml"


def bare_xml(text: str, name: str = "aircraft") -> str:
    """The aircraft's text with its ``<flight_control>`` emptied, its ``<autopilot>`` removed and
    the model's planet added after the file header; every other byte as given."""
    out, n = re.subn(r"<flight_control\b.*?</flight_control>",
                     '<flight_control name="none: the surfaces are written by the controller"/>', text, count=1,
                     flags=re.S)
    if n != 1:
        raise AircraftError(f"{name}: no <flight_control> section to remove")
    out = re.sub(r"[ \t]*<autopilot\b[^>]*/>[ \t]*\n?", "", out)
    if "<planet" in out:
        raise AircraftError(f"{name}: the aircraft has a planet of its own")
    planet = ('\n    <planet name="spherical, non-rotating Earth of the model">\n'
              f'        <equatorial_radius unit="M">{R_EARTH!r}</equatorial_radius>\n'
              f'        <polar_radius unit="M">{R_EARTH!r}</polar_radius>\n'
              '        <rotation_rate unit="RAD/SEC">0.0</rotation_rate>\n'
              f'        <GM unit="M3/SEC2">{MU_EARTH!r}</GM>\n'
              "        <J2>0.0</J2>\n    </planet>\n")
    out, n = re.subn(r"</fileheader>[ \t]*\n", lambda m: m.group(0) + planet, out, count=1)
    if n != 1:
        raise AircraftError(f"{name}: no </fileheader> to put the planet after")
    return out


def section(text: str, tag: str) -> str:
    """The text of the first ``<tag ...>...</tag>`` element of an aircraft file ('' when absent)."""
    m = re.search(rf"<{tag}\b.*?</{tag}>", text, flags=re.S)
    return m.group(0) if m else ""


def bare_aircraft(name: str, root: Path) -> Path:
    """Write the bare copy of the shipped aircraft ``name`` as ``root/<name>/<name>.xml`` (JSBSim's
    aircraft layout) when it is not there with the same bytes; returns ``root``."""
    text = bare_xml(shipped_file(name).read_text(encoding="utf-8"), name)
    path = root / name / f"{name}.xml"
    if not path.is_file() or path.read_text(encoding="utf-8") != text:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    return root


def surface_limits(text: str, airframe: Airframe) -> tuple[float, float, float]:
    """Each surface's symmetric limit [rad]: the FCS channel that writes the surface's property,
    its last ``<clipto>`` up to that component, the smaller of |min| and max."""
    root = ET.fromstring(text)
    out = []
    for prop in airframe.surfaces:
        found = None
        for channel in root.iter("channel"):
            clip = None
            for comp in channel:
                c = comp.find("clipto")
                if c is not None:
                    clip = (float(c.findtext("min", "nan")), float(c.findtext("max", "nan")))
                if (comp.findtext("output") or "").strip() == prop:
                    found = clip
                    break
            if found is not None:
                break
        if found is None or not all(math.isfinite(v) for v in found):
            raise AircraftError(f"{airframe.name}: no clipped FCS channel writes {prop}")
        out.append(min(abs(found[0]), abs(found[1])))
    return out[0], out[1], out[2]


@dataclass(frozen=True)
class Loads:
    """JSBSim's aerodynamics at one point, as coefficients: lift, drag, side force (wind axes, per
    q·S) and the moments about the centre of gravity in the model's body axes (roll, yaw per q·S·b,
    pitch per q·S·c)."""

    cl: float
    cd: float
    cy: float
    mx: float
    my: float
    mz: float


class Evaluator:
    """The bare aircraft in JSBSim, its aerodynamics evaluated at a state given in the model's terms."""

    def __init__(self, airframe: Airframe, root: Path) -> None:
        jsbsim = jsbsim_module()
        saved = os.environ.get("JSBSIM_DEBUG")
        os.environ.setdefault("JSBSIM_DEBUG", "0")
        try:
            self.fdm = jsbsim.FGFDMExec(None)
        finally:
            if saved is None:
                os.environ.pop("JSBSIM_DEBUG", None)
        self.fdm.set_debug_level(0)
        self.fdm.set_aircraft_path(str(root))
        if not self.fdm.load_model(airframe.name):
            raise AircraftError(f"JSBSim could not load {airframe.name} from {root}")
        self.fdm["simulation/gravity-model"] = 0
        self.airframe = airframe
        self._sound: dict[float, float] = {}

    def __getitem__(self, prop: str) -> float:
        return float(self.fdm[prop])

    def speed_of_sound(self, altitude: float) -> float:
        """JSBSim's speed of sound [m/s] at ``altitude`` [m]."""
        if altitude not in self._sound:
            self.set_state(altitude, 300.0, 0.0, 0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
            self._sound[altitude] = self["atmosphere/a-fps"] * FT
        return self._sound[altitude]

    def set_state(self, altitude: float, speed: float, alpha: float, beta: float, rates: Sequence[float],
                  delta: Sequence[float]) -> None:
        """Altitude [m], speed [m/s], α, β [rad], the model's body rates ωx1, ωy1, ωz1 [rad/s] and
        deflections δx, δy, δz [rad]; the body level (its Euler angles zero)."""
        f = self.fdm
        ca_, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
        values = {"ic/h-sl-ft": altitude / FT, "ic/lat-gc-rad": 0.0, "ic/long-gc-rad": 0.0,
                  "ic/u-fps": speed * ca_ * cb / FT, "ic/v-fps": speed * sb / FT, "ic/w-fps": speed * sa * cb / FT,
                  "ic/psi-true-rad": 0.0, "ic/theta-rad": 0.0, "ic/phi-rad": 0.0,
                  "ic/p-rad_sec": rates[0], "ic/q-rad_sec": rates[2], "ic/r-rad_sec": -rates[1]}
        for k, v in values.items():
            f[k] = float(v)
        for prop, d in zip(self.airframe.surfaces, delta):
            f[prop] = float(d)
        f.run_ic()
        f.run_ic()  # the induced drag reads the previous evaluation's CL²

    def loads(self, altitude: float, mach: float, alpha: float, beta: float = 0.0,
              rates_bar: Sequence[float] = (0.0, 0.0, 0.0), delta: Sequence[float] = (0.0, 0.0, 0.0)) -> Loads:
        """JSBSim's coefficients at (altitude [m], Mach, α, β [rad], ω̄x, ω̄y, ω̄z [-], δ [rad])."""
        v = mach * self.speed_of_sound(altitude)
        b, c = self["metrics/bw-ft"] * FT, self["metrics/cbarw-ft"] * FT
        rates = (rates_bar[0] * 2 * v / b, rates_bar[1] * 2 * v / b, rates_bar[2] * 2 * v / c)
        self.set_state(altitude, v, alpha, beta, rates, delta)
        qs = self["aero/qbar-psf"] * self["metrics/Sw-sqft"]
        bw, cw = self["metrics/bw-ft"], self["metrics/cbarw-ft"]
        return Loads(self["forces/fwz-aero-lbs"] / qs, self["forces/fwx-aero-lbs"] / qs,
                     self["forces/fwy-aero-lbs"] / qs,
                     self["moments/l-aero-lbsft"] / (qs * bw), -self["moments/n-aero-lbsft"] / (qs * bw),
                     self["moments/m-aero-lbsft"] / (qs * cw))


#: Each table: the coefficient it differentiates and the variable (its index in the perturbation
#: vector [α, β, ω̄x, ω̄y, ω̄z, δx, δy, δz]).
TABLE_TERMS = {
    "mz_a": ("mz", 0), "mz_dz": ("mz", 7), "mz_wz": ("mz", 4),
    "mx_b": ("mx", 1), "mx_dx": ("mx", 5), "mx_dy": ("mx", 6), "mx_wx": ("mx", 2), "mx_wy": ("mx", 3),
    "my_b": ("my", 1), "my_dy": ("my", 6), "my_dx": ("my", 5), "my_wy": ("my", 3), "my_wx": ("my", 2),
    "cz_b": ("cy", 1), "cz_dy": ("cy", 6),
}
_STEPS = (STEP_ANGLE, STEP_ANGLE, STEP_RATE, STEP_RATE, STEP_RATE, STEP_DEFLECTION, STEP_DEFLECTION, STEP_DEFLECTION)


def _at(ev: Evaluator, altitude: float, mach: float, x: Sequence[float]) -> Loads:
    return ev.loads(altitude, mach, x[0], x[1], x[2:5], x[5:8])


def tables(ev: Evaluator, altitude: float, alpha_deg: Sequence[float] = ALPHA_DEG, mach: Sequence[float] = MACH
           ) -> tuple[dict[str, list[list[float]]], dict[str, float]]:
    """The 15 tables (rows α, columns Mach, per rad) by central differences at the grid points, and
    per table its residual: the largest |JSBSim − linear term| at twice the step over the grid, as a
    fraction of the term's largest size there (0 for an exactly linear term)."""
    out: dict[str, list[list[float]]] = {t: [[0.0] * len(mach) for _ in alpha_deg] for t in TABLE_TERMS}
    worst = {t: 0.0 for t in TABLE_TERMS}
    scale = {t: 0.0 for t in TABLE_TERMS}
    for i, a in enumerate(alpha_deg):
        for j, m in enumerate(mach):
            x0 = [math.radians(a), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
            base = _at(ev, altitude, m, x0)
            for k, h in enumerate(_STEPS):
                pts = {}
                for s in (-2, -1, 1, 2):
                    x = list(x0)
                    x[k] += s * h
                    pts[s] = _at(ev, altitude, m, x)
                for t, (coef, var) in TABLE_TERMS.items():
                    if var != k:
                        continue
                    f = {s: getattr(p, coef) for s, p in pts.items()}
                    slope = (f[1] - f[-1]) / (2 * h)
                    out[t][i][j] = slope
                    f0 = getattr(base, coef)
                    for s in (-2, 2):
                        worst[t] = max(worst[t], abs(f[s] - f0 - slope * s * h))
                        scale[t] = max(scale[t], abs(slope * s * h))
    return out, {t: (worst[t] / scale[t] if scale[t] > 0 else 0.0) for t in TABLE_TERMS}


def balance_alpha(ev: Evaluator, altitude: float, mach: float) -> float:
    """α [rad] at which JSBSim's pitch moment is zero at zero deflection and rate (secant steps)."""
    a0, a1 = 0.0, math.radians(2.0)
    f0, f1 = ev.loads(altitude, mach, a0).mz, ev.loads(altitude, mach, a1).mz
    for _ in range(30):
        if f1 == f0 or abs(a1 - a0) < 1e-12:
            break
        a0, a1, f0 = a1, a1 - f1 * (a1 - a0) / (f1 - f0), f1
        f1 = ev.loads(altitude, mach, a1).mz
    return a1


def trimmed(ev: Evaluator, altitude: float, mach: float, alpha: float) -> tuple[float, Loads]:
    """The elevator [rad] zeroing JSBSim's pitch moment at (Mach, α), zero rates (secant steps), and the loads there."""
    d0, d1 = 0.0, -STEP_DEFLECTION

    def mz(d: float) -> float:
        return ev.loads(altitude, mach, alpha, delta=(0.0, 0.0, d)).mz

    f0, f1 = mz(d0), mz(d1)
    for _ in range(30):
        if f1 == f0 or abs(d1 - d0) < 1e-12:
            break
        d0, d1, f0 = d1, d1 - f1 * (d1 - d0) / (f1 - f0), f1
        f1 = mz(d1)
    return d1, ev.loads(altitude, mach, alpha, delta=(0.0, 0.0, d1))


def fit_exponential(alpha_term: Array, mach: Array, y: Array) -> tuple[tuple[float, float, float, float], float]:
    """(c0, c_alpha, c_mach, k_mach) of y ≈ c0 + c_alpha·alpha_term + c_mach·exp(k_mach·Ma), least
    squares; k_mach scanned over [−3, 1] in steps of 0.001 (0 excluded: it duplicates c0), the
    others linear; and the largest |error|."""
    best: tuple[float, Array, float] | None = None
    for kk in range(-3000, 1001):
        if kk == 0:
            continue
        k = kk / 1000.0
        a = np.column_stack([np.ones_like(y), alpha_term, np.exp(k * mach)])
        coef, *_ = np.linalg.lstsq(a, y, rcond=None)
        r = float(np.sum((a @ coef - y) ** 2))
        if best is None or r < best[0] - 1e-18:
            best = (r, coef, k)
    assert best is not None
    _, coef, k = best
    err = float(np.max(np.abs(np.column_stack([np.ones_like(y), alpha_term, np.exp(k * mach)]) @ coef - y)))
    return (float(coef[0]), float(coef[1]), float(coef[2]), k), err


#: Below this size a number is written as 0 (a difference of equal doubles' rounding, not data).
NOISE = 1e-9


def _g(x: float) -> str:
    """A number to :data:`DIGITS` significant digits, as TOML reads it (no negative zero; below
    :data:`NOISE` in size, 0)."""
    s = f"{(0.0 if abs(x) < NOISE else x):.{DIGITS}g}"
    return "0.0" if float(s) == 0.0 else (s if any(c in s for c in ".en") else s + ".0")


@dataclass(frozen=True)
class Built:
    """The vehicle file's text and what it was built from: the numbers its header reports."""

    text: str
    residuals: dict[str, float]


def build(name: str = "X15", altitude: float = ALTITUDE_M, alpha_deg: Sequence[float] = ALPHA_DEG,
          mach: Sequence[float] = MACH, fit_alpha_deg: Sequence[float] = FIT_ALPHA_DEG,
          fit_mach: Sequence[float] = FIT_MACH, mach_condition: float = MACH_CONDITION,
          check_points: int = 400) -> Built:
    """The vehicle file of JSBSim's aircraft ``name`` (module docstring), evaluated at ``altitude`` [m]."""
    airframe = AIRCRAFT.get(name)
    if airframe is None:
        raise AircraftError(f"aircraft must be one of {sorted(AIRCRAFT)}, got {name!r}")
    from model.atmosphere import Z_TOP

    if isinstance(altitude, bool) or not isinstance(altitude, (int, float)) or not 0.0 <= altitude <= Z_TOP:
        raise AircraftError(f"altitude must be a number of metres inside the atmosphere, 0 <= altitude <= "
                            f"{Z_TOP:.0f}, got {altitude!r}")
    src = shipped_file(name)
    raw = src.read_bytes()
    text = raw.decode("utf-8")
    limits = surface_limits(text, airframe)
    with tempfile.TemporaryDirectory(prefix="from_aircraft.") as tmp:
        ev = Evaluator(airframe, bare_aircraft(name, Path(tmp)))
        ev.loads(altitude, mach_condition, 0.0)
        mass = ev["inertia/mass-slugs"] * SLUG
        ixx, iyy, izz, ixz = (ev[f"inertia/{k}-slugs_ft2"] * KG_M2_PER_SLUG_FT2 for k in ("ixx", "iyy", "izz", "ixz"))
        area, span, chord = ev["metrics/Sw-sqft"] * FT**2, ev["metrics/bw-ft"] * FT, ev["metrics/cbarw-ft"] * FT
        tabs, tab_res = tables(ev, altitude, alpha_deg, mach)
        ab = balance_alpha(ev, altitude, mach_condition)
        fa, fm, cl, cd, de = [], [], [], [], []
        for m in fit_mach:
            for a in fit_alpha_deg:
                d, lo = trimmed(ev, altitude, m, math.radians(a))
                if abs(d) > limits[2]:  # not trimmable: the model cannot fly there
                    continue
                fa.append(a)
                fm.append(m)
                cl.append(lo.cl)
                cd.append(lo.cd)
                de.append(d)
        aa, mm = np.array(fa), np.array(fm)
        lift, lift_err = fit_exponential(aa, mm, np.array(cl))
        drag, drag_err = fit_exponential(aa**2, mm, np.array(cd))
        body = _body(name, src, limits, mass, (ixx, izz, iyy), area, span, chord, lift, drag, ab, alpha_deg, mach,
                     tabs)
        check = model_check(ev, body, altitude, check_points)
    sha = hashlib.sha256(raw).hexdigest()
    jsb = jsbsim_module().__version__
    residuals = {**{f"table {t}": v for t, v in tab_res.items()}, "lift fit |dCL|": lift_err,
                 "drag fit |dCD|": drag_err, **check}
    header = [
        f"# {name} of JSBSim {jsb}, as a vehicle file: GENERATED by `python -m codegen.jsbsim.from_aircraft {name}`;",
        "# do not edit (codegen/jsbsim/from_aircraft.py; docs/jsbsim.md, 'A second airframe').",
        f"# Source: jsbsim {jsb} aircraft/{name}/{name}.xml, sha256 {sha}.",
        f"# Evaluated at {altitude:g} m (US 1976 atmosphere), its flight-control system removed, the model's planet;",
        "# tables by central differences of JSBSim's total aerodynamic moments about the CG at the grid points;",
        f"# balance_alpha at Mach {mach_condition:g}; lift and drag fitted to JSBSim's trimmed lift and drag (the",
        f"# elevator zeroing the pitch moment) over alpha {fit_alpha_deg[0]:g}..{fit_alpha_deg[-1]:g} deg, Mach "
        f"{fit_mach[0]:g}..{fit_mach[-1]:g},",
        f"# where that elevator is within its limit: {len(fa)} of {len(fit_alpha_deg) * len(fit_mach)} points, "
        f"alpha {min(fa):g}..{max(fa):g} deg,",
        f"# trim elevator {math.degrees(min(de)):.2f}..{math.degrees(max(de)):.2f} deg.",
        "# Deflections: dx = " + airframe.surfaces[0] + ", dy = " + airframe.surfaces[1] + ", dz = "
        + airframe.surfaces[2] + " (JSBSim's signs);",
        "# limits: the FCS channels' clips (the smaller side). Not in the model: the product of inertia "
        f"Ixz = {ixz:.6g} kg m2,",
        "# the side force of the aileron, the lift of the elevator away from trim, altitude dependence below 24.4 km.",
        "# Residuals (tables: largest |JSBSim - linear term| at twice the step / the term's size; fits: largest error;",
        "# model: largest |model - JSBSim| moment coefficient at random combined points / the largest JSBSim one):",
        *(f"#   {k}: {_g(v) if v >= NOISE else f'below {NOISE:g}'}" for k, v in residuals.items()),
        "",
    ]
    return Built("\n".join(header) + body, residuals)


def _body(name: str, src: Path, limits: tuple[float, float, float], mass: float, inertia: tuple[float, float, float],
          area: float, span: float, chord: float, lift: tuple[float, float, float, float],
          drag: tuple[float, float, float, float], alpha_b: float, alpha_deg: Sequence[float], mach: Sequence[float],
          tabs: dict[str, list[list[float]]]) -> str:
    lines = [
        f'name = "{name}-JSBSim"',
        f'description = "JSBSim\'s {name} ({src.parent.name}/{src.name}), tables evaluated by '
        'codegen.jsbsim.from_aircraft"',
        "",
        "[mass]",
        f"mass_kg = {_g(mass)}",
        f"inertia_kg_m2 = [{', '.join(_g(v) for v in inertia)}]  # Jx1 = Ixx, Jy1 = Izz, Jz1 = Iyy",
        "",
        "[reference]",
        f"force_area_m2 = {_g(area)}",
        f"moment_area_m2 = {_g(area)}",
        f"chord_m = {_g(chord)}",
        f"span_m = {_g(span)}",
        "",
        "[limits]",
        f"deflection_max_deg = [{', '.join(_g(math.degrees(v)) for v in limits)}]",
        f"alpha_min_deg = {_g(ALPHA_RANGE_DEG[0])}",
        f"alpha_max_deg = {_g(ALPHA_RANGE_DEG[1])}",
        "",
        "[lift]",
        *(f"{k} = {_g(v)}" for k, v in zip(("c0", "c_alpha", "c_mach", "k_mach"), lift)),
        "",
        "[drag]",
        *(f"{k} = {_g(v)}" for k, v in zip(("c0", "c_alpha2", "c_mach", "k_mach"), drag)),
        "",
        "[moments]",
        f"balance_alpha_deg = {_g(math.degrees(alpha_b))}",
        "control_effectiveness = 1.0",
        "",
        "[moments.tables]",
        f"alpha_deg = [{', '.join(_g(a) for a in alpha_deg)}]",
        f"mach = [{', '.join(_g(m) for m in mach)}]",
    ]
    for t in TABLE_TERMS:
        lines.append(f"{t} = [")
        lines.extend(f"    [{', '.join(_g(v) for v in row)}]," for row in tabs[t])
        lines.append("]")
    return "\n".join(lines) + "\n"


def model_check(ev: Evaluator, body: str, altitude: float, points: int, seed: int = 43) -> dict[str, float]:
    """The vehicle file's moments (:func:`model.aerodynamics.aero_loads`, CasADi) against JSBSim's at
    ``points`` random combined points (α −2..10°, β ±3°, ω̄ ±0.003, δ within ±70 % of the limits,
    Mach 3.5..6.5): per axis the largest |model − JSBSim| coefficient over the largest |JSBSim| one."""
    import casadi as ca

    from model import aerodynamics as aero
    from model.vehicle import parse_vehicle

    veh = parse_vehicle(tomllib.loads(body), "from_aircraft")
    al, be, v, mach, qbar = (ca.SX.sym(n) for n in ("alpha", "beta", "V", "mach", "qbar"))
    w, d = ca.SX.sym("w", 3), ca.SX.sym("d", 3)
    fc = aero.FlightCondition(ca.SX(0), ca.SX(0), mach, qbar, ca.SX(1))
    lo = aero.aero_loads(veh, al, be, w, v, fc, d[1])
    f = ca.Function("m", [al, be, v, mach, qbar, w, d], [lo.m0 + lo.c_delta @ d])
    rng = np.random.default_rng(seed)
    worst, size = np.zeros(3), np.zeros(3)
    for _ in range(points):
        m = rng.uniform(3.5, 6.5)
        a, b = math.radians(rng.uniform(-2.0, 10.0)), math.radians(rng.uniform(-3.0, 3.0))
        wb = rng.uniform(-0.003, 0.003, 3)
        dl = rng.uniform(-0.7, 0.7, 3) * np.array(veh.deflection_max)
        got = ev.loads(altitude, m, a, b, wb.tolist(), dl.tolist())
        speed = m * ev.speed_of_sound(altitude)
        rates = [wb[0] * 2 * speed / veh.span, wb[1] * 2 * speed / veh.span, wb[2] * 2 * speed / veh.chord]
        ours = np.asarray(f(a, b, speed, m, 1.0, rates, dl)).ravel()
        ours = ours / (veh.moment_area * np.array([veh.span, veh.span, veh.chord]))
        js = np.array([got.mx, got.my, got.mz])
        worst = np.maximum(worst, np.abs(ours - js))
        size = np.maximum(size, np.abs(js))
    return {f"model {axis} moment": float(worst[i] / size[i]) for i, axis in enumerate(("roll", "yaw", "pitch"))}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m codegen.jsbsim.from_aircraft", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("aircraft", choices=sorted(AIRCRAFT), help="the shipped JSBSim aircraft")
    ap.add_argument("--out", type=Path, required=True, help="the vehicle file to write")
    ap.add_argument("--altitude-m", type=float, default=ALTITUDE_M, help=f"altitude of the evaluation [m] "
                    f"(default {ALTITUDE_M:g})")
    args = ap.parse_args(argv)
    from model.atmosphere import Z_TOP

    if args.out.is_dir():
        print(f"error: --out {args.out} is a folder: give the vehicle file to write", file=sys.stderr)
        return 2
    if not 0.0 <= args.altitude_m <= Z_TOP:  # NaN too: JSBSim's tables would be read at no altitude
        print(f"error: --altitude-m must be inside the atmosphere, 0 <= --altitude-m <= {Z_TOP:.0f}, got "
              f"{args.altitude_m!r}", file=sys.stderr)
        return 2
    try:
        built = build(args.aircraft, args.altitude_m)
    except AircraftError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    try:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(built.text, encoding="utf-8")
    except OSError as exc:
        print(f"error: --out {args.out}: cannot write it: {exc.strerror or exc}", file=sys.stderr)
        return 1
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
