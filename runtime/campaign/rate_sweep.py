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
from collections.abc import Callable
from pathlib import Path
from typing import Any

from model.layout import PLANT_PARAM, PLANT_PARAM_DEFAULT, PLANT_PARAM_RANGE
from runtime import atomic_files, strict_json
from runtime.campaign import engine, report
from runtime.campaign.runner import base_document, base_scenario, check_spec
from runtime.campaign.spec import CampaignSpec, SpecError
from runtime.sim import scenario as scn


def parse_targets(items: list[str]) -> dict[str, float]:
    """``NAME=TO`` items: the plant parameters to ramp and their targets, checked by name and range
    (each name once)."""
    out: dict[str, float] = {}
    for it in items:
        name, sep, val = it.partition("=")
        if not sep or name not in PLANT_PARAM:
            raise SpecError(f"--param must be NAME=TO with NAME one of {list(PLANT_PARAM)}, got {it!r}")
        if name in out:
            raise SpecError(f"--param {name} is given twice; give each parameter once")
        try:
            to = float(val)
        except ValueError:
            raise SpecError(f"--param {name}: the target must be a number, got {val!r}") from None
        lo, hi = PLANT_PARAM_RANGE[PLANT_PARAM.index(name)]
        if not lo <= to <= hi:
            raise SpecError(f"--param {name}={to:g} must satisfy {lo:g} <= {name} <= {hi:g}")
        out[name] = to
    if not out:
        raise SpecError("give at least one --param NAME=TO")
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


def check_sweep(spec: CampaignSpec, durations: list[float], start: float) -> None:
    """Refuse durations that are not distinct finite positive seconds and a start at or after the
    base scenario's end (its ramps would never happen)."""
    if not durations or any(not (math.isfinite(d) and d > 0) for d in durations):
        raise SpecError(f"--durations must be finite positive numbers of seconds, got {durations!r}")
    dup = sorted({d for d in durations if durations.count(d) > 1})
    if dup:
        raise SpecError(f"--durations lists {', '.join(f'{d:g}' for d in dup)} more than once; give each once")
    end = base_scenario(spec).duration
    if not (math.isfinite(start) and 0 <= start < end):
        raise SpecError(f"--start must satisfy 0 <= --start < {end:g} s (the base scenario's duration_s: a ramp "
                        f"starting later never happens), got {start:g}")


def sweep(spec: CampaignSpec, targets: dict[str, float], durations: list[float], start: float, out: Path,
          workers: int | None = None, scheduler: str | None = None,
          progress: Callable[[int, int, str], None] | None = None) -> dict[str, Any]:
    """Fly the campaign once per ramp duration; per duration and controller the success rate.

    Every duration's folder is checked before anything is written: one that holds another sweep's
    scenario (other targets or start) is refused, so that no campaign's scenario is overwritten."""
    check_sweep(spec, durations, start)
    docs = {d: ramped_document(spec, targets, start, d) for d in durations}
    for d, doc in docs.items():
        scn.parse(doc, f"--durations {d:g} (the ramped scenario)")
    texts = {d: scn.to_toml(doc) for d, doc in docs.items()}
    for d, text in texts.items():
        old = out / f"ramp_{d:g}s" / "scenario.toml"
        if old.exists() and old.read_text() != text:
            raise SpecError(f"--out {out}: {old} is another sweep's scenario (other --param or --start); use "
                            "another folder")
    base = base_document(spec).get("plant", {})
    rows = []
    for dur in durations:
        sub = ramped_spec(spec, texts[dur], dur, out / f"ramp_{dur:g}s")
        table = engine.run_campaign(sub, out / f"ramp_{dur:g}s", workers, scheduler, progress)
        s = report.summary(sub, table)
        for ctrl, r in s["controllers"].items():
            rates = {n: (to - float(base.get(n, PLANT_PARAM_DEFAULT[PLANT_PARAM.index(n)]))) / dur
                     for n, to in targets.items()}
            th1 = r["theorem1_in_flight"]
            rows.append({"duration_s": dur, "controller": ctrl, "rate_per_s": rates, "runs": r["runs"],
                         "passed": r["passed"], "rate": r["rate"], "clopper_pearson_90": r["clopper_pearson_90"],
                         "inside_design_dv": {d: t["fraction_inside_design_dv"] for d, t in th1.items()}})
    result = {"spec": spec.name, "targets": targets, "start_s": start, "rows": rows}
    strict_json.write(out / "rate_sweep.json", result)
    from runtime.plots.campaign_figures import rate_sweep_figure

    rate_sweep_figure(result, out / "rate_sweep.png")
    lines = [f"# Rate sweep of {spec.name}", "",
             "Ramped from t = " + f"{start:g} s: " + ", ".join(f"`{n}` to {to:g}" for n, to in targets.items()) + ".",
             "", "Runs inside Theorem 1's dv: the share whose true ḋ stayed within the dv the flown NESO exponent a "
                 "is optimal for (group 1 / group 2); where it falls, the observer's certificate stops holding.",
             "", "| ramp duration | controller | passed | rate | 90 % interval | runs inside dv (d1 / d2) |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        lo, hi = r["clopper_pearson_90"]
        ins = r["inside_design_dv"]
        lines.append(f"| {r['duration_s']:g} s | {r['controller']} | {r['passed']}/{r['runs']} | "
                     f"{r['rate'] * 100:.1f} % | [{lo * 100:.1f}, {hi * 100:.1f}] % | "
                     f"{ins.get('d1', float('nan')) * 100:.1f} % / {ins.get('d2', float('nan')) * 100:.1f} % |")
    atomic_files.write_text(out / "rate_sweep.md", "\n".join(lines) + "\n")
    return result
