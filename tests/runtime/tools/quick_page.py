"""The quick results page, checked in parts (``test_results_page_*.py``, one part per file so that
``make test-slow``'s workers, which take a file each, fly the parts at once): each part writes the page
with its sections only, from real runs, and finds every heading of them."""

from __future__ import annotations

from pathlib import Path

import pytest

from runtime.tools import results

#: Each section (:func:`runtime.tools.results.sections`) and the headings its quick lines hold.
HEADINGS = {
    "compare": ("## The paper's Section 4 beside this reproduction",), "lag": ("## The actuator lag",),
    "realisation": ("## The discrete realisations against the continuous-time reference",),
    "predictor": ("## The predictor realisation against the delay-free one (CasADi's VM)",),
    "window-h0": ("## The command filter's h0 and the window length N",),
    "substeps": ("## Plant RK4 steps per period",),
    "campaign": ("## Campaigns", "### Why NESO fails on `standard`", "### Theorem 1 in flight (`standard`, NESO)"),
    "composed-base": ("### A user's base scenario composed with the dispersions",),
    "rate-sweep": ("## Rate sweep",), "clearance": ("## Clearance", "### Tuning of N, h0 and r_β on `standard`"),
    "cleared": ("## The cleared configuration",),
    "wide": ("## The wide box (`wide`) and the rudder-governed configuration",),
    "rare-event": ("## Rare events",), "sensitivity": ("## Which uncertainty matters",),
    "clearance-region": ("## Where the cleared region ends",),
    "theorem1-invariant": ("## Theorem 1's bounds that hold",),
    "theorem1-bound": ("## Theorem 1 in flight against the certified noisy sampled bound",),
    "jsbsim": ("## The plant against JSBSim",),
}
#: The parts, about a third of the page's time each on 2 cores; processor in the loop and the benchmarks
#: have their own tests and take minutes: in no part.
PARTS = {
    "a": ("compare", "lag", "realisation", "predictor", "window-h0", "substeps", "campaign", "composed-base",
          "rate-sweep", "clearance", "clearance-region", "jsbsim"),
    "b": ("cleared", "wide", "sensitivity"),
    "c": ("rare-event", "theorem1-bound", "theorem1-invariant"),
}
LEFT_OUT = ("pil", "bench")


def check_part(part: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Write the quick page with the sections of ``part`` and check each one's headings."""
    from runtime.stability import bounds
    from runtime.tools import wide_box

    monkeypatch.setattr(wide_box, "pil_cost", lambda names: None)
    monkeypatch.setattr(wide_box, "FIGURE", tmp_path / "docs" / "images" / "wide_tradeoff.png")
    # the noisy certificate takes about 100 s of its own: a verdict "unknown" in its place here (the real one
    # flies in tests/runtime/campaign/test_theorem1_bound.py and on the page)
    monkeypatch.setattr(bounds, "noisy_sampled_bound", lambda *a: {"verdict": "unknown", "detail": "left out here",
                                                                  "x1_bound": None, "seconds": 0.0})
    every = results.sections
    monkeypatch.setattr(results, "sections", lambda quick=False: {k: f for k, f in every(quick).items()
                                                                  if k in PARTS[part]})
    page = results.write(tmp_path / "docs" / "results.md", quick=True).read_text()
    for name in PARTS[part]:
        for heading in HEADINGS[name]:
            assert heading in page, (name, heading)
    assert "(quick: smaller campaigns and searches)" in page
    assert " nan" not in page.lower() and "inf " not in page  # undefined values are null, −∞ a departure
    assert (tmp_path / "docs" / "images" / "nominal.png").stat().st_size > 10_000
