"""Controller configurations side by side: the same campaign samples, their success and their tracking cost.

A variant is a scenario (a shipped name or a file): the paper's ``nominal``, the ``cleared``
configuration, the authority-aware ``governed`` one, a ``tuned.toml`` written by ``tune``. Each is
the base scenario of the same campaign spec, so every variant flies the same dispersion samples
and the same noise (common random numbers: the variants differ by their scenario alone), with an
optional other root seed for samples none of them was chosen on. Per variant: the campaign's
passes, rate and one-sided Clopper-Pearson lower bound (at the confidence, 90 % by default) against
the requirement (99.73 % by default), the failures
by criterion, and the tracking cost in the variant's own undispersed manoeuvre (rise and settling
times of the bank and of α, the sideslip peak, the largest deflection), beside the first variant's.

Each variant's campaign is a folder under ``out`` (resumable like any campaign); ``variants.json``
and ``variants.md`` hold the comparison.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from runtime import atomic_files, strict_json, validation
from runtime.campaign import engine, report
from runtime.campaign.runner import check_spec, nominal_scenario
from runtime.campaign.spec import CampaignSpec
from runtime.campaign.statistics import CONFIDENCE, REQUIREMENT
from runtime.errors import InputError
from runtime.sim import scenario as scn

#: The nominal-flight metrics that state a variant's tracking cost, with their unit.
COST: tuple[tuple[str, str], ...] = (
    ("bank_rise_time_s", "s"), ("bank_settling_time_s", "s"), ("alpha_rise_time_s", "s"),
    ("alpha_settling_time_s", "s"), ("sideslip_peak_deg", "deg"), ("max_deflection_deg", "deg"))


def check_variants(scenarios: list[str], flag: str = "--scenario") -> list[str]:
    """At least two variants (a list or tuple, not one name nor a generator), each loadable, with
    distinct folder names (their file stems); ``flag``: the setting's name in the messages."""
    if not isinstance(scenarios, (list, tuple)):
        raise InputError(f"{flag} must be a list of scenario names or paths, got {scenarios!r}")
    if len(scenarios) < 2:
        raise InputError(f"{flag} must name at least two scenarios (the variants compared), got {len(scenarios)}")
    for s in scenarios:
        scn.load(s)  # refused by name when it cannot be loaded
    stems = [Path(s).stem for s in scenarios]
    if len(set(stems)) != len(stems):
        raise InputError(f"{flag} values must have distinct names (each names its campaign folder), got {stems}")
    return stems


def _cost(spec: CampaignSpec, controller: str) -> dict[str, Any]:
    """The tracking cost of the variant's undispersed manoeuvre: its base scenario with the spec's
    changes and fixed dispersions (:func:`runtime.campaign.runner.nominal_scenario`)."""
    from runtime.run_files import fly_scenario

    _, _, metrics = fly_scenario(nominal_scenario(spec), controller, "run", None)
    return {"status": metrics["status"], **{k: metrics[k] for k, _ in COST}}


def compare(spec: CampaignSpec, scenarios: list[str], out: Path, controller: str = "neso",
            workers: int | None = None, scheduler: str | None = None,
            names: Mapping[str, str] = validation.FLAGS, requirement: float = REQUIREMENT,
            confidence: float = CONFIDENCE) -> dict[str, Any]:
    """Fly ``spec`` on each scenario of ``scenarios`` (same samples), write the comparison; returns it
    (``names``: how the messages name the settings; each variant's ``lower_bound`` is one-sided at
    ``confidence``, ``meets_requirement`` whether it reaches ``requirement``)."""
    stems = check_variants(scenarios, names["scenarios"])
    if controller not in spec.controllers:
        raise InputError(f"{names['controller']} must be one of the spec's controllers {list(spec.controllers)}, "
                         f"got {controller!r}")
    specs = [dataclasses.replace(spec, scenario=sc, controllers=(controller,)) for sc in scenarios]
    for sc, vs in zip(scenarios, specs):  # every variant checked before any flies (a refusal leaves nothing)
        try:
            check_spec(vs)
        except InputError as exc:
            raise type(exc)(f"{names['scenarios']} {sc}: {exc}") from None
    rows = []
    for name, sc, vs in zip(stems, scenarios, specs):
        table = engine.run_campaign(vs, out / name, workers, scheduler)
        s = report.summary(vs, table, requirement, confidence)["controllers"][controller]
        rows.append({"variant": name, "scenario": sc, "passed": s["passed"], "runs": s["runs"], "rate": s["rate"],
                     "raised": s["errors"],
                     "lower_bound": s["lower_bound"], "meets_requirement": s["meets_requirement"],
                     "failures_by_criterion": s["failures_by_criterion"], "nominal": _cost(vs, controller)})
    res = {"spec": spec.source, "seed": spec.seed, "runs": spec.runs, "set": dict(spec.overrides),
           "controller": controller,
           "requirement": {"p": requirement, "confidence": confidence}, "variants": rows}
    out.mkdir(parents=True, exist_ok=True)
    strict_json.write(out / "variants.json", res)
    atomic_files.write_text(out / "variants.md", markdown(res))
    return res


def _num(v: Any, unit: str = "") -> str:
    if isinstance(v, list):  # per channel
        return " / ".join(_num(x) for x in v) + (f" {unit}" if unit else "")
    shown = strict_json.shown(v, ".3g")
    return shown if shown == "null" else f"{shown}{(' ' + unit) if unit else ''}"


def _raised(r: dict[str, Any]) -> str:
    return f" ({r['raised']} raised, counted in no rate)" if r.get("raised") else ""


def markdown(res: dict[str, Any]) -> str:
    """The comparison as two tables: the campaign on the same samples, and the nominal tracking cost."""
    changed = "" if not res.get("set") else " Every variant with " + ", ".join(
        f"`{k} = {v!r}`" for k, v in res["set"].items()) + "."
    lines = [f"Spec `{Path(res['spec']).stem}`, root seed {res['seed']}, {res['runs']} runs per variant, the same "
             f"samples for every variant; controller {res['controller']}; requirement "
             f"{res['requirement']['p'] * 100:g} % at one-sided {res['requirement']['confidence'] * 100:g} % "
             f"confidence.{changed}", "",
             f"| variant | passed | rate | lower bound ({res['requirement']['confidence'] * 100:g} %) | meets | "
             "failures by criterion |",
             "|---|---|---|---|---|---|"]
    for r in res["variants"]:
        fails = ", ".join(f"{k} {v}" for k, v in r["failures_by_criterion"].items() if v) or "none"
        lines.append(f"| `{r['variant']}` | {r['passed']}/{r['runs']}{_raised(r)} | "
                     f"{strict_json.shown(r['rate'] * 100 if r['runs'] else None, '.2f')} % | "
                     f"{r['lower_bound'] * 100:.3f} % | {'yes' if r['meets_requirement'] else 'no'} | {fails} |")
    lines += ["", "Tracking cost in each variant's undispersed manoeuvre:", "",
              "| variant | " + " | ".join(k + (" (x / y / z)" if k == "max_deflection_deg" else "") for k, _ in COST)
              + " |", "|---|" + "---|" * len(COST)]
    for r in res["variants"]:
        lines.append(f"| `{r['variant']}` | " + " | ".join(_num(r["nominal"][k], u) for k, u in COST) + " |")
    return "\n".join(lines) + "\n"
