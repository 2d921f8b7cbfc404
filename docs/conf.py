"""Sphinx configuration of the documentation site (``make docs``: warnings are errors)."""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import runtime  # noqa: E402 (after the path: the checkout's package, its installed version)

project = "HGV NESO-assisted backstepping attitude control"
author = "the project's developers"
copyright = f"2026, {author}"  # noqa: A001 (Sphinx's name for the footer's holder)
release = version = runtime.__version__
# myst_nb: MyST Markdown (it includes myst_parser) and the gallery's notebooks, shown with the outputs
# they were saved with (make notebooks runs them; the site never does)
extensions = ["myst_nb", "sphinx.ext.autodoc", "sphinx.ext.napoleon"]
nb_execution_mode = "off"
# the API's numpydoc sections (Parameters, Returns, Examples; a result type's Attributes as fields)
napoleon_google_docstring = False
napoleon_use_ivar = True
source_suffix = {".md": "myst-nb", ".ipynb": "myst-nb", ".rst": "restructuredtext"}
exclude_patterns = ["_build", "README.md"]
myst_heading_anchors = 3
# $...$ and $$...$$ typeset (MathJax), with amsmath environments (cases, aligned)
myst_enable_extensions = ["dollarmath", "amsmath"]
autodoc_member_order = "bysource"
autodoc_typehints = "description"
# furo: a maintained theme whose code blocks scroll instead of being cut at the page's edge
html_theme = "furo"
html_title = f"{project} {release}"
