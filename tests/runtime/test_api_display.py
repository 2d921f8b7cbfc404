"""Every result the API returns shows itself and plots itself: a one-line ``repr``, a notebook table
(``_repr_html_``) and ``plot()`` returning a figure whose panels name their quantities with units
and give every line a legend entry (the figure test's rules, :func:`tests.runtime.plots.test_figures._check`)."""

from __future__ import annotations

import html
import inspect
import io
import typing
from collections.abc import Callable
from typing import Any

import pytest
from matplotlib.figure import Figure

import runtime
from runtime import api
from runtime.errors import InputError
from tests.runtime.plots.test_figures import _check, _record

SHORT = {"duration_s": 2.0}

#: A cheap call of every API function that returns a result, by the result's type.
BUILDERS: dict[str, Callable[[], Any]] = {
    "Flight": lambda: runtime.fly("nominal", overrides=SHORT),
    "CampaignResult": lambda: runtime.run_campaign("standard", runs=2, workers=1, overrides=SHORT),
    "RateSweep": lambda: runtime.rate_sweep("standard", {"moment_scale": 0.8}, durations=[1.0], start=0.5, runs=2,
                                            workers=1, overrides=SHORT),
    "WorstCase": lambda: runtime.worst_case("standard", budget=10, workers=1, overrides=SHORT),
    "RareEvent": lambda: runtime.rare_event("standard", per_level=100, repeats=1, workers=1, overrides=SHORT),
    "Envelope": lambda: runtime.envelope(altitude="50000:50000:1", speed="4000:5000:2", workers=1, overrides=SHORT),
    "Margins": lambda: runtime.margins(altitude="50000:50000:1", speed="5000:5000:1"),
    "Variants": lambda: runtime.variants(["nominal", "cleared"], runs=2, workers=1, overrides=SHORT),
    "Tuning": lambda: runtime.tune("standard", candidates=2, runs=2, workers=1, overrides=SHORT),
    "OpenLoop": lambda: runtime.plant(duration=1.0),
    "Atmosphere": lambda: runtime.atmosphere(40000.0),
    "Trim": lambda: runtime.trim(50000.0, 5000.0),
    "Design": lambda: runtime.design_neso(30.0, 50.0, dv=0.0871),
    "Verification": lambda: runtime.verify(beta1=30.0, beta2=50.0, a=0.75, delta=1.5e-4, simulate=False),
    "Realisation": lambda: runtime.realisation(runtime.load_scenario("nominal", {"duration_s": 0.4}),
                                               periods=[0.02, 0.01]),
    "Comparison": lambda: runtime.compare(),
    "ClearanceRegion": lambda: runtime.clearance_region("standard", runs=20, requirement=0.8, tolerance=0.5,
                                                        k_max=1.0, workers=1, keys=["plant.control_scale_y"]),
    "Sensitivity": lambda: runtime.sensitivity("standard", base_runs=8, workers=1, overrides={"duration_s": 12.0}),
    "JSBSimAgreement": lambda: runtime.jsbsim_agreement(cases=["doublet-elevator"]),
    "JSBSimFlight": lambda: runtime.jsbsim_flight("nominal", overrides=SHORT),
    "JSBSimCampaign": lambda: runtime.jsbsim_campaign("standard", runs=2, workers=1, overrides=SHORT),
    "JSBSimAirframe": lambda: runtime.jsbsim_airframe(cases=["beyond-authority"]),
}
#: In ``make test-slow``: three 30 s flights and their 25 figures; the region checks of Theorem 1;
#: a search of ten runs and the two flights its plot flies; a linearisation; the X-15's C generated and
#: compiled on first use (about 15 s).
SLOW = {"Comparison", "Verification", "WorstCase", "Margins", "JSBSimAirframe"}


def _result_types() -> set[str]:
    """The types the API's functions return (``load_scenario`` returns an input, a Scenario, not a result)."""
    out = set()
    for name in api.__all__:
        obj = getattr(api, name)
        if inspect.isfunction(obj) and name != "load_scenario":
            out.add(typing.get_type_hints(obj)["return"].__name__)
    return out


