"""The flight envelope: the maneuver flown from the level-glide trim at each point of an altitude ×
speed grid, optionally a small campaign per point, on the campaign engine.

At each grid point the level-glide trim (:func:`runtime.sim.trim.level_glide`: θ = 0, wings level,
no rates, the α that holds level flight) is solved; a point without trim is marked (its reason kept
in the table and a hatched cell in the maps), never dropped. From the trimmed state the spec's base
scenario is flown with its own commands, disturbance and loop (the paper's maneuver for
``nominal``: α to 15°, bank to −60°): the grid values enter as ``set`` dispersions of the
scenario's ``[initial]`` table in front of the spec's own, so every point is an ordinary campaign
row (its criteria, margins, robustness and Theorem 1 columns).

Without a spec: ``standard``'s criteria and controllers, no dispersions, one flight per point and
controller. With a spec and ``runs`` > 0: the first ``runs`` samples of the spec at every point
(the same samples and noise at each), and the success rate per point.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from model.vehicle import load_vehicle
from runtime import atomic_files, strict_json, validation
from runtime.campaign import runner
from runtime.campaign.engine import Evaluator
from runtime.campaign.report import clopper_pearson
from runtime.campaign.sampling import samples
from runtime.campaign.spec import CampaignSpec, Dispersion
from runtime.campaign.statistics import CONFIDENCE
from runtime.errors import InputError
from runtime.sim.trim import NoTrimError, level_glide

#: The most grid points (altitudes × speeds) a map may have.
MAX_POINTS = 10_000
#: The [initial] keys a grid point sets: altitude, speed and the trimmed attitude.
INITIAL_KEYS = ("altitude_m", "speed_m_s", "alpha_deg", "theta_deg", "gammaV_deg", "beta_deg")
#: The per-point quantities the maps show, worst over the point's runs (label, unit).
MAPS = (("passed", "pass (1) / fail (0)", ""), ("steady_state_error_deg", "steady-state error, worst channel", "deg"),
        ("sideslip_peak_deg", "sideslip peak", "deg"), ("saturated_fraction", "saturated fraction, worst surface", ""))


def parse_axis(flag: str, text: str) -> np.ndarray:
    """``LO:HI:N``: N evenly spaced values from LO to HI (N = 1: LO alone, and HI must equal it)."""
    parts = text.split(":") if isinstance(text, str) else []
    if len(parts) != 3:
        raise InputError(f"{flag} must be LO:HI:N, got {text!r}")
    try:
        lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise InputError(f"{flag} must be LO:HI:N with numbers LO, HI and an integer N, got {text!r}") from None
    validation.finite(f"{flag} LO", lo)
    validation.finite(f"{flag} HI", hi)
    if not 1 <= n <= 1000:
        raise InputError(f"{flag}: N must satisfy 1 <= N <= 1000, got {n}")
    if n == 1 and hi != lo or n > 1 and not hi > lo:
        raise InputError(f"{flag}: LO < HI is required (LO = HI with N = 1), got {text!r}")
    return np.linspace(lo, hi, n)


def check_grid(altitudes: np.ndarray, speeds: np.ndarray, names: Mapping[str, str] = validation.FLAGS) -> None:
    """A grid the map can fly: at most :data:`MAX_POINTS` points, altitudes in the atmosphere model,
    speeds > 0 (``names``: how the messages name the axes, :data:`runtime.validation.FLAGS` or ``ARGUMENTS``)."""
    if altitudes.size * speeds.size > MAX_POINTS:
        raise InputError(f"the grid has {altitudes.size * speeds.size} points; at most {MAX_POINTS}")
    for h in altitudes:
        validation.altitude(names["altitude"], float(h))
    for v in speeds:
        validation.positive(names["speed"], float(v))


def grid(altitude: str, speed: str, names: Mapping[str, str] = validation.FLAGS) -> tuple[np.ndarray, np.ndarray]:
    """The checked grid of ``--altitude LO:HI:N`` and ``--speed LO:HI:N``."""
    alt, spd = parse_axis(names["altitude"], altitude), parse_axis(names["speed"], speed)
    check_grid(alt, spd, names)
    return alt, spd


@dataclass(frozen=True)
class Point:
    """A grid point and its trim (``alpha_deg`` None and ``reason`` set where none exists)."""

    altitude: float
    speed: float
    alpha_deg: float | None
    reason: str


def trims(vehicle: str, altitudes: np.ndarray, speeds: np.ndarray) -> list[Point]:
    """The level-glide trim at every (altitude, speed), altitude-major."""
    veh = load_vehicle(vehicle)
    check_grid(altitudes, speeds)
    out = []
    for h in altitudes:
        for v in speeds:
            try:
                t = level_glide(veh, float(h), float(v))
                out.append(Point(float(h), float(v), math.degrees(t.alpha), ""))
            except NoTrimError as exc:
                out.append(Point(float(h), float(v), None, str(exc)))
    return out


def grid_spec(spec: CampaignSpec) -> CampaignSpec:
    """``spec`` with the grid's [initial] keys as fixed ``set`` dispersions in front of its own (a spec
    that disperses one of them is refused: the row would fly another point than its cell)."""
    runner.check_not_set_by(spec, [f"initial.{k}" for k in INITIAL_KEYS], "envelope (at each grid point's trim)")
    base = runner.base_document(spec).get("initial", {})
    front = [Dispersion(f"initial.{k}", "set", "fixed", {"value": float(base.get(k, 0.0))}) for k in INITIAL_KEYS]
    return dataclasses.replace(spec, dispersions=[*front, *spec.dispersions])


def default_spec() -> CampaignSpec:
    """``standard``'s criteria and controllers with no dispersions."""
    return dataclasses.replace(runner.load("standard"), name="envelope", dispersions=[], runs=1,
                               description="the base scenario's maneuver from trim, no dispersions")


