"""Property tests of the vehicle parser: documents mutated from B1's file (hypothesis).

Whatever the mutation, parsing either gives a vehicle or raises VehicleError naming the file; a
misspelt key at any depth is always refused by its name.
"""

from __future__ import annotations

import math
import os
import tomllib

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from model.vehicle import VEHICLE_DIR, VehicleError, parse_vehicle
from tests.parser_mutations import any_mutation, misspelt

B1 = tomllib.loads((VEHICLE_DIR / "b1.toml").read_text())
SETTINGS = settings(max_examples=int(os.environ.get("HGV_PROPERTY_EXAMPLES", "200")), deadline=None)


@SETTINGS
@given(data=st.data())
def test_a_misspelt_key_at_any_depth_is_refused_by_name(data: st.DataObject) -> None:
    doc, new = data.draw(misspelt(B1))
    with pytest.raises(VehicleError, match=new):
        parse_vehicle(doc, "mutated.toml")


@SETTINGS
@given(data=st.data())
def test_any_value_of_any_type_gives_a_vehicle_or_a_named_refusal(data: st.DataObject) -> None:
    doc = data.draw(any_mutation(B1))
    try:
        v = parse_vehicle(doc, "mutated.toml")
    except VehicleError as exc:
        assert str(exc).startswith("mutated.toml: "), exc
        return
    assert v.mass > 0 and all(i > 0 for i in v.inertia) and all(math.isfinite(t) for t in v.table_mach)
