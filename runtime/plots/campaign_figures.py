"""A campaign's figures: metric histograms per controller and pass/fail against the strongest drivers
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
    fig.tight_layout()
    path = out / "campaign_histograms.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return [path]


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
        fig.tight_layout()
        path = out / f"campaign_pass_fail_{ctrl}.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        paths.append(path)
    return paths
