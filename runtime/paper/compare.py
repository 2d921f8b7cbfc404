"""The comparison report (``python -m runtime compare``): the paper's three cases beside ours."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from runtime import atomic_files, strict_json
from runtime.paper.reference import PAPER, SCENARIOS, STEADY_STATE_BOUND_DEG
from runtime.plots.closed_loop_figures import baseline_figures, low_fast_figures
from runtime.run_files import run_scenario

#: The one caveat shared by every row, stated once at the top of the report.
PLANT_CAVEAT = (
    "Plant caveat: the paper flies the unpublished model of its reference [6]; these runs fly the documented "
    "public substitute B1 (CAV-H forces, scaled winged-cone moments, control effectiveness x2; see docs/plant.md), "
    "so no number below is expected to equal the paper's. Same controller structure, the paper's stated gains, "
    "filters, observer parameters, thresholds and disturbances; the choices the paper leaves open are parameters: "
    "the command filter's h0, r_beta, the window length N. The controller runs at the paper's T = 0.02 s in "
    "a discrete realisation that adds no period of delay (docs/controller.md): within 0.001 deg of the "
    "continuous-time setting in attitude on the nominal case."
)
#: Per metric, the one reason that applies when ours differs from the paper's by more than a quarter.
REASONS = {
    "alpha_rise_time_s": ("the alpha reference is Han's discrete tracking differentiator with r_alpha = 20 deg/s^2 "
                          "and h0 = cmd_h0 (not given by the paper), and alpha follows it from 16 deg below B1's "
                          "balance angle"),
    "alpha_settling_time_s": ("the run starts at alpha = 0, 16 deg below B1's balance angle, where a large nose-up "
                              "moment acts while the sliding window still keeps the NESO estimates out (the first "
                              "N samples), so alpha settles only after the observers are trusted"),
    "alpha_overshoot_deg": ("the nose-up moment of B1 at alpha far below its balance angle (16 deg) is "
                            "uncompensated during the window's first N samples and carries alpha past 15 deg"),
    "bank_rise_time_s": ("the bank follows Han's differentiator with r_gammaV = 5 deg/s^2, whose bang-bang "
                         "reference crosses 10 % and 90 % of the 120 deg reversal 5.4 s apart"),
    "bank_settling_time_s": ("the reversal is paced by r_gammaV = 5 deg/s^2 and the roll-rate limit SM = 0.3 rad/s, "
                             "so the bank reaches its 2 % band only after the reference does"),
    "bank_overshoot_deg": ("the bank follows Han's differentiator with h0 = cmd_h0, which the paper does not give, "
                           "on B1's roll inertia and authority"),
    "sideslip_peak_deg": ("B1 is directionally unstable at Mach 15 (m_y^beta > 0) and its rudder works near its "
                          "limit during the reversal; the peak depends on the window length N, open in the paper"),
    "max_body_rate_rad_s": ("the body-rate peaks are bounded by the pseudo-control filter's amplitude limits "
                            "SM = 0.3/0.1/0.5 rad/s, which the paper gives; the pitch peak is the alpha transient "
                            "from 16 deg below B1's balance angle"),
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


#: The three runs' metrics beside the report.
METRICS_FILE = "metrics.json"


def compare(out: Path) -> Path:
    """Fly the three scenarios into ``out/<name>/``; write ``out/report.md`` with Figs. 20-26 and
    ``out/metrics.json`` with the three runs' metrics."""
    out.mkdir(parents=True, exist_ok=True)
    runs = {name: run_scenario(name, out / name) for name in SCENARIOS}
    baseline_figures(runs["backstepping"]["result"], out)
    low_fast_figures(runs["low-fast"]["result"], out)
    nom, base, low = (runs[k]["metrics"] for k in ("nominal", "backstepping", "low-fast"))
    lines = [
        "# The paper's Section 4 beside this reproduction", "",
        PLANT_CAVEAT, "",
        "## Nominal case (50 km, 5000 m/s)", "",
        "| metric | paper | ours | note |", "|---|---|---|---|",
    ]
    for key, paper in PAPER.items():
        ours = nom[key]
        note = f"differs by more than 25 %: {REASONS[key]}" if _differs(ours, paper) else "within 25 % of the paper"
        lines.append(f"| {key} | {_fmt(paper)} | {_fmt(ours)} | {note} |")
    sse = max(nom["steady_state_error_deg"])
    lines += [
        f"| steady_state_error_deg (max of 3) | < {STEADY_STATE_BOUND_DEG} | {_fmt(sse)} | "
        f"{'meets the paper' if sse < STEADY_STATE_BOUND_DEG else 'does not meet the paper'} |",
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
        f"Every metric of the three runs: `{METRICS_FILE}` (and each run's `metrics.json`).", "",
    ]
    strict_json.write(out / METRICS_FILE, {"nominal": nom, "backstepping": base, "low-fast": low})
    path = out / "report.md"
    atomic_files.write_text(path, "\n".join(lines))
    return path
