"""The campaign report: success rates with exact confidence intervals, failure drivers, figures,
and the worst runs exported as scenario files.

* Clopper-Pearson: the exact two-sided interval of a binomial proportion at the confidence C (by
  default 90 %, :data:`runtime.campaign.statistics.CONFIDENCE`) and at 95 %, and the one-sided
  lower bound at C, which is what "met in ≥ P of cases at confidence C" checks (NASA/TP-2010-216447);
  the requirement P (by default 99.73 %) and C are stated beside the verdict (``requirement``).
* The runs a requirement needs: with zero failures, n = ⌈ln(1 − C)/ln(P)⌉ (852 for 99.73 % at 90 %).
* Failure drivers: Spearman's rank correlation with failure of each dispersed quantity and of its
  distance from the middle of its box (for quantities whose both ends fail), per controller,
  strongest first.
* The k worst runs by robustness (the smallest normalised criterion margin) as scenario files in
  ``worst/``: ``python -m runtime run --scenario worst/<file>`` flies each bit for bit.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
from scipy import stats

from runtime import atomic_files, strict_json
from runtime.atomic_files import NotWritten
from runtime.campaign import theorem1_bound
from runtime.campaign.runner import (
    base_document,
    base_name,
    base_scenario,
    column_factors,
    document_for,
    flown_dispersions,
    raised,
)
from runtime.campaign.sampling import samples
from runtime.campaign.spec import CampaignSpec
from runtime.campaign.statistics import CONFIDENCE, REQUIREMENT, clopper_pearson, lower_bound, runs_needed
from runtime.errors import OutputWriteError
from runtime.sim import scenario as scn
from runtime.stability import in_flight
from runtime.table_columns import Columns

#: Failures below which a driver table is printed with a caveat (the ranks are noise).
MIN_FAILURES_TO_RANK = 10
#: What the controller did, compared between failed and passed runs (docs/howto/campaign.md).
DIAGNOSTICS = ("saturated_fraction_x", "saturated_fraction_y", "saturated_fraction_z", "mode_switches_attitude",
               "mode_switches_rates", "trusted_fraction_attitude", "trusted_fraction_rates",
               "d2_estimate_error_peak_x", "d2_estimate_error_peak_y", "d2_estimate_error_peak_z")


def _median(v: np.ndarray) -> float | None:
    v = v[np.isfinite(v)]
    return float(np.median(v)) if v.size else None


def raised_lines(s: dict[str, Any], where: str) -> list[str]:
    """One line per controller of the summary ``s`` whose runs raised: how many, the first one's run
    and status, and ``where`` the rest are listed (the command line's error lines, the API's warnings)."""
    return [f"{r['errors']} {ctrl} run(s) raised and are counted in no rate (run {r['error_runs'][0]['run']}: "
            f"{r['error_runs'][0]['status']}); {where.format(ctrl=ctrl)}"
            for ctrl, r in s["controllers"].items() if r["errors"]]


#: The runs that raised a summary lists by their status, at most.
MAX_ERRORS_LISTED = 10


def summary(spec: CampaignSpec, table: pa.Table, requirement: float = REQUIREMENT,
            confidence: float = CONFIDENCE, bound: dict[str, Any] | None = None) -> dict[str, Any]:
    """Per controller: n (the runs flown to their end), successes, rate, the intervals, the drivers
    and the worst runs; and apart, the runs that raised (``errors``, ``error_runs``: their run and
    status), which are in none of those. ``dispersions``: each one as flown on the base scenario
    (:func:`runtime.campaign.runner.flown_dispersions`). ``requirement`` P and ``confidence`` C:
    ``clopper_pearson`` is the two-sided interval at C, ``lower_bound`` the one-sided bound at C,
    ``meets_requirement`` whether it reaches P; both stated under ``requirement``. ``bound``: the
    campaign's certified noisy sampled bound (:func:`runtime.campaign.theorem1_bound.certificate`), each
    controller's runs judged against it per group under ``theorem1_in_flight``'s ``noisy_sampled_bound``
    (:func:`runtime.campaign.theorem1_bound.judge`)."""
    cols = Columns(table)
    out: dict[str, Any] = {"requirement": {"p": requirement, "confidence": confidence,
                                           "failure_free_runs_needed": runs_needed(requirement, confidence)},
                           "controllers": {},
                           "base_scenario": spec.scenario, "base_set": dict(spec.overrides),
                           "dispersions": flown_dispersions(spec, base_document(spec))}
    ctrl_col = np.asarray(cols["controller"])
    error = np.asarray([raised(st) for st in cols["status"]], dtype=bool)
    middles = [0.5 * sum(d.bounds()) * f for d, f in zip(spec.dispersions, column_factors(spec, base_document(spec)))]
    for ctrl in spec.controllers:
        errs = (ctrl_col == ctrl) & error
        sel = (ctrl_col == ctrl) & ~error
        passed = np.asarray(cols["passed"], dtype=bool)[sel]
        n, k = int(sel.sum()), int(passed.sum())
        rob = np.asarray(cols["robustness"], dtype=np.float64)[sel]
        runs = np.asarray(cols["run"])[sel]
        drivers: list[dict[str, Any]] = []
        for d, middle in zip(spec.dispersions, middles):
            x = np.asarray(cols[d.column], dtype=np.float64)[sel]
            if 0 < k < n and np.ptp(x) > 0:
                rho = float(stats.spearmanr(x, ~passed).statistic)
                # a quantity whose both ends fail (a bias, a sign-symmetric error) shows in its
                # distance from the middle of its box, not in its signed value
                rho_abs = float(stats.spearmanr(np.abs(x - middle), ~passed).statistic)
                drivers.append({"quantity": d.column, "spearman_with_failure": rho,
                                "spearman_distance_from_middle": rho_abs,
                                "strength": max(abs(rho), abs(rho_abs))})
        drivers.sort(key=lambda dr: -dr["strength"])
        fails: dict[str, int] = {}
        for name in spec.criteria:
            fails[name] = int((~np.asarray(cols[f"pass_{name}"], dtype=bool)[sel]).sum())
        mechanism = []
        for col in DIAGNOSTICS:
            if col in cols:
                v = np.asarray(cols[col], dtype=np.float64)[sel]
                mechanism.append({"quantity": col, "median_failed": _median(v[~passed]),
                                  "median_passed": _median(v[passed])})
        order = np.argsort(rob, kind="stable")
        theorem1: dict[str, dict[str, Any]] = {}
        for g in ("d1", "d2"):
            if f"inside_design_{g}" not in cols:
                continue
            inside = np.asarray(cols[f"inside_design_{g}"], dtype=bool)[sel]
            ratio = np.concatenate([np.asarray(cols[f"certificate_ratio_{g}_{ax}"], dtype=np.float64)[sel]
                                    for ax in "xyz"])
            ratio = ratio[np.isfinite(ratio)]
            theorem1[g] = {"design_dv": _median(np.asarray(cols[f"design_dv_{g}"], dtype=np.float64)[sel]),
                           "fraction_inside_design_dv": float(inside.mean()) if n else math.nan,
                           "certificate_ratio_median": _median(ratio),
                           "certificate_ratio_max": float(ratio.max()) if ratio.size else None,
                           "channels_within_radius": float((ratio <= 1.0).mean()) if ratio.size else None}
            if bound is not None and g in bound["controllers"].get(ctrl, {}):
                ddot, obs, r0 = (np.stack([np.asarray(cols[f"{q}_{g}_{ax}"], dtype=np.float64)[sel] for ax in "xyz"],
                                          axis=1) for q in ("ddot_peak", "obs_error_peak", "r0"))
                cert = bound["controllers"][ctrl][g]
                group = dict((d, name) for name, d in in_flight.GROUPS)[g]
                def column(name: str, s: np.ndarray = sel) -> np.ndarray:
                    return np.asarray(cols[name])[s]

                flew = theorem1_bound.flew_certified(spec, column, group, cert)
                theorem1[g]["noisy_sampled_bound"] = theorem1_bound.judge(
                    cert, ddot, obs, np.asarray(cols[f"design_dv_{g}"], dtype=np.float64)[sel], runs, r0, flew)
        status = np.asarray(cols["status"])[errs]
        out["controllers"][ctrl] = {
            "runs": n, "passed": k, "rate": k / n if n else math.nan,
            "errors": int(errs.sum()),
            "error_runs": [{"run": int(r), "status": str(st)} for r, st in
                           zip(np.asarray(cols["run"])[errs][:MAX_ERRORS_LISTED], status[:MAX_ERRORS_LISTED])],
            "clopper_pearson": clopper_pearson(k, n, confidence), "clopper_pearson_95": clopper_pearson(k, n, 0.95),
            "lower_bound": lower_bound(k, n, confidence),
            "meets_requirement": lower_bound(k, n, confidence) >= requirement,
            "failures_by_criterion": fails, "drivers": drivers, "mechanism": mechanism,
            "worst_runs": [{"run": int(runs[j]), "robustness": float(rob[j])} for j in order[:5]],
            "theorem1_in_flight": theorem1,
        }
    return out


#: Samples per block of the envelopes' percentiles (bounds the working copies of a large campaign).
ENVELOPE_BLOCK = 50


def envelopes(spec: CampaignSpec, out: Path) -> dict[str, dict[str, np.ndarray]]:
    """Per controller and signal, the envelopes over the runs at each kept sample: rows min, 5 %,
    50 %, 95 %, max (NaN-aware: a run that stopped early counts until it stopped).

    Memory stays bounded by one signal of one controller (runs × samples × 8 bytes: 240 MB for
    100,000 runs), filled part by part, its percentiles taken over blocks of
    :data:`ENVELOPE_BLOCK` samples."""
    import pyarrow.parquet as pq

    from runtime.campaign.engine import SERIES

    files = sorted((out / SERIES).glob("*.parquet")) if (out / SERIES).exists() else []
    if not files:
        return {}
    ctrl_of = [pq.read_table(f, columns=["controller"]).column("controller").to_numpy(zero_copy_only=False)
               for f in files]
    signals = [n for n in pq.read_schema(files[0]).names if n not in ("controller", "run")]
    res: dict[str, dict[str, np.ndarray]] = {}
    for c in spec.controllers:
        n = int(sum((ctl == c).sum() for ctl in ctrl_of))
        if not n:
            continue
        res[c] = {}
        for k in signals:
            v: np.ndarray | None = None
            row = 0
            for f, ctl in zip(files, ctrl_of):
                sel = ctl == c
                if not sel.any():
                    continue
                col = pq.read_table(f, columns=[k]).column(k).combine_chunks()
                part = col.flatten().to_numpy(zero_copy_only=False).reshape(len(col), -1)[sel]
                if v is None:
                    v = np.empty((n, part.shape[1]), dtype=np.float64)
                v[row:row + part.shape[0]] = part
                row += part.shape[0]
            assert v is not None
            res[c][k], res[c]["_flying_percent"] = _envelope(v)
            del v  # before the next signal's array: only one lives at a time
    return res


def _envelope(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows min, 5 %, 50 %, 95 %, max over the runs (rows of ``v``) at each sample, in blocks of
    :data:`ENVELOPE_BLOCK` samples, and the share of runs still flying at each sample [%]. (A
    function of its own, so that no view of ``v`` outlives it.)"""
    env = np.empty((5, v.shape[1]))
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a sample no run reached: NaN, meant
        for j in range(0, v.shape[1], ENVELOPE_BLOCK):
            b = v[:, j:j + ENVELOPE_BLOCK]
            env[:, j:j + b.shape[1]] = np.vstack([np.nanmin(b, axis=0), *np.nanpercentile(b, [5, 50, 95], axis=0),
                                                  np.nanmax(b, axis=0)])
    return env, (100.0 * np.isfinite(v).mean(axis=0))[None, :]


