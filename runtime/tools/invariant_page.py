"""The results page's section on Theorem 1's bounds that hold (``python -m runtime.tools.results --section
theorem1-invariant``): ``verify --paper --invariant``'s certificates per NESO group, continuous, sampled at
the shipped period and sub-steps, the largest certified period with the sampled bound's growth with T,
and both with the ``realism`` campaign's measurement error, each beside its adversary's simulated peak.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Any


def _cell(e: dict[str, Any] | None, adversary: str) -> str:
    if not e:
        return "-"
    if e["verdict"] != "holds":
        return f"{e['verdict']}"
    adv = e.get(adversary)
    peak = f", adversary {adv:.3g} of it" if isinstance(adv, float) else ""
    m = e["extra"].get("level_factor", 1.0)
    wider = f" (a wider set: {m:g} times the float level)" if m > 2.0 else ""
    return f"holds: {e['x1_bound']:.4g} ({e['x1_over_r0']:.3g} r0){peak}{wider}"


#: The measurement error bounds of the sweep, as multiples of the ``realism`` sensors' n̄ (0: perfect).
SWEEP = (0.0, 0.25, 0.5, 1.0, 2.0)


def sweep_lines(specs: list[Any], groups: list[dict[str, Any]]) -> list[str]:
    """The bounds as a function of n̄ per group (:func:`runtime.stability.bounds.noise_sweep`)."""
    from runtime.stability import bounds

    lines = ["The bounds as a function of the measurement error bound n̄ (input-to-state style), at multiples of "
             "`realism`'s n̄: |x̃1| ≤ X1 of the continuous and of the sampled set (shipped T and h), each over r0 "
             "and over n̄; a sampled set proved only as a wider one names its level.", "",
             "| group | n̄ / realism's | n̄ | continuous X1 | X1 / r0 | X1 / n̄ | sampled X1 | X1 / r0 | X1 / n̄ |",
             "|---|---|---|---|---|---|---|---|---|"]
    for s, g in zip(specs, groups):
        for m, row in zip(SWEEP, bounds.noise_sweep(g["beta1"], g["beta2"], g["a"], g["delta"], g["dv"], s.substeps,
                                                    [m * s.noise for m in SWEEP])):
            cells = []
            for key in ("continuous", "sampled"):
                e = row[key]
                if e["verdict"] != "holds":
                    cells += [e["verdict"], "-", "-"]
                    continue
                lf = e["extra"].get("level_factor", 1.0)
                wider = f" ({lf:g}x)" if lf > 2.0 else ""
                cells += [f"{e['x1_bound']:.4g}{wider}", f"{e['x1_bound'] / g['r0']:.3g}",
                          "-" if row["noise"] == 0.0 else f"{e['x1_bound'] / row['noise']:.3g}"]
            lines.append(f"| {g['name']} | {m:g} | {row['noise']:.4g} | " + " | ".join(cells) + " |")
    return [*lines, ""]


def section(quick: bool = False) -> list[str]:
    """The section's lines; ``quick``: group 1 only, without the measurement error and the largest
    period's bisection (a check of the section, not the page)."""
    from runtime.campaign.spec import with_sensor_errors
    from runtime.stability import report as vr

    specs = with_sensor_errors(vr.paper_specs())
    if quick:  # group 1 without the measurement error: the noisy proofs have their own tests
        specs = [dataclasses.replace(specs[0], noise=None)]
    t0 = time.perf_counter()
    groups = [vr.check_group(s, simulate=True, invariant=True, largest=not quick) for s in specs]
    wall = time.perf_counter() - t0
    lines = ["## Theorem 1's bounds that hold (`python -m runtime verify --paper --invariant`)", "",
             "Per NESO group at the dv its exponent a is optimal for: the smallest sublevel set {V <= c} of the "
             "smooth candidate proved invariant (sound interval arithmetic; the level tried at 1.02 to 2 times the "
             "float search's, and a sampled set not proved at 2 at 8, 32 and 128 times), its bound on |x̃1| and in "
             "units of the theorem's r0, and its adversary's simulated "
             "peak as a share of the bound (the resonant ḋ; with noise also the measurement error pushed outward or "
             "in resonance). n̄ is the `realism` campaign's worst sensor error, 3σ + |bias| (attitude [rad] for "
             "group 1, rates [rad/s] for group 2).", "",
             "| group | r0 | continuous | sampled (shipped T, h) | largest certified T (h) | n̄ | noisy continuous "
             "| noisy sampled | measured-error bound |", "|---|---|---|---|---|---|---|---|---|"]
    for g in groups:
        inv = g["invariant"]
        lp = inv.get("largest_period")
        largest = (f"{lp['largest_period']:.4g} s ({lp['largest_h']:.4g} s); {lp['first_unproved']:.4g} s "
                   f"{lp['first_unproved_verdict']}" if lp and lp["largest_period"] is not None else
                   ("not proved" if lp else "not searched (quick)"))
        mb = inv.get("noisy_sampled", {}).get("measured_x1_bound")
        noise = "not given (quick)" if "noise" not in inv else f"{inv['noise']:.4g}"
        lines.append(f"| {g['name']} | {g['r0']:.4g} | {_cell(inv['continuous'], 'resonant_x1_over_bound')} | "
                     f"{_cell(inv['sampled'], 'resonant_x1_over_bound')} (T = {inv['period']:g} s, h = "
                     f"{inv['h']:g} s) | {largest} | {noise} | "
                     f"{_cell(inv.get('noisy_continuous'), '')} | "
                     f"{_cell(inv.get('noisy_sampled'), 'adversary_x1_over_bound')} | "
                     f"{'-' if mb is None else f'{mb:.4g}'} |")
    lines += ["", "Where a verdict is not \"holds\": "
              + ("; ".join(f"{g['name']} {k}: {g['invariant'][k]['verdict']} ({g['invariant'][k]['detail']})"
                           for g in groups for k in ("continuous", "sampled", "noisy_continuous", "noisy_sampled")
                           if k in g["invariant"] and g["invariant"][k]["verdict"] != "holds") or "none") + ".", ""]
    for g in groups:
        lp = g["invariant"].get("largest_period")
        if not lp:
            continue
        lines += [f"The sampled bound's growth with the period, {g['name']} ({g['invariant']['substeps']} sub-step(s), "
                  "one proof per T at 2 times the float level; the continuous bound "
                  f"{g['invariant']['continuous']['x1_bound']:.4g}):", "",
                  "| T [s] | h [s] | verdict | bound abs x̃1 | bound abs x̃2 |", "|---|---|---|---|---|"]
        lines += [f"| {t['period']:.5g} | {t['h']:.5g} | {t['verdict']} | "
                  f"{'-' if t['x1_bound'] is None else format(t['x1_bound'], '.4g')} | "
                  f"{'-' if t['x2_bound'] is None else format(t['x2_bound'], '.4g')} |" for t in lp["tried"]]
        lines.append("")
    if not quick:
        lines += sweep_lines(specs, groups)
    errors = [e for g in groups for e in g["errors"]]
    lines += [f"Engine disagreements: {len(errors)}" + (": " + "; ".join(errors) if errors else "") + ". "
              f"Wall time: {wall:.0f} s.", ""]
    return lines
