"""Scenario and campaign spec objects changed after loading: their documents read back to the same
object, and a change that breaks a file's rule is refused by name before anything flies."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import runtime
from model import controller_params as cp
from model.layout import IDX, LOOP_PARAM_NAMES
from runtime.campaign import runner, sampling
from runtime.campaign import spec as cs
from runtime.errors import InputError
from runtime.sim import scenario as scn


def same_scenario(a: scn.Scenario, b: scn.Scenario) -> None:
    """Every field of ``b`` that of ``a`` (its angles to within their degree conversions)."""
    for f in dataclasses.fields(a):
        if f.name == "source":  # where it was read from: the file, or the object
            continue
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            # the angles pass through degrees and back: at most a rounding of each conversion
            np.testing.assert_allclose(y, x, rtol=1e-15, atol=0, err_msg=f.name)
        else:
            assert y == x, f.name


def _run_scenarios() -> list[scn.Scenario]:
    """Every shipped scenario and the first runs of each shipped spec, of each of its controllers:
    every key a file or a dispersion sets."""
    out = [scn.load(n) for n in scn.shipped()]
    for name in cs.shipped():
        spec = dataclasses.replace(runner.load(name), runs=8)
        base, values = runner.base_document(spec), sampling.samples(spec)
        out += [scn.parse(runner.document_for(spec, base, values[i], i, c), f"{name} run {i}")
                for c in spec.controllers for i in range(spec.runs)]
    return out


def test_a_scenario_s_document_parses_back_to_it() -> None:
    scenarios = _run_scenarios()
    assert any(s.plant_ramps for s in scenarios) or any(s.noise_sigma.any() for s in scenarios)
    for sc in scenarios:
        same_scenario(sc, scn.parse(scn.to_document(sc), "back"))
        _identical(scn.check(sc), sc)  # what flies is the object, its values untouched


def _identical(a: scn.Scenario, b: scn.Scenario) -> None:
    """Every field of ``a`` equal to ``b``'s, bit for bit, and of the same type."""
    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        assert type(x) is type(y), f.name
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and np.array_equal(x, y), f.name
        else:
            assert x == y, f.name


def _loop_param(name: str, value: float) -> Callable[[scn.Scenario], None]:
    return lambda s: s.loop_params.__setitem__(LOOP_PARAM_NAMES.index(name), value)


@pytest.mark.parametrize("change,needle", [
    (lambda s: s.params.__setitem__(cp.OFFSET["period"], -1.0), "[controller_params] period_s = -1.0 must satisfy"),
    (lambda s: s.x0.__setitem__(IDX["H"], np.nan), "[initial] altitude_m must be a finite number, got nan"),
    (lambda s: s.x0.__setitem__(IDX["beta"], 2.0), "[initial] beta_deg must satisfy |beta_deg| < 90"),
    (lambda s: setattr(s, "duration", 30.01), "duration_s = 30.01 s must be a positive whole multiple of the period"),
    (lambda s: setattr(s, "x0", [1.0, 2.0]), "field x0 must be 12 real numbers (a list, tuple or array), got "
                                             "[1.0, 2.0]"),
    (lambda s: setattr(s, "md_form", "wobble"), "[disturbance] form must be one of"),
    (lambda s: s.noise_sigma.__setitem__(0, -1.0), "[sensor] noise_deg must hold standard deviations >= 0"),
    (lambda s: setattr(s, "plant_ramps", [(99, 1.0, 0.0, 1.0)]), "plant_ramps[0] must be (an index into PLANT_PARAM"),
    (lambda s: setattr(s, "plant_ramps", [7]), "plant_ramps[0] must be (an index into PLANT_PARAM"),
    (lambda s: setattr(s, "plant_ramps", [(3, 1.0, -1.0, 1.0)]), "start_s and duration_s must be >= 0"),
    (lambda s: setattr(s, "controller", "pid"), "key 'controller' must be \"neso\" or \"backstepping\""),
    (lambda s: s.params.__setitem__(cp.OFFSET["use_neso"], 0.0), "field controller = 'neso' but params' use_neso = 0 "
                                                                 "(the other controller's)"),
    (_loop_param("sensor_delay", 0.5), "[sensor] delay must be 0 or 1 (periods), got 0.5"),
    (_loop_param("act_tau_y", -0.1), "gives act_tau_y = -0.1, which must satisfy"),
])
def test_a_changed_scenario_object_is_refused_by_name_before_it_flies(change: Callable[[scn.Scenario], None],
                                                                      needle: str) -> None:
    sc = scn.load("nominal")
    change(sc)
    with pytest.raises(scn.ScenarioError) as exc:
        runtime.fly(sc)
    assert str(exc.value).startswith("Scenario 'nominal'") and needle in str(exc.value)


def test_a_scenario_object_changed_within_the_rules_flies_as_the_file_would() -> None:
    sc = scn.load("nominal")
    sc.md = sc.md * 0.5
    f = runtime.fly(sc)
    g = runtime.fly("nominal", overrides={"disturbance.moment_N_m": (scn.load("nominal").md * 0.5).tolist()})
    np.testing.assert_array_equal(f.result.x, g.result.x)
    _identical(f.scenario, sc)


def test_a_spec_s_document_parses_back_to_it() -> None:
    for name in cs.shipped():
        spec = runner.load(name)
        back = cs.parse(cs.to_document(spec), spec.source)
        assert dataclasses.replace(back, text=spec.text) == spec and cs.check(spec) == spec


@pytest.mark.parametrize("change,needle", [
    ({"batch_size": 0}, "key 'batch_size' must be an integer with 1 <= batch_size <= 10000, got 0"),
    ({"seed": -1}, "key 'seed' must be an integer with 0 <= seed < 2**63, got -1"),
    ({"criteria": {"bogus": 1.0}}, "unknown criterion 'bogus' in [criteria]"),
    ({"controllers": ("pid",)}, "key 'controllers' must be a list of distinct names"),
    ({"sampler": "grid"}, "key 'sampler' must be one of"),
])
def test_a_changed_spec_object_is_refused_by_name_before_it_flies(change: dict[str, Any], needle: str) -> None:
    spec = dataclasses.replace(runner.load("standard"), **change)
    with pytest.raises(InputError) as exc:
        runtime.run_campaign(spec, runs=2, workers=1)
    assert str(exc.value).startswith("CampaignSpec 'standard'") and needle in str(exc.value)


def test_a_spec_object_whose_dispersion_makes_no_valid_scenario_is_refused() -> None:
    spec = runner.load("standard")
    d = spec.dispersions[0]
    bad = dataclasses.replace(d, key="plant.moment_scale", op="set", dist="uniform", args={"lo": -5.0, "hi": -4.0})
    with pytest.raises(InputError, match="the dispersions make an invalid scenario"):
        runtime.run_campaign(dataclasses.replace(spec, dispersions=[bad, *spec.dispersions[1:]]), runs=2, workers=1)


def test_a_spec_object_with_a_dispersion_given_as_a_table_flies_as_the_file_would() -> None:
    spec = dataclasses.replace(runner.load("standard"), controllers=("neso",))
    d = spec.dispersions[0]
    as_table = dataclasses.replace(spec, dispersions=[{"key": d.key, "op": d.op, "dist": d.dist, **d.args},
                                                      *spec.dispersions[1:]])
    assert cs.check(as_table) == spec
    a, b = (runtime.run_campaign(s, runs=2, workers=1).table for s in (as_table, spec))
    assert a.equals(b)
