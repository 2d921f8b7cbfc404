"""The documentation: every page in the site, every README link a file, the generated reference
pages complete, the hand-written scenario table naming every key the parser takes."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from runtime.cli.main import build_parser
from runtime.sim import scenario as scn
from runtime.tools import docs_pages

ROOT = Path(__file__).resolve().parents[3]
DOCS = ROOT / "docs"


def test_the_readme_is_a_front_page_whose_links_all_exist() -> None:
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 250
    links = re.findall(r"\]\(([^)#]+)\)", text)
    assert links and all((ROOT / link).exists() for link in links), [x for x in links if not (ROOT / x).exists()]


def test_every_page_is_in_the_site() -> None:
    index = (DOCS / "index.md").read_text()
    listed = set(re.findall(r"^([\w/.-]+)$", index, flags=re.M))
    pages = {p.relative_to(DOCS).with_suffix("").as_posix() for p in DOCS.rglob("*.md")
             if "_generated" not in p.parts and "evidence" not in p.parts and p.name != "index.md"}
    assert pages <= listed, sorted(pages - listed)
    assert {f"_generated/{n.removesuffix('.md')}" for n in docs_pages.PAGES} <= listed


def test_the_command_line_page_names_every_command_and_option() -> None:
    page = docs_pages.cli_page()
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    for name, p in sub.choices.items():
        assert f"## `{name}`" in page
        for a in p._actions:
            for opt in a.option_strings:
                if opt not in ("-h", "--help"):
                    assert f"`{opt}" in page, (name, opt)


def test_every_option_of_every_command_says_what_it_means() -> None:
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    empty = [(name, a.option_strings or a.dest) for name, p in sub.choices.items() for a in p._actions
             if not isinstance(a, argparse._HelpAction) and not (a.help or "").strip()]
    assert empty == []
    page = docs_pages.cli_page()
    assert "%%" not in page and "%(" not in page  # as --help shows it
    envelope = page.split("## `envelope`")[1].split("## `")[0]
    assert "| `spec` | required |" not in envelope  # its spec is optional


def test_the_closed_loop_page_names_every_scenario_key() -> None:
    text = (DOCS / "closed-loop.md").read_text()
    for keys in (scn._TOP, scn._INITIAL, scn._COMMAND, scn._DIST, scn._ACTUATOR, scn._SENSOR, scn._RAMP):
        missing = sorted(k for k in keys if not any(f"`{form}`" in text for form in (k, f"[{k}]", f"[[{k}]]")))
        assert not missing, missing


def test_the_generated_pages_hold_every_parameter_and_function() -> None:
    import json

    from model import controller_params as cp
    from model.layout import LOOP_PARAM_NAMES, PLANT_PARAM

    page = docs_pages.scenario_page()
    assert all(f"`{n}`" in page for n in (*PLANT_PARAM, *cp.KEYS, *LOOP_PARAM_NAMES))
    api = docs_pages.c_api_page()
    man = json.loads((ROOT / "generated" / "MANIFEST.json").read_text())
    assert all(f"`{f['name']}`" in api for f in man["functions"]) and "hgv_fsw_init" in api
    run = next(f for f in man["functions"] if f["name"] == "hgv_closed_loop_run")
    row = next(line for line in api.splitlines() if line.startswith("| `hgv_closed_loop_run`"))
    assert f"| {run['sz_w']} |" in row  # the work an integrator must give the call


def test_the_pages_give_the_summarys_size_as_the_layout_has_it() -> None:
    from model.layout import NRUN_SUMMARY

    said = [(p.name, int(n)) for p in DOCS.rglob("*.md") if "_generated" not in p.parts
            for n in re.findall(r"summary of (\d+) numbers", p.read_text())]
    assert len(said) >= 2 and all(n == NRUN_SUMMARY for _, n in said), said


def test_the_controller_page_gives_the_sub_steps_as_the_parameters_make_them() -> None:
    import numpy as np

    from model import controller_params as cp

    said = re.findall(r"\|hλ\| ≈ ([0-9.]+), ([0-9.]+) and ([0-9.]+)", (DOCS / "controller.md").read_text())
    p = np.array(cp.DEFAULT)
    steps = [float(cp.observer_step(p, g)) for g in ("neso1", "neso2")] + [max(float(cp.filter_step(p, k))
                                                                                for k in range(3))]
    assert said and [float(v) for v in said[0]] == [round(v, 2) for v in steps], (said, steps)


def test_the_code_generation_page_gives_the_memory_the_layout_and_the_manifest_make() -> None:
    import json

    from model.interface import RUN_STEPS, SUMMARY_BLOCK
    from model.layout import NCLOSED_LOOP_TELEMETRY

    text = (DOCS / "codegen.md").read_text().replace("\n", " ")
    work = {f["name"]: f["sz_w"] * 8 / 1e6 for f in json.loads((ROOT / "generated" / "MANIFEST.json").read_text())[
        "functions"]}
    said = re.findall(r"the run's ([0-9.]+) MB of telemetry: the run needs ([0-9.]+) MB and the flight ([0-9.]+) MB",
                      text)
    assert said == [(f"{NCLOSED_LOOP_TELEMETRY * RUN_STEPS * 8 / 1e6:.2f}", f"{work['hgv_closed_loop_run']:.2f}",
                     f"{work['hgv_closed_loop_flight']:.2f}")], said
    assert f"({NCLOSED_LOOP_TELEMETRY * SUMMARY_BLOCK * 8 / 1e3:.0f} kB of telemetry)" in text


def test_every_metric_and_every_campaign_column_has_a_meaning() -> None:
    import runtime
    from runtime.sim.metrics import METRICS

    flown = runtime.fly("nominal", overrides={"duration_s": 6.0})
    assert list(flown.metrics) == list(METRICS)  # the same keys, in order
    assert all(unit is not None and meaning for unit, meaning in METRICS.values())
    page = docs_pages.metrics_page()
    assert all(f"`{k}`" in page for k in METRICS)
    from runtime.campaign import runner

    c = runtime.run_campaign("standard", runs=2, workers=1)
    spec = runner.load("standard")
    missing = [name for name in c.table.columns if not docs_pages.column_meaning(name, spec)]
    assert missing == []
    columns = docs_pages.columns_page()
    assert "`margin_<criterion>`" in columns and "`r0_<d1/d2>_<x/y/z>`" in columns
