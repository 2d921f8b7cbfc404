"""The Python API attacked as a hostile caller would: numpy numbers, strings and None where numbers
go, refused calls that must leave no folder behind, messages that must name the Python argument
(not the command line's flag), and results that must print short, pickle and compare."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

import runtime
from runtime.errors import InputError

#: The hostile probe's cases, about 40 s of runs: `make test-slow` (CI runs them).
pytestmark = pytest.mark.slow

D = {"duration_s": 2.0}


def _a_file(tmp_path: Path) -> Path:
    f = tmp_path / "a-file"
    f.write_text("not a folder")
    return f


def test_numpy_numbers_are_taken_as_numbers_by_every_function(tmp_path: Path) -> None:
    # a campaign function checks `out` last: refused for it alone, every numpy argument before it was taken
    f = _a_file(tmp_path)
    i, x = np.int64, np.float32
    calls = [
        lambda: runtime.run_campaign("standard", runs=i(2), workers=i(1), seed=i(3), requirement=x(0.5),
                                     confidence=x(0.8), until_bound=x(0.5), overrides={"duration_s": x(2.0)}, out=f),
        lambda: runtime.worst_case("standard", budget=i(10), trials=i(1), workers=i(1), out=f),
        lambda: runtime.tune("standard", candidates=i(2), runs=i(2), workers=i(1), requirement=x(0.5),
                             confidence=x(0.8), out=f),
        lambda: runtime.variants(["nominal", "cleared"], runs=i(2), seed=i(1), workers=i(1), requirement=x(0.5),
                                 confidence=x(0.8), out=f),
        lambda: runtime.rare_event("standard", per_level=i(100), p0=x(0.25), repeats=i(1), workers=i(1), out=f),
        lambda: runtime.rate_sweep("standard", {"moment_scale": x(0.75)}, durations=np.array([1.0, 0.5]),
                                   start=x(0.5), runs=i(2), workers=i(1), requirement=x(0.5), confidence=x(0.8),
                                   overrides=D, out=f),
        lambda: runtime.envelope(runs=i(0), workers=i(1), confidence=x(0.8), out=f),
        lambda: runtime.margins(nichols=np.bool_(False), out=f),
    ]
    for call in calls:
        with pytest.raises(InputError, match="^out .* is an existing file, not a folder$"):
            call()
    d = runtime.design_neso(x(30.0), i(50), dv=x(0.0871))
    assert (d.beta1, d.beta2, type(d.beta2)) == (30.0, 50.0, float)
    assert runtime.design_neso(x(30.0), i(50), a=x(0.75), delta=x(1.5e-4)).eq9
    v = runtime.verify(beta1=x(1.0), beta2=i(50), a=x(0.75), delta=x(1.5e-4), simulate=np.bool_(False))
    assert (v.groups[0].beta1, v.groups[0].eq9) == (1.0, False)  # condition (9) fails: no region is checked
    # the invariant part's settings as numpy's numbers too (they were refused: "invariant must be True or False")
    v = runtime.verify(beta1=x(1.0), beta2=i(50), a=x(0.75), delta=x(1.5e-4), simulate=np.bool_(False),
                       invariant=np.bool_(True), period=x(0.02), substeps=i(2), noise=x(1e-3),
                       largest_period=np.bool_(False))
    assert v.groups[0].eq9 is False and "invariant bounds were not computed" in v.groups[0].statement
    assert runtime.trim(x(50000.0), i(5000)) == runtime.trim(50000.0, 5000.0)
    ol = runtime.plant(duration=i(2), dt=x(0.5), substeps=i(2), disturbance=np.array([0.0, 0.0, 100.0]),
                       deflections=[(x(1.0), np.array([0.0, 0.0, 1.0]))], about_trim=np.bool_(True))
    assert (ol.status, ol.samples) == ("ok", 5)


@pytest.mark.parametrize("call,message", [
    (lambda: runtime.trim(None, 5000.0), "altitude must be a number, got None"),
    (lambda: runtime.trim(True, 5000.0), "altitude must be a number, got True"),
    (lambda: runtime.trim("50000", 5000.0), "altitude must be a number, got '50000'"),
    (lambda: runtime.trim(50000.0, "x"), "speed must be a number, got 'x'"),
    (lambda: runtime.plant(duration="1"), "duration must be a number, got '1'"),
    (lambda: runtime.plant(duration=0.2, disturbance="1,2,3"), "disturbance must be 3 numbers, got '1,2,3'"),
    (lambda: runtime.plant(duration=0.2, vehicle=None), "vehicle must be a shipped name or a file path"),
    (lambda: runtime.realisation("nominal", periods=[]), "periods must name at least one controller period"),
    (lambda: runtime.worst_case("standard", budget=10, workers=1, campaign_dir=5),
     "campaign_dir must be a campaign folder's path (a non-empty string or a path), got int 5"),
    (lambda: runtime.worst_case("standard", budget=10, workers=1, campaign_dir=""),
     "campaign_dir must be a campaign folder's path (a non-empty string or a path), got str ''"),
    (lambda: runtime.margins(altitude="40000:50000:2", speed="x"), "speed must be LO:HI:N, got 'x'"),
    (lambda: runtime.margins(altitude="40000:50000:2", speed="-5:5000:2"), "speed must be > 0"),
    (lambda: runtime.fly("nominal", overrides={5: 1.0}), "overrides key must look like \"duration_s\""),
    (lambda: runtime.load_scenario("nominal", {"plant..x": 1.0}), "overrides key must look like \"duration_s\""),
])
def test_a_value_of_the_wrong_kind_is_refused_naming_the_python_argument(call: object, message: str) -> None:
    with pytest.raises(InputError) as exc:
        call()  # type: ignore[operator]
    assert message in str(exc.value) and "--" not in str(exc.value)


def test_a_refused_call_leaves_no_folder_behind(tmp_path: Path) -> None:
    calls = {
        "plant": lambda o: runtime.plant(duration=0.2, disturbance=(1.0, 2.0), out=o),
        "realisation": lambda o: runtime.realisation("nominal", periods=[1.0], out=o),
        "verify": lambda o: runtime.verify(beta1=30.0, beta2=50.0, a=0.75, delta=-1.0, report=o),
        "worst_case": lambda o: runtime.worst_case("standard", budget=10, workers=1, campaign_dir=5, out=o),
    }
    for name, call in calls.items():
        with pytest.raises(InputError):
            call(tmp_path / name / "deeper")
        assert not (tmp_path / name).exists(), name


def test_a_folder_of_another_campaign_is_refused_naming_out_and_runs(tmp_path: Path) -> None:
    c = runtime.run_campaign("standard", runs=1, workers=1, overrides={"duration_s": 1.0}, out=tmp_path)
    with pytest.raises(InputError, match=f"^out {tmp_path} holds another campaign"):
        runtime.run_campaign("standard", runs=1, workers=1, overrides=D, out=tmp_path)
    # a typed field is a copy: changing it leaves the summary as written
    c.controllers["neso"].failures_by_criterion["no_departure"] = 99
    assert c.summary["controllers"]["neso"]["failures_by_criterion"]["no_departure"] == 0
    assert len(repr(c)) < 1500 and "table=" not in repr(c) and "summary=" not in repr(c)


def test_results_print_short_pickle_and_compare_by_value() -> None:
    f = runtime.fly("nominal", overrides=D)
    assert len(repr(f)) < 2500 and "telemetry" not in repr(f)
    g = pickle.loads(pickle.dumps(f))  # a multiprocessing worker's return: without its C library
    assert g == f and g.result == f.result and g.scenario == f.scenario
    assert g.to_pandas().equals(f.to_pandas())
    g.result.x = g.result.x + 1.0
    assert g != f
    assert runtime.load_scenario("nominal") == runtime.load_scenario("nominal")
    assert runtime.load_scenario("nominal") != runtime.load_scenario("nominal", D)
    ol = runtime.plant(duration=0.2)
    assert len(repr(ol)) < 1000 and pickle.loads(pickle.dumps(ol)) == ol
    v = runtime.verify(beta1=1.0, beta2=50.0, a=0.75, delta=1.5e-4, simulate=False)
    assert len(repr(v)) < 1000 and "regions=" not in repr(v) and pickle.loads(pickle.dumps(v)) == v


def test_a_function_s_result_is_its_command_s_json(capsys: pytest.CaptureFixture[str]) -> None:
    import dataclasses
    import json

    from runtime.cli.main import main

    def command(*argv: str, status: int = 0) -> object:
        capsys.readouterr()
        assert main([*argv, "--json"]) == status
        return json.loads(capsys.readouterr().out)

    assert command("trim", "--altitude", "50000", "--speed", "5000") == runtime.trim(50000.0, 5000.0).as_dict()
    assert command("atmosphere", "--altitude", "1000") == dataclasses.asdict(runtime.atmosphere(1000.0))
    assert command("design-neso", "--beta1", "30", "--beta2", "50", "--dv", "0.0871") == \
        runtime.design_neso(30.0, 50.0, dv=0.0871).as_dict()
    # condition (9) fails (exit 1, `holds` False): no region is checked
    v = runtime.verify(beta1=1.0, beta2=50.0, a=0.75, delta=1.5e-4)
    assert command("verify", "--beta1", "1", "--beta2", "50", "--a", "0.75", "--delta", "1.5e-4", status=1) == v.raw
    assert not v.holds


def test_a_scenario_object_where_a_name_goes_is_refused_in_one_short_line() -> None:
    for call in (lambda sc: runtime.run_campaign("standard", runs=1, workers=1, scenario=sc),
                 lambda sc: runtime.worst_case("standard", budget=10, workers=1, scenario=sc)):
        with pytest.raises(InputError, match="^scenario must be a shipped scenario's name or a file's path, got the "
                                             "Scenario object 'nominal': give its name or file") as exc:
            call(runtime.load_scenario("nominal"))
        assert len(str(exc.value)) < 200


def test_a_claimed_radius_too_large_for_the_regions_arithmetic_is_refused_by_name() -> None:
    # r0 = 1e300 overflowed (RuntimeWarning) into an "unknown" verdict no docstring names
    with pytest.raises(InputError, match=r"^r0 = 1e\+300 must satisfy 0 < r0 <= 1e\+06$"):
        runtime.verify(beta1=30.0, beta2=50.0, a=0.75, delta=1.5e-4, r0=1e300, simulate=False)


def test_a_campaign_spec_s_numpy_integers_are_taken_as_integers(tmp_path: Path) -> None:
    import dataclasses

    from runtime.campaign import runner
    from runtime.campaign import spec as cs

    spec = runner.load("standard")
    got = cs.check(dataclasses.replace(spec, runs=np.int64(5), seed=np.int64(7), batch_size=np.int32(4)))
    assert (got.runs, got.seed, got.batch_size, type(got.runs)) == (5, 7, 4, int)
    with pytest.raises(InputError, match="^out .* is an existing file"):  # every other argument taken
        runtime.run_campaign(dataclasses.replace(spec, runs=np.int64(2)), workers=1, out=_a_file(tmp_path))
    with pytest.raises(InputError, match="key 'runs' must be an integer"):
        cs.check(dataclasses.replace(spec, runs=np.float64(2.0)))
