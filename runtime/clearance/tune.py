"""Tuning of controller parameters for the success of a campaign.

The tuned parameters, a named set (:data:`TUNABLE_SETS`) or the caller's: ``open`` (the default,
:data:`TUNABLES`), the ones the paper leaves open: the sliding window N (eq. 51; an integer), the
command filter's h0 (Han's tracking differentiator) and the sideslip channel's acceleration bound
r_β (the paper gives r_γV and r_α only); ``shaping``, every parameter that shapes the commands
(the three bounds r, h0, N, the pseudo-control filter's limits); ``governor``, the
authority-aware command filter's three (``cmd_governor``, not in the paper); ``governed``, both;
``rudder``, the governor's on the rudder's demand alone (its onset, span and floor speed and the
bank channel's relief ``cmd_governor_relief``, not in the paper; fly it on a base scenario whose
demand scale leaves the aileron and the elevator out, such as ``rudder-governed``).
Each candidate is flown on the spec's campaign (its first ``runs`` samples, the same samples and
noise for every candidate: common random numbers, so candidates differ by their parameters alone);
its score is the one-sided Clopper-Pearson lower bound of the success rate at the confidence (90 %
by default), ties broken by the median robustness; each score says whether that bound meets the
requirement (99.73 % by default). The candidates: the parameters in use (candidate 0) and a Latin hypercube over
the box. The score does not weigh tracking: :mod:`runtime.clearance.variants` states the cost.

The best candidate and the parameters in use are then flown on held-out samples: the spec with
its root seed + 1 (other samples, other noise), the same number of runs. The result says whether
the held-out lower bound improved, measured; a tuned scenario file (the base scenario with the
tuned ``[controller_params]``) is written either way.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from scipy.stats import qmc

from model import controller_params as cp
from runtime import atomic_files, strict_json, validation
from runtime.campaign.engine import Evaluator
from runtime.campaign.runner import base_document, base_value, check_not_set_by, document_for
from runtime.campaign.sampling import samples
from runtime.campaign.spec import CampaignSpec, Dispersion
from runtime.campaign.statistics import CONFIDENCE, REQUIREMENT, lower_bound
from runtime.errors import InputError
from runtime.sim import scenario as scn

Tunable = tuple[str, float, float, bool]


def _deg(lo: float, hi: float) -> tuple[float, float]:
    return math.radians(lo), math.radians(hi)


def _key(name: str, i: int | None = None) -> str:
    """The dispersion key of entry ``name`` (its element ``i``): the entry's scenario key."""
    return f"controller_params.{cp.ENTRY[name].key}" + ("" if i is None else f"[{i}]")


def _around(name: str, lo: float, hi: float) -> tuple[Tunable, ...]:
    """Each entry of a block over [lo, hi] × its default (the paper's value)."""
    e = cp.ENTRY[name]
    return tuple((_key(name, i), lo * d, hi * d, False) for i, d in enumerate(e.default))


