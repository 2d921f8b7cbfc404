"""Property tests of the campaign spec parser: documents mutated from the shipped specs (hypothesis).

Whatever the mutation, parsing either gives a spec or raises SpecError with a message naming the
file, and a spec's document (what a CampaignSpec object is checked by) parses back to it; a
misspelt key is always refused by its name.
"""

from __future__ import annotations

import dataclasses
import os
import tomllib
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from runtime.campaign.spec import SPEC_DIR, SpecError, parse, shipped, to_document
from tests.parser_mutations import any_mutation, misspelt

DOCS = {n: tomllib.loads((SPEC_DIR / f"{n}.toml").read_text()) for n in shipped()}
SETTINGS = settings(max_examples=int(os.environ.get("HGV_PROPERTY_EXAMPLES", "150")), deadline=None)


def _parse_or_refuse(doc: dict[str, Any]) -> None:
    try:
        spec = parse(doc, "mutated.toml")
    except SpecError as exc:
        assert str(exc).startswith("mutated.toml: "), exc
        return
    assert 1 <= spec.batch_size and 1 <= spec.runs and spec.controllers
    assert dataclasses.replace(parse(to_document(spec), "mutated.toml"), text=spec.text) == spec


@pytest.mark.parametrize("name", DOCS)
@SETTINGS
@given(data=st.data())
def test_a_misspelt_key_is_refused_by_name(name: str, data: st.DataObject) -> None:
    doc, new = data.draw(misspelt(DOCS[name]))
    with pytest.raises(SpecError, match=f"'{new}'"):
        parse(doc, "mutated.toml")


@pytest.mark.parametrize("name", DOCS)
@SETTINGS
@given(data=st.data())
def test_any_value_of_any_type_gives_a_spec_or_a_named_refusal(name: str, data: st.DataObject) -> None:
    _parse_or_refuse(data.draw(any_mutation(DOCS[name])))
