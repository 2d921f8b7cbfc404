"""The results page's readings of campaign tables and runs (runtime/tools/results.py)."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pandas as pd
import pytest

from model.layout import IDX
from runtime.tools import results


def _rows(runs: list[tuple[str, bool, bool, bool, bool, float | None]]) -> dict[str, list[Any]]:
    """A campaign table by column: (controller, passed, inside d1, inside d2, steady passed, its β error)."""
    cols: dict[str, list[Any]] = {k: [] for k in ("controller", "passed", "inside_design_d1", "inside_design_d2",
                                                  "pass_no_departure", "pass_steady_state_error_deg",
                                                  "steady_state_error_deg_gammaV", "steady_state_error_deg_beta",
                                                  "steady_state_error_deg_alpha")}
    for ctrl, passed, d1, d2, steady, err in runs:
        for k, v in (("controller", ctrl), ("passed", passed), ("inside_design_d1", d1), ("inside_design_d2", d2),
                     ("pass_no_departure", passed or not steady), ("pass_steady_state_error_deg", steady),
                     ("steady_state_error_deg_gammaV", 0.01), ("steady_state_error_deg_beta", err),
                     ("steady_state_error_deg_alpha", 0.02)):
            cols[k].append(v)
    return cols


def test_only_neso_failures_inside_dv_in_both_groups_are_read() -> None:
    rows = _rows([("neso", True, True, True, True, 0.01),  # passed: not a failure
                  ("neso", False, True, True, False, 0.07),  # inside both, failed the steady state
                  ("neso", False, True, True, False, 0.06),
                  ("neso", False, True, False, True, math.nan),  # outside d2: departed
                  ("backstepping", False, True, True, False, 0.5)])  # another controller
    assert results.inside_dv_failures(rows) == ("2 of NESO's 3 failures stayed inside dv in both groups; the "
                                                "criteria they failed: steady_state_error_deg 2; their largest "
                                                "steady-state errors 0.060-0.070 deg")


def test_an_undefined_error_or_no_failure_inside_gives_no_range() -> None:
    rows = _rows([("neso", False, True, True, True, None), ("neso", False, False, True, True, None)])
    assert results.inside_dv_failures(rows) == ("1 of NESO's 2 failures stayed inside dv in both groups; the "
                                                "criteria they failed: no_departure 1")
    rows = _rows([("neso", False, True, True, True, math.nan), ("neso", False, False, True, True, math.nan)])
    assert results.inside_dv_failures(rows) == ("1 of NESO's 2 failures stayed inside dv in both groups; the "
                                                "criteria they failed: no_departure 1")
    none = _rows([("neso", False, False, False, True, math.nan)])
    assert results.inside_dv_failures(none).startswith("0 of NESO's 1 failures stayed inside dv in both groups; "
                                                       "the criteria they failed: -")


def test_the_first_times_are_each_event_s_first_sample_and_nan_for_never() -> None:
    n, period = 10, 0.5
    cmd, x = np.zeros((n, 3)), np.zeros((n, 12))
    cmd[4:, 1] = -0.35  # the rudder's command at its limit from sample 4 on (|δ| >= the limit counts)
    cmd[7, 2] = 0.36  # the elevator's beyond it at sample 7 only
    x[6:, IDX["beta"]] = math.radians(5.0) * np.array([1.0, 1.0001, 1.0, 1.2])  # beyond 5 deg first at sample 7
    run = SimpleNamespace(t=np.arange(n) * period, x=x, telemetry={"delta_cmd": cmd})
    got = results.first_times(run, [0.35, 0.35, 0.35], 5.0)
    assert got["rudder"] == 2.0 and got["elevator"] == 3.5 and got["sideslip"] == 3.5
    assert math.isnan(got["aileron"])


def test_the_true_error_line_counts_the_neso_runs_beyond_standard_s_limit() -> None:
    table = pd.DataFrame({"controller": ["neso"] * 4 + ["backstepping"],
                          "steady_state_error_deg_gammaV": [0.01, 0.06, math.nan, 0.02, 0.9],
                          "steady_state_error_deg_beta": [0.01, 0.01, math.nan, 0.051, 0.9],
                          "steady_state_error_deg_alpha": [0.04, 0.01, math.nan, 0.01, 0.9]})
    assert results.true_error_line(table).startswith("`realism`, NESO: 2 of the 3 runs with a steady state have a "
                                                     "true attitude steady-state error beyond 0.05 deg")


def _channel(name: str, up: float, down: float | None, pm: float, disk: float, inside: bool = False) -> dict[str, Any]:
    return {"channel": name, "gain_margin_up_dB": up, "gain_margin_down_dB": down, "phase_margin_deg": pm,
            "disk_margin": disk, "disk_gain_margin_dB": 10.0 * disk, "disk_phase_margin_deg": 50.0 * disk,
            "enters_exclusion_region": inside}


def test_the_grid_margins_read_only_settled_points_and_name_the_weakest_channel() -> None:
    points = [{"point": "A", "settled": True, "stable": True, "spectral_radius": 0.98,
               "channels": [_channel("x", 18.4, None, 69.0, 1.2), _channel("y", 18.5, -12.0, 70.0, 1.1)]},
              {"point": "B", "settled": True, "stable": True, "spectral_radius": 0.99,
               "channels": [_channel("x", 18.45, None, 69.5, 1.2), _channel("y", 18.5, -5.0, 69.9, 0.6, True)]},
              {"point": "C", "settled": False, "stable": False, "spectral_radius": 1.2,  # not settled: not ranged
               "channels": [_channel("y", 1.0, -0.1, 5.0, 0.1, True)]},
              {"point": "D", "settled": False, "stable": True, "spectral_radius": 0.9, "channels": [
                  _channel("x", 18.4, None, 69.0, 1.2)]},
              {"point": "E", "channels": []}]  # no trim
    (line,) = results.grid_margins_lines(points)
    assert line.startswith("Over the envelope's grid: 4 of 5 points trimmed, 2 of them settle within 10 s of holding "
                           "the trim, 2 of those stable (spectral radius 0.980 to 0.990).")
    assert "gain margin up +18.40 to +18.50 dB, phase margin 69.0 to 70.0 deg, disk margin 0.600 to 1.200." in line
    assert "The closest gain margin down: -5.00 dB (y at B)." in line
    assert "The smallest disk margin: 0.600 (6.0 dB, 30.0 deg; y at B)." in line
    assert "Loci entering the exclusion region: y at B." in line
    assert line.endswith("The 2 trimmed points that do not settle (C; D) are flagged `settled: false`; 1 of them "
                         "have a spectral radius ≥ 1.")


def test_a_range_is_one_value_where_the_bounds_agree_and_a_dash_for_none() -> None:
    assert results._range([0.9811, 0.9809], ".3f") == "0.981"
    assert results._range([2.0, 1.0, 3.0], ".1f") == "1.0 to 3.0"
    assert results._range([], ".1f") == "-"


def test_theorem1_in_flight_counts_the_runs_inside_both_dv_s_and_outside() -> None:
    group = {"fraction_inside_design_dv": 0.5, "design_dv": 0.0871, "channels_within_radius": None,
             "certificate_ratio_max": None}
    neso = {"theorem1_in_flight": {"d1": group, "d2": dict(group, channels_within_radius=1.0,
                                                             certificate_ratio_max=0.874)}}
    table = pd.DataFrame({"controller": ["neso"] * 4 + ["backstepping"], "passed": [True, False, True, False, True],
                          "inside_design_d1": [True, True, True, False, True],
                          "inside_design_d2": [True, True, False, False, True]})
    (_, _, line, _) = results.theorem1_lines(neso, table)
    assert "group 1: 50.0 % of the runs kept ḋ1 within the design's dv (0.0871 rad/s²), and null % of the channels" \
        in line
    assert "(largest ratio 0.874)" in line
    assert line.endswith("Of the 2 runs inside both design dv's, 1 passed; of the 2 outside, 1 did.")


def test_the_inside_dv_counts_are_neso_s_failed_and_all_inside_both() -> None:
    rows = _rows([("neso", True, True, True, True, 0.01), ("neso", False, True, True, False, 0.07),
                  ("neso", False, True, False, True, None), ("backstepping", False, True, True, False, 0.5)])
    assert results.inside_dv_counts(rows) == (1, 2)


def test_a_departure_is_said_by_where_it_departed_and_another_stop_by_its_first_reason() -> None:
    both = ("diverged: attitude more than 90 deg from its reference from t = 9.52 s; the plant left its model "
            "in the period from t = 19.30 s: |beta| < 90 deg (sideslip) does not hold")
    assert results.departure(both) == "departs at t = 9.52 s"
    left = "diverged: the plant left its model in the period from t = 3.00 s: V > 0 does not hold"
    assert results.departure(left) == left


def test_the_aims_table_has_a_row_per_figure_and_a_verdict_other_than_met_in_bold() -> None:
    from runtime.tools.bench import Aim

    rows = results.aims_table([Aim("flight", 1.32, "1.32 x", "<=", 1.2, "1.2 x"),
                               Aim("period", 16600.0, "16,600", "<=", 17000.0, "17,000")])
    body = [r for r in rows if r.startswith("| ") and not r.startswith("| figure")]
    assert body == ["| flight | 1.32 x | aim <= 1.2 x | **missed** |", "| period | 16,600 | aim <= 17,000 | met |"]
    assert "|---|---|---|---|" in rows and rows[-1] == ""


def test_the_quick_page_s_parts_hold_every_section_once() -> None:
    from tests.runtime.tools.quick_page import HEADINGS, LEFT_OUT, PARTS

    named = [n for part in PARTS.values() for n in part]
    assert len(named) == len(set(named))  # each section in one part
    assert set(named) | set(LEFT_OUT) == set(results.sections(True)) and not set(named) & set(LEFT_OUT)
    assert set(HEADINGS) == set(named)


def test_a_section_is_rewritten_alone_and_the_rest_of_the_page_kept(tmp_path: Path,
                                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    from runtime.tools import results

    page = tmp_path / "results.md"
    page.write_text("# Results\n\nintro\n\n## A\n\nold a\n\n## Benchmarks (`make bench`)\n\nold bench\n\n## C\n\nc\n")
    monkeypatch.setattr(results, "sections", lambda quick=False: {"bench": lambda: ["## Benchmarks (`make bench`)",
                                                                                  "", "new bench"]})
    results.rewrite(page, ["bench"])
    text = page.read_text()
    assert "old bench" not in text and "new bench" in text and "Rewritten alone on " in text
    assert text.startswith("# Results\n\nintro\n\n## A\n\nold a\n\n## Benchmarks") and text.endswith("## C\n\nc\n")
    with pytest.raises(SystemExit, match="--section must be among"):
        results.rewrite(page, ["nope"])