#: (dispersion key, lo, hi, integer): the window N [samples], h0 [s], r_β [rad/s²].
TUNABLES: tuple[Tunable, ...] = (
    (_key("window"), 5.0, 60.0, True),
    (_key("cmd_h0"), 0.02, 0.2, False),
    (_key("cmd_accel", 1), *_deg(5.0, 40.0), False),
)
#: Every parameter that shapes the commands: the command filter's bounds r_γV, r_β, r_α [rad/s²]
#: and h0 [s], the window N, the pseudo-control filter's rate and amplitude limits (eq. 36;
#: half to twice the paper's, rad/s² and rad/s).
SHAPING: tuple[Tunable, ...] = (
    (_key("cmd_accel", 0), *_deg(2.0, 6.0), False),
    (_key("cmd_accel", 1), *_deg(5.0, 40.0), False),
    (_key("cmd_accel", 2), *_deg(10.0, 30.0), False),
    (_key("cmd_h0"), 0.02, 0.2, False),
    (_key("window"), 5.0, 60.0, True),
    *_around("pf_rate", 0.5, 2.0),
    *_around("pf_amp", 0.5, 2.0),
)
#: The authority-aware command filter alone (onset, span, floor speed [rad/s]; on: span ≥ 0.1).
GOVERNOR: tuple[Tunable, ...] = (
    (_key("cmd_governor", 0), 0.2, 0.7, False),
    (_key("cmd_governor", 1), 0.1, 0.6, False),
    (_key("cmd_governor_floor"), *_deg(3.0, 20.0), False),
)
#: :data:`SHAPING` and :data:`GOVERNOR`.
GOVERNED: tuple[Tunable, ...] = (*SHAPING, *GOVERNOR)
#: The governor on the rudder's demand (a base scenario's ``cmd_governor_scale`` leaves the other
#: deflections out): onset and span (fractions of the rudder's limit), the floor speed [rad/s] and
#: the bank channel's relief (:func:`model.controller.td_step`).
RUDDER: tuple[Tunable, ...] = (
    (_key("cmd_governor", 0), 0.02, 0.3, False),
    (_key("cmd_governor", 1), 0.02, 0.2, False),
    (_key("cmd_governor_floor"), 0.1, 0.4, False),
    (_key("cmd_governor_relief", 0), 0.0, 0.9, False),
)
#: The named sets ``tune --parameters`` offers.
TUNABLE_SETS: dict[str, tuple[Tunable, ...]] = {"open": TUNABLES, "shaping": SHAPING, "governor": GOVERNOR,
                                                "governed": GOVERNED, "rudder": RUDDER}


def tunable_set(name: str, flag: str = "--parameters") -> tuple[Tunable, ...]:
    """A named set of tunables (:data:`TUNABLE_SETS`; ``flag``: the setting's name in the message)."""
    if not isinstance(name, str) or name not in TUNABLE_SETS:
        raise InputError(f"{flag} must be one of {sorted(TUNABLE_SETS)}, got {name!r}")
    return TUNABLE_SETS[name]


def check_candidates(n: object, flag: str = "--candidates") -> int:
    """A number of candidates: an integer with 2 <= n <= 10,000 (the parameters in use and one more)."""
    if isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= 10_000:
        raise InputError(f"{flag} must satisfy 2 <= {flag} <= 10000 (an integer: the parameters in use and one "
                         f"more), got {n!r}")
    return n


#: The held-out samples' root seed, from the spec's.
HELD_OUT_OFFSET = 1


def _in_use(spec: CampaignSpec, key: str) -> float:
    """The value a tunable has in the spec's base scenario (its default when not given)."""
    d = Dispersion(key, "set", "fixed", {"value": 0.0})
    cur = base_value(spec, base_document(spec), d)
    i = d.path[2]
    return float(cur[i] if i is not None else (cur[0] if isinstance(cur, list) else cur))


def candidates(spec: CampaignSpec, tunables: tuple[Tunable, ...], n: int, seed: int
               ) -> np.ndarray:
    """(n, tunables): the parameters in use, then n − 1 Latin-hypercube points of the box (integers rounded)."""
    check_candidates(n)
    lo = np.array([t[1] for t in tunables])
    hi = np.array([t[2] for t in tunables])
    u = qmc.LatinHypercube(d=len(tunables), seed=np.random.default_rng(seed)).random(n - 1)
    pts = lo + u * (hi - lo)
    for j, t in enumerate(tunables):
        if t[3]:
            pts[:, j] = np.round(pts[:, j])
    return np.vstack(([_in_use(spec, t[0]) for t in tunables], pts))


def _dispersions(spec: CampaignSpec, tunables: tuple[Tunable, ...]) -> list[Dispersion]:
    """The tunables as fixed ``set`` dispersions (at the values in use)."""
    return [Dispersion(t[0], "set", "fixed", {"value": _in_use(spec, t[0])}) for t in tunables]


def tuning_spec(spec: CampaignSpec, tunables: tuple[Tunable, ...]) -> CampaignSpec:
    """``spec`` with the tunables as fixed ``set`` dispersions in front of its own (a spec that disperses
    a tunable is refused: the candidate would fly another value than it reports)."""
    check_not_set_by(spec, [t[0] for t in tunables], "tune (each candidate's value)")
    return dataclasses.replace(spec, dispersions=[*_dispersions(spec, tunables), *spec.dispersions])


