"""US76 against docs/plant.md §6 and its behaviour outside the model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from model.atmosphere import BASES, G0, R_AIR, Z_TOP
from model.interface import atmosphere_function
from runtime.backend.binding import Library
from runtime.cli.main import main

# z [km], T [K], p [Pa], rho [kg/m^3], a [m/s] (docs/plant.md §6)
TABLE = [
    (20, 216.65, 5529.3, 8.891e-2, 295.1),
    (30, 226.51, 1197.0, 1.841e-2, 301.7),
    (35, 236.51, 574.59, 8.4634e-3, 308.3),
    (40, 250.35, 287.14, 3.9957e-3, 317.2),
    (50, 270.65, 79.779, 1.0269e-3, 329.8),
    (60, 247.02, 21.959, 3.0968e-4, 315.1),
]


def sig4(a: float, b: float) -> bool:
    """Equal to four significant digits (b is the table value)."""
    return abs(a - b) <= 0.5 * 10 ** (math.floor(math.log10(abs(b))) - 3)


@pytest.mark.parametrize("z_km,T,p,rho,a", TABLE)
def test_us76_matches_table_to_four_digits(lib: Library, z_km: float, T: float, p: float, rho: float, a: float) -> None:
    for label, res in (("casadi", atmosphere_function()(z_km * 1000.0)),
                       ("c", list(lib["hgv_atmosphere"](altitude=z_km * 1000.0).values()))):
        got = [float(np.asarray(v).ravel()[0]) for v in res]
        for name, g, want in zip(("T", "p", "rho", "a"), got[:4], (T, p, rho, a)):
            assert sig4(g, want), f"{label}: {name}({z_km} km) = {g}, table {want}"
        assert got[4] == 1.0


def _us76_pressure_by_layer(z: float) -> float:
    """US76 pressure [Pa] from the layer formulas with libm's pow (independent of the model's selection)."""
    hg = 6_356_766.0 * z / (6_356_766.0 + z)
    for hb, ht, lapse, tb, pb in BASES:
        if hg <= ht:
            if lapse == 0.0:
                return pb * math.exp(-G0 * (hg - hb) / (R_AIR * tb))
            return pb * math.pow((tb + lapse * (hg - hb)) / tb, -G0 / (R_AIR * lapse))
    raise AssertionError(z)


def test_pressure_equals_the_layer_formulas(lib: Library) -> None:
    zs = np.linspace(0.0, Z_TOP, 4001)
    want = np.array([_us76_pressure_by_layer(float(z)) for z in zs])
    got_py = np.array([float(atmosphere_function()(z)[1]) for z in zs[::40]])
    got_c = np.array([lib["hgv_atmosphere"](altitude=float(z))["pressure"][0] for z in zs])
    np.testing.assert_allclose(got_c, want, rtol=1e-14, atol=0)
    np.testing.assert_allclose(got_py, want[::40], rtol=1e-14, atol=0)


def test_layers_are_continuous() -> None:
    f = atmosphere_function()
    # geometric altitudes of the geopotential layer boundaries
    r0 = 6_356_766.0
    for hb in (11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0):
        z = r0 * hb / (r0 - hb)
        lo = np.array([float(v) for v in f(z - 1e-6)][:4])
        hi = np.array([float(v) for v in f(z + 1e-6)][:4])
        np.testing.assert_allclose(lo, hi, rtol=1e-9, err_msg=f"jump at Hg = {hb} m")


@pytest.mark.parametrize("z", [-1.0, Z_TOP + 1.0, 120_000.0])
def test_outside_the_model_is_nan_and_flagged(lib: Library, z: float) -> None:
    res = lib["hgv_atmosphere"](altitude=z)
    assert res["in_range"][0] == 0.0
    for k in ("temperature", "pressure", "density", "speed_of_sound"):
        assert np.isnan(res[k][0]), f"{k} at z = {z} m must be NaN, got {res[k][0]}"


def test_top_of_model_is_inside(lib: Library) -> None:
    res = lib["hgv_atmosphere"](altitude=Z_TOP)
    assert res["in_range"][0] == 1.0
    assert res["temperature"][0] == pytest.approx(186.946, abs=1e-3)  # US76 at 86 km


def test_cli_atmosphere_json(capsys: pytest.CaptureFixture[str]) -> None:
    import json

    assert main(["atmosphere", "--altitude", "50000", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= {"density_kg_m3", "pressure_Pa", "temperature_K", "speed_of_sound_m_s"}
    assert sig4(out["density_kg_m3"], 1.0269e-3)


@pytest.mark.parametrize("z", ["-5", "90000", "nan"])
def test_cli_atmosphere_rejects_altitude_outside(capsys: pytest.CaptureFixture[str], z: str) -> None:
    assert main(["atmosphere", "--altitude", z]) == 2
    err = capsys.readouterr().err
    assert "altitude" in err and ("outside the atmosphere model" in err or "finite" in err)
