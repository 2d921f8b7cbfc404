"""A function for every command, with the command's options under Python names; the typed results
agree with what the command writes; the requirement and the confidence are arguments; bad input is
refused naming the Python argument."""

from __future__ import annotations

import argparse
import inspect
import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import runtime
from runtime import api
from runtime.campaign.statistics import clopper_pearson, lower_bound
from runtime.cli.main import build_parser, main
from runtime.errors import InputError

#: The commands whose function is not named after them.
FUNCTION_OF = {"run": "fly", "campaign": "run_campaign", "jsbsim-fly": "jsbsim_flight"}
#: An option's Python name where it is not the flag's (``--set KEY=VALUE`` is ``overrides``, ...).
PYTHON_NAME = {"set": "overrides", "campaign": "campaign_dir", "param": "params", "period": "periods",
               "no_simulate": "simulate"}
#: Per command, an option's Python name where the command's own differs from :data:`PYTHON_NAME`.
PYTHON_NAME_OF = {"plant": {"set": "initial", "deflection": "deflections"}, "variants": {"scenario": "scenarios"},
                  "jsbsim-agreement": {"case": "cases"}, "jsbsim-airframe": {"case": "cases"},
                  "sensitivity": {"metric": "metrics"}, "clearance-region": {"key": "keys"},
                  "verify": {"period": "period", "no_largest_period": "largest_period"}}
#: Options with no argument: printing (``--json``) and an exit status.
NOT_ARGUMENTS = {"json", "help", "allow_divergence"}
#: Options that are the arguments of a result's method instead: ``run --out``, ``--format`` and
#: ``--dpi`` are :meth:`runtime.Flight.save`'s (the flight is flown by ``fly``, written by ``save``).
METHOD_OF = {"run": ({"out", "figure_format", "dpi"}, runtime.Flight.save)}


def _commands() -> dict[str, argparse.ArgumentParser]:
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def test_every_command_has_a_function_that_takes_its_options() -> None:
    commands = _commands()
    assert len(commands) == 22
    for command, parser in commands.items():
        name = FUNCTION_OF.get(command, command.replace("-", "_"))
        assert name in api.__all__, f"{command}: no runtime.{name}"
        params = inspect.signature(getattr(api, name)).parameters
        on_method, method = METHOD_OF.get(command, (set(), None))
        for action in parser._actions:
            dest = action.dest
            if dest in NOT_ARGUMENTS:
                continue
            py = PYTHON_NAME_OF.get(command, {}).get(dest, PYTHON_NAME.get(dest, dest))
            if dest in on_method:
                assert py in inspect.signature(method).parameters, f"{command} {action.option_strings}: {method}"
                continue
            assert py in params, f"{command} {action.option_strings or dest}: runtime.{name} has no {py!r}"


def test_every_result_type_documents_its_fields() -> None:
    import dataclasses

    for name in api.__all__:
        obj = getattr(api, name)
        if not dataclasses.is_dataclass(obj):
            continue
        doc = inspect.getdoc(obj) or ""
        assert "Attributes\n----------" in doc, name
        listed = set(re.findall(r"^([a-z_0-9A-Z, ]+) : ", doc, flags=re.M))
        names = {n.strip() for line in listed for n in line.split(",")}
        undocumented = [f.name for f in dataclasses.fields(obj) if f.name not in names]
        assert undocumented == [], f"{name}: {undocumented}"


def _keys(doc: Any) -> set[str]:
    if isinstance(doc, dict):
        return set(doc) | {k for v in doc.values() for k in _keys(v)}
    if isinstance(doc, list):
        return {k for v in doc for k in _keys(v)}
    return set()


