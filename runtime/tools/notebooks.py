"""The gallery notebooks (``examples/notebooks/*.ipynb``), executed with their outputs kept.

``python -m runtime.tools.notebooks [NAME ...]`` (``make notebooks``) runs each notebook top to
bottom in a fresh kernel, in a temporary working folder, and writes it back with its outputs (the
figures inline), so that the site shows them as they ran. The tests run the same notebooks in a
kernel of the installed wheel (:func:`execute` with ``python`` and ``env``) and require that no
cell raises and that each notebook shows its figures.

Needs ``nbclient``, ``nbformat`` and ``ipykernel`` (the ``test`` extra).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

#: The gallery's folder.
GALLERY = Path(__file__).resolve().parents[2] / "examples" / "notebooks"
#: The longest a cell may run [s] (a campaign of a few hundred runs, a tuning).
CELL_TIMEOUT_S = 900


def notebooks() -> list[Path]:
    """The gallery's notebooks, in their order (their names start with a number)."""
    return sorted(GALLERY.glob("*.ipynb"))


def execute(path: Path, python: str | None = None, env: Mapping[str, str] | None = None) -> Any:
    """``path`` run top to bottom in a fresh kernel (``python``: that interpreter's, with ``env``;
    default this one's), in a temporary working folder; returns the executed notebook. A cell that
    raises raises ``nbclient.exceptions.CellExecutionError`` naming it."""
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    with tempfile.TemporaryDirectory() as tmp:
        kernels = Path(tmp) / "kernels" / "gallery"
        kernels.mkdir(parents=True)
        # a kernel spec of its own: the interpreter (a wheel's, in the tests) and its environment
        (kernels / "kernel.json").write_text(json.dumps({
            "argv": [python or sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
            "display_name": "gallery", "language": "python", "env": dict(env or {})}))
        work = Path(tmp) / "work"
        work.mkdir()
        old = os.environ.get("JUPYTER_PATH")
        os.environ["JUPYTER_PATH"] = tmp
        try:
            NotebookClient(nb, timeout=CELL_TIMEOUT_S, kernel_name="gallery", record_timing=False,
                           resources={"metadata": {"path": str(work)}}).execute()
        finally:
            if old is None:
                os.environ.pop("JUPYTER_PATH", None)
            else:
                os.environ["JUPYTER_PATH"] = old
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    return nb


def images(nb: Any) -> int:
    """How many figures the executed notebook ``nb`` shows (PNG outputs)."""
    return sum(1 for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
               if "image/png" in o.get("data", {}))


def main(argv: list[str] | None = None) -> int:
    """Execute the named notebooks (default: all) and write each back with its outputs."""
    import nbformat

    ap = argparse.ArgumentParser(prog="python -m runtime.tools.notebooks", description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help="notebook file names (default: every notebook of the gallery)")
    opts = ap.parse_args(argv)
    chosen = [GALLERY / n for n in opts.names] if opts.names else notebooks()
    for path in chosen:
        nb = execute(path)
        nbformat.write(nb, path)
        print(f"wrote {path} ({images(nb)} figures)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