def export_worst(spec: CampaignSpec, table: pa.Table, out: Path, k: int = 5) -> list[Path]:
    """The k worst runs of each controller as scenario files in ``out/worst``."""
    s = summary(spec, table)
    base, values = base_document(spec), samples(spec)
    docs = {}
    for ctrl, rep in s["controllers"].items():
        for w in rep["worst_runs"][:k]:
            doc = document_for(spec, base, values[w["run"]], w["run"], ctrl)
            doc["description"] = (f"campaign {spec.name} run {w['run']} ({ctrl}): robustness "
                                  f"{w['robustness']:.4g}; exported to be flown again exactly")
            docs[f"{ctrl}-{w['run']:06d}"] = doc
    return scn.write_files(out / "worst", docs)  # the k worst of this table, no file of an earlier one


def _num(v: float | None) -> str:
    return strict_json.shown(v)


def _g(v: Any) -> str:
    """A number, or a list of them (nested), in short form."""
    return f"[{', '.join(_g(x) for x in v)}]" if isinstance(v, list) else f"{v:g}"


def _percent(rate: float) -> str:
    """A rate in percent, ``null`` where no run was flown to its end."""
    return strict_json.shown(rate * 100 if math.isfinite(rate) else None, ".2f") + " %"


def _args(args: dict[str, Any]) -> str:
    return ", ".join(f"{k} {v:g}" if isinstance(v, float) else f"{k} {v}" for k, v in args.items())


