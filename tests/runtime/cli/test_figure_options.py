"""``--format png|svg|pdf`` and ``--dpi N`` on every command that draws, and on no other: a run in svg or
pdf writes files of that type and no PNG, its report and its output name them; ``--dpi`` sets a PNG's
size; the default writes the PNGs it always wrote; a bad value is refused naming the option."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from runtime.cli.main import build_parser, main
from tests.runtime.plots.test_figure_files import png_size

#: The commands that write figures.
DRAWING = {"run", "compare", "plant", "verify", "campaign", "rate-sweep", "worst-case", "envelope", "margins",
           "clearance-region"}
MAGIC = {"svg": b"<svg", "pdf": b"%PDF"}


def _is(path: Path, fmt: str) -> bool:
    """Whether ``path`` holds a file of ``fmt`` (its first bytes; an svg's after its XML prologue)."""
    head = path.read_bytes()[:400]
    return head.startswith(MAGIC[fmt]) if fmt == "pdf" else MAGIC[fmt] in head


def _figures(folder: Path) -> dict[str, list[str]]:
    """The figure files under ``folder`` by suffix."""
    out: dict[str, list[str]] = {}
    for p in sorted(folder.rglob("*")):
        if p.suffix in (".png", ".svg", ".pdf"):
            out.setdefault(p.suffix[1:], []).append(str(p.relative_to(folder)))
    return out


def test_the_commands_that_draw_have_the_options_and_the_others_none() -> None:
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    having = set()
    for name, p in sub.choices.items():
        opts = {o: a for a in p._actions for o in a.option_strings}
        if "--format" in opts:
            having.add(name)
            assert opts["--format"].choices == ("png", "svg", "pdf") and opts["--format"].default == "png"
            assert opts["--dpi"].default is None, name
        else:
            assert "--dpi" not in opts, name
    assert having == DRAWING


def test_a_run_in_svg_writes_svg_figures_and_no_png(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "--set", "duration_s=1", "--format", "svg", "--out", str(tmp_path / "r")]) == 0
    figs = _figures(tmp_path / "r")
    assert list(figs) == ["svg"] and len(figs["svg"]) == 15 and "fig05_command.svg" in figs["svg"]
    assert all(_is(tmp_path / "r" / f, "svg") for f in figs["svg"])
    assert "fig*.svg" in capsys.readouterr().out


def test_a_run_again_in_another_format_replaces_its_figures(tmp_path: Path) -> None:
    out = tmp_path / "r"
    assert main(["plant", "--duration", "1", "--out", str(out)]) == 0
    png = _figures(out)["png"]
    assert main(["plant", "--duration", "1", "--format", "svg", "--out", str(out)]) == 0
    figs = _figures(out)
    assert list(figs) == ["svg"] and [f[:-4] for f in figs["svg"]] == [f[:-4] for f in png]  # each once, in svg


def test_an_open_loop_run_in_pdf_lists_its_pdf(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plant", "--duration", "1", "--format", "pdf", "--dpi", "300", "--out", str(tmp_path / "p"),
                 "--json"]) == 0
    files = [Path(f) for f in json.loads(capsys.readouterr().out)["files"]]
    assert files == [tmp_path / "p" / "timeseries.csv", tmp_path / "p" / "open_loop.pdf"]
    assert _is(files[1], "pdf") and _figures(tmp_path / "p") == {"pdf": ["open_loop.pdf"]}
    assert [Path(f) for f in json.loads((tmp_path / "p" / "summary.json").read_text())["files"]] == files


