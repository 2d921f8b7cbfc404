"""Theorem 1's conditions for one or both NESO groups, checked and reported (``python -m runtime verify``).

For each group: the design quantities (:mod:`runtime.stability.design`), the rigorous region
verdicts (:mod:`runtime.stability.checker`), the independent sampling engine's cross-check
(:mod:`runtime.stability.sampler`; any disagreement is an error in the report and the exit
status), and the dynamic cross-check of G0 (:mod:`runtime.stability.bound_sim`).

Radius: Theorem 1 asks r > r0 (eqs. 21, 26). At r = r0 = p1(a*) exactly, dV2/dt and dV4/dt
reach 0 at the corners (±r0, ±β1·r0), which lie on G0's boundary: a tie that floating point
cannot decide either way. Unless ``--r0`` is given, the regions are therefore checked at
r = r0·(1 + 1e-9) and the report says so; ``--r0 R`` checks exactly R.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from model import interface
from model import theorem1 as th
from runtime import validation
from runtime.errors import InputError
from runtime.stability import checker as lc
from runtime.stability.bound_sim import simulate_bound
from runtime.stability.design import Design, Eq9Error, design, given, inverse
from runtime.stability.sampler import sample

R0_MARGIN = 1e-9
SAMPLER = ("second engine: dense sampling of the region (log- and linearly spaced x1, x2 along and between the "
           "constraint lines, d_dot in {-dv, 0, dv}) with float membership, then Nelder-Mead from the 8 best points")

@dataclass(frozen=True)
class GroupSpec:
    """One NESO group to check: its gains, and dv (design) or a and δ (an existing design)."""

    name: str
    beta1: float
    beta2: float
    dv: float | None = None
    a: float | None = None
    delta: float | None = None
    r0: float | None = None  # user-claimed radius (--r0)
    substeps: int = 1  # the observer's RK4 sub-steps per period (the sampled bound)
    noise: float | None = None  # the measurement error bound n̄ (noise and bias) of the noisy bounds
    sensors: str | None = None  # or the campaign spec whose sensors give n̄ (resolved by the caller)


#: The paper's two NESO groups (Section 4).
PAPER_GROUPS = (
    GroupSpec("group 1 (attitude, eq. 44)", 30.0, 50.0, None, 0.75, 1.5e-4),
    GroupSpec("group 2 (body rates, eq. 45)", 100.0, 500.0, None, 0.65, 0.015),
)


def _design(spec: GroupSpec) -> Design:
    if spec.a is None:
        if spec.dv is None:
            raise InputError("give dv (design) or a and delta (an existing design)")
        return design(spec.beta1, spec.beta2, spec.dv, spec.delta)
    if spec.delta is None:
        raise InputError("a needs delta: give --a A --delta D")
    if spec.dv is None:
        return inverse(spec.beta1, spec.beta2, spec.a, spec.delta)
    return given(spec.beta1, spec.beta2, spec.a, spec.delta, spec.dv)


def _cross_check(case: lc.Case, s_max: float, s_point: dict[str, float] | None, prm: lc.Params) -> str | None:
    """None when the two engines agree on ``case``, else the disagreement in words."""
    if s_point is None:
        return None if case.sup_at is None else f"the sampler found no point in {case.region} ({case.branch})"
    x1, x2 = abs(s_point["x1"]), abs(s_point["x2"])
    scale = prm.dv + prm.beta1**2 * x1 + prm.beta1 * x2 + prm.beta2 * max(x1, prm.delta) ** prm.a + 1e-300
    tol = 1e-12 * scale
    where = f"{case.region} ({case.branch})"
    if s_max > case.sup_upper + tol:
        return (f"{where}: the sampler found dV/dt = {s_max:.17g} at {s_point}, above the rigorous upper bound "
                f"{case.sup_upper:.17g}")
    if case.verdict == "holds" and s_max > tol:
        return f"{where}: rigorous 'holds' but the sampler found dV/dt = {s_max:.17g} >= 0 at {s_point}"
    if case.verdict == "fails" and s_max < -tol:
        return (f"{where}: rigorous 'fails' (counterexample {case.counterexample}) but the sampler's largest "
                f"dV/dt is {s_max:.17g} < 0")
    return None


def check_group(spec: GroupSpec, simulate: bool = True, invariant: bool = False, period: float | None = None,
                largest: bool = True) -> dict[str, Any]:
    """The report of one group (the JSON 'groups' entry); ``invariant``: the bounds that hold
    (:func:`runtime.stability.bounds.group_bounds`) at ``period`` [s] (default the controller's)."""
    out: dict[str, Any] = {"name": spec.name, "beta1": spec.beta1, "beta2": spec.beta2}
    try:
        d = _design(spec)
    except Eq9Error as exc:
        out.update({"dv": spec.dv, "a": spec.a, "delta": spec.delta, "eq9": False, "eq9_detail": exc.detail,
                    "eq11": None, "r0": None, "verdict": "not applicable", "regions": {},
                    "counterexamples": [], "simulated_bound": None, "invariant": None, "errors": [],
                    "method": lc.METHOD,
                    "statement": f"condition (9) fails ({exc.detail}): Theorem 1's design, which needs it for the "
                                 "optimality of a*, does not apply; the regions were not checked"
                                 + ("; the invariant bounds were not computed (they take the design of condition (9))"
                                    if invariant else "")})
        return out
    r_checked = spec.r0 if spec.r0 is not None else d.r0 * (1.0 + R0_MARGIN)
    prm = lc.Params(d.beta1, d.beta2, d.a, d.delta, r_checked, d.dv)
    cases = lc.check_all(prm)
    regions: dict[str, Any] = {}
    counterexamples: list[dict[str, Any]] = []
    errors: list[str] = []
    for g in interface.REGIONS:
        cs = cases[g]
        top = max(cs, key=lambda c: c.sup)
        entries = []
        for c in cs:
            smp = sample(g, c.branch, prm)
            disagreement = _cross_check(c, smp.max_value, smp.point, prm)
            if disagreement:
                errors.append(disagreement)
            e = c.as_dict()
            e["sampler"] = {"max": smp.max_value, "at": smp.point, "points": smp.evaluated,
                            "agrees": disagreement is None}
            entries.append(e)
            if c.counterexample:
                counterexamples.append({"region": g, "branch": c.branch, **c.counterexample})
        regions[g] = {"verdict": lc.verdict_of(cs), "sup": lc.json_num(top.sup), "sup_upper":
                      lc.json_num(max(c.sup_upper for c in cs)), "sup_at": top.sup_at, "sup_note": top.sup_note,
                      "definition": interface.region_info(g).description, "cases": entries}
    verdict = lc.aggregate([r["verdict"] for r in regions.values()])
    bound = simulate_bound(d.beta1, d.beta2, d.a, d.delta, d.dv, r_checked) if simulate else None
    inv_part = None
    if invariant:
        from runtime.stability.bounds import PERIOD, group_bounds

        resonant = bound["by_strategy"]["resonant"]["x1"] if bound else None
        inv_part = group_bounds(d.beta1, d.beta2, d.a, d.delta, d.dv, d.r0, spec.substeps,
                                PERIOD if period is None else period, spec.noise, resonant, largest)
        errors.extend(inv_part["errors"])
    out.update({
        "mode": d.mode, "dv": d.dv, "a": d.a, "delta": d.delta, "delta_source": d.delta_source,
        "delta_remark1": th.remark1_delta(d.a, d.beta1, d.beta2),
        "p1": d.p1, "p2": d.p2, "p3": d.p3, "eq9": d.eq9, "eq9_detail": d.eq9_detail, "eq11": d.eq11,
        "r0_theorem": d.r0, "r0": r_checked,
        "r0_source": ("claimed (--r0), checked as given" if spec.r0 is not None else
                      f"Theorem 1, checked at r0*(1 + {R0_MARGIN:g}) since eqs. 21/26 need r > r0"),
        "verdict": verdict, "regions": regions, "counterexamples": counterexamples,
        "simulated_bound": bound, "invariant": inv_part, "errors": errors, "method": f"{lc.METHOD}. {SAMPLER}.",
    })
    out["statement"] = statement(out)
    return out


def statement(g: dict[str, Any]) -> str:
    """A plain-language summary of one group's result."""
    a_word = "the optimal exponent a*" if g["mode"] == "design" else "optimal"
    parts = [f"{g['name']}: beta1={g['beta1']:g}, beta2={g['beta2']:g}, a={g['a']:.6g} is {a_word} for "
             f"dv={g['dv']:.6g}." if g["mode"] != "given" else
             f"{g['name']}: beta1={g['beta1']:g}, beta2={g['beta2']:g}, a={g['a']:.6g}, dv={g['dv']:.6g}."]
    src = "The given" if g["delta_source"] == "given" else "Remark 1's"
    if g["eq11"]:
        parts.append(f"{src} delta={g['delta']:.6g} satisfies (11)/(29) (p3={g['p3']:.4g} <= p2={g['p2']:.4g}), so "
                     f"Theorem 1 guarantees r0 = max(p1, p2) = {g['r0_theorem']:.6g}.")
    else:
        parts.append(f"{src} delta={g['delta']:.6g} does NOT satisfy (11)/(29): p3={g['p3']:.4g} > "
                     f"p2={g['p2']:.4g}; the theorem then guarantees only r0 = max(p1, p2, p3) = "
                     f"{g['r0_theorem']:.6g}, {g['r0_theorem'] / max(g['p1'], g['p2']):.3g}x the optimal bound "
                     f"{max(g['p1'], g['p2']):.6g} that Remark 1's delta={g['delta_remark1']:.6g} would give.")
    if not g["eq9"]:
        parts.append(f"Condition (9) fails ({g['eq9_detail']}).")
    held = [k for k, r in g["regions"].items() if r["verdict"] == "holds"]
    bad = {k: r["verdict"] for k, r in g["regions"].items() if r["verdict"] != "holds"}
    parts.append(f"At r = {g['r0']:.6g}: " + ("every region holds." if not bad else
                 f"{', '.join(f'{k} {v}' for k, v in bad.items())}" + (f"; {', '.join(held)} hold." if held else ".")))
    sb = g.get("simulated_bound")
    if sb:
        st = sb["by_strategy"]
        parts.append(
            f"Simulated ultimate bound under the static worst case: |x1| <= {st['static']['x1_over_r0']:.4f} r0, "
            f"|x2| <= {st['static']['x2_over_beta1_r0']:.4f} beta1*r0; under the resonant switching d_dot: "
            f"{st['resonant']['x1_over_r0']:.4f} r0 and {st['resonant']['x2_over_beta1_r0']:.4f} beta1*r0"
            + (" (G0 is left: the region conditions hold, yet G0 is not invariant under an admissible d_dot)."
               if sb["exceeds_G0"] else " (inside G0)."))
    parts.extend(invariant_statement(g.get("invariant")))
    if g["errors"]:
        parts.append(f"ENGINE DISAGREEMENT: {len(g['errors'])} case(s), see errors.")
    return " ".join(parts)


def _bound_words(e: dict[str, Any]) -> str:
    if e["verdict"] != "holds":
        cx = f", counterexample {e['counterexample']}" if e.get("counterexample") else ""
        return f"{e['verdict']} ({e['detail']}{cx})"
    return (f"holds: |x1| <= {e['x1_bound']:.4g} ({e['x1_over_r0']:.3f} r0), |x2| <= {e['x2_bound']:.4g}")


def invariant_statement(inv: dict[str, Any] | None) -> list[str]:
    """The invariant part's sentences (the bound that holds, sampled, noisy)."""
    if not inv:
        return []
    c = inv["continuous"]
    out = [f"Invariant set {{V <= c}} (continuous, eq. 12 under every |d_dot| <= dv): {_bound_words(c)}"
           + (f"; the resonant adversary reaches {c['resonant_x1_over_bound']:.3f} of it." if c.get("resonant_x1")
              is not None and c["verdict"] == "holds" else ".")]
    sm = inv["sampled"]
    out.append(f"Sampled observer (T = {inv['period']:g} s, {inv['substeps']} RK4 sub-step(s), h = {inv['h']:g} s): "
               + _bound_words(sm) + (f"; its resonant adversary reaches {sm['resonant_x1_over_bound']:.3f} of it."
                                     if sm.get("resonant_x1_over_bound") is not None and sm["verdict"] == "holds"
                                     else "."))
    lp = inv.get("largest_period")
    if lp:
        out.append(f"Largest certified period: {lp['detail']}." if lp["largest_period"] is not None else
                   f"Largest certified period: none ({lp['detail']}).")
    if "noisy_sampled" in inv:
        ns, nc = inv["noisy_sampled"], inv["noisy_continuous"]
        out.append(f"With the measurement error |n| <= {inv['noise']:.4g}: continuous {_bound_words(nc)}; sampled "
                   f"{_bound_words(ns)}" + (f" (the measured error |z1 - y| <= {ns['measured_x1_bound']:.4g})."
                                             if ns["verdict"] == "holds" else "."))
    return out


def paper_specs(r0: float | None = None) -> list[GroupSpec]:
    """The paper's two groups, each at the dv for which its a is optimal, with the generated sub-steps,
    their measurement error to be that of the ``realism`` campaign's sensors."""
    from runtime.stability.bounds import GROUP_SUBSTEPS

    return [GroupSpec(p.name, p.beta1, p.beta2, None, p.a, p.delta, r0, n, None, "realism")
            for p, n in zip(PAPER_GROUPS, GROUP_SUBSTEPS)]


#: The largest measurement error bound ``verify`` takes [rad, rad/s]: one radian of attitude error, or one
#: radian per second of rate error, is far beyond any sensor the observers are tuned for, and the float
#: search for a level grows its set by 1 % steps (minutes and an "unknown" beyond it).
MAX_NOISE = 1.0


def group_specs(paper: bool, beta1: float | None = None, beta2: float | None = None, dv: float | None = None,
                a: float | None = None, delta: float | None = None, r0: float | None = None,
                names: Mapping[str, str] = validation.FLAGS, substeps: int | None = None,
                noise: float | None = None) -> list[GroupSpec]:
    """The groups ``verify`` checks: the paper's two (``paper``), or one of the given gains with ``dv``
    (a design) or ``a`` and ``delta`` (an existing design); ``r0``: a claimed radius checked instead
    of the theorem's; ``substeps`` (the observer's RK4 sub-steps per period, default 1) and ``noise`` (the
    measurement error bound n̄ ≥ 0) for the sampled and noisy bounds of a custom group (the paper's take
    the generated sub-steps and the ``realism`` sensors). Refused by ``names`` (how the messages name
    the settings)."""
    from runtime.stability.design import check_settings

    n = names
    if r0 is not None:  # bounded as the gains are: a larger radius overflows the regions' arithmetic
        validation.neso_value(n["r0"], r0)
    if paper:
        if beta1 is not None or beta2 is not None:
            raise InputError(f"{n['paper']} takes no {n['beta1']}/{n['beta2']}: it checks the paper's two groups")
        if substeps is not None or noise is not None:
            raise InputError(f"{n['paper']} takes no {n['substeps']}/{n['noise']}: its groups fly the generated "
                             "sub-steps and are judged at the realism campaign's sensor error")
        return paper_specs(r0)
    if beta1 is None or beta2 is None:
        raise InputError(f"give {n['paper']}, or {n['beta1']} and {n['beta2']} with {n['dv']} or "
                         f"{n['a']}/{n['delta']}")
    check_settings(beta1, beta2, dv, a, delta, names)
    if dv is None and (a is None or delta is None):
        raise InputError(f"give {n['dv']} (a design) or {n['a']} and {n['delta']} (an existing design)")
    if a is not None and delta is None:
        raise InputError(f"{n['a']} needs {n['delta']}")
    sub = 1 if substeps is None else validation.substep_count(n["substeps"], substeps)
    nb = None
    if noise is not None:
        nb = validation.finite(n["noise"], noise)
        if not 0.0 <= nb <= MAX_NOISE:
            raise InputError(f"{n['noise']} must satisfy 0 <= {n['noise']} <= {MAX_NOISE:g} (a bound of the "
                             f"measurement error [rad for the attitude, rad/s for the rates]), got {nb}")
    return [GroupSpec("custom", beta1, beta2, dv, a, delta, r0, sub, nb)]


def check_invariant_options(invariant: bool, given: Mapping[str, bool], names: Mapping[str, str] = validation.FLAGS
                            ) -> None:
    """Refuse the invariant part's settings without it: ``given`` says which of period, substeps, noise
    and largest_period the caller set (each only changes the invariant bounds, so without ``invariant``
    it would be accepted and do nothing)."""
    if invariant:
        return
    set_ = [names[k] for k in ("period", "substeps", "noise", "largest_period") if given.get(k)]
    if set_:
        raise InputError(f"{', '.join(set_)} set(s) the invariant bounds, which only {names['invariant']} computes: "
                         f"give {names['invariant']}, or leave {', '.join(set_)} out")


def exit_status(report: dict[str, Any]) -> int:
    """0 when every region of every group holds and the engines agree, 1 otherwise."""
    ok = all(g["verdict"] == "holds" and not g["errors"] for g in report["groups"])
    return 0 if ok else 1


def to_markdown(report: dict[str, Any]) -> str:
    """A readable report of :func:`check_group` results."""
    lines = ["# Theorem 1 check of the NESO design", ""]
    for g in report["groups"]:
        lines += [f"## {g['name']}", "", g["statement"], ""]
        if not g["regions"]:
            continue
        lines += ["| quantity | value |", "|---|---|"]
        for k in ("beta1", "beta2", "a", "delta", "dv", "p1", "p2", "p3", "r0_theorem", "r0", "delta_remark1"):
            lines.append(f"| {k} | {g[k]:.10g} |")
        lines += [f"| eq9 | {g['eq9']} |", f"| eq11 | {g['eq11']} |", "",
                  "| region | branch | verdict | sup dV/dt | rigorous upper bound | where | sampler max |",
                  "|---|---|---|---|---|---|---|"]
        for name, r in g["regions"].items():
            for c in r["cases"]:
                at = c["sup_at"] or {}
                where = ", ".join(f"{k}={v:.6g}" for k, v in at.items())
                where += f" ({c['sup_note']})" if c["sup_note"] else ""
                domain = c["domain"].replace("|", "\\|")
                lines.append(f"| {name} | {domain} | {c['verdict']} | {_fmt(c['sup'])} | {_fmt(c['sup_upper'])} "
                             f"| {where} | {_fmt(c['sampler']['max'])} |")
        if g["counterexamples"]:
            lines += ["", "Counterexamples (re-evaluated on the symbolic dV/dt):", ""]
            lines += [f"- {c['region']} ({c['branch']}): x1={c['x1']:.10g}, x2={c['x2']:.10g}, d_dot={c['d_dot']:.6g}: "
                      f"dV/dt = {c['dVdt']:.6g}" for c in g["counterexamples"]]
        if g["errors"]:
            lines += ["", "**Engine disagreements:**", ""] + [f"- {e}" for e in g["errors"]]
        sb = g["simulated_bound"]
        if sb:
            it = sb["integration"]
            lines += ["", f"Dynamic cross-check ({it['initial_points']} initial errors, RK4 h={it['h']:.3g} s over "
                      f"{it['T']:.3g} s, bound over the last quarter; relative change with h halved "
                      f"{it['relative_change_with_h_halved']:.2g}):", "",
                      "| d_dot strategy | max abs x1 / r0 | max abs x2 / (beta1 r0) |", "|---|---|---|"]
            for k, v in sb["by_strategy"].items():
                lines.append(f"| {k} | {v['x1_over_r0']:.6f} | {v['x2_over_beta1_r0']:.6f} |")
        lines += invariant_table(g.get("invariant"))
        lines += ["", f"Method: {g['method']}", ""]
    return "\n".join(lines) + "\n"


#: The invariant part's certificates in the report's order, with their rows' names.
_INVARIANT_ROWS = (("continuous", "continuous (eq. 12)"), ("sampled", "sampled (as generated)"),
                   ("noisy_continuous", "continuous, |n| <= n̄"), ("noisy_sampled", "sampled, |n| <= n̄"))


def invariant_table(inv: dict[str, Any] | None) -> list[str]:
    """The invariant bounds of one group as Markdown tables: each certificate, and the sampled bound's
    growth with the period (the largest certified period's bisection)."""
    if not inv:
        return []
    lines = ["", "Invariant sets {V <= c} (sound verdicts; the adversary: the resonant ḋ of each, and with noise "
             "the measurement error pushed outward or in resonance):", "",
             "| certificate | verdict | bound abs x1 | x1 / r0 | bound abs x2 | adversary / bound | level x | boxes "
             "| s |",
             "|---|---|---|---|---|---|---|---|---|"]
    for key, name in _INVARIANT_ROWS:
        e = inv.get(key)
        if not e:
            continue
        adv = e.get("resonant_x1_over_bound", e.get("adversary_x1_over_bound"))
        lines.append(f"| {name} | {e['verdict']} | {_fmt(e['x1_bound'])} | {_fmt(e['x1_over_r0'])} | "
                     f"{_fmt(e['x2_bound'])} | {_fmt(adv)} | {_fmt(e['extra'].get('level_factor'))} | {e['boxes']} | "
                     f"{e['seconds']:.2f} |")
    if "noise" in inv:
        lines += ["", f"n̄ = {inv['noise']:.6g}; the telemetry's measured error abs(z1 - y) is bounded by "
                  f"{_fmt(inv['noisy_sampled'].get('measured_x1_bound'))} when the noisy sampled bound holds."]
    lp = inv.get("largest_period")
    if lp:
        lines += ["", f"Largest certified period ({lp['detail']}); the sampled bound at each period tried "
                  f"({inv['substeps']} sub-step(s), h = T/{inv['substeps']}, one proof at 2x the float level):", "",
                  "| T [s] | h [s] | verdict | bound abs x1 | bound abs x2 |", "|---|---|---|---|---|"]
        lines += [f"| {t['period']:.6g} | {t['h']:.6g} | {t['verdict']} | {_fmt(t['x1_bound'])} | "
                  f"{_fmt(t['x2_bound'])} |" for t in lp["tried"]]
    return lines


def _fmt(v: Any) -> str:
    return f"{v:.6g}" if isinstance(v, float) and math.isfinite(v) else str(v)
