"""Where the runtime finds its files: one home for every path.

In a checkout (or an editable install) the committed ``generated/`` folder sits beside the
packages and the library is built into ``build/``. In an installed wheel the same generated files
are package data (``runtime/_generated``) and the library is built into a per-user cache folder.
``HGV_LIBRARY`` names another library file (the tests point it at the one their session built).
"""

from __future__ import annotations

import os
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
ROOT = PACKAGE.parent
#: The flight-software wrapper and the C programs around it (C sources, shipped as package data).
HARNESS = PACKAGE / "embedded" / "c"
#: The shipped closed-loop scenarios.
SCENARIOS = PACKAGE / "sim" / "scenarios"
#: The shipped campaign specs.
CAMPAIGN_SPECS = PACKAGE / "campaign" / "specs"


def _generated() -> Path:
    checkout = ROOT / "generated"
    if (checkout / "MANIFEST.json").is_file():
        return checkout
    return PACKAGE / "_generated"


#: The committed generated code: hgv.c, hgv.h, hgv_layout.h, MANIFEST.json, the golden vectors.
GENERATED = _generated()
#: The golden vectors of the nominal run's controller steps.
GOLDEN = GENERATED / "golden_nominal.txt"


def build_dir() -> Path:
    """Where compiled artefacts go: ``build/`` in a checkout, a user cache folder otherwise."""
    if GENERATED == ROOT / "generated":
        return ROOT / "build"
    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    return cache / "hgv-neso-control"


def vehicle_libraries() -> Path:
    """Where the libraries of vehicles other than the committed one are generated and cached
    (:mod:`codegen.vehicle_library`): ``build_dir()/vehicles``."""
    return build_dir() / "vehicles"


def library() -> Path:
    """The shared library the runtime loads: ``$HGV_LIBRARY`` if set, else ``build_dir()/libhgv.so``."""
    env = os.environ.get("HGV_LIBRARY")
    return Path(env) if env else build_dir() / "libhgv.so"