def _or(v: float | None) -> float:
    """A score's median robustness for ranking: a candidate none of whose runs was flown ranks last."""
    return -math.inf if v is None else v


def _score(rows: list[dict[str, Any]], requirement: float = REQUIREMENT, confidence: float = CONFIDENCE
           ) -> dict[str, Any]:
    """A candidate's runs as a campaign counts them: the runs that raised apart (``raised``), in no
    rate; ``lower_bound`` one-sided at ``confidence``, ``meets_requirement`` whether it reaches
    ``requirement``."""
    flown = [r for r in rows if not r.get("error")]
    k, n = sum(1 for r in flown if r["passed"]), len(flown)
    rob = np.array([float(r["robustness"]) for r in flown])
    bound = lower_bound(k, n, confidence) if n else 0.0
    return {"passed": k, "runs": n, "raised": len(rows) - n, "rate": k / n if n else None,
            "lower_bound": bound, "meets_requirement": bound >= requirement,
            "median_robustness": float(np.median(rob)) if n else None}


def _fly(spec: CampaignSpec, tunables: tuple[Tunable, ...], params: np.ndarray, runs: int,
         controller: str, workers: int | None, scheduler: str | None, requirement: float = REQUIREMENT,
         confidence: float = CONFIDENCE) -> list[dict[str, Any]]:
    """Each parameter set (rows of ``params``) on the spec's first ``runs`` samples: a score each."""
    ts = tuning_spec(spec, tunables)
    own = samples(dataclasses.replace(spec, runs=runs))
    out = []
    with Evaluator(ts, workers, scheduler) as ev:
        for p in params:
            vals = np.hstack((np.repeat(p[None, :], runs, axis=0), own))
            out.append(_score(ev.rows(vals, controller), requirement, confidence))
    return out


def tune(spec: CampaignSpec, out: Path, n_candidates: int = 12, runs: int | None = None, controller: str = "neso",
         workers: int | None = None, scheduler: str | None = None,
         tunables: tuple[Tunable, ...] = TUNABLES, names: Mapping[str, str] = validation.FLAGS,
         requirement: float = REQUIREMENT, confidence: float = CONFIDENCE) -> dict[str, Any]:
    """Search, pick, check on held-out samples; writes ``tune.json``, ``tune.md``, ``candidates.csv``
    and ``tuned.toml`` into ``out``; returns the result (``names``: how the messages name the settings;
    the scores' bounds at ``confidence``, judged against ``requirement``)."""
    if controller not in spec.controllers:
        raise InputError(f"{names['controller']} must be one of the spec's controllers {list(spec.controllers)}, "
                         f"got {controller!r}")
    n = validation.count(names["runs"], spec.runs if runs is None else runs, 1, 100_000)
    cands = candidates(spec, tunables, n_candidates, spec.seed)
    train = _fly(spec, tunables, cands, n, controller, workers, scheduler, requirement, confidence)
    best = max(range(len(cands)), key=lambda j: (train[j]["lower_bound"], _or(train[j]["median_robustness"]), -j))
    held_spec = dataclasses.replace(spec, seed=spec.seed + HELD_OUT_OFFSET)
    held = _fly(held_spec, tunables, cands[[0, best]], n, controller, workers, scheduler, requirement, confidence)
    keys = [t[0] for t in tunables]
    doc = _tuned_document(spec, tunables, cands[best], controller)
    out.mkdir(parents=True, exist_ok=True)
    atomic_files.write_text(out / "tuned.toml", scn.to_toml(doc))
    res = {"spec": spec.source, "scenario_in_use": spec.scenario, "set": dict(spec.overrides), "controller": controller,
           "runs": n, "requirement": {"p": requirement, "confidence": confidence},
           "candidates": len(cands),
           "tunables": [{"key": t[0], "lo": t[1], "hi": t[2], "integer": t[3]} for t in tunables],
           "in_use": dict(zip(keys, cands[0].tolist())), "tuned": dict(zip(keys, cands[best].tolist())),
           "best_candidate": best, "training": {"in_use": train[0], "tuned": train[best]},
           "held_out": {"seed": held_spec.seed, "in_use": held[0], "tuned": held[1]},
           "improved_held_out": held[1]["lower_bound"] > held[0]["lower_bound"],
           "scenario": str(out / "tuned.toml")}
    strict_json.write(out / "tune.json", res)
    with atomic_files.writing(out / "candidates.csv") as fh:
        w = csv.writer(fh)
        w.writerow(["candidate", *keys, "passed", "runs", "rate", "lower_bound", "meets_requirement",
                    "median_robustness"])
        for j, (c, s) in enumerate(zip(cands, train)):
            w.writerow([j, *c.tolist(), s["passed"], s["runs"], s["rate"], s["lower_bound"], s["meets_requirement"],
                        s["median_robustness"]])
    _write_md(out / "tune.md", res)
    return res


