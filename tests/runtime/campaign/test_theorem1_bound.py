"""The campaign's certified noisy sampled bound of Theorem 1: the judgement's counting, the cache, the
opt-in flag, the sensors' n̄ of a spec object, and a campaign with the real certificate."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.parquet as pq
import pytest

import runtime
from model import units
from runtime import strict_json
from runtime.campaign import engine, runner
from runtime.campaign import spec as cs
from runtime.campaign import theorem1_bound as tb
from runtime.cli.main import main
from runtime.errors import InputError
from runtime.stability import bounds

SPEC = """
name = "bound"
scenario = "nominal"
runs = 4
seed = 5
sampler = "random"
controllers = ["neso", "backstepping"]
batch_size = 2

[set]
duration_s = 8.0

[criteria]
no_departure = true

[[dispersion]]
key = "plant.control_scale_z"
dist = "uniform"
lo = 0.8
hi = 1.2
"""


def _spec(tmp_path: Path, text: str = SPEC) -> cs.CampaignSpec:
    p = tmp_path / "bound.toml"
    p.write_text(text)
    return runner.load(p)


class Fake:
    """A certificate function that counts its calls: "holds" with X1 = ``x1`` (by β1), or ``verdict``."""

    def __init__(self, verdict: str = "holds", x1: dict[float, float] | None = None) -> None:
        self.calls: list[tuple[float, ...]] = []
        self.verdict = verdict
        self.x1 = x1 or {30.0: 1e-3, 100.0: 2e-2}

    def __call__(self, b1: float, b2: float, a: float, dl: float, dv: float, sub: int, period: float,
                 noise: float) -> dict[str, Any]:
        self.calls.append((b1, b2, a, dl, dv, sub, period, noise))
        holds = self.verdict == "holds"
        x1 = self.x1.get(b1, 1e-2)
        return {"kind": "sampled", "verdict": self.verdict, "detail": None if holds else "budget spent",
                "x1_bound": x1, "x2_bound": 10 * x1, "dv": dv, "noise": noise, "period": period, "substeps": sub,
                "measured_x1_bound": x1 + noise if holds else None, "seconds": 0.01}


HOLDS = {"verdict": "holds", "detail": None, "dv": 2.0, "noise": 0.1, "x1_bound": 0.9, "x2_bound": 3.0,
         "measured_x1_bound": 1.0, "period": 0.02, "substeps": 1, "seconds": 1.0, "cached": False}


def _synthetic() -> tuple[np.ndarray, ...]:
    """Five runs: 0 meets the hypotheses and stays inside; 1 has a ḋ peak above dv on one channel, inside;
    2 meets them and leaves the bound on one channel; 3 flew other observer gains (another design dv),
    inside; 4 has no observer error peak (a run shorter than the convergence time)."""
    ddot = np.array([[1.0, 2.0, 0.5], [1.0, 2.5, 0.5], [0.1, 0.1, 0.1], [0.1, 0.1, 0.1], [0.1, 0.1, 0.1]])
    obs = np.array([[0.5, 1.0, 0.2], [0.5, 0.5, 0.5], [0.5, 1.01, 0.5], [0.1, 0.1, 0.1], [np.nan] * 3])
    design = np.array([2.0, 2.0, 2.0, 3.0, 2.0])
    r0 = np.array([[0.6, 0.6, 0.6], [0.4, 0.6, 0.6], [np.nan, 2.0, 2.0], [1.0, 1.0, 1.0], [1.0, 1.0, 1.0]])
    return ddot, obs, design, np.arange(10, 15), r0


def test_the_judgement_counts_hypotheses_met_and_runs_inside_on_a_synthetic_table() -> None:
    ddot, obs, design, runs, r0 = _synthetic()
    j = tb.judge(HOLDS, ddot, obs, design, runs, r0)
    assert j["runs_judged"] == 4  # run 14: no peak, judged neither way
    assert j["runs_inside"] == 3 and j["fraction_inside"] == 0.75  # 10, 11, 13; 12 is 0.01 beyond
    assert j["runs_hypotheses_met"] == 2 and j["fraction_hypotheses_met"] == 0.5  # 10 (ḋ at dv counts), 12
    assert j["runs_inside_given_hypotheses"] == 1 and j["fraction_inside_given_hypotheses"] == 0.5
    assert j["outside_given_hypotheses"] == [12]
    assert j["channels_inside"] == 11 / 12
    assert j["runs_within_r0"] == 1 and j["fraction_runs_within_r0"] == 0.25  # 13 only (10's y: 1.0 > 0.6)
    assert j["said"] is None and j["verdict"] == "holds"


@pytest.mark.parametrize("verdict", ["unknown", "fails", "not applicable"])
def test_a_certificate_that_does_not_hold_gives_null_shares_and_says_its_verdict(verdict: str) -> None:
    cert = {**HOLDS, "verdict": verdict, "detail": "31694 boxes not proved", "measured_x1_bound": 5.0}
    j = tb.judge(cert, *_synthetic())
    for k in ("runs_inside", "fraction_inside", "channels_inside", "runs_hypotheses_met", "fraction_hypotheses_met",
              "runs_inside_given_hypotheses", "fraction_inside_given_hypotheses", "outside_given_hypotheses"):
        assert j[k] is None, k  # no count against a bound that is not proved, whatever it says
    assert f'"{verdict}"' in j["said"] and "31694 boxes" in j["said"]
    assert j["runs_judged"] == 4 and j["fraction_runs_within_r0"] == 0.25  # r0's share stays
    json.loads(strict_json.dumps(j))


def test_the_certificate_is_cached_in_the_folder_and_computed_again_only_for_what_changed(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec, out = _spec(tmp_path), tmp_path / "c"
    out.mkdir()
    fake = Fake()
    first = tb.certificate(spec, out, fake)
    assert len(fake.calls) == 2  # one per group: both controllers fly the same observer parameters
    (b1, b2, a, dl, dv, sub, period, noise), = [c for c in fake.calls if c[0] == 30.0]
    assert (b1, b2, a, dl, sub, period, noise) == (30.0, 50.0, 0.75, 1.5e-4, 1, 0.02, 0.0)
    assert dv == pytest.approx(0.0871, abs=1e-4)
    assert all(not g["cached"] for c in first["controllers"].values() for g in c.values())
    doc = json.loads((out / tb.FILE).read_text())  # strict JSON
    assert doc["version"] == tb.VERSION and len(doc["entries"]) == 2
    again = tb.certificate(spec, out, fake)
    assert len(fake.calls) == 2 and all(g["cached"] for c in again["controllers"].values() for g in c.values())
    assert again["controllers"]["neso"]["d1"]["measured_x1_bound"] == first["controllers"]["neso"]["d1"][
        "measured_x1_bound"]
    # a changed spec: the attitude sensor's noise changes group 1's n̄ alone
    noisy = cs.with_overrides(spec, {"sensor.noise_deg": [0.01, 0.01, 0.01]})
    tb.certificate(noisy, out, fake)
    assert len(fake.calls) == 3 and fake.calls[-1][0] == 30.0 and fake.calls[-1][-1] == pytest.approx(
        0.03 * units.DEG2RAD)
    # a changed controller: other group 2 gains
    gains = cs.with_overrides(noisy, {"controller_params.neso2[0]": 120.0})
    res = tb.certificate(gains, out, fake)
    assert len(fake.calls) == 4 and fake.calls[-1][0] == 120.0 and res["controllers"]["neso"]["d1"]["cached"]
    # a changed prover
    monkeypatch.setattr(tb, "prover_digest", lambda: "another prover")
    tb.certificate(gains, out, fake)
    assert len(fake.calls) == 6
    # a damaged file is computed again, not trusted
    (out / tb.FILE).write_text("{not json")
    tb.certificate(gains, out, fake)
    assert len(fake.calls) == 8


def _edit_first(out: Path, edit: Any) -> None:
    """The cache file with its first entry's certificate edited by ``edit`` (in place), written back."""
    doc = json.loads((out / tb.FILE).read_text())
    edit(doc["entries"][0]["certificate"])
    (out / tb.FILE).write_text(json.dumps(doc))


