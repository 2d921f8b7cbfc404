"""Where the cleared region ends: the box scaled about its centre, the sequential verdict at a k, the
bracketing and bisection, the command and the API."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest

import runtime
from runtime.campaign import runner
from runtime.campaign import spec as cs
from runtime.campaign.spec import Dispersion
from runtime.campaign.statistics import runs_needed
from runtime.clearance import region as rg
from runtime.cli.main import main
from runtime.errors import InputError

#: A spec of two dispersions: the rudder's effectiveness (a scale, kept positive) and the disturbance
#: factor U(0, 2) (from zero: widened to reversed moments), batches of 5.
SPEC = """
name = "tiny-region"
scenario = "cleared"
runs = 50
seed = 9
sampler = "random"
controllers = ["neso", "backstepping"]
batch_size = 5

[criteria]
no_departure = true
steady_state_error_deg = 0.05
sideslip_peak_deg = 5.0

[[dispersion]]
key = "plant.control_scale_y"
dist = "uniform"
lo = 0.8
hi = 1.2

[[dispersion]]
key = "disturbance.moment_N_m"
op = "scale"
dist = "uniform"
lo = 0.0
hi = 2.0

[[dispersion]]
key = "actuator.bias_deg[0]"
dist = "fixed"
value = 0.0
"""


@pytest.fixture
def tiny(tmp_path: Path) -> Path:
    path = tmp_path / "tiny.toml"
    path.write_text(SPEC)
    return path


def _args(d: Dispersion) -> dict[str, Any]:
    return {k: pytest.approx(v) for k, v in d.args.items()}


def test_each_distribution_is_scaled_about_its_centre() -> None:
    u = Dispersion("plant.static_scale_x", "auto", "uniform", {"lo": 0.7, "hi": 1.3})
    assert rg.scaled(u, 2.0).args == _args(Dispersion("", "", "", {"lo": 0.4, "hi": 1.6}))
    assert rg.scaled(u, 0.5).args == _args(Dispersion("", "", "", {"lo": 0.85, "hi": 1.15}))
    lg = Dispersion("plant.density_scale", "auto", "loguniform", {"lo": 0.01, "hi": 1.0})  # centre 0.1, in log space
    assert rg.centre(lg) == pytest.approx(0.1)
    assert rg.scaled(lg, 0.5).args == _args(Dispersion("", "", "", {"lo": 0.1 * 0.1 ** 0.5, "hi": 0.1 * 10 ** 0.5}))
    n = Dispersion("sensor.bias_deg[0]", "auto", "normal", {"mean": 0.02, "sd": 0.01})
    assert rg.scaled(n, 3.0).args == _args(Dispersion("", "", "", {"mean": 0.02, "sd": 0.03}))
    t = Dispersion("sensor.bias_deg[0]", "auto", "truncnormal", {"mean": 0.2, "sd": 0.1, "lo": 0.0, "hi": 1.0})
    # the affine image c + k (X - c), c = 0.5: the mean moves with the box, the sd scales
    assert rg.scaled(t, 0.5).args == _args(Dispersion("", "", "", {"mean": 0.35, "sd": 0.05, "lo": 0.25, "hi": 0.75}))
    for fixed in (Dispersion("a.b", "auto", "fixed", {"value": 2.0}),
                  Dispersion("a.b", "auto", "choice", {"values": [1.0, 2.0]})):
        assert rg.scaled(fixed, 3.0) is fixed and rg.held(fixed) is fixed and rg.centre(fixed) is None
    assert rg.held(u) == Dispersion("plant.static_scale_x", "auto", "fixed", {"value": 1.0})


def test_a_scaled_spec_is_an_ordinary_checked_spec_and_one_key_alone_holds_the_others(tiny: Path) -> None:
    spec = runner.load(tiny)
    s = rg.scaled_spec(spec, 1.5)
    assert cs.check(s) == s  # meets a spec file's every rule
    assert [d.args for d in s.dispersions[:2]] == [{"lo": pytest.approx(0.7), "hi": pytest.approx(1.3)},
                                                   {"lo": pytest.approx(-0.5), "hi": pytest.approx(2.5)}]
    assert s.dispersions[2] == spec.dispersions[2]  # fixed: unchanged
    one = rg.scaled_spec(spec, 2.0, "plant.control_scale_y")
    assert one.dispersions[0].args == {"lo": pytest.approx(0.6), "hi": pytest.approx(1.4)}
    assert one.dispersions[1] == Dispersion("disturbance.moment_N_m", "scale", "fixed", {"value": 1.0})
    assert rg.lines(spec) == ["box", "plant.control_scale_y", "disturbance.moment_N_m"]


@pytest.mark.parametrize("k, line, message", [
    (5.5, "box", "plant.control_scale_y' reach"),  # 1 - 0.2 k <= 0: a scale may not reach zero
    (0.0, "box", "k must be a finite number > 0"),
    (math.nan, "box", "k must be a finite number > 0"),
    (True, "box", "k must be a finite number > 0"),
    (1.0, "plant.nope", "line must be 'box' or one of"),
])
def test_a_k_that_makes_no_valid_box_is_refused_naming_the_key(tiny: Path, k: float, line: str, message: str) -> None:
    with pytest.raises(InputError, match=message):
        rg.scaled_spec(runner.load(tiny), k, line)


def test_the_upper_limit_is_the_largest_valid_k_with_its_reason(tiny: Path) -> None:
    spec = runner.load(tiny)
    cap, why = rg.largest_valid_k(spec, "plant.control_scale_y", 8.0, 0.02)
    assert 5.0 - 0.005 <= cap < 5.0 and "plant.control_scale_y" in (why or "")  # 1 - 0.2 k > 0
    assert rg.largest_valid_k(spec, "disturbance.moment_N_m", 8.0, 0.02) == (8.0, None)  # a reversed moment flies
    lag = cs.parse({**_doc(spec), "dispersion": [{"key": "actuator.tau_s[0]", "dist": "uniform", "lo": 0.0,
                                                  "hi": 0.03}]}, str(spec.source))
    cap, why = rg.largest_valid_k(lag, "box", 4.0, 0.02)
    assert cap == 1.0 and "act_tau_x" in (why or "")  # a lag from 0 s: the scenario refuses a negative one
    # the table's short form: the key and the condition, no file path
    short = rg.cap_text(why or "")
    assert short.startswith("k = 1.00") and "act_tau_x" in short and ".toml" not in short
    short = rg.cap_text(rg.largest_valid_k(spec, "plant.control_scale_y", 8.0, 0.02)[1] or "")
    assert short.startswith("k = 5.0") and "`plant.control_scale_y` reaches" in short and "kept positive" in short


def _doc(spec: cs.CampaignSpec) -> dict[str, Any]:
    return cs.to_document(spec)


def test_the_verdict_is_the_first_look_that_decides_and_an_undecided_cap_is_unknown() -> None:
    p, c = 0.9973, 0.9
    n = runs_needed(p, c)  # 852 failure-free runs
    verdict, upto = rg.decide([True] * 1000, 20, p, c)
    assert (verdict, upto) == ("met", 20 * math.ceil(n / 20))
    assert rg.decide([False, False] + [True] * 18, 20, p, c) == ("cannot be met", 20)
    assert rg.decide([True] * 400, 20, p, c) == (None, 400)
    # a run that raised counts in no rate: 860 passes and 5 raised still decide at the look of 865 runs
    assert rg.decide([None] * 5 + [True] * 900, 5, p, c) == ("met", 5 + 5 * math.ceil(n / 5))
    q = rg.point(1.0, [True] * 400, None, c, [])
    assert q.verdict == "unknown" and q.runs == 400 and q.rate == 1.0 and q.lower_bound < p
    q = rg.point(1.0, [None, True, False], "cannot be met", c, [])
    assert (q.runs, q.passed, q.raised, q.rate) == (2, 1, 1, 0.5)


def _synthetic(boundary: float, flips: set[float] = frozenset()) -> tuple[list[float], Any]:  # type: ignore[assignment]
    seen: list[float] = []

    def flown(k: float) -> rg.Point:
        seen.append(k)
        met = (k <= boundary) != (round(k, 6) in flips)
        return rg.point(k, [True] * 10, "met" if met else "cannot be met", 0.9, [])
    return seen, flown


@pytest.mark.parametrize("boundary, cap", [(1.37, 4.0), (0.3, 4.0), (3.9, 3.32), (0.001, 4.0)])
def test_bracketing_then_bisection_finds_the_boundary_to_the_tolerance(boundary: float, cap: float) -> None:
    seen, flown = _synthetic(boundary)
    rg.search_line(flown, cap, 0.02)
    pts = [flown(k) for k in sorted(set(seen))]
    s = rg.summarise(pts, cap, 0.02)
    assert s["monotone"]
    if boundary >= cap:
        assert s["capped"] and s["k_met"] == cap and s["k_not_met"] is None
    elif boundary < 0.02:
        assert s["k_met"] is None and s["below_tolerance"] and s["k_not_met"] == 0.02
    else:
        assert s["k_met"] <= boundary < s["k_not_met"] and s["k_not_met"] - s["k_met"] <= 0.02
    assert seen[0] == 1.0


def test_a_k_not_met_below_a_k_met_is_flagged_not_monotone() -> None:
    pts = [rg.point(k, [True], v, 0.9, []) for k, v in ((0.5, "cannot be met"), (1.0, "met"), (2.0, "unknown"))]
    s = rg.summarise(pts, 4.0, 0.02)
    assert not s["monotone"] and s["not_met_below_k_met"] == [0.5]
    assert (s["k_met"], s["k_not_met"], s["verdict_at_k_not_met"]) == (1.0, 2.0, "unknown")


def test_the_search_writes_strict_json_resumes_and_refuses_other_settings(tiny: Path, tmp_path: Path,
                                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    spec = runner.load(tiny)
    out = tmp_path / "r"
    args: dict[str, Any] = {"runs": 20, "requirement": 0.8, "tolerance": 0.5, "k_max": 1.5, "workers": 1,
                            "only": ["plant.control_scale_y"]}
    res = rg.region(spec, out, **args)
    doc = json.loads((out / rg.JSON).read_text(), parse_constant=lambda c: pytest.fail(f"not strict JSON: {c}"))
    assert doc == json.loads(json.dumps(res)) and doc["complete"] and doc["seed"] == rg.held_out_seed(9) != 9
    line = doc["lines"][0]
    assert line["line"] == "plant.control_scale_y" and line["points"][0]["k"] == 1.0
    for q in line["points"]:
        assert q["runs"] <= 20 and q["runs"] % 5 == 0 and q["passed"] <= q["runs"]
        assert q["verdict"] in ("met", "cannot be met", "unknown")
        assert q["lower_bound"] <= q["clopper_pearson"][1]
    assert (out / rg.MARKDOWN).read_text().count("| `plant.control_scale_y` |") == 1
    assert (out / rg.FIGURE).stat().st_size > 0

    def no_flight(*a: Any, **k: Any) -> None:
        raise AssertionError("a resumed search flew again")
    monkeypatch.setattr(rg, "fly_point", no_flight)
    assert rg.region(spec, out, **args)["lines"] == res["lines"]  # every k read back, none flown
    with pytest.raises(InputError, match="other settings .*requirement"):
        rg.region(spec, out, **{**args, "requirement": 0.7})
    # a changed model (another `make generate`) is another search, not one to resume
    from runtime.backend import binding

    real = binding.read_manifest()
    monkeypatch.setattr(binding, "read_manifest", lambda *a: {**real, "model_sha256": "0" * 64})
    with pytest.raises(InputError, match=r"other settings \(model_sha256 differ"):
        rg.region(spec, out, **args)


def test_the_same_k_sees_the_same_samples_whatever_the_order(tiny: Path) -> None:
    from runtime.campaign.sampling import samples

    base = rg.held_out(runner.load(tiny), None, 40, "neso", 0.9, 0.9, {"controller": "c", "seed": "s", "runs": "r"})
    a = samples(rg.scaled_spec(base, 1.3))
    samples(rg.scaled_spec(base, 0.7))
    b = samples(rg.scaled_spec(base, 1.3))
    assert (a == b).all()
    # common random numbers: k = 2 is k = 1 scaled about the centre (1.0 for the rudder's scale)
    one, two = samples(rg.scaled_spec(base, 1.0))[:, 0], samples(rg.scaled_spec(base, 2.0))[:, 0]
    assert two == pytest.approx(1.0 + 2.0 * (one - 1.0))


@pytest.mark.parametrize("argv, message", [
    (["--seed", "9"], "--seed must differ from the spec's own root seed 9"),
    (["--tolerance", "0"], "--tolerance must satisfy 0 < --tolerance <= 0.5"),
    (["--k-max", "0.5"], "--k-max must satisfy 1 <= --k-max <= 100"),
    (["--key", "plant.nope"], "--key must be among ['box', 'plant.control_scale_y'"),
    (["--controller", "pid"], "--controller must be one of the spec's controllers"),
    (["--runs", "0"], "--runs must satisfy 1 <= --runs"),
    (["--requirement", "1.5"], "--requirement must satisfy 0 < --requirement < 1"),
    (["--runs", "5"], "--runs must be at least 852, the runs without a failure that show 0.9973 at 0.9"),
    (["--key", "box", "--key", "box"], "--key values must be distinct"),
])
def test_the_command_refuses_bad_input_by_name(tiny: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                               argv: list[str], message: str) -> None:
    out = tmp_path / "bad"
    assert main(["clearance-region", str(tiny), "--out", str(out), "--workers", "1", *argv]) == 2
    said = capsys.readouterr()
    assert message in said.err and "held-out root seed" not in said.out  # refused before it says a seed
    assert not out.exists()


def test_the_command_prints_the_seed_and_the_table_and_owns_its_folder(tiny: Path, tmp_path: Path,
                                                                       capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "cr"
    assert main(["clearance-region", str(tiny), "--out", str(out), "--workers", "1", "--runs", "20",
                 "--requirement", "0.8", "--tolerance", "0.5", "--k-max", "1", "--key", "disturbance.moment_N_m",
                 "--seed", "123", "--format", "svg"]) == 0
    text = capsys.readouterr().out
    assert "held-out root seed 123" in text and "| `disturbance.moment_N_m` |" in text
    assert (out / "region.svg").read_bytes().find(b"<svg") >= 0 and not (out / "region.png").exists()
    assert (out / ".hgv-command").read_text().strip() == "clearance-region"
    assert main(["campaign", str(tiny), "--out", str(out), "--runs", "1", "--workers", "1"]) == 2  # not its folder


def test_the_api_returns_a_typed_result_and_refuses_bad_keys(tiny: Path) -> None:
    r = runtime.clearance_region(tiny, runs=20, requirement=0.8, tolerance=0.5, k_max=1.0, workers=1,
                                 keys=["disturbance.moment_N_m"], seed=5)
    assert isinstance(r, runtime.ClearanceRegion) and r.seed == 5 and r.out is None
    line = r.line("disturbance.moment_N_m")
    assert isinstance(line, runtime.RegionLine) and line.k_cap == 1.0 and line.points[0]["k"] == 1.0
    assert line.capped == (line.points[0]["verdict"] == "met")
    with pytest.raises(InputError, match="name must be one of"):
        r.line("box")
    with pytest.raises(InputError, match="keys must be among"):
        runtime.clearance_region(tiny, keys=["plant.nope"], workers=1)
    with pytest.raises(InputError, match="keys must be a non-empty list"):
        runtime.clearance_region(tiny, keys="box", workers=1)
    with pytest.raises(InputError, match="seed must differ"):
        runtime.clearance_region(tiny, seed=9, workers=1)


def test_the_search_on_a_dask_cluster_finds_what_it_finds_locally(tiny: Path, tmp_path: Path) -> None:
    from distributed import LocalCluster

    spec = runner.load(tiny)
    args: dict[str, Any] = {"runs": 20, "requirement": 0.8, "tolerance": 0.5, "k_max": 1.5,
                            "only": ["plant.control_scale_y"]}
    local = rg.region(spec, tmp_path / "local", workers=1, **args)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster:
        dask = rg.region(spec, tmp_path / "dask", scheduler=cluster.scheduler_address, **args)
    assert dask["lines"] == local["lines"] and len(local["lines"][0]["points"]) >= 2
    assert dask["identity"] == local["identity"]  # the engine is not part of the search's identity
