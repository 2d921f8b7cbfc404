"""``python -m runtime compare``: the three scenarios and a report beside the paper's numbers."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from runtime.cli import PAPER, run_scenario
from runtime.closed_loop_plots import baseline_figures, low_fast_figures

#: Why a number may differ from the paper's (the report cites these where ours differ by > 25 %).
REASONS = {
    "plant": "the plant is the public substitute B1 (hgv_model.md), not the paper's unpublished vehicle of [6]",
    "alpha0": ("the run starts at alpha = 0, 16 deg below B1's balance angle alpha_b: a large nose-up "
               "moment acts while the window still holds the NESO out (its first N samples), hence the "
               "alpha overshoot and the longer settling"),
    "rates": ("the body-rate peaks are set by the pseudo-control filter's amplitude limits SM = 0.3/0.1/0.5 "
              "rad/s, which the paper gives and this run honours"),
    "td": ("the command filter is Han's discrete tracking differentiator with filter factor h0 = cmd_h0 "
           "(a parameter; the paper does not give it) and the paper's r_gammaV = 5 deg/s^2: the 120 deg "
           "reversal takes at least 2*sqrt(120/5) = 9.8 s in the reference, and the roll-rate limit "
           "0.3 rad/s slows the vehicle below it"),
    "window": ("the sliding-window length N is open in the paper; the default N = 30 was chosen because on "
               "B1 at 50 km N <= 25 lets the gain switching depart in sideslip during the reversal"),
}
NOTES = {
    "alpha_rise_time_s": ["plant", "alpha0", "td"],
    "alpha_settling_time_s": ["plant", "alpha0"],
    "alpha_overshoot_deg": ["plant", "alpha0"],
    "bank_rise_time_s": ["plant", "td", "rates"],
    "bank_settling_time_s": ["plant", "td", "rates"],
    "bank_overshoot_deg": ["plant", "td"],
    "sideslip_peak_deg": ["plant", "rates", "window"],
    "max_body_rate_rad_s": ["rates", "plant"],
}


def _fmt(v: Any) -> str:
    if isinstance(v, list):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    if isinstance(v, float):
        return "n/a" if math.isnan(v) else f"{v:.4g}"
    return str(v)


def _differs(ours: Any, paper: Any) -> bool:
    if isinstance(paper, list):
        return any(_differs(o, p) for o, p in zip(ours, paper))
    if not isinstance(ours, float) or math.isnan(ours):
        return True
    return abs(ours - paper) > 0.25 * abs(paper)


def compare(out: Path) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    runs = {name: run_scenario(name, out / name) for name in ("nominal", "backstepping", "low-fast")}
    baseline_figures(runs["backstepping"]["result"], out)
    low_fast_figures(runs["low-fast"]["result"], out)
    nom, base, low = (runs[k]["metrics"] for k in ("nominal", "backstepping", "low-fast"))
    lines = [
        "# The paper's Section 4 beside this reproduction", "",
        "Plant caveat: the paper flies the unpublished model of its reference [6]; these runs fly the "
        "documented public substitute B1 (CAV-H forces, scaled winged-cone moments, control effectiveness x2; "
        "see README and shared/design/hgv_model.md). Same controller structure, the paper's stated gains, "
        "filters, observer parameters, thresholds and disturbances; the choices the paper leaves open are "
        "parameters: the command filter's h0, r_beta, the window length N.", "",
        "## Nominal case (50 km, 5000 m/s)", "",
        "| metric | paper | ours | note |", "|---|---|---|---|",
    ]
    for key, paper in PAPER.items():
        ours = nom[key]
        note = ""
        if _differs(ours, paper):
            note = "differs by more than 25 %: " + "; ".join(REASONS[r] for r in NOTES[key])
        lines.append(f"| {key} | {_fmt(paper)} | {_fmt(ours)} | {note} |")
    sse = max(nom["steady_state_error_deg"])
    lines += [
        f"| steady_state_error_deg (max of 3) | < 0.05 | {_fmt(sse)} | "
        f"{'meets the paper' if sse < 0.05 else 'does not meet the paper'} |",
        f"| max_deflection_deg | within limits, rudder briefly saturating | {_fmt(nom['max_deflection_deg'])} "
        f"(saturated fraction {_fmt(nom['saturated_fraction'])}) | |",
        f"| diverged | no | {nom['diverged']} | |", "",
        "## Baseline: plain backstepping without NESO (paper Figs. 20-22)", "",
        f"Paper: the tracking oscillates and diverges. Ours: {base['status']}; steady-state error "
        f"{_fmt(base['steady_state_error_deg'])} deg, diverged = {base['diverged']}.", "",
        "## Second flight condition: 35 km, 2600 m/s (paper Figs. 23-26)", "",
        f"Paper: stable and accurate tracking with the same controller. Ours: {low['status']}; steady-state error "
        f"{_fmt(low['steady_state_error_deg'])} deg; sideslip peak {_fmt(low['sideslip_peak_deg'])} deg; "
        f"alpha rise/settling/overshoot {_fmt(low['alpha_rise_time_s'])} s / {_fmt(low['alpha_settling_time_s'])} s / "
        f"{_fmt(low['alpha_overshoot_deg'])} deg.", "",
        "Figures: nominal/fig05..fig19, backstepping/fig20..22 (and here fig20..22), fig23..26 here.", "",
        "Metrics (JSON): " + json.dumps({"nominal": nom, "backstepping": base, "low-fast": low}), "",
    ]
    path = out / "report.md"
    path.write_text("\n".join(lines))
    return path