def _worst(rows: list[dict[str, Any]], key: str) -> float:
    cols = [k for k in rows[0] if k == key or k.startswith(key + "_")] if rows else []
    vals = [math.nan if r.get(c) is None else float(r[c]) for r in rows for c in cols]  # null: undefined
    if not vals:
        return math.nan
    return math.nan if any(math.isnan(v) for v in vals) else max(vals)


def envelope(spec: CampaignSpec | None, altitudes: np.ndarray, speeds: np.ndarray, out: Path, runs: int = 0,
             workers: int | None = None, scheduler: str | None = None,
             names: Mapping[str, str] = validation.FLAGS, confidence: float = CONFIDENCE) -> dict[str, Any]:
    """Fly the map; writes ``envelope.csv``, ``envelope.json``, ``envelope.md`` and the heat maps
    (``names``: how the messages name the settings; a campaign per point gives each cell its
    two-sided Clopper-Pearson interval at ``confidence``)."""
    check_grid(altitudes, speeds, names)
    base_spec = default_spec() if spec is None else spec
    runs = validation.count(names["runs"], runs, 0, 10_000)
    if runs and not base_spec.dispersions:
        raise InputError(f"{names['runs']} needs a spec with dispersions (a campaign per point)")
    # one flight per point flies the base scenario with the spec's fixed dispersions (changes every
    # run makes); a campaign per point adds the other dispersions
    kept = base_spec if runs else dataclasses.replace(
        base_spec, dispersions=[d for d in base_spec.dispersions if d.dist == "fixed"])
    gs = grid_spec(kept)
    vehicle = runner.base_scenario(base_spec).vehicle
    points = trims(vehicle, altitudes, speeds)
    own = samples(dataclasses.replace(kept, runs=max(runs, 1))) if kept.dispersions else np.zeros((1, 0))
    per_point = own.shape[0]
    flown = [p for p in points if p.alpha_deg is not None]
    cells: list[dict[str, Any]] = []
    with Evaluator(gs, workers, scheduler) as ev:
        for ctrl in base_spec.controllers:
            rows = iter(_fly_points(ev, gs, flown, own, ctrl, runs > 0))
            cells += [_cell(ctrl, p, None if p.alpha_deg is None else next(rows), runs > 0, confidence)
                      for p in points]
    out.mkdir(parents=True, exist_ok=True)
    _write_csv(out / "envelope.csv", cells)
    result = {"spec": base_spec.source if spec is not None else None, "vehicle": vehicle,
              "scenario": base_spec.scenario, "set": dict(base_spec.overrides), "altitudes_m": altitudes.tolist(),
              "speeds_m_s": speeds.tolist(),
              "runs_per_point": per_point if runs else 1, "confidence": confidence,
              "controllers": list(base_spec.controllers),
              "points": len(points), "points_with_trim": len(flown),
              "pass_region": {c: sum(1 for x in cells if x["controller"] == c and x["passed"]) for c in
                              base_spec.controllers},
              "cells": cells}
    strict_json.write(out / "envelope.json", result)
    from runtime.plots.envelope_figures import heat_maps

    figs = heat_maps(result, MAPS, out)
    _write_md(out / "envelope.md", result, figs)
    return result


