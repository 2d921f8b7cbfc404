"""The embeddable build keeps the controller and drops the plant and the whole-run machinery."""

from __future__ import annotations

from pathlib import Path

import pytest

from runtime.embedded import gates as harness


def test_embeddable_build_keeps_only_what_flight_software_needs(tmp_path: Path) -> None:
    rep = harness.footprint(tmp_path, levels=("-Os",))  # the -O2 build beside it is the bench's (one compile less)
    for needed in ("hgv_fsw_init", "hgv_fsw_step", "hgv_controller_step", "hgv_controller_init",
                   "hgv_param_check", "hgv_input_check"):
        assert needed in rep["kept_functions"], needed
    assert rep["not_embedded_present"] == []
    assert 0 < rep["Os"]["total_bytes"] and rep["Os"]["within_aim"], rep["Os"]


@pytest.mark.parametrize("levels", [("-O2",), ("-Os", "-O3")])
def test_the_footprint_refuses_levels_without_the_embeddable_one(tmp_path: Path, levels: tuple[str, ...]) -> None:
    with pytest.raises(ValueError, match="levels must hold -Os"):
        harness.footprint(tmp_path, levels=levels)
