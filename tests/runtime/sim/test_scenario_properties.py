"""Property tests of the scenario parser: documents mutated from the shipped ones (hypothesis).

Whatever the mutation, parsing either gives a valid scenario or raises ScenarioError with a
message naming the file, and a valid one's document parses back to it; a misspelt key at any
depth is always refused by its name.
"""

from __future__ import annotations

import os
import tomllib
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from runtime import validation
from runtime.sim.scenario import SCENARIO_DIR, ScenarioError, parse, to_document
from tests.parser_mutations import any_mutation, misspelt
from tests.runtime.sim.test_scenario_objects import same_scenario

DOCS = {n: tomllib.loads((SCENARIO_DIR / f"{n}.toml").read_text()) for n in ("nominal", "backstepping", "low-fast")}
SETTINGS = settings(max_examples=int(os.environ.get("HGV_PROPERTY_EXAMPLES", "150")), deadline=None)


def _parse_or_refuse(doc: dict[str, Any]) -> None:
    try:
        sc = parse(doc, "mutated.toml")
    except ScenarioError as exc:
        assert str(exc).startswith("mutated.toml: "), exc
        return
    assert not validation.controller_param_violations(sc.params)
    assert validation.state_violations(sc.x0) == []
    assert 1 <= sc.steps <= validation.MAX_SAMPLES
    same_scenario(sc, parse(to_document(sc), "back"))  # what a Scenario object is checked by


@pytest.mark.parametrize("name", DOCS)
@SETTINGS
@given(data=st.data())
def test_a_misspelt_key_at_any_depth_is_refused_by_name(name: str, data: st.DataObject) -> None:
    doc, new = data.draw(misspelt(DOCS[name]))
    with pytest.raises(ScenarioError, match=f"'{new}'"):
        parse(doc, "mutated.toml")


@pytest.mark.parametrize("name", DOCS)
@SETTINGS
@given(data=st.data())
def test_any_value_of_any_type_gives_a_scenario_or_a_named_refusal(name: str, data: st.DataObject) -> None:
    _parse_or_refuse(data.draw(any_mutation(DOCS[name])))
