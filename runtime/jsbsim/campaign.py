"""A campaign's samples flown on JSBSim's vehicle and on the model's plant: the same dispersed
scenarios (:func:`runtime.campaign.runner.document_for`), the same controller (the wrapper's C on
JSBSim, the generated loop on the model), the same criteria (:func:`runtime.campaign.runner.criteria_margins`
of each run's metrics), so that the two pass rates answer one question on two plants.

The model's row of a run is the campaign's own (:func:`runtime.campaign.runner.run_one`); JSBSim's
is :func:`runtime.jsbsim.closed_loop.fly` of the same run's scenario, its dispersions written as
JSBSim reads them (:meth:`runtime.jsbsim.engine.JSBSimPlant.of`). A spec whose base scenario has
sensors, actuators or ramps, or that disperses the Earth's rotation, is refused by name. The runs
go to the campaign's local worker processes (:mod:`runtime.campaign.engine`), one run per task.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from runtime.campaign import runner, sampling
from runtime.campaign import statistics as st
from runtime.campaign.spec import CampaignSpec
from runtime.errors import InputError

#: The columns of a run's row for each plant (``model_...``, ``jsbsim_...``).
PLANT_COLUMNS = ("passed", "robustness", "status", "steady_state_error_deg", "sideslip_peak_deg",
                 "bank_settling_time_s")


def _plant_columns(prefix: str, passed: bool | None, robustness: float, status: str,
                   m: dict[str, Any] | None) -> dict[str, Any]:
    def number(v: Any) -> float | None:
        return None if v is None or not math.isfinite(float(v)) else float(v)

    ss = None if m is None else m["steady_state_error_deg"]
    return {f"{prefix}_passed": passed, f"{prefix}_robustness": robustness, f"{prefix}_status": status,
            f"{prefix}_steady_state_error_deg": None if ss is None else number(max(ss)),
            f"{prefix}_sideslip_peak_deg": None if m is None else number(m["sideslip_peak_deg"]),
            f"{prefix}_bank_settling_time_s": None if m is None else number(m["bank_settling_time_s"])}


def fly_pair(spec: CampaignSpec, base: dict[str, Any], values: np.ndarray, index: int,
             controller: str) -> dict[str, Any]:
    """Run ``index`` (its sample ``values``) on the model's plant and on JSBSim: its row."""
    from model.vehicle import load_vehicle
    from runtime.backend.selection import library_for
    from runtime.jsbsim.closed_loop import fly
    from runtime.sim import scenario as scn
    from runtime.sim.metrics import compute

    unchanged(spec)
    model = runner.run_one(spec, base, values, index, controller)
    row: dict[str, Any] = {"run": index, **{d.column: model[d.column] for d in spec.dispersions}}
    row.update(_plant_columns("model", None if model["error"] else bool(model["passed"]),
                              float(model["robustness"]), str(model["status"]), None))
    ss = [model.get(f"steady_state_error_deg_{c}") for c in ("gammaV", "beta", "alpha")]
    row["model_steady_state_error_deg"] = max(float(v) for v in ss if v is not None) if None not in ss else None
    row["model_sideslip_peak_deg"] = model.get("sideslip_peak_deg")
    row["model_bank_settling_time_s"] = model.get("bank_settling_time_s")
    try:
        doc = runner.document_for(spec, base, values, index, controller)
        sc = scn.parse(doc, f"run {index}")
        res = fly(sc, library_for(load_vehicle(sc.vehicle)))
        m = compute(res)
        margins = runner.criteria_margins(spec, m)
        row.update(_plant_columns("jsbsim", all(v >= 0 for v in margins.values()),
                                  min(margins.values()) if margins else 0.0, str(m["status"]), m))
    except Exception as exc:  # a run never stops the campaign: its row says why
        row.update(_plant_columns("jsbsim", None, -math.inf, f"{runner.ERROR_STATUS}{type(exc).__name__}: {exc}",
                                  None))
    unchanged(spec)
    return row


def unchanged(spec: CampaignSpec) -> None:
    """Refuse (a :class:`runtime.campaign.spec.SpecError`) a run whose spec, base scenario or vehicle
    file no longer reads as the campaign began with (``spec.pinned``): a file edited while the runs
    flew would mix two vehicles in one table, the later runs of both plants flying the new one."""
    from runtime.campaign.spec import SpecError

    try:
        runner.check_unchanged(spec)
    except SpecError:
        try:
            vehicle = f" or its vehicle file {runner.base_scenario(spec).vehicle}"
        except InputError:
            vehicle = " or its vehicle file"
        raise SpecError(f"{spec.source}: its base scenario {spec.scenario_path()}{vehicle} changed while the runs "
                        "flew: no run flies content other than the campaign began with, and none is written; put the "
                        "file back, or fly the new content again") from None


def check(spec: CampaignSpec) -> None:
    """Refuse a spec JSBSim's loop cannot fly: its base scenario's loop (sensors, actuators, ramps)
    or a dispersed Earth rotation; then the spec's own checks (:func:`runtime.campaign.runner.check_spec`)."""
    from runtime.jsbsim.closed_loop import check_flyable

    runner.check_spec(spec)
    check_flyable(runner.base_scenario(spec))  # its sensors, actuators, Earth rotation; JSBSim installed
    for d in spec.dispersions:
        if d.key == "plant.earth_rate":
            raise InputError(f"{spec.source}: dispersion {d.key!r}: JSBSim's aircraft flies a non-rotating planet")
        if d.key.split(".")[0] in ("sensor", "actuator", "loop"):
            raise InputError(f"{spec.source}: dispersion {d.key!r}: JSBSim's loop has no sensors or actuators")


