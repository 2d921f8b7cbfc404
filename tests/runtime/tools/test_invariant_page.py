"""The results page's Theorem 1 bounds section: the sweep over n̄ rendered from the certificates."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import pytest

from runtime.tools import invariant_page as ip


def test_the_sweep_says_each_bound_over_r0_and_n_bar_and_a_wider_set_s_level(monkeypatch: pytest.MonkeyPatch) -> None:
    from runtime.stability import bounds

    def entry(verdict: str, x1: float | None, factor: float = 1.5) -> dict[str, Any]:
        return {"verdict": verdict, "x1_bound": x1, "extra": {"level_factor": factor}}

    asked: list[list[float]] = []

    def sweep(*a: Any) -> list[dict[str, Any]]:
        asked.append(a[-1])
        return [{"noise": 0.0, "continuous": entry("holds", 2e-4), "sampled": entry("holds", 3e-4)},
                {"noise": 1e-3, "continuous": entry("holds", 4e-3), "sampled": entry("holds", 8e-3, 8.0)},
                {"noise": 2e-3, "continuous": entry("holds", 8e-3), "sampled": entry("unknown", None, 2.0)}]

    monkeypatch.setattr(bounds, "noise_sweep", sweep)
    monkeypatch.setattr(ip, "SWEEP", (0.0, 0.5, 1.0))
    spec = SimpleNamespace(substeps=1, noise=2e-3)
    group = {"name": "g", "beta1": 30.0, "beta2": 50.0, "a": 0.75, "delta": 1.5e-4, "dv": 0.087, "r0": 1e-4}
    lines = ip.sweep_lines([spec], [group])
    assert asked == [[0.0, 1e-3, 2e-3]]  # the multiples of the spec's n̄
    rows = [ln for ln in lines if ln.startswith("| g |")]
    assert rows[0] == "| g | 0 | 0 | 0.0002 | 2 | - | 0.0003 | 3 | - |"
    assert rows[1] == "| g | 0.5 | 0.001 | 0.004 | 40 | 4 | 0.008 (8x) | 80 | 8 |"
    assert rows[2] == "| g | 1 | 0.002 | 0.008 | 80 | 4 | unknown | - | - |"
