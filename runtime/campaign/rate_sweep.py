"""The rate sweep: the same campaign with plant parameters ramped at increasing rates.

The paper's stated limit ("the parameters of the vehicle do not change too quickly") as a curve:
for each ramp duration, the spec's campaign flies with every named plant parameter ramped from its
base value to its target over [start, start + duration] (``[[plant_ramp]]`` in the base scenario),
and the success rate with its Clopper-Pearson interval is plotted against the rate of change, beside
the share of runs whose true ḋ stayed within Theorem 1's dv (the rate at which the observer's
certificate stops holding, :mod:`runtime.stability.in_flight`).
Each duration is a campaign of its own in ``DIR/ramp_<duration>s/`` (resumable like any).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from model.layout import PLANT_PARAM, PLANT_PARAM_DEFAULT, PLANT_PARAM_RANGE
from runtime import atomic_files, strict_json, validation
from runtime.campaign import engine, report
from runtime.campaign.runner import base_document, base_scenario, check_spec
from runtime.campaign.spec import CampaignSpec, SpecError
from runtime.campaign.statistics import CONFIDENCE, REQUIREMENT
from runtime.sim import scenario as scn


def parse_targets(items: list[str], flag: str = "--param") -> dict[str, float]:
    """``NAME=TO`` items: the plant parameters to ramp and their targets, checked by name and range
    (each name once; :func:`check_targets`)."""
    out: dict[str, float] = {}
    for it in items:
        name, sep, val = it.partition("=")
        if not sep or name not in PLANT_PARAM:
            raise SpecError(f"{flag} must be NAME=TO with NAME one of {list(PLANT_PARAM)}, got {it!r}")
        if name in out:
            raise SpecError(f"{flag} {name} is given twice; give each parameter once")
        try:
            out[name] = float(val)
        except ValueError:
            raise SpecError(f"{flag} {name}: the target must be a number, got {val!r}") from None
    return check_targets(out, flag)


def check_targets(targets: object, name: str = "--param") -> dict[str, float]:
    """The plant parameters to ramp and their targets (a mapping of :data:`model.layout.PLANT_PARAM`
    names to numbers, at least one, each inside its range); ``name``: the setting in the messages."""
    if not isinstance(targets, Mapping):
        raise SpecError(f"{name} must be a mapping of plant parameter names to targets, e.g. "
                        f"{{\"moment_scale\": 0.7}}, got {targets!r}")
    out: dict[str, float] = {}
    for key, to in targets.items():
        if key not in PLANT_PARAM:
            raise SpecError(f"{name}: unknown plant parameter {key!r}; use one of {list(PLANT_PARAM)}")
        if isinstance(to, bool) or not isinstance(to, (int, float)) or not math.isfinite(to):
            raise SpecError(f"{name} {key}: the target must be a finite number, got {to!r}")
        lo, hi = PLANT_PARAM_RANGE[PLANT_PARAM.index(key)]
        if not lo <= to <= hi:
            raise SpecError(f"{name} {key}={to:g} must satisfy {lo:g} <= {key} <= {hi:g}")
        out[key] = float(to)
    if not out:
        raise SpecError(f"give at least one {name} NAME=TO" if name.startswith("--") else
                        f"{name} must name at least one plant parameter")
    return out


def ramped_document(spec: CampaignSpec, targets: dict[str, float], start: float, duration: float
                    ) -> dict[str, Any]:
    """The base scenario's document with the ramps added."""
    doc = base_document(spec)
    doc["name"] = f"{doc['name']}-ramp-{duration:g}s"
    ramps = list(doc.get("plant_ramp", []))
    for name, to in targets.items():
        ramps.append({"param": name, "to": to, "start_s": start, "duration_s": duration})
    doc["plant_ramp"] = ramps
    return doc


def ramped_spec(spec: CampaignSpec, text: str, duration: float, folder: Path) -> CampaignSpec:
    """``spec`` on the ramped scenario ``text`` (written into ``folder``)."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "scenario.toml"
    atomic_files.write_text(path, text)
    out = dataclasses.replace(spec, name=f"{spec.name}-ramp-{duration:g}s", scenario=str(path))
    check_spec(out)
    return out


def check_sweep(spec: CampaignSpec, durations: list[float], start: float,
                names: Mapping[str, str] = validation.FLAGS) -> None:
    """Refuse durations that are not distinct finite positive seconds and a start at or after the
    base scenario's end (its ramps would never happen); ``names``: how the messages name the settings."""
    dn, sn = names["durations"], names["start"]
    if (not isinstance(durations, (list, tuple)) or not durations
            or any(isinstance(d, bool) or not isinstance(d, (int, float)) or not (math.isfinite(d) and d > 0)
                   for d in durations)):
        raise SpecError(f"{dn} must be finite positive numbers of seconds, got {durations!r}")
    dup = sorted({d for d in durations if list(durations).count(d) > 1})
    if dup:
        raise SpecError(f"{dn} lists {', '.join(f'{d:g}' for d in dup)} more than once; give each once")
    end = base_scenario(spec).duration
    if isinstance(start, bool) or not isinstance(start, (int, float)) or not (math.isfinite(start) and
                                                                               0 <= start < end):
        raise SpecError(f"{sn} must satisfy 0 <= {sn} < {end:g} s (the base scenario's duration_s: a "
                        f"ramp starting later never happens), got {start!r}")