def campaign(spec: CampaignSpec, controller: str = "neso", workers: int | None = None,
             progress: Callable[[int, int], None] | None = None) -> dict[str, Any]:
    """Every run of ``spec`` (its runs and seed) with ``controller`` on both plants: the rows (in
    run order) and the summary (:func:`summary`)."""
    from concurrent.futures import as_completed

    from runtime.campaign.engine import _process_pool

    if controller not in spec.controllers:  # the API and the command line say it by their names first
        raise InputError(f"controller must be one of the spec's {list(spec.controllers)}, got {controller!r}")
    check(spec)
    import dataclasses

    spec = dataclasses.replace(spec, pinned=spec.digest)  # every run flies these files' content or none
    from runtime.campaign.runner import spec_library
    from runtime.jsbsim.closed_loop import wrapper_library

    wrapper_library(spec_library(spec))  # built here once, before the workers ask for it
    base = runner.base_document(spec)
    values = sampling.samples(spec)
    rows: list[dict[str, Any] | None] = [None] * spec.runs
    import os

    n_workers = workers if workers is not None else (os.cpu_count() or 1)
    if n_workers == 1:
        for i in range(spec.runs):
            rows[i] = fly_pair(spec, base, values[i], i, controller)
            if progress:
                progress(i + 1, spec.runs)
    else:
        with _process_pool(n_workers) as pool:
            futures = {pool.submit(fly_pair, spec, base, values[i], i, controller): i for i in range(spec.runs)}
            for done, fut in enumerate(as_completed(futures), 1):
                rows[futures[fut]] = fut.result()
                if progress:
                    progress(done, spec.runs)
    flown = [r for r in rows if r is not None]
    return {"spec": spec.name, "source": str(spec.source), "scenario": runner.base_name(spec),
            "controller": controller, "runs": spec.runs, "seed": spec.seed, "criteria": dict(spec.criteria),
            "summary": summary(flown), "rows": flown}


def summary(rows: list[dict[str, Any]], confidence: float = st.CONFIDENCE) -> dict[str, Any]:
    """The two pass rates of ``rows`` (a run that raised on a plant is counted in neither of its
    rates), their two-sided Clopper-Pearson intervals at ``confidence``, and the runs the two plants
    judge alike and apart."""
    out: dict[str, Any] = {"confidence": confidence}
    for plant in ("model", "jsbsim"):
        judged = [r for r in rows if r[f"{plant}_passed"] is not None]
        k, n = sum(bool(r[f"{plant}_passed"]) for r in judged), len(judged)
        lo, hi = st.clopper_pearson(k, n, confidence) if n else (math.nan, math.nan)
        out[plant] = {"passed": k, "judged": n, "raised": len(rows) - n, "rate": k / n if n else None,
                      "interval": [lo, hi] if n else None}
    both = [r for r in rows if r["model_passed"] is not None and r["jsbsim_passed"] is not None]
    out["agree"] = sum(r["model_passed"] == r["jsbsim_passed"] for r in both)
    out["model_only"] = [r["run"] for r in both if r["model_passed"] and not r["jsbsim_passed"]]
    out["jsbsim_only"] = [r["run"] for r in both if r["jsbsim_passed"] and not r["model_passed"]]
    diffs = [abs(r["model_steady_state_error_deg"] - r["jsbsim_steady_state_error_deg"]) for r in both
             if r["model_steady_state_error_deg"] is not None and r["jsbsim_steady_state_error_deg"] is not None]
    out["steady_state_error_difference_deg"] = {"largest": max(diffs) if diffs else None,
                                                "median": float(np.median(diffs)) if diffs else None}
    return out


def markdown(res: dict[str, Any]) -> str:
    """The summary as a Markdown table (the results page's and ``summary.md``)."""
    s = res["summary"]
    lines = [f"`{res['spec']}` ({res['runs']} runs, seed {res['seed']}, {res['controller']}; base scenario "
             f"{res['scenario']}): each run flown on the model's plant and on JSBSim, the same samples and criteria.",
             "", f"| plant | passed | rate | {s['confidence']:.0%} interval (Clopper-Pearson) | runs that raised |",
             "|---|---|---|---|---|"]
    for plant, name in (("model", "the model's plant"), ("jsbsim", "JSBSim")):
        p = s[plant]
        rate = "–" if p["rate"] is None else f"{p['rate']:.2%}"
        ci = "–" if p["interval"] is None else f"[{p['interval'][0]:.2%}, {p['interval'][1]:.2%}]"
        lines.append(f"| {name} | {p['passed']}/{p['judged']} | {rate} | {ci} | {p['raised']} |")
    d = s["steady_state_error_difference_deg"]
    lines += ["", f"The two plants judge {s['agree']} runs alike; passed on the model only: "
              f"{s['model_only'] or 'none'}; on JSBSim only: {s['jsbsim_only'] or 'none'}. The largest difference "
              f"of a run's steady-state error between the plants: "
              + ("–" if d["largest"] is None else f"{d['largest']:.3g}° (median {d['median']:.3g}°)") + "."]
    return "\n".join(lines) + "\n"
