"""The FMUs built once per test session (per xdist worker) into a private folder, and extracted."""

from __future__ import annotations

from pathlib import Path

import pytest

FMPY_MISSING = "fmpy is not installed (pip install '.[fmu]')"


@pytest.fixture(scope="session")
def fmus(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    pytest.importorskip("fmpy", reason=FMPY_MISSING)
    from runtime.embedded import fmu_build

    return fmu_build.build(tmp_path_factory.mktemp("fmu"))


@pytest.fixture(scope="session")
def unzipped(fmus: dict[str, Path], tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    from runtime.embedded.fmu_cosim import extract

    base = tmp_path_factory.mktemp("fmu_extracted")
    return {m: extract(p, base / m) for m, p in fmus.items()}
