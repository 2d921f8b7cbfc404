"""Linear margins: a hand-checked discrete loop against its closed form and python-control, the
linearisation against the nonlinear step, and the reported gain margin making the loop marginal."""

from __future__ import annotations

import math
from pathlib import Path

import control
import numpy as np
import pytest

from model import interface
from model.vehicle import load_vehicle
from runtime.clearance import margins as mg
from runtime.cli.main import main

A_POLE, K, T = 0.5, 0.8, 0.02


def _hand_loop() -> control.StateSpace:
    # L(z) = K / (z (z − a)): phase −180° where cos(ωT) = a/2, |L| = K there, so GM = 1/K exactly;
    # |L| = 1 where cos(ωT) = (1 + a² − K²)/(2a)
    return control.ss(control.tf([K], [1.0, -A_POLE, 0.0], T))


def test_a_hand_checked_loop_has_its_closed_form_margins() -> None:
    m = mg.margins_of(_hand_loop())
    w180 = math.acos(A_POLE / 2) / T
    assert m["gain_margin"] == pytest.approx(1 / K, rel=1e-9) and m["gain_margin_up"] == pytest.approx(1 / K, rel=1e-9)
    assert m["gain_margin_down"] is None
    assert m["phase_crossover_rad_s"] == pytest.approx(w180, rel=1e-9)
    wc = math.acos((1 + A_POLE**2 - K**2) / (2 * A_POLE))
    pm = 180.0 - math.degrees(wc) - math.degrees(math.atan2(math.sin(wc), math.cos(wc) - A_POLE))
    assert m["phase_margin_deg"] == pytest.approx(pm, rel=1e-9) and m["gain_crossover_rad_s"] == pytest.approx(wc / T)
    # python-control on the transfer function itself (its polynomial method) agrees
    gm, pmc, _, wpc, wgc, _ = control.stability_margins(control.tf([K], [1.0, -A_POLE, 0.0], T))
    assert (m["gain_margin"], m["phase_margin_deg"]) == pytest.approx((gm, pmc), rel=1e-6)
    assert (m["phase_crossover_rad_s"], m["gain_crossover_rad_s"]) == pytest.approx((wpc, wgc), rel=1e-6)
    # a disk margin is a guaranteed simultaneous gain-and-phase variation: inside the classical ones
    assert 0 < m["disk_gain_margin_dB"] <= m["gain_margin_dB"]
    assert 0 < m["disk_phase_margin_deg"] <= m["phase_margin_deg"]
    # and the closed loop z² − a z + k K with k = GM is marginal: its roots' product is k K = 1
    assert np.max(np.abs(np.roots([1.0, -A_POLE, m["gain_margin"] * K]))) == pytest.approx(1.0, rel=1e-9)
    # the locus crosses −180° at 1/GM = K, i.e. 20 log10(1/K) dB below 0: inside the region exactly when
    # that is less than its half-height
    assert m["enters_exclusion_region"] == (20 * math.log10(1 / K) < mg.EXCLUSION_DB)
    # the diamond itself: its centre is in, points past a corner are out
    deg = math.radians(1.0)
    assert mg.enters_exclusion(np.array([-1.0 + 0j]))
    assert not mg.enters_exclusion(np.array([10 ** (-6.1 / 20) * np.exp(1j * math.pi)]))  # 6.1 dB below
    assert not mg.enters_exclusion(np.array([np.exp(1j * (math.pi - 46 * deg))]))  # 46° from −180°, 0 dB
    assert mg.enters_exclusion(np.array([10 ** (2.9 / 20) * np.exp(1j * (math.pi - 22 * deg))]))


@pytest.fixture(scope="module")
def nominal() -> mg.Linearisation:
    return mg.linearise("nominal", 50_000.0, 5_000.0)


def test_the_linearisation_is_the_step_s_jacobian(nominal: mg.Linearisation) -> None:
    # the nonlinear closed-loop step from the converged point, moved a little along random directions,
    # against A (frozen flight condition and run lengths, as the linearisation has them)
    sc, x, ls, s, _ = mg.operating_point("nominal", 50_000.0, 5_000.0)
    f = interface.closed_loop_step_function(load_vehicle(sc.vehicle))

    def step(z: np.ndarray) -> np.ndarray:
        xx, cs = x.copy(), s.copy()
        xx[mg.ROTATION], ll, cs[mg.CONTINUOUS] = z[:6], z[6:15], z[15:]
        xn, lsn, sn, _ = f(xx, ll, cs, sc.command, sc.md, sc.params, sc.plant_params, sc.loop_params, np.zeros(6))
        return np.concatenate((np.asarray(xn).ravel()[mg.ROTATION], np.asarray(lsn).ravel(),
                               np.asarray(sn).ravel()[mg.CONTINUOUS]))

    z0 = np.concatenate((x[mg.ROTATION], ls, s[mg.CONTINUOUS]))
    rng = np.random.default_rng(1)
    for _ in range(3):
        d = rng.standard_normal(z0.size) * 1e-7
        lin = nominal.A @ d
        assert np.linalg.norm(step(z0 + d) - step(z0) - lin) <= 1e-3 * np.linalg.norm(lin)
    # each actuator input reaches the loop, and the command does not see it within the period
    assert nominal.B.shape == (z0.size, 3) and np.all(np.abs(nominal.B).sum(axis=0) > 0)


def test_the_paper_point_is_stable_and_its_gain_margins_are_marginal(nominal: mg.Linearisation) -> None:
    rep = mg.point_report(nominal)
    assert rep["stable"] and rep["spectral_radius"] < 1.0 and not rep["saturated_at_point"] and rep["settled"]
    for i, ch in enumerate(rep["channels"]):
        assert mg.spectral_radius_with_gain(nominal, i, 1.0) == pytest.approx(rep["spectral_radius"], rel=1e-9)
        for side in ("up", "down"):
            k, db = ch[f"gain_margin_{side}"], ch[f"gain_margin_{side}_dB"]
            assert (k is None) == (db is None)
            if k is not None:  # in dB too; then the time-domain check: marginal at the margin (within 5 %),
                # stable inside it
                assert db == pytest.approx(20 * math.log10(k), rel=1e-12) and (db > 0) == (k > 1)
                assert mg.spectral_radius_with_gain(nominal, i, k) == pytest.approx(1.0, abs=0.05)
                inside = k / 1.05 if k > 1 else k * 1.05
                assert mg.spectral_radius_with_gain(nominal, i, inside) < 1.0
        assert ch["phase_margin_deg"] > 0 and ch["disk_margin"] > 0


def test_cli_margins_writes_the_table_and_refuses_half_a_grid(tmp_path: Path,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["margins", "--altitude", "30000:40000:2", "--out", str(tmp_path / "m")]) == 2
    assert "--altitude and --speed go together" in capsys.readouterr().err
    assert main(["margins", "--altitude", "35000:35000:1", "--speed", "2600:2600:1", "--out", str(tmp_path / "g"),
                 "--json"]) == 0
    assert (tmp_path / "g" / "margins.csv").read_text().count("\n") == 4  # header and three channels
    # a point without trim is kept and marked, not dropped
    res = mg.margins_table([("none", 70_000.0, 2_000.0)], tmp_path / "n")
    assert res["points"][0]["trim"] is False and "no level-glide trim" in res["points"][0]["reason"]
    md = (tmp_path / "n" / "margins.md").read_text()
    assert "no trim" in md and res["points"][0]["reason"] in md  # the reason in the report, not only the JSON
    md = (tmp_path / "g" / "margins.md").read_text()
    assert "GM up (factor, dB)" in md and "GM down (factor, dB)" in md and "positive dB" in md
