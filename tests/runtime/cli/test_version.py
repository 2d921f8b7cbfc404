"""``--version`` and ``runtime.__version__``: the installed package's version, from its metadata."""

from __future__ import annotations

import tomllib
from importlib import metadata
from pathlib import Path

import pytest

import runtime
from runtime.cli.main import main

ROOT = Path(__file__).resolve().parents[3]


def test_the_version_is_the_project_s_in_every_place(capsys: pytest.CaptureFixture[str]) -> None:
    want = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert runtime.__version__ == metadata.version("hgv-neso-control") == want
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0 and capsys.readouterr().out.strip() == f"hgv-neso-control {want}"