@pytest.mark.parametrize("edit", [
    lambda c: c.update(measured_x1_bound="abc"),  # not a number: the judgement's comparison raised
    lambda c: c.update(measured_x1_bound=None),  # "holds" without a bound
    lambda c: c.update(measured_x1_bound=-1.0),  # a bound no run can be inside
    lambda c: c.update(measured_x1_bound=True),
    lambda c: c.update(measured_x1_bound=c["measured_x1_bound"] * 2),  # not X1 + n̄ of its own inputs
    lambda c: c.update(dv=c["dv"] * 2),  # the certificate's dv overrode the inputs' in the judgement
    lambda c: c.update(noise=1.0),
    lambda c: c.update(verdict=5),
    lambda c: c.update(verdict="unknown"),  # an unknown with a bound still in it
    lambda c: c.clear(),
], ids=["string", "null", "negative", "bool", "not-x1-plus-n", "dv", "noise", "verdict-type", "unknown-bound",
        "empty"])
def test_a_hand_edited_cache_entry_is_computed_again_not_trusted(tmp_path: Path, edit: Any) -> None:
    spec, out = _spec(tmp_path), tmp_path / "c"
    out.mkdir()
    fake = Fake()
    first = tb.certificate(spec, out, fake)
    _edit_first(out, edit)
    again = tb.certificate(spec, out, fake)
    assert len(fake.calls) == 3  # the edited entry alone computed again
    for ctrl in ("neso", "backstepping"):
        for d in ("d1", "d2"):
            assert again["controllers"][ctrl][d]["measured_x1_bound"] == first["controllers"][ctrl][d][
                "measured_x1_bound"]
            assert again["controllers"][ctrl][d]["dv"] == first["controllers"][ctrl][d]["dv"]


