"""The embeddable build keeps the controller and drops the plant and the whole-run machinery."""

from __future__ import annotations

from pathlib import Path

from runtime.embedded import gates as harness


def test_embeddable_build_keeps_only_what_flight_software_needs(tmp_path: Path) -> None:
    rep = harness.footprint(tmp_path)
    for needed in ("hgv_fsw_init", "hgv_fsw_step", "hgv_controller_step", "hgv_controller_init",
                   "hgv_param_check", "hgv_input_check"):
        assert needed in rep["kept_functions"], needed
    assert rep["not_embedded_present"] == []
    assert 0 < rep["Os"]["total_bytes"] < rep["O2"]["total_bytes"]
