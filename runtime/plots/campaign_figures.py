"""A campaign's figures: metric histograms per controller, pass/fail against the strongest drivers and the
signals' percentile envelopes over time
(``spec`` is a :class:`runtime.campaign.spec.CampaignSpec`; plots sit below the campaign layer).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pyarrow as pa

METRICS = (("steady_state_error_deg_alpha", "steady-state error alpha [deg]"),
           ("steady_state_error_deg_gammaV", "steady-state error gammaV [deg]"),
           ("sideslip_peak_deg", "sideslip peak [deg]"), ("saturated_fraction_y", "rudder saturated fraction"))


def _save(fig: Any, path: Path, dpi: int) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def histograms(table: pa.Table, spec: Any, out: Path) -> list[Path]:
    """One figure: a histogram per metric, one colour per controller."""
    cols = table.to_pydict()
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    for ax, (key, label) in zip(axes.ravel(), METRICS):
        for ctrl in spec.controllers:
            v = np.asarray([x for c, x in zip(cols["controller"], cols.get(key, [])) if c == ctrl], dtype=float)
            v = v[np.isfinite(v)]
            if v.size:
                ax.hist(v, bins=30, alpha=0.6, label=ctrl)
        ax.set_xlabel(label)
        ax.set_ylabel("runs")
        ax.legend()
    return [_save(fig, out / "campaign_histograms.png", 90)]


def pass_fail_scatter(table: pa.Table, spec: Any, summary: dict[str, Any], out: Path) -> list[Path]:
    """Per controller with failures: pass/fail over its two strongest failure drivers."""
    cols = table.to_pydict()
    paths = []
    for ctrl, rep in summary["controllers"].items():
        if len(rep["drivers"]) < 2:
            continue
        kx, ky = rep["drivers"][0]["quantity"], rep["drivers"][1]["quantity"]
        sel = np.asarray(cols["controller"]) == ctrl
        x, y = np.asarray(cols[kx], dtype=float)[sel], np.asarray(cols[ky], dtype=float)[sel]
        ok = np.asarray(cols["passed"], dtype=bool)[sel]
        fig, ax = plt.subplots(figsize=(6, 5))
        ax.scatter(x[ok], y[ok], s=8, c="tab:green", label="pass")
        ax.scatter(x[~ok], y[~ok], s=12, c="tab:red", marker="x", label="fail")
        ax.set_xlabel(kx)
        ax.set_ylabel(ky)
        ax.set_title(f"{spec.name}: {ctrl}")
        ax.legend()
        paths.append(_save(fig, out / f"campaign_pass_fail_{ctrl}.png", 90))
    return paths


def envelope_figures(env: dict[str, dict[str, Any]], dt: float, name: str, out: Path) -> list[Path]:
    """Per controller: each signal's envelope over the runs (5/50/95 % and the extremes) against time."""
    paths = []
    for ctrl, sig in env.items():
        keys = list(sig)
        fig, axes = plt.subplots(len(keys), 1, figsize=(9, 2.0 * len(keys)), sharex=True)
        for ax, k in zip(np.atleast_1d(axes), keys):
            e = np.asarray(sig[k])
            t = np.arange(e.shape[1]) * dt
            ax.fill_between(t, e[0], e[4], color="tab:blue", alpha=0.15, label="min-max")
            ax.fill_between(t, e[1], e[3], color="tab:blue", alpha=0.35, label="5-95 %")
            ax.plot(t, e[2], color="tab:blue", lw=1.0, label="median")
            ax.set_ylabel(k.replace("_deg", " [deg]").replace("_", " "), fontsize=8)
        np.atleast_1d(axes)[0].legend(fontsize=7, loc="upper right")
        np.atleast_1d(axes)[-1].set_xlabel("t [s]")
        fig.suptitle(f"{name}: {ctrl}, envelopes over the runs")
        paths.append(_save(fig, out / f"campaign_envelopes_{ctrl}.png", 80))
    return paths


def rate_sweep_figure(result: dict[str, Any], path: Path) -> Path:
    """Success rate (with its 90 % interval) against the ramp duration, one line per controller."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for ctrl in sorted({r["controller"] for r in result["rows"]}):
        rows = sorted((r for r in result["rows"] if r["controller"] == ctrl), key=lambda r: r["duration_s"])
        d = np.array([r["duration_s"] for r in rows])
        rate = np.array([r["rate"] for r in rows]) * 100
        lo = np.array([r["clopper_pearson_90"][0] for r in rows]) * 100
        hi = np.array([r["clopper_pearson_90"][1] for r in rows]) * 100
        ax.errorbar(d, rate, yerr=[rate - lo, hi - rate], marker="o", capsize=3, label=ctrl)
    ax.set_xscale("log")
    ax.invert_xaxis()  # faster change to the right
    ax.set_xlabel("ramp duration [s] (faster change to the right)")
    ax.set_ylabel("runs passed [%]")
    ax.set_title("success rate against the rate of parameter change")
    ax.legend()
    return _save(fig, path, 90)