def _fmt(lo_hi: tuple[float, float]) -> str:
    return f"[{lo_hi[0] * 100:.2f} %, {lo_hi[1] * 100:.2f} %]"


def _share(v: float | None) -> str:
    return "null" if v is None else f"{v * 100:.1f} %"


def bound_lines(theorem1: dict[str, Any]) -> list[str]:
    """The report's lines of the certified noisy sampled bound per group (``theorem1``: a controller's
    ``theorem1_in_flight``; none without the bound): the certificate, the runs inside it, those meeting
    its hypotheses and the share inside among them, beside the channels and runs within r0."""
    groups = {d: t["noisy_sampled_bound"] for d, t in theorem1.items() if "noisy_sampled_bound" in t}
    if not groups:
        return []
    lines = ["Theorem 1 as proven for the observer that flew (per NESO group: the certified invariant set of the "
             "sampled observer at the flown period and sub-steps, for |ḋ| ≤ dv, the dv the flown a is optimal "
             "for, and |n| ≤ n̄ of the campaign's sensors, 3σ + |bias|; a run is inside when every channel's "
             "measured |z1 − y| after 5 s stayed within X1 + n̄, and meets the hypotheses when it flew those "
             "observer parameters and every channel's ḋ peak stayed within dv):", "",
             "| group | verdict | dv | n̄ | X1 | X1 + n̄ | runs inside | runs meeting the hypotheses | "
             "inside among those | channels inside | channels within r0 | runs within r0 |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for d, b in groups.items():
        lines.append(f"| {d} | {b['verdict']} | {_num(b['dv'])} | {_num(b['noise'])} | {_num(b['x1_bound'])} | "
                     f"{_num(b['measured_x1_bound'])} | {_share(b['fraction_inside'])} | "
                     f"{_share(b['fraction_hypotheses_met'])} | {_share(b['fraction_inside_given_hypotheses'])} | "
                     f"{_share(b['channels_inside'])} | {_share(theorem1[d]['channels_within_radius'])} | "
                     f"{_share(b['fraction_runs_within_r0'])} |")
    notes = len(lines)
    for d, b in groups.items():
        if b["said"]:
            lines.append(f"Group {d}: {b['said']}.")
        elif b["outside_given_hypotheses"]:
            lines.append(f"Group {d}: runs outside the bound though they met its hypotheses (a departure from "
                         "what the proof assumes beyond the checked hypotheses: a noise sample beyond 3σ, the known "
                         "part's error): " + ", ".join(str(r) for r in b["outside_given_hypotheses"]) + ".")
    return lines + ([""] if len(lines) == notes else ["", ""])


#: What a report that could not be written keeps (:class:`runtime.errors.OutputWriteError`'s line).
REPORT_KEPT = ("the campaign's table and parts are kept, and the report's files written before it: make room "
               "(or make the file writable) and run the same command again, which flies no run again and writes "
               "the report")


def write_report(spec: CampaignSpec, table: pa.Table, out: Path, requirement: float = REQUIREMENT,
                 confidence: float = CONFIDENCE, bound: dict[str, Any] | None = None) -> Path:
    """report.md, summary.json, the figures and the worst runs' scenario files, with the folder
    held (:func:`runtime.campaign.engine.folder_lock`, reentrant: the campaign command holds it from
    its first run to here). Each file is written whole or not at all; a file that cannot be written
    (a full disk) raises :class:`runtime.errors.OutputWriteError` naming it (:data:`REPORT_KEPT`).
    ``requirement``, ``confidence`` and ``bound``: as :func:`summary` takes them."""
    from runtime.campaign.engine import folder_lock

    with folder_lock(out, "report"):
        try:
            return _write_report(spec, table, out, requirement, confidence, bound)
        except NotWritten as exc:
            raise OutputWriteError(exc.path, exc, REPORT_KEPT) from None


def _write_report(spec: CampaignSpec, table: pa.Table, out: Path, requirement: float, confidence: float,
                  bound: dict[str, Any] | None) -> Path:
    from runtime.campaign.runner import SERIES_EVERY
    from runtime.plots.campaign_figures import certificate_figure, envelope_figures, histograms, pass_fail_scatter

    s = summary(spec, table, requirement, confidence, bound)
    c = f"{confidence * 100:g} %"
    worst = export_worst(spec, table, out)
    sc = base_scenario(spec)
    figs = histograms(table, spec, out) + pass_fail_scatter(table, spec, s, out) + envelope_figures(
        envelopes(spec, out), sc.period * SERIES_EVERY, spec.name, out) + certificate_figure(table, spec, out)
    strict_json.write(out / "summary.json", s)  # whole or not at all
    lines = [f"# Campaign {spec.name}", "", spec.description, "",
             f"Base scenario `{base_name(spec)}`, {spec.runs} runs per controller, sampler `{spec.sampler}`, "
             f"root seed {spec.seed}. Criteria: " + ", ".join(f"`{k}` {v}" for k, v in spec.criteria.items()) + ".",
             "", f"| controller | passed | rate | {c} interval | 95 % interval | one-sided {c} lower bound | "
                 f"meets {requirement * 100:g} % at {c} |",
             "|---|---|---|---|---|---|---|"]
    for ctrl, r in s["controllers"].items():
        lines.append(f"| {ctrl} | {r['passed']}/{r['runs']} | {_percent(r['rate'])} | "
                     f"{_fmt(r['clopper_pearson'])} | {_fmt(r['clopper_pearson_95'])} | "
                     f"{r['lower_bound'] * 100:.2f} % | {'yes' if r['meets_requirement'] else 'no'} |")
    for ctrl, r in s["controllers"].items():
        if r["errors"]:
            lines += ["", f"**{r['errors']} {ctrl} run(s) raised** and are counted in no rate above (neither passed "
                          "nor failed): " + "; ".join(f"run {e['run']}: {e['status']}" for e in r["error_runs"]) +
                      ("; ..." if r["errors"] > len(r["error_runs"]) else "") + "."]
    lines += ["", "Dispersions as flown on the base scenario (a factor key's box is relative to the base's value):",
              "", "| key | as written | flown as | base value | box flown |", "|---|---|---|---|---|"]
    lines += [f"| `{d['key']}` | {d['dist']} {_args(d['args'])}{'' if d['op'] == 'auto' else ', op ' + d['op']} | "
              f"{d['flown_as']} | {_g(d['base_value'])} | {_g(d['box_flown'])} |" for d in s["dispersions"]]
    req = s["requirement"]
    lines += ["", f"A requirement of {req['p'] * 100:g} % at {req['confidence'] * 100:g} % confidence needs "
                  f"{req['failure_free_runs_needed']} failure-free runs (exact binomial).", ""]
    for ctrl, r in s["controllers"].items():
        lines += [f"## {ctrl}", "", "Failures by criterion: " +
                  ", ".join(f"`{k}` {v}" for k, v in r["failures_by_criterion"].items()) + ".", ""]
        if r["drivers"]:
            failures = r["runs"] - r["passed"]
            if failures < MIN_FAILURES_TO_RANK:
                lines += [f"Caveat: these correlations rest on {failures} failure(s), fewer than "
                          f"{MIN_FAILURES_TO_RANK}; they do not rank the drivers.", ""]
            lines += ["| quantity | Spearman ρ of the value with failure | of its distance from the box's middle |",
                      "|---|---|---|"]
            lines += [f"| `{d['quantity']}` | {d['spearman_with_failure']:+.3f} | "
                      f"{d['spearman_distance_from_middle']:+.3f} |" for d in r["drivers"]]
            lines.append("")
        if r["passed"] not in (0, r["runs"]):
            lines += ["What the controller did, median over failed and passed runs (saturated fraction of "
                      "each surface, variable-structure switches and trusted share per group, peak error of "
                      "the d2 estimate [rad/s²]):", "", "| quantity | failed | passed |", "|---|---|---|"]
            lines += [f"| `{mch['quantity']}` | {_num(mch['median_failed'])} | {_num(mch['median_passed'])} |"
                      for mch in r["mechanism"]]
            lines.append("")
        if r["theorem1_in_flight"]:
            lines += ["Theorem 1 in flight (per NESO group: the share of runs whose true ḋ stayed within the "
                      "dv the flown exponent a is optimal for; the observed |x̃1| after 5 s over the radius r0 "
                      "the theorem gives at each channel's observed rate, over every channel of every run):", "",
                      "| group | design dv | runs inside it | ratio median | ratio max | channels within r0 |",
                      "|---|---|---|---|---|---|"]
            lines += [f"| {d} | {_num(t['design_dv'])} | {t['fraction_inside_design_dv'] * 100:.1f} % | "
                      f"{_num(t['certificate_ratio_median'])} | {_num(t['certificate_ratio_max'])} | "
                      f"{_num(None if t['channels_within_radius'] is None else t['channels_within_radius'] * 100)} % |"
                      for d, t in r["theorem1_in_flight"].items()]
            lines.append("")
            lines += bound_lines(r["theorem1_in_flight"])
        lines += ["Worst runs (robustness = the smallest normalised criterion margin): " +
                  ", ".join(f"{w['run']} ({w['robustness']:.3g})" for w in r["worst_runs"]) + ".", ""]
    lines += ["Figures: " + ", ".join(p.name for p in figs) + ".",
              "Worst runs as scenario files (`python -m runtime run --scenario FILE` flies each again): " +
              ", ".join(f"`worst/{p.name}`" for p in worst) + ".", ""]
    path = out / "report.md"
    atomic_files.write_text(path, "\n".join(lines))
    return path