def test_every_result_type_has_a_builder_here() -> None:
    assert _result_types() == set(BUILDERS)


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in SLOW else n for n in BUILDERS])
def test_a_result_shows_itself_in_a_line_and_a_table_and_plots(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    if name.startswith("JSBSim"):
        pytest.importorskip("jsbsim", reason="JSBSim is not installed (pip install '.[jsbsim]')")
    result = BUILDERS[name]()
    assert type(result).__name__ == name
    line = repr(result)
    assert line.startswith(f"{name}(") and "\n" not in line and len(line) < 700, line
    assert "nan" not in line.replace("n/a", ""), line
    table = result._repr_html_()
    assert table.startswith("<table>") and table.endswith("</table>") and "<caption" in table
    head = line[len(name) + 1:].split(";")[0]
    assert html.escape(head) in table  # the table's headline is the line's
    seen = _record(monkeypatch)
    fig = result.plot()
    assert isinstance(fig, Figure) and fig.axes
    fig.savefig(io.BytesIO(), format="png")
    _check(seen, 1)
    assert hasattr(fig, "_repr_png_") and fig._repr_png_().startswith(b"\x89PNG")  # shown inline in a notebook


def test_a_result_draws_on_the_axes_it_is_given_and_refuses_others() -> None:
    r = runtime.run_campaign("standard", runs=2, workers=1, overrides=SHORT)
    fig = Figure()
    axes = fig.subplots(2, 2)
    assert r.plot("sideslip_peak_deg", ax=axes[0]) is fig
    assert axes[0][1].get_ylabel() == "sideslip_peak_deg [deg]"
    assert runtime.design_neso(30.0, 50.0, dv=0.0871).plot(ax=axes[1][0]) is fig
    with pytest.raises(InputError, match="ax must be a sequence of 2 distinct matplotlib Axes"):
        r.plot(ax=axes[1][1])
    with pytest.raises(InputError, match="ax must be axes of one figure"):
        r.plot(ax=[axes[1][1], Figure().subplots()])
    with pytest.raises(InputError, match="metric must be a numeric column of the campaign table, got 'status'"):
        r.plot("status")
    with pytest.raises(InputError, match="metric must be a column of the campaign table"):
        r.plot("nope")


def test_a_flight_draws_on_six_given_axes_and_another_overlays_them() -> None:
    a = runtime.fly("nominal", overrides=SHORT)
    b = runtime.fly("nominal", overrides={**SHORT, "controller_params.cmd_accel_rad_s2[0]": 0.07})
    fig = Figure()
    axes = fig.subplots(3, 2)
    assert a.plot(ax=axes) is fig and b.plot(on=fig) is fig
    assert [line.get_label() for line in axes[0][0].lines][-1] == b.label()
    with pytest.raises(InputError, match="ax must be a sequence of 6 distinct matplotlib Axes"):
        a.plot(ax=[axes[0][0]] * 6)
    with pytest.raises(InputError, match="give on .* or ax .*, not both"):
        a.plot(on=fig, ax=axes)


def test_the_plots_refuse_what_they_cannot_draw_on() -> None:
    f = runtime.fly("nominal", overrides=SHORT)
    fig = Figure()
    polar = [fig.add_subplot(3, 2, k + 1, projection="polar") for k in range(6)]
    with pytest.raises(InputError, match=r"plain 2-D ones .* got 6: PolarAxes \(polar\)"):
        f.plot(ax=polar)
    other = Figure()
    other.subplots(2, 4)
    with pytest.raises(InputError, match="on must be the figure another flight's plot"):
        f.plot(on=other)
    t = runtime.trim(50000.0, 5000.0)
    for bad in ("1800", 5.0, [], [True], [-100.0], ["abc"], [float("nan")]):
        with pytest.raises(InputError, match="speeds must be a non-empty list of speeds"):
            t.plot(speeds=bad)
    assert t.plot(speeds=[4500.0, 5000.0]).axes


@pytest.mark.slow  # a worst-case search of ten runs
def test_a_long_result_prints_its_first_rows_and_counts_the_rest() -> None:
    w = runtime.worst_case("standard", budget=10, workers=1, overrides=SHORT)
    line = repr(w)
    assert len(line) < 400 and line.endswith("more rows)") and "\n" not in line
    assert all(k in w._repr_html_() for k in w.worst_values)  # every row in the notebook's table
