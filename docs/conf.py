"""Sphinx configuration of the documentation site (``make docs``: warnings are errors)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import runtime  # noqa: E402 (after the path: the checkout's package, its installed version)

project = "HGV NESO-assisted backstepping attitude control"
author = "the project's developers"
copyright = f"2026, {author}"  # noqa: A001 (Sphinx's name for the footer's holder)
release = version = runtime.__version__
# myst_nb: MyST Markdown (it includes myst_parser) and the gallery's notebooks, shown with the outputs
# they were saved with (make notebooks runs them; the site never does)
extensions = ["myst_nb", "sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx.ext.intersphinx"]
nb_execution_mode = "off"
# the API's numpydoc sections (Parameters, Returns, Examples; a result type's Attributes as fields)
napoleon_google_docstring = False
napoleon_use_ivar = True
source_suffix = {".md": "myst-nb", ".ipynb": "myst-nb", ".rst": "restructuredtext"}
exclude_patterns = ["_build", "README.md", "evidence/*.md"]  # evidence.md: included by howto/embedding.md
myst_heading_anchors = 3
# $...$ and $$...$$ typeset (MathJax), with amsmath environments (cases, aligned)
myst_enable_extensions = ["dollarmath", "amsmath"]
autodoc_member_order = "bysource"
autodoc_typehints = "description"
# Links to Python's, numpy's, pandas', matplotlib's and CasADi's documentation, each from an inventory
# committed under _inventories/ (its source and date: _inventories/SOURCES.toml and the dependencies page):
# the second element is a local file only, so a build downloads nothing (a missing file is a warning,
# an error under -W). CasADi publishes no inventory: runtime.tools.inventories writes its one.
INVENTORIES = {
    "python": "https://docs.python.org/3/",
    "numpy": "https://numpy.org/doc/stable/",
    "pandas": "https://pandas.pydata.org/docs/",
    "matplotlib": "https://matplotlib.org/stable/",
    "casadi": "https://web.casadi.org/",
}
intersphinx_mapping = {name: (site, f"_inventories/{name}.inv") for name, site in INVENTORIES.items()}
# furo: a maintained theme whose code blocks scroll instead of being cut at the page's edge
html_theme = "furo"
html_title = f"{project} {release}"
# The short names the docstrings' types use ("str or Path") and the annotations of names imported only
# for type checking ("pd.DataFrame", "Figure": autodoc cannot evaluate them), and the objects they stand for
SHORT_NAMES = {
    "Path": "pathlib.Path",
    "mapping": "collections.abc.Mapping",
    "sequence": "collections.abc.Sequence",
    "pd.DataFrame": "pandas.DataFrame",
    "Figure": "matplotlib.figure.Figure",
}


def _full_name(app: object, env: object, node: dict[str, str], contnode: object) -> None:
    """A Python reference to a short name that resolved nowhere in the site takes the full name, which
    intersphinx (its handler runs after this one) then links; the text shown stays as written."""
    if node.get("refdomain") == "py" and node.get("reftarget") in SHORT_NAMES:
        node["reftarget"] = SHORT_NAMES[node["reftarget"]]


def setup(app: Any) -> None:
    app.connect("missing-reference", _full_name, priority=400)  # intersphinx's runs at the default 500
