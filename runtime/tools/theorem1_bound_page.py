"""The results page's section on Theorem 1 in flight against the certified noisy sampled bound
(``python -m runtime.tools.results --section theorem1-bound``): a held-out ``realism`` campaign of the
NESO controller flown with ``theorem1_bound=True`` (:mod:`runtime.campaign.theorem1_bound`), per NESO
group the certificate of the sampled observer that flew and the share of runs inside it, beside the
share of channels (and of runs) within Theorem 1's r0 at their own ḋ peak."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

#: The held-out root seed of this section's campaign (no other section of the page flies it).
HELD_OUT_SEED = 20262146
#: Its runs: the page's, and ``--quick``'s.
RUNS, QUICK_RUNS = 1000, 50
#: Local worker processes of its campaign.
WORKERS = 2


def _f(v: Any, fmt: str = ".4g") -> str:
    return "null" if v is None else format(v, fmt)


def _pct(v: float | None) -> str:
    return "null" if v is None else f"{v * 100:.1f} %"


def _in_noise(v: float, unit: str, noise: float) -> str:
    """A measured error in its unit and, where there is a measurement error bound n̄, in n̄."""
    return f"{v:.3g} {unit}" + (f" ({v / noise:.2f} n̄)" if noise else "")


def section(quick: bool = False) -> list[str]:
    """The section's lines (``quick``: :data:`QUICK_RUNS` runs; the certificate costs the same)."""
    import dataclasses

    import runtime
    from runtime.campaign import runner

    runs = QUICK_RUNS if quick else RUNS
    spec = dataclasses.replace(runner.load("realism"), controllers=("neso",))
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        c = runtime.run_campaign(spec, runs=runs, seed=HELD_OUT_SEED, workers=WORKERS, out=Path(tmp) / "c",
                                 theorem1_bound=True)
    wall = time.perf_counter() - t0
    th = c.summary["controllers"]["neso"]["theorem1_in_flight"]
    units = {"d1": ("rad", "rad/s²"), "d2": ("rad/s", "rad/s³")}
    lines = ["## Theorem 1 in flight against the certified noisy sampled bound (`campaign --theorem1-bound`)", "",
             f"`realism`, NESO, {runs} runs on the held-out root seed {HELD_OUT_SEED}. Per NESO group the certificate "
             "of the observer that flew (`runtime.stability.bounds.noisy_sampled_bound`: the generated sampled "
             "observer at its period and RK4 sub-steps, the rate bound dv for which the flown exponent a is "
             "optimal, and the measurement error |n| ≤ n̄ = 3σ + |bias| of the spec's sensors), and the runs "
             "judged against it: inside when every channel's measured |z1 − y| after 5 s stayed within X1 + n̄, "
             "meeting the hypotheses when every channel's ḋ peak stayed within dv. Beside it, Theorem 1's r0 at "
             "each channel's own ḋ peak, as the campaign's columns judge it.", "",
             "| group | verdict | dv | n̄ | n̄ / r0 at dv | X1 | X1 + n̄ | certificate time | runs inside X1 + n̄ | "
             "runs meeting the hypotheses | inside among those | channels inside | channels within r0 | "
             "runs within r0 |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    notes: list[str] = []
    measured: list[str] = []
    for d, t in th.items():
        b = t["noisy_sampled_bound"]
        r0_dv = _r0_at_dv(spec, d)
        u, ru = units[d]
        lines.append(f"| {d} | {b['verdict']} | {_f(b['dv'])} {ru} | {_f(b['noise'])} {u} | "
                     f"{_f(None if r0_dv is None else b['noise'] / r0_dv, '.3g')} | {_f(b['x1_bound'])} | "
                     f"{_f(b['measured_x1_bound'])} | {_f(b['wall_seconds'], '.0f')} s | "
                     f"{_pct(b['fraction_inside'])} | "
                     f"{_pct(b['fraction_hypotheses_met'])} | {_pct(b['fraction_inside_given_hypotheses'])} | "
                     f"{_pct(b['channels_inside'])} | {_pct(t['channels_within_radius'])} | "
                     f"{_pct(b['fraction_runs_within_r0'])} |")
        kept = c.table[c.table["diverged"] == False]  # noqa: E712 (a column compared element by element)
        peaks = kept[[f"obs_error_peak_{d}_{ax}" for ax in "xyz"]].max(axis=1).dropna()
        q50, q95, top = (float(v) for v in (peaks.median(), peaks.quantile(0.95), peaks.max()))
        n_bar = b["noise"]
        measured.append(f"{d} median {_in_noise(q50, u, n_bar)}, 95th percentile {_in_noise(q95, u, n_bar)}, "
                        f"largest {_in_noise(top, u, n_bar)}")
        if b["verdict"] != "holds":
            notes.append(f"- Group {d}'s certificate is \"{b['verdict']}\" ({b['detail']}): no share of runs inside "
                         "the noisy sampled bound is reported, only the share within r0. The aim, the share inside the "
                         "certified bound beside the share within r0, is not met for this group here; the noisy proof "
                         "does not conclude within its box budget at this n̄.")
        elif b["outside_given_hypotheses"]:
            notes.append(f"- Group {d}: runs outside the bound though they met its hypotheses: "
                         + ", ".join(str(r) for r in b["outside_given_hypotheses"]) + ".")
    lines += ["", *(notes + [""] if notes else []),
              "The share of runs whose ḋ stayed within dv (the hypothesis alone, whatever the verdict): "
              + "; ".join(f"{d} {_pct(t['fraction_inside_design_dv'])}" for d, t in th.items())
              + f". Over the {len(kept)} runs that did not depart, the largest measured |z1 − y| of the three "
              "channels after 5 s: " + "; ".join(measured)
              + f". Wall time (campaign, certificate and report): {wall:.0f} s on {WORKERS} workers.", ""]
    return lines


def _r0_at_dv(spec: Any, d: str) -> float | None:
    """Theorem 1's r0 (eq. 26) of group ``d`` of ``spec``'s NESO at its design dv (the scale n̄ is compared to)."""
    import math

    from runtime.campaign import runner
    from runtime.stability import in_flight

    g = [dd for _, dd in in_flight.GROUPS].index(d)
    b1, b2, a, dl = in_flight.group_parameters(runner.nominal_scenario(spec, "neso").params)[g]
    r = in_flight.radius(b1, b2, a, dl, in_flight.design_dv(b1, b2, a, dl))
    return r if math.isfinite(r) and r > 0 else None