def test_a_cache_file_with_a_non_finite_token_is_computed_again(tmp_path: Path) -> None:
    spec, out = _spec(tmp_path), tmp_path / "c"
    out.mkdir()
    fake = Fake()
    tb.certificate(spec, out, fake)
    text = (out / tb.FILE).read_text()
    x1 = json.loads(text)["entries"][0]["certificate"]["measured_x1_bound"]
    (out / tb.FILE).write_text(text.replace(json.dumps(x1), "NaN", 1))  # Python's json reads it, RFC 8259 does not
    res = tb.certificate(spec, out, fake)
    assert len(fake.calls) == 4  # the file is not strict JSON: nothing in it is trusted
    assert all(isinstance(g["measured_x1_bound"], float) for c in res["controllers"].values() for g in c.values())
    json.loads((out / tb.FILE).read_text(), parse_constant=lambda t: pytest.fail(f"{t} in the rewritten file"))


def test_the_certificate_is_not_computed_where_its_hypotheses_cannot_hold(tmp_path: Path) -> None:
    fake = Fake()
    spec = cs.with_overrides(_spec(tmp_path), {"sensor.delay": 1})
    res = tb.certificate(spec, None, fake)
    assert not fake.calls
    g = res["controllers"]["neso"]["d2"]
    assert g["verdict"] == "not applicable" and "delayed" in g["detail"] and g["measured_x1_bound"] is None


def test_a_group_without_a_design_dv_says_condition_9_as_the_paper_states_it(tmp_path: Path) -> None:
    fake = Fake()
    spec = cs.with_overrides(_spec(tmp_path), {"controller_params.neso1[1]": 500.0})
    g = tb.certificate(spec, None, fake)["controllers"]["neso"]["d1"]
    assert [c[0] for c in fake.calls] == [100.0]  # group 1 not certified
    assert g["verdict"] == "not applicable" and g["measured_x1_bound"] is None
    # (9) is β1²/2 > β2 > dv; here β1²/2 = 450 <= β2 = 500 (the message said "β1²/2 < β2, fails")
    assert "β1²/2 > β2" in g["detail"] and "450" in g["detail"] and "500" in g["detail"], g["detail"]
    assert "β1²/2 < β2" not in g["detail"]