def test_the_requirement_and_the_confidence_are_arguments_stated_beside_the_verdict() -> None:
    a = runtime.run_campaign("standard", runs=6, workers=1)
    b = runtime.run_campaign("standard", runs=6, workers=1, requirement=0.5, confidence=0.6)
    assert a.table["passed"].tolist() == b.table["passed"].tolist()  # the same runs, judged otherwise
    for c, req, conf in ((a, 0.9973, 0.90), (b, 0.5, 0.6)):
        assert (c.requirement, c.confidence) == (req, conf) and c.summary["requirement"]["p"] == req
        assert c.summary["requirement"]["confidence"] == conf
        for ctrl, r in c.controllers.items():
            k, n = r.passed, r.runs
            assert n == 6 and k == int(c.table[c.table["controller"] == ctrl]["passed"].sum())
            assert r.lower_bound == lower_bound(k, n, conf) and r.clopper_pearson == clopper_pearson(k, n, conf)
            assert r.meets_requirement == (lower_bound(k, n, conf) >= req)
    neso_a, neso_b = a.controllers["neso"], b.controllers["neso"]
    assert neso_b.lower_bound > neso_a.lower_bound  # a lower confidence, a higher bound
    assert not neso_a.meets_requirement and neso_b.meets_requirement  # 6 runs never show 99.73 %; 5/6 shows 50 %
    assert not [k for k in _keys(a.summary) if re.search(r"99_73|_90$|_90_", k)]


@pytest.mark.parametrize("call,needle", [
    (lambda: runtime.run_campaign("standard", runs=2, requirement=1.0), "requirement must satisfy 0 < requirement < 1"),
    (lambda: runtime.run_campaign("standard", runs=2, confidence=0), "confidence must satisfy 0 < confidence < 1"),
    (lambda: runtime.run_campaign("standard", runs=2, confidence=True), "confidence must satisfy"),
    (lambda: runtime.variants(["nominal", "cleared"], requirement="0.99"), "requirement must satisfy"),
    (lambda: runtime.tune("standard", confidence=1.5), "confidence must satisfy 0 < confidence < 1"),
    (lambda: runtime.envelope(altitude="50000:50000:1", speed="5000:5000:1", confidence=-0.1),
     "confidence must satisfy"),
    (lambda: runtime.rate_sweep("standard", {"moment_scale": 0.8}, requirement=2), "requirement must satisfy"),
    (lambda: runtime.rate_sweep("standard", {"warp": 0.8}), "params: unknown plant parameter 'warp'"),
    (lambda: runtime.rate_sweep("standard", "moment_scale=0.8"), "params must be a mapping"),  # type: ignore[arg-type]
    (lambda: runtime.rate_sweep("standard", {"moment_scale": 0.8}, durations=[5, 5]), "durations lists 5 more than"),
    (lambda: runtime.rate_sweep("standard", {"moment_scale": 0.8}, start=1e300),
     "start must satisfy 0 <= start < 30 s"),
    (lambda: runtime.atmosphere(1e6), "altitude = 1000000.0 m is outside the atmosphere model"),
    (lambda: runtime.trim(50000.0, -1.0), "speed"),
    (lambda: runtime.plant(params={"warp": 2.0}), "params: unknown plant parameter 'warp'"),
    (lambda: runtime.plant(initial={"Q": 1.0}), "initial: unknown state 'Q'"),
    (lambda: runtime.plant(start="table2", about_trim=True), "about_trim needs start trim"),
    (lambda: runtime.plant(start="level"), "start must be one of ['trim', 'table2']"),
    (lambda: runtime.plant(deflections=["0.5:0,0,-1"]), "deflections entries must be (t_s, (dx_deg"),
    (lambda: runtime.plant(deflections=[(0.5, (0.0, 1.0))]), "deflections at t = 0.5 s must give 3 deflections"),
    (lambda: runtime.plant(disturbance=(1.0, 2.0)), "disturbance must have 3 entries"),
    (lambda: runtime.plant(backend="gpu"), "backend must be one of"),
    (lambda: runtime.design_neso(30.0, 50.0), "give dv (a design; delta optional) or a and delta"),
    (lambda: runtime.design_neso(30.0, 50.0, a=1.5, delta=0.1), "a must satisfy 0 < a < 1"),
    (lambda: runtime.design_neso(1e300, 50.0, dv=1.0), "beta1 = 1e+300 must satisfy"),
    (lambda: runtime.verify(paper=True, beta1=30.0), "paper takes no beta1/beta2"),
    (lambda: runtime.verify(beta1=30.0, beta2=50.0, a=0.5), "give dv (a design) or a and delta"),
    (lambda: runtime.verify(paper=True, r0=-1.0), "r0 must be a finite number > 0"),
    (lambda: runtime.realisation(periods=[1e-300]), "every periods must satisfy"),
    (lambda: runtime.realisation(periods=0.01), "periods must be a list of controller periods"),  # type: ignore
    (lambda: runtime.margins(nichols="yes"), "nichols must be True or False"),
    (lambda: runtime.margins(overrides={"plant.nosuch": 1.0}), "overrides: "),
    (lambda: runtime.envelope(altitude="50000:50000:1", speed="5000:5000:1", overrides={"plant.nosuch": 1}),
     "overrides refused: "),
    (lambda: runtime.run_campaign("standard", runs=2, overrides={"plant.nosuch": 1}), "overrides refused: "),
    (lambda: runtime.envelope(altitude="50000:50000:1", speed="5000:5000:1", scenario="nosuch"), "nosuch"),
    (lambda: runtime.compare(figure_format="jpeg"), "figure_format must be one of ['png', 'svg', 'pdf'], got 'jpeg'"),
    (lambda: runtime.plant(out="p", dpi=0), "dpi must satisfy 1 <= dpi <= 1200 (an integer number of dots per inch)"),
    (lambda: runtime.verify(paper=True, simulate=False, report="v", figure_format="PDF"), "figure_format must be"),
    (lambda: runtime.run_campaign("standard", runs=2, out="c", dpi=1.5), "dpi must satisfy 1 <= dpi <= 1200"),
    (lambda: runtime.rate_sweep("standard", {"moment_scale": 0.8}, out="r", figure_format=None),
     "figure_format must be one of"),
    (lambda: runtime.worst_case("standard", 10, out="w", dpi="300"), "dpi must satisfy"),
    (lambda: runtime.envelope(altitude="50000:50000:1", speed="5000:5000:1", out="e", dpi=True), "dpi must satisfy"),
    (lambda: runtime.margins(out="m", dpi=1201), "dpi must satisfy 1 <= dpi <= 1200"),
    (lambda: runtime.fly("nominal", overrides={"duration_s": 0.1}).save("f", figure_format="gif"),
     "figure_format must be one of"),
])
def test_a_bad_argument_is_refused_by_its_python_name(call: Any, needle: str, tmp_path: Path,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(InputError) as exc:
        call()
    assert needle in str(exc.value)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv,needle", [
    (["campaign", "standard", "--runs", "2", "--requirement", "1.5"],
     "--requirement must satisfy 0 < --requirement < 1"),
    (["campaign", "standard", "--runs", "2", "--confidence", "0"], "--confidence must satisfy 0 < --confidence < 1"),
    (["variants", "standard", "--scenario", "nominal", "--scenario", "cleared", "--requirement", "0"],
     "--requirement must satisfy"),
    (["tune", "standard", "--confidence", "1"], "--confidence must satisfy"),
    (["rate-sweep", "standard", "--param", "moment_scale=0.8", "--requirement", "-1"], "--requirement must satisfy"),
    (["envelope", "--altitude", "50000:50000:1", "--speed", "5000:5000:1", "--confidence", "2"],
     "--confidence must satisfy"),
    (["margins", "--set", "plant.nosuch=1"], "--set: "),
])
def test_the_command_line_names_the_flag(argv: list[str], needle: str, tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*argv, "--out", str(tmp_path / "o")]) == 2
    assert needle in capsys.readouterr().err and not (tmp_path / "o").exists()


