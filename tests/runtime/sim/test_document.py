"""A scenario document's copy and key parsing (runtime/sim/document.py)."""

from __future__ import annotations

import copy
import tomllib
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from runtime.errors import InputError
from runtime.sim import document
from runtime.sim.scenario import SCENARIO_DIR

SCALARS = st.one_of(st.integers(), st.floats(allow_nan=False), st.text(max_size=4), st.booleans())
DOCS = st.recursive(SCALARS, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                       st.dictionaries(st.text(max_size=3), inner, max_size=3)),
                    max_leaves=20)


def _mutate_every_container(obj: Any) -> None:
    if isinstance(obj, dict):
        for v in list(obj.values()):
            _mutate_every_container(v)
        obj["__mutated__"] = 1
    elif isinstance(obj, list):
        for v in list(obj):
            _mutate_every_container(v)
        obj.append("__mutated__")


@settings(max_examples=200, deadline=None)
@given(doc=st.dictionaries(st.text(max_size=3), DOCS, max_size=4))
def test_a_copied_document_equals_a_deep_copy_and_shares_no_container(doc: dict[str, Any]) -> None:
    before = copy.deepcopy(doc)
    c = document.copy_document(doc)
    assert c == before
    _mutate_every_container(c)
    assert doc == before  # no table or list of the original changed


def test_a_shipped_scenario_copies_whole() -> None:
    doc = tomllib.loads((SCENARIO_DIR / "nominal.toml").read_text())
    assert document.copy_document(doc) == copy.deepcopy(doc)


def test_a_key_parses_alike_every_time_and_a_bad_one_is_refused_each_time() -> None:
    assert document.parse_key("controller_params.cmd_accel_rad_s2[2]") == ("controller_params", "cmd_accel_rad_s2", 2)
    assert document.parse_key("controller_params.cmd_accel_rad_s2[2]") == ("controller_params", "cmd_accel_rad_s2", 2)
    for _ in range(2):  # a refusal is not remembered as a result
        with pytest.raises(InputError, match="--set KEY must look like"):
            document.parse_key("plant..x", "--set KEY")
    with pytest.raises(InputError, match="got 3"):
        document.parse_key(3, "key")  # type: ignore[arg-type]
