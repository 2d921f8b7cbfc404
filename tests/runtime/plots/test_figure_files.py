"""A figure written through ``save``: without a choice the PNG it always was, byte for byte; with one, a
file of that format (its suffix and its content) at that resolution, and the path returned is the file's."""

from __future__ import annotations

import io
import struct
from pathlib import Path

from matplotlib.figure import Figure

from runtime.figure_format import check, writing_as
from runtime.plots import subplots
from runtime.plots.figure_files import save


def png_size(path: Path) -> tuple[int, int]:
    """A PNG's width and height in pixels (its IHDR chunk), after its signature."""
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n", (path, head[:8])
    w, h = struct.unpack(">II", head[16:24])
    return int(w), int(h)


def _figure() -> Figure:
    fig, ax = subplots(figsize=(4, 3))
    ax.plot([0, 1, 2], [0, 1, 4], label="x²")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("x [m]")
    return fig


def test_without_a_choice_the_png_is_the_one_savefig_writes_at_the_figures_own_dpi(tmp_path: Path) -> None:
    path = save(_figure(), tmp_path / "a.png", 90)
    assert path == tmp_path / "a.png" and png_size(path) == (360, 270)
    direct = _figure()
    direct.tight_layout()
    buf = io.BytesIO()
    direct.savefig(buf, dpi=90, format="png")  # what save wrote before the choice existed
    assert path.read_bytes() == buf.getvalue()
    with writing_as(check("png")):  # the default chosen explicitly: the same file
        assert save(_figure(), tmp_path / "b.png", 90).read_bytes() == buf.getvalue()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png", "b.png"]


def test_a_chosen_format_is_the_files_suffix_and_content(tmp_path: Path) -> None:
    for fmt, magic in (("svg", b"<svg"), ("pdf", b"%PDF")):
        with writing_as(check(fmt)):
            path = save(_figure(), tmp_path / "fig05_command.png", 100)
        assert path == tmp_path / f"fig05_command.{fmt}"
        head = path.read_bytes()[:400]
        assert (head.startswith(magic) if fmt == "pdf" else magic in head), head[:80]
        assert sorted(p.name for p in tmp_path.iterdir()) == [f"fig05_command.{fmt}"]  # the earlier format's gone


def test_a_chosen_dpi_sets_a_pngs_size(tmp_path: Path) -> None:
    with writing_as(check("png", 50)):
        small = save(_figure(), tmp_path / "small.png", 110)
    with writing_as(check("png", 300)):
        large = save(_figure(), tmp_path / "large.png", 110)
    assert png_size(small) == (200, 150) and png_size(large) == (1200, 900)
    assert png_size(save(_figure(), tmp_path / "own.png", 110)) == (440, 330)