def _tuned_document(spec: CampaignSpec, tunables: tuple[Tunable, ...], values: np.ndarray,
                    controller: str) -> dict[str, Any]:
    """The base scenario with the tuned values set (the campaign's own document builder, with the
    tunables as its only dispersions)."""
    base = base_document(spec)
    doc = document_for(dataclasses.replace(spec, dispersions=_dispersions(spec, tunables)), base, values, 0, controller)
    doc["name"] = f"{base.get('name', 'scenario')}-tuned"
    doc["description"] = (f"{base.get('description', '')} -- tuned for campaign spec {spec.name}: "
                          + ", ".join(f"{t[0]} = {v:g}" for t, v in zip(tunables, values)))
    return doc


def _write_md(path: Path, res: dict[str, Any]) -> None:
    def row(name: str, s: dict[str, Any]) -> str:
        rate = strict_json.shown(None if s["rate"] is None else s["rate"] * 100, ".1f")
        raised = f" ({s['raised']} raised, counted in no rate)" if s["raised"] else ""
        return (f"| {name} | {s['passed']}/{s['runs']}{raised} | {rate} % | {s['lower_bound'] * 100:.2f} % | "
                f"{'yes' if s['meets_requirement'] else 'no'} | {strict_json.shown(s['median_robustness'])} |")

    req = res["requirement"]
    c = f"{req['confidence'] * 100:g} %"

    lines = [f"# Tuning of {len(res['tunables'])} controller parameters ({res['controller']}, spec "
             f"`{Path(res['spec']).stem}`, base scenario `{res['scenario_in_use']}`)", "",
             f"{res['candidates']} candidates (the parameters in use, then a Latin hypercube) on {res['runs']} runs "
             f"each; score: the one-sided {c} Clopper-Pearson lower bound of the success rate; the requirement "
             f"{req['p'] * 100:g} % at {c}.", "",
             "| parameter | in use | tuned | box |", "|---|---|---|---|"]
    for t in res["tunables"]:
        lines.append(f"| `{t['key']}` | {res['in_use'][t['key']]:g} | {res['tuned'][t['key']]:g} | "
                     f"[{t['lo']:g}, {t['hi']:g}]{' (integer)' if t['integer'] else ''} |")
    lines += ["", f"| set | passed | rate | lower bound ({c}) | meets {req['p'] * 100:g} % | median robustness |",
              "|---|---|---|---|---|---|",
              row("training, in use", res["training"]["in_use"]), row("training, tuned", res["training"]["tuned"]),
              row(f"held-out (seed {res['held_out']['seed']}), in use", res["held_out"]["in_use"]),
              row(f"held-out (seed {res['held_out']['seed']}), tuned", res["held_out"]["tuned"]), "",
              "The held-out lower bound " + (
                  f"improved: `{Path(res['scenario']).name}` holds the tuned parameters." if res["improved_held_out"]
                  else f"did not improve: `{Path(res['scenario']).name}` holds the training's best candidate, which "
                       "the held-out samples do not confirm; the parameters in use are as good as any found.")]
    atomic_files.write_text(path, "\n".join(lines) + "\n")