def test_a_group_without_a_design_dv_gives_none_not_nan_through_the_api(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(bounds, "noisy_sampled_bound", Fake())
    spec = cs.with_overrides(_spec(tmp_path), {"controller_params.neso1[1]": 500.0})
    c = runtime.run_campaign(spec, workers=1, theorem1_bound=True)
    b = c.theorem1_bound["neso"]["d1"]
    assert b.verdict == "not applicable" and b.dv is None  # it was nan: an undefined number is None
    assert c.summary["controllers"]["neso"]["theorem1_in_flight"]["d1"]["noisy_sampled_bound"]["dv"] is None


def test_an_unknown_certificate_keeps_no_bound_even_if_the_prover_gives_an_extent(tmp_path: Path) -> None:
    res = tb.certificate(_spec(tmp_path), None, Fake("unknown"))
    g = res["controllers"]["neso"]["d1"]
    assert g["verdict"] == "unknown" and g["x1_bound"] is None and g["measured_x1_bound"] is None


def test_the_sensor_error_of_a_spec_object_takes_its_base_changes_and_dispersions_as_flown(tmp_path: Path) -> None:
    assert cs.sensor_error(_spec(tmp_path)) == (0.0, 0.0)  # perfect sensors: n̄ = 0
    att, rate = cs.sensor_error("realism")
    assert att == pytest.approx(0.08 * units.DEG2RAD) and rate == pytest.approx(0.007)  # 3·0.01° + 0.05°
    assert cs.sensor_error(cs.load("realism")) == (att, rate)
    text = SPEC + """
[[dispersion]]
key = "sensor.bias_deg[1]"
dist = "uniform"
lo = -0.05
hi = 0.02

[[dispersion]]
key = "sensor.rate_noise_rad_s"
op = "scale"
dist = "uniform"
lo = 1.0
hi = 3.0
"""
    spec = cs.with_overrides(_spec(tmp_path, text), {"sensor.noise_deg": [0.02, 0.01, 0.01],
                                                     "sensor.rate_noise_rad_s": [0.001, 0.002, 0.001],
                                                     "sensor.rate_bias_rad_s": [0.0, 0.0, 0.003]})
    att, rate = cs.sensor_error(spec)
    # per channel 3σ + |bias|: γV 0.06°, β 0.03° + 0.05°; the largest
    assert att == pytest.approx(0.08 * units.DEG2RAD)
    # the scaled list: σ up to 3 × the base's per channel; z's bias 0.003 with 3·0.003
    assert rate == pytest.approx(max(9 * 0.002, 9 * 0.001 + 0.003))
    # a dataclass changed after loading is judged as it is
    assert cs.sensor_error(dataclasses.replace(spec, dispersions=[])) == pytest.approx(
        (0.06 * units.DEG2RAD, 3 * 0.001 + 0.003))


@pytest.mark.parametrize("bad", ["yes", 1, None, 0.0])
def test_the_api_flag_refuses_what_is_not_a_bool_before_flying(tmp_path: Path, bad: object) -> None:
    with pytest.raises(InputError, match=r"theorem1_bound must be True or False.*got"):
        runtime.run_campaign(_spec(tmp_path), workers=1, out=tmp_path / "c", theorem1_bound=bad)
    assert not (tmp_path / "c").exists()


def test_the_cli_flag_takes_no_value(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _spec(tmp_path)
    assert main(["campaign", str(tmp_path / "bound.toml"), "--out", str(tmp_path / "c"), "--theorem1-bound=yes"]) == 2
    assert "--theorem1-bound: ignored explicit argument 'yes'" in capsys.readouterr().err
    assert not (tmp_path / "c").exists()


def _recount(table: Any, ctrl: str, d: str, bound: float, dv: float) -> tuple[int, int]:
    t = table[table.controller == ctrl]
    obs = np.stack([t[f"obs_error_peak_{d}_{ax}"].to_numpy(dtype=float) for ax in "xyz"], axis=1)
    ddot = np.stack([t[f"ddot_peak_{d}_{ax}"].to_numpy(dtype=float) for ax in "xyz"], axis=1)
    return int((obs <= bound).all(axis=1).sum()), int((ddot <= dv).all(axis=1).sum())


@pytest.mark.parametrize("op, lo, hi", [("set", 1e-3, 1e-2), ("scale", 2.0, 5.0)])
def test_a_run_that_flew_another_linear_zone_width_does_not_meet_the_hypotheses(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, op: str, lo: float, hi: float) -> None:
    # δ leaves the design dv of eq. (28) unchanged: design_dv alone let such runs count as flying the
    # certified observer (all 4 runs "met the hypotheses" of the certificate proved at δ = 1.5e-4)
    _spec(tmp_path, SPEC + f"""
[[dispersion]]
key = "controller_params.neso1[3]"
op = "{op}"
dist = "uniform"
lo = {lo}
hi = {hi}
""")
    fake = Fake(x1={30.0: 1.0, 100.0: 1.0})
    monkeypatch.setattr(bounds, "noisy_sampled_bound", fake)
    c = runtime.run_campaign(tmp_path / "bound.toml", workers=1, theorem1_bound=True)
    table = c.table[c.table.controller == "neso"]
    assert table["design_dv_d1"].nunique() == 1  # the same design dv as the certificate's
    d1, d2 = c.theorem1_bound["neso"]["d1"], c.theorem1_bound["neso"]["d2"]
    assert d1.runs_judged == 4 and d1.fraction_hypotheses_met == 0.0 and d1.fraction_inside_given_hypotheses is None
    assert d1.fraction_inside == 1.0  # inside the bound is what was measured, whatever flew
    assert d2.runs_judged == 4 and d2.fraction_hypotheses_met == 1.0  # group 2 flew its certified observer
    raw = c.summary["controllers"]["neso"]["theorem1_in_flight"]["d1"]["noisy_sampled_bound"]
    assert raw["runs_hypotheses_met"] == 0 and raw["runs_flew_certified_observer"] == 0


def test_the_cli_campaign_with_the_bound_counts_the_runs_as_the_table_says(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    _spec(tmp_path)
    # X1 among backstepping's group 1 peaks (1.45e-3 to 1.74e-3 rad), so that its count is neither 0 nor all
    fake = Fake(x1={30.0: 1.6e-3, 100.0: 1.0})
    monkeypatch.setattr(bounds, "noisy_sampled_bound", fake)
    out = tmp_path / "c"
    argv = ["campaign", str(tmp_path / "bound.toml"), "--out", str(out), "--workers", "1", "--theorem1-bound",
            "--json"]
    assert main(argv) == 0
    s = json.loads(capsys.readouterr().out)
    assert len(fake.calls) == 2 and (out / tb.FILE).exists()
    table = pq.read_table(out / engine.TABLE).to_pandas()
    for ctrl in ("neso", "backstepping"):
        for d in ("d1", "d2"):
            b = s["controllers"][ctrl]["theorem1_in_flight"][d]["noisy_sampled_bound"]
            inside, met = _recount(table, ctrl, d, b["measured_x1_bound"], b["dv"])
            assert (b["runs_inside"], b["runs_hypotheses_met"], b["runs_judged"]) == (inside, met, 4)
    assert 0 < s["controllers"]["backstepping"]["theorem1_in_flight"]["d1"]["noisy_sampled_bound"]["runs_inside"] < 4
    assert json.loads((out / "summary.json").read_text())["controllers"] == s["controllers"]
    report = (out / "report.md").read_text()
    assert "Theorem 1 as proven for the observer that flew" in report and "| d2 | holds | 8.662 |" in report
    # a resume reads it back (the folder's file, as the same command again would: test above)
    assert tb.certificate(runner.load(tmp_path / "bound.toml"), out, fake)["controllers"]["neso"]["d2"]["cached"]
    assert len(fake.calls) == 2


def test_the_api_returns_the_typed_judgement_and_a_certificate_that_is_unknown_gives_nulls(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(bounds, "noisy_sampled_bound", Fake("unknown"))
    spec = dataclasses.replace(_spec(tmp_path), controllers=("neso",), runs=2)
    c = runtime.run_campaign(spec, workers=1, theorem1_bound=True)
    b = c.theorem1_bound["neso"]["d1"]
    assert isinstance(b, runtime.Theorem1Bound) and b.verdict == "unknown" and b.detail == "budget spent"
    assert b.fraction_inside is None and b.fraction_inside_given_hypotheses is None and b.runs_judged == 2
    assert b.noise == 0.0 and b.dv == pytest.approx(0.0871, abs=1e-4)
    assert runtime.run_campaign(spec, workers=1).theorem1_bound == {}


@pytest.mark.slow  # the real certificate of group 1, noise-free (about 15 s): `make test-slow`
def test_a_small_campaign_with_the_real_certificate(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # group 1 through the real prover; group 2's (about a minute) by the fake, to keep the slow suite small
    real, fake = bounds.noisy_sampled_bound, Fake()

    def certify(b1: float, *rest: Any) -> dict[str, Any]:
        return real(b1, *rest) if b1 == 30.0 else fake(b1, *rest)

    monkeypatch.setattr(bounds, "noisy_sampled_bound", certify)
    spec = dataclasses.replace(_spec(tmp_path), controllers=("neso",), runs=3)
    c = runtime.run_campaign(spec, workers=1, out=tmp_path / "c", theorem1_bound=True)
    b = c.theorem1_bound["neso"]["d1"]
    assert len(fake.calls) == 1 and b.verdict in ("holds", "unknown", "fails")
    if b.verdict == "holds":  # as measured: X1 = 3.9e-4 rad (1.9 r0), and the runs' |z1 − y| near 5e-6 rad
        assert b.x1_bound is not None and b.measured_x1_bound == b.x1_bound > 0  # n̄ = 0
        assert b.fraction_inside == 1.0 and b.runs_judged == 3
    else:
        assert b.fraction_inside is None
    doc = json.loads((tmp_path / "c" / tb.FILE).read_text())
    assert len(doc["entries"]) == 2 and "Theorem 1 as proven" in (tmp_path / "c" / "report.md").read_text()