def _fly_points(ev: Evaluator, gs: CampaignSpec, flown: list[Point], own: np.ndarray, ctrl: str, campaign: bool
                ) -> list[list[dict[str, Any]]]:
    """The rows of each flown point: its one flight (``own`` one empty sample; all points in one
    batch, run 0's seeds), or its campaign of the samples ``own`` (run i with run i's seeds at every
    point, so the points differ by their flight condition alone)."""
    def values(p: Point) -> np.ndarray:
        return np.array([[p.altitude, p.speed, p.alpha_deg, 0.0, 0.0, 0.0, *s] for s in own],
                        dtype=np.float64).reshape(len(own), len(gs.dispersions))

    if not flown:
        return []
    if not campaign:
        rows = ev.rows(np.vstack([values(p) for p in flown]), ctrl, 0, 0)
        return [[r] for r in rows]
    out = []
    for k, p in enumerate(flown):
        rows = ev.rows(values(p), ctrl)
        for j, r in enumerate(rows):  # numbered across the map, seeded per sample
            r["run"] = k * len(own) + j
        out.append(rows)
    return out


def _cell(ctrl: str, p: Point, rows: list[dict[str, Any]] | None, campaign: bool,
          confidence: float = CONFIDENCE) -> dict[str, Any]:
    """A map cell: the point, its trim and, where it was flown, its runs' summary (worst over them)."""
    cell: dict[str, Any] = {"controller": ctrl, "altitude_m": p.altitude, "speed_m_s": p.speed,
                            "trim": p.alpha_deg is not None, "trim_alpha_deg": p.alpha_deg, "no_trim_reason": p.reason}
    flown = [r for r in rows or [] if not r.get("error")]  # a run that raised counts in no rate
    raised = len(rows or []) - len(flown)
    if not flown:
        cell.update({"runs": 0, "passed_runs": 0, "passed": None, "success_rate": None, "robustness": None,
                     **{m: None for m, _, _ in MAPS[1:]}, "raised_runs": raised,
                     "status": "no trim" if rows is None else rows[0]["status"]})
        return cell
    npass = sum(1 for r in flown if r["passed"])
    cell.update({"runs": len(flown), "passed_runs": npass, "passed": npass == len(flown),
                 "success_rate": npass / len(flown), "robustness": min(float(r["robustness"]) for r in flown),
                 **{m: _worst(flown, m) for m, _, _ in MAPS[1:]}, "raised_runs": raised,
                 "status": flown[0]["status"] if not campaign else
                 f"{npass}/{len(flown)} passed" + (f", {raised} raised (counted in no rate)" if raised else "")})
    if campaign:
        cell["clopper_pearson"] = list(clopper_pearson(npass, len(flown), confidence))
    return cell


def _write_csv(path: Path, cells: list[dict[str, Any]]) -> None:
    keys = [k for k in cells[0] if k != "clopper_pearson"] if cells else []
    with atomic_files.writing(path) as fh:
        w = csv.DictWriter(fh, keys, extrasaction="ignore")
        w.writeheader()
        for c in cells:
            w.writerow({k: "" if c[k] is None else c[k] for k in keys})


def _write_md(path: Path, res: dict[str, Any], figs: list[Path]) -> None:
    lines = [f"# Flight envelope ({res['vehicle']}, scenario `{res['scenario']}`)", "",
             f"{len(res['altitudes_m'])} altitudes × {len(res['speeds_m_s'])} speeds: {res['points']} points, "
             f"{res['points_with_trim']} with a level-glide trim (the others are marked 'no trim'); "
             f"{res['runs_per_point']} run(s) per point and controller.", ""]
    for c in res["controllers"]:
        lines.append(f"- {c}: passes at {res['pass_region'][c]} of the {res['points_with_trim']} trimmed points.")
    lines += ["", "| controller | altitude [m] | speed [m/s] | trim α [deg] | passed | steady-state error [deg] | "
                  "sideslip peak [deg] | saturated fraction | status |", "|---|---|---|---|---|---|---|---|---|"]
    for x in res["cells"]:
        f = strict_json.shown
        lines.append(f"| {x['controller']} | {x['altitude_m']:g} | {x['speed_m_s']:g} | {f(x['trim_alpha_deg'])} | "
                     f"{f(x['success_rate']) if res['runs_per_point'] > 1 else f(x['passed'])} | "
                     f"{f(x['steady_state_error_deg'])} | {f(x['sideslip_peak_deg'])} | "
                     f"{f(x['saturated_fraction'])} | {x['status'][:80]} |")
    lines += ["", "Maps: " + ", ".join(p.name for p in figs) + "."]
    atomic_files.write_text(path, "\n".join(lines) + "\n")