def test_dpi_sets_a_pngs_size_and_the_default_is_the_figures_own(tmp_path: Path,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plant", "--duration", "1", "--out", str(tmp_path / "own")]) == 0
    assert main(["plant", "--duration", "1", "--dpi", "40", "--out", str(tmp_path / "small")]) == 0
    assert main(["plant", "--duration", "1", "--format", "png", "--out", str(tmp_path / "png")]) == 0
    assert "open_loop.png" in capsys.readouterr().out
    own, small = tmp_path / "own" / "open_loop.png", tmp_path / "small" / "open_loop.png"
    assert png_size(own) == (1210, 990)  # 11 x 9 inches at the figure's own 110 dpi, as before the options
    assert png_size(small) == (440, 360)
    assert (tmp_path / "png" / "open_loop.png").read_bytes() == own.read_bytes()


@pytest.mark.parametrize("argv,needle", [
    (["plant", "--format", "jpeg"], "argument --format: invalid choice: 'jpeg' (choose from 'png', 'svg', 'pdf')"),
    (["run", "--format", "PNG"], "argument --format: invalid choice: 'PNG'"),
    (["plant", "--dpi", "0"], "argument --dpi: must be a whole number of dots per inch, 1 <= --dpi <= 1200, got '0'"),
    (["run", "--dpi", "x"], "argument --dpi: must be a whole number of dots per inch, 1 <= --dpi <= 1200, got 'x'"),
    (["campaign", "standard", "--dpi", "1201"], "argument --dpi: must be a whole number"),
    (["margins", "--dpi", "-3"], "got '-3'"),
    (["plant", "--dpi", "1_00"], "got '1_00'"),  # Python's int() takes it; no user means 100 by it
    (["plant", "--dpi", "\u0663\u0660\u0660"], "must be a whole number"),  # Arabic-Indic 300
    (["envelope", "--altitude", "50000:50000:1", "--speed", "5000:5000:1", "--dpi", "72.5"], "got '72.5'"),
    (["tune", "standard", "--format", "svg"], "unrecognized arguments: --format svg"),  # it draws nothing
    (["realisation", "--dpi", "100"], "unrecognized arguments: --dpi 100"),
])
def test_a_bad_format_or_dpi_is_refused_naming_the_option(argv: list[str], needle: str, tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == f"error: {needle}" or (err[-1].startswith("error: ") and needle in err[-1]), err
    assert not (tmp_path / "o").exists()


@pytest.mark.slow  # a campaign, the margins, the envelope and Theorem 1's check: about 40 s
def test_the_reports_name_the_figures_in_the_format_written(tmp_path: Path) -> None:
    assert main(["campaign", "standard", "--runs", "2", "--workers", "1", "--set", "duration_s=2", "--format", "pdf",
                 "--out", str(tmp_path / "c"), "--json"]) == 0
    assert main(["margins", "--altitude", "50000:50000:1", "--speed", "5000:5000:1", "--nichols", "--format", "svg",
                 "--out", str(tmp_path / "m"), "--json"]) == 0
    assert main(["envelope", "--altitude", "50000:50000:1", "--speed", "5000:5000:1", "--workers", "1", "--set",
                 "duration_s=2", "--format", "svg", "--dpi", "200", "--out", str(tmp_path / "e"), "--json"]) == 0
    assert main(["verify", "--beta1", "30", "--beta2", "50", "--dv", "1", "--no-simulate", "--format", "pdf",
                 "--report", str(tmp_path / "v"), "--json"]) in (0, 1)
    for folder, fmt, line, n in (("c", "pdf", "Figures: ", 4), ("m", "svg", "Nichols plots: ", 1),
                                 ("e", "svg", "Maps: ", 4), ("v", "pdf", None, 2)):
        figs = _figures(tmp_path / folder)
        assert list(figs) == [fmt] and len(figs[fmt]) >= n, (folder, figs)
        assert all(_is(tmp_path / folder / f, fmt) for f in figs[fmt])
        if line is not None:
            md = next(p for p in (tmp_path / folder).glob("*.md"))
            named = next(ln for ln in md.read_text().splitlines() if ln.startswith(line))
            assert sorted(named[len(line):].rstrip(".").split(", ")) == figs[fmt], (named, figs)
    assert sorted(_figures(tmp_path / "v")["pdf"]) == ["design.pdf", "regions.pdf"]


def test_compare_passes_the_choice_through_its_python_function(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                                capsys: pytest.CaptureFixture[str]) -> None:
    """``compare`` runs :func:`runtime.compare`, whose own default (png) must not undo the command's
    choice: the three flights (13 s) replaced by one figure written as the flights' are."""
    from runtime.paper import compare as paper
    from runtime.plots import subplots
    from runtime.plots.figure_files import save

    def three_flights(out: Path) -> Path:
        fig, ax = subplots(figsize=(4, 3))
        ax.plot([0, 1], [0, 1])
        save(fig, out / "nominal" / "fig05_command.png", 100)
        (out / paper.METRICS_FILE).write_text("{}")
        (out / "report.md").write_text("# The paper's Section 4 beside this reproduction\n")
        return out / "report.md"

    monkeypatch.setattr(paper, "compare", three_flights)
    assert main(["compare", "--format", "svg", "--out", str(tmp_path / "s")]) == 0
    assert main(["compare", "--dpi", "50", "--out", str(tmp_path / "p")]) == 0
    assert _figures(tmp_path / "s") == {"svg": ["nominal/fig05_command.svg"]}
    assert png_size(tmp_path / "p" / "nominal" / "fig05_command.png") == (200, 150)
    assert "report.md" in capsys.readouterr().out