def test_a_changed_vehicle_moves_the_margins(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    grid = {"altitude": "50000:50000:1", "speed": "5000:5000:1"}
    plain = runtime.margins(**grid)
    weak = runtime.margins(**grid, overrides={"plant.control_scale_x": 0.6})
    assert weak.overrides == {"plant.control_scale_x": 0.6} and plain.overrides == {}
    p, w = plain.points[0].channels[0], weak.points[0].channels[0]
    assert p.channel == w.channel == "aileron (x)"
    # a weaker aileron lowers the loop gain at it: more gain margin upwards
    assert w.gain_margin_up is not None and p.gain_margin_up is not None and w.gain_margin_up > p.gain_margin_up
    assert w.phase_margin_deg != p.phase_margin_deg
    assert main(["margins", *[f"--{k}={v}" for k, v in grid.items()], "--set", "plant.control_scale_x=0.6",
                 "--out", str(tmp_path / "m"), "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    assert cli["set"] == {"plant.control_scale_x": 0.6} and cli["points"] == weak.raw["points"]
    assert "`plant.control_scale_x = 0.6`" in (tmp_path / "m" / "margins.md").read_text()


def test_the_envelope_takes_a_scenario_and_overrides() -> None:
    grid = {"altitude": "50000:50000:1", "speed": "5000:5000:1", "workers": 1}
    plain = runtime.envelope(**grid)
    weak = runtime.envelope(**grid, overrides={"plant.control_scale_y": 0.4})
    cleared = runtime.envelope(**grid, scenario="cleared")
    assert weak.overrides == {"plant.control_scale_y": 0.4} and plain.overrides == {}
    assert (plain.scenario, cleared.scenario) == ("nominal", "cleared")
    assert [c.controller for c in plain.cells] == ["neso", "backstepping"]
    assert plain.cells[0].sideslip_peak_deg != weak.cells[0].sideslip_peak_deg
    assert plain.cells[0].sideslip_peak_deg != cleared.cells[0].sideslip_peak_deg
    assert list(plain.to_pandas()["controller"]) == ["neso", "backstepping"]


def test_the_plant_commands_functions_give_what_the_commands_print(tmp_path: Path,
                                                                    capsys: pytest.CaptureFixture[str]) -> None:
    import dataclasses

    assert main(["atmosphere", "--altitude", "30000", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == dataclasses.asdict(runtime.atmosphere(30000.0))
    assert main(["trim", "--altitude", "40000", "--speed", "4000", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == {"vehicle": "B1", **runtime.trim(40000.0, 4000.0).as_dict()}
    assert main(["design-neso", "--beta1", "30", "--beta2", "50", "--a", "0.75", "--delta", "1.5e-4", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == runtime.design_neso(30.0, 50.0, a=0.75, delta=1.5e-4).as_dict()
    argv = ["plant", "--duration", "2", "--start", "trim", "--set", "gammaV_deg=5", "--about-trim",
            "--deflection", "0.5:0,0,-1", "--disturbance", "10,0,-20", "--param", "moment_scale=0.8", "--json"]
    assert main([*argv, "--out", str(tmp_path / "p")]) == 0
    cli = json.loads(capsys.readouterr().out)
    ol = runtime.plant(out=tmp_path / "q", duration=2.0, initial={"gammaV_deg": 5.0}, about_trim=True,
                       deflections=[(0.5, (0.0, 0.0, -1.0))], disturbance=(10.0, 0.0, -20.0),
                       params={"moment_scale": 0.8})
    assert ol.final_state == cli["final_state"] and ol.samples == cli["samples"] == 101
    assert ol.files == [tmp_path / "q" / "timeseries.csv", tmp_path / "q" / "open_loop.png"]
    assert all(f.is_file() for f in ol.files) and (tmp_path / "q" / "summary.json").is_file()
    plain = runtime.plant(duration=2.0)
    assert plain.files == [] and plain.final_state != ol.final_state
    np.testing.assert_allclose(ol.to_pandas()["t_s"].to_numpy(), np.arange(101) * 0.02, atol=1e-12)


def test_the_open_loop_figure_is_written_in_the_format_and_at_the_dpi_given(tmp_path: Path) -> None:
    from tests.runtime.plots.test_figure_files import png_size

    svg = runtime.plant(out=tmp_path / "svg", duration=1.0, figure_format="svg")
    assert svg.files == [tmp_path / "svg" / "timeseries.csv", tmp_path / "svg" / "open_loop.svg"]
    assert b"<svg" in svg.files[1].read_bytes()[:400] and not list((tmp_path / "svg").glob("*.png"))
    small = runtime.plant(out=tmp_path / "small", duration=1.0, dpi=np.int64(40))
    own = runtime.plant(out=tmp_path / "own", duration=1.0)
    assert png_size(small.files[1]) == (440, 360) and png_size(own.files[1]) == (1210, 990)  # the figure's 110 dpi


def test_a_flight_saves_its_figures_in_the_format_given(tmp_path: Path) -> None:
    flight = runtime.fly("nominal", overrides={"duration_s": 1.0})
    assert flight.save(tmp_path / "f", figure_format="pdf") == tmp_path / "f"
    pdfs = sorted((tmp_path / "f").glob("fig*"))
    assert len(pdfs) == 15 and all(p.suffix == ".pdf" and p.read_bytes()[:4] == b"%PDF" for p in pdfs)