def sweep(spec: CampaignSpec, targets: dict[str, float], durations: list[float], start: float, out: Path,
          workers: int | None = None, scheduler: str | None = None,
          progress: Callable[[int, int, str], None] | None = None, requirement: float = REQUIREMENT,
          confidence: float = CONFIDENCE, names: Mapping[str, str] = validation.FLAGS) -> dict[str, Any]:
    """Fly the campaign once per ramp duration; per duration and controller the success rate, its
    two-sided Clopper-Pearson interval and one-sided lower bound at ``confidence``, and whether that
    bound meets ``requirement`` (both stated in the result's ``requirement``).

    Every duration's folder is checked before anything is written: one that holds another sweep's
    scenario (other targets or start) is refused, so that no campaign's scenario is overwritten."""
    check_sweep(spec, durations, start, names)
    durations = [float(d) for d in durations]
    docs = {d: ramped_document(spec, targets, start, d) for d in durations}
    for d, doc in docs.items():
        scn.parse(doc, f"{names['durations']} {d:g} (the ramped scenario)")
    texts = {d: scn.to_toml(doc) for d, doc in docs.items()}
    for d, text in texts.items():
        old = out / f"ramp_{d:g}s" / "scenario.toml"
        if old.exists() and old.read_text() != text:
            raise SpecError(f"{names['out']} {out}: {old} is another sweep's scenario (other {names['params']} or "
                            f"{names['start']}); use another folder")
    base = base_document(spec).get("plant", {})
    rows = []
    for dur in durations:
        sub = ramped_spec(spec, texts[dur], dur, out / f"ramp_{dur:g}s")
        table = engine.run_campaign(sub, out / f"ramp_{dur:g}s", workers, scheduler, progress, None, confidence)
        s = report.summary(sub, table, requirement, confidence)
        for ctrl, r in s["controllers"].items():
            rates = {n: (to - float(base.get(n, PLANT_PARAM_DEFAULT[PLANT_PARAM.index(n)]))) / dur
                     for n, to in targets.items()}
            th1 = r["theorem1_in_flight"]
            rows.append({"duration_s": dur, "controller": ctrl, "rate_per_s": rates, "runs": r["runs"],
                         "passed": r["passed"], "rate": r["rate"], "clopper_pearson": r["clopper_pearson"],
                         "lower_bound": r["lower_bound"], "meets_requirement": r["meets_requirement"],
                         "inside_design_dv": {d: t["fraction_inside_design_dv"] for d, t in th1.items()}})
    result = {"spec": spec.name, "targets": targets, "start_s": start, "set": dict(spec.overrides),
              "requirement": {"p": requirement, "confidence": confidence}, "rows": rows}
    strict_json.write(out / "rate_sweep.json", result)
    from runtime.plots.campaign_figures import rate_sweep_figure

    rate_sweep_figure(result, out / "rate_sweep.png")
    lines = [f"# Rate sweep of {spec.name}", "",
             "Ramped from t = " + f"{start:g} s: " + ", ".join(f"`{n}` to {to:g}" for n, to in targets.items()) + ".",
             "", "Runs inside Theorem 1's dv: the share whose true ḋ stayed within the dv the flown NESO exponent a "
                 "is optimal for (group 1 / group 2); where it falls, the observer's certificate stops holding.",
             "", f"| ramp duration | controller | passed | rate | {confidence * 100:g} % interval | "
                 f"meets {requirement * 100:g} % at {confidence * 100:g} % | runs inside dv (d1 / d2) |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lo, hi = r["clopper_pearson"]
        ins = r["inside_design_dv"]
        lines.append(f"| {r['duration_s']:g} s | {r['controller']} | {r['passed']}/{r['runs']} | "
                     f"{r['rate'] * 100:.1f} % | [{lo * 100:.1f}, {hi * 100:.1f}] % | "
                     f"{'yes' if r['meets_requirement'] else 'no'} | "
                     f"{ins.get('d1', float('nan')) * 100:.1f} % / {ins.get('d2', float('nan')) * 100:.1f} % |")
    atomic_files.write_text(out / "rate_sweep.md", "\n".join(lines) + "\n")
    return result
