"""The reference pages the documentation site generates from the code, so that they cannot drift from it.

``python -m runtime.tools.docs_pages --out DIR`` writes (``make docs`` runs it into
``docs/_generated/`` before Sphinx):

- ``cli.md``: every command and option, from the parser the command line runs;
- ``scenario.md``: the scenario file's keys, from the scenario parser's key sets, and the plant,
  controller and loop parameters with their defaults, ranges and units, from the model's tables
  (the ranges every entry point checks), and the controller's input ranges (the table the C
  wrapper's checks are generated from);
- ``spec.md``: the campaign spec's keys, criteria, distributions and the dispersion rules;
- ``vehicle.md``: the vehicle file's sections and keys, from the vehicle parser;
- ``metrics.md``: every key of a run's metrics.json with its unit and meaning;
- ``campaign_columns.md``: every column of a campaign's table, by family;
- ``gallery/``: the gallery's notebooks (``examples/notebooks``), rendered with their outputs;
- ``c_api.md``: the generated functions with their inputs and outputs (from ``MANIFEST.json``) and
  the flight-software wrapper's header;
- ``fmu_variables.md``: every variable of the controller and plant FMUs, from the lists their model
  descriptions are written from (:mod:`runtime.embedded.fmu_description`).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from model import controller_params as cp
from model import interface
from model.layout import LOOP_PARAM, PLANT_PARAM, PLANT_PARAM_DEFAULT, PLANT_PARAM_DOC, PLANT_PARAM_RANGE
from runtime.paths import GENERATED, HARNESS


def _table(head: list[str], rows: list[list[str]]) -> list[str]:
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(c.replace("|", "\\|").replace("\n", " ") for c in r) + " |" for r in rows]
    return out


def _num(v: float) -> str:
    return "∞" if math.isinf(v) else f"{v:.6g}"


def cli_page() -> str:
    """Every sub-command: its help line, its usage and its options."""
    from runtime.cli.main import build_parser

    ap = build_parser()
    sub = next(a for a in ap._actions if isinstance(a, argparse._SubParsersAction))
    helps = {a.dest: a.help for a in sub._choices_actions}
    lines = ["# Command line", "", "`python -m runtime COMMAND ...`; generated from the parser the command runs. "
             "Exit status: 0 success, 1 a run that stopped early or a check that failed (its files are still "
             "written), 2 bad input (the message names the parameter and the violated condition), 130 after "
             "Ctrl-C.", ""]
    for name, p in sub.choices.items():
        lines += [f"## `{name}`", "", helps.get(name) or "", "", "```text", p.format_usage().strip(), "```", ""]
        rows = []
        for a in p._actions:
            if isinstance(a, argparse._HelpAction):
                continue
            flag = ", ".join(a.option_strings) if a.option_strings else a.dest
            required = a.required or (not a.option_strings and a.nargs not in ("?", "*"))
            default = "" if a.default in (None, argparse.SUPPRESS, False, []) or required else f"{a.default}"
            meaning = p._get_formatter()._expand_help(a) if a.help else ""  # "%%" and %(default)s as --help shows them
            rows.append([f"`{flag}`", "required" if required else default, meaning])
        if rows:
            lines += _table(["option", "default", "meaning"], rows) + [""]
    return "\n".join(lines)


def scenario_page() -> str:
    """The scenario file's keys and the parameter tables behind them."""
    from runtime.sim import scenario as scn

    lines = ["# Scenario files", "", "Generated from the scenario parser and the model's parameter tables. A scenario "
             "is TOML; every key below is checked when the file is read, an unknown, missing or invalid one is "
             "refused with the file and the key named (exit 2). Units are in the key names (`_deg`, `_s`, "
             "`_m`, `_rad_s`). The keys' meanings: the closed loop's scenario section.", ""]
    tables = [("top level", scn._TOP), ("[initial]", scn._INITIAL), ("[command]", scn._COMMAND),
              ("[disturbance]", scn._DIST), ("[actuator]", scn._ACTUATOR), ("[sensor]", scn._SENSOR),
              ("[[plant_ramp]]", scn._RAMP)]
    lines += _table(["table", "keys"], [[t, ", ".join(f"`{k}`" for k in sorted(keys))] for t, keys in tables])
    lines += ["", "Shipped scenarios (`runtime/sim/scenarios/`, flown by name): "
              + ", ".join(f"`{n}`" for n in scn.shipped()) + "."]
    lines += ["", f"Disturbance forms: {', '.join(f'`{f}`' for f in scn.MD_FORMS)}.", "",
              "## `[plant]`: plant parameters", ""]
    lines += _table(["name", "default", "range", "meaning"],
                    [[f"`{n}`", _num(d), f"[{_num(lo)}, {_num(hi)}]", doc]
                     for n, d, (lo, hi), doc in zip(PLANT_PARAM, PLANT_PARAM_DEFAULT, PLANT_PARAM_RANGE,
                                                    PLANT_PARAM_DOC)])
    lines += ["", "## `[controller_params]`: controller parameters", "",
              "In SI units and radians, as the file takes them; each key ends in its unit (`_s`, `_rad`, "
              "`_rad_s`, `_rad_s2`, `_per_s`, `_samples`; none for a dimensionless entry and for the NESO gain "
              "vectors, taken as the paper gives them). A list for a block of several entries; one element can "
              "be set from Python or with `run --set controller_params.KEY[i]=VALUE`. The C layout "
              "(`HGV_CP_*`) names each entry without its unit.", ""]
    lines += _table(["key", "default", "range", "unit", "meaning"],
                    [[f"`{e.key}`", ", ".join(_num(v) for v in e.default), f"[{_num(e.lo)}, {_num(e.hi)}]",
                      e.unit, e.doc] for e in cp.TABLE])
    lines += ["", "Conditions between entries, checked in Python and in C (`hgv_param_check`):", ""]
    lines += [f"- `{c.label}`: {c.text}" for c in cp.CONDITIONS]
    lines += ["", "## The loop's parameters (`[actuator]`, `[sensor]`)", ""]
    lines += _table(["name", "default", "range", "meaning"],
                    [[f"`{n}`", _num(d), f"[{_num(lo)}, {_num(hi)}]", doc] for n, d, lo, hi, doc in LOOP_PARAM])
    lines += ["", "## The controller's input ranges", "",
              "The initial attitude, rates, flight condition and command of a scenario must lie in these ranges, "
              "the table the flight-software wrapper's input and init checks are generated from (radians, rad/s, "
              "m, m/s).", ""]
    lines += _table(["input", "lo", "hi"], [[f"`{n}`", _num(lo), _num(hi)] for n, lo, hi in interface.INPUTS])
    return "\n".join(lines) + "\n"


def spec_page() -> str:
    """The campaign spec's keys and the rules its dispersions follow."""
    from model.layout import PLANT_PARAM
    from runtime.campaign import runner
    from runtime.campaign import spec as cs
    from runtime.sim import document

    lines = ["# Campaign specs", "", "Generated from the spec parser. A spec is TOML: a base scenario, the runs, the "
             "pass criteria and the dispersions; every key is checked, and so is every value each dispersion can "
             "give (each `choice` value, the ends and the middle of a continuous box, and the joint corners of the "
             f"dispersions of each table, every pair's where a table has more than {runner.MAX_JOINT}) against the "
             "scenario parser, with the base scenario's vehicle checked against the generated library's.",
             "", f"Top-level keys: {', '.join(f'`{k}`' for k in sorted(cs._TOP))}; at most {cs.MAX_RUNS} runs.",
             "", f"Samplers: {', '.join(f'`{s}`' for s in cs.SAMPLERS)}.", "",
             f"Criteria (`[criteria]`): {', '.join(f'`{c}`' for c in sorted(cs.CRITERIA))}.", "",
             f"Shipped specs (`runtime/campaign/specs/`): {', '.join(f'`{n}`' for n in cs.shipped())}.", "",
             "`[[dispersion]]`: `key` (`table.name` or `table.name[i]`), `op` "
             f"({', '.join(f'`{o}`' for o in cs.OPS)}; default `auto`: a factor key, "
             + ", ".join(f"`plant.{n}`" for n in PLANT_PARAM if document.is_factor("plant", n))
             + ", flies the base scenario's value times the sample, any other key the sample, refused where the "
             "base gives the key another value than its default; `set`: the sample whatever the base says; "
             "`scale` multiplies the base value, and the table's column is then `KEY (factor)`), `dist` and its "
             "arguments:", ""]
    need = {"uniform": "lo < hi", "loguniform": "0 < lo < hi", "normal": "mean, sd > 0",
            "truncnormal": "mean, sd > 0, lo < hi, lo <= mean <= hi", "choice": "values (a non-empty list)",
            "fixed": "value"}
    lines += _table(["dist", "arguments"], [[f"`{d}`", need[d]] for d in cs.DISTRIBUTIONS])
    lines += ["", "Keys no dispersion may address:", ""]
    lines += [f"- `{t}.{n}`: {why}" for (t, n), why in runner.FIXED_KEYS.items()]
    lines += ["", "Keys with integer values (dispersed by a `choice` or `fixed` of integers, not with `op = "
              "\"scale\"`): "
              + ", ".join(f"`{t}.{n}`" for t, n in sorted(runner.INTEGER_KEYS)) + "."]
    return "\n".join(lines) + "\n"


def vehicle_page() -> str:
    """A vehicle file's sections and keys, from the vehicle parser's key sets."""
    from model import vehicle

    lines = ["# Vehicle files", "", "Generated from the vehicle parser. A vehicle is TOML with `name`, `description` "
             "and these sections; every key is checked (an unknown one, at any depth, is refused by name), "
             "units are in the key names. The shipped vehicle is `model/vehicles/b1.toml`; how to write your "
             "own: the vehicle how-to.", ""]
    lines += _table(["section", "keys"], [[f"`[{sec}]`", ", ".join(f"`{k}`" for k in sorted(keys))]
                                         for sec, keys in vehicle.SECTION_KEYS.items()])
    lines += ["", "`[moments.tables]`: the grid `alpha_deg` and `mach`, and a table per coefficient: "
              + ", ".join(f"`{t}`" for t in vehicle.TABLES) + " (the control derivatives "
              + ", ".join(f"`{t}`" for t in vehicle.CONTROL_TABLES) + " are multiplied by `control_effectiveness`)."]
    return "\n".join(lines) + "\n"


def c_api_page() -> str:
    """The generated functions (from the manifest) and the wrapper's header."""
    man: dict[str, Any] = json.loads((GENERATED / "MANIFEST.json").read_text())

    def io(args: list[dict[str, Any]]) -> str:
        return ", ".join(f"`{a['name']}[{a['shape'][0]}" + (f"x{a['shape'][1]}" if a["shape"][1] != 1 else "") + "]`"
                         for a in args)

    lines = ["# C API", "", f"Generated from `generated/MANIFEST.json` (CasADi {man['casadi_version']}) and "
             "`runtime/embedded/c/hgv_fsw.h`.", "", "## The generated functions (`generated/hgv.c`)", "",
             "Each follows CasADi's calling convention (`arg`, `res`, `iw`, `w`, `mem`) with its "
             "`_work`, `_n_in`, `_name_in`, ... companions; the flight-software wrapper below is the "
             "calling convention for embedding.", ""]
    lines += _table(["function", "inputs", "outputs", "work `w` (doubles)", "CasADi instructions"],
                    [[f"`{f['name']}`", io(f["inputs"]), io(f["outputs"]), str(f["sz_w"]), str(f["n_instructions"])]
                     for f in man["functions"]])
    header = (HARNESS / "hgv_fsw.h").read_text()
    lines += ["", "## The flight-software wrapper (`runtime/embedded/c/hgv_fsw.h`)", "", "```c", header.rstrip(), "```"]
    return "\n".join(lines) + "\n"


def metrics_page() -> str:
    """Every key of a run's metrics.json, its unit and meaning (:data:`runtime.sim.metrics.METRICS`)."""
    from runtime.sim.metrics import METRICS

    rows = [[f"`{k}`", unit or "-", meaning] for k, (unit, meaning) in METRICS.items()]
    intro = ("The keys of `metrics.json` (`runtime.fly(...).metrics`), in its order; generated from the table the "
             "metrics are computed beside. An undefined value is `null`. How each is measured: [the "
             "definitions](../reference/metrics.md).")
    return "\n".join(["# Metrics of a run", "", intro, "",
                      *_table(["key", "unit", "meaning"], rows), ""])


#: The campaign table's columns that are neither a metric, a dispersion, Theorem 1 in flight nor a
#: criterion: their meanings.
TABLE_COLUMNS = {
    "controller": "the controller flown",
    "run": "the run's number, 0 to runs − 1 (its sample and its random streams' seeds)",
    "status": "ok, or why the run stopped, departed or raised (in words)",
    "error": "true when the run raised (counted in no rate; its metrics are null)",
    "diverged": "true when the run departed or left its model",
    "warnings": "the names of the run's warnings, comma-separated",
    "passed": "true when every criterion holds",
    "robustness": "the smallest margin of the criteria (negative: a criterion violated; −∞: a departure)",
}


def column_meaning(name: str, spec: Any = None) -> str:
    """The meaning of a campaign table's column ``name`` ("" when it has none): a column of
    :data:`TABLE_COLUMNS`, a metric's (its channel named), Theorem 1 in flight's, a criterion's, or
    (``spec`` given) a dispersion's value flown."""
    from runtime.campaign import runner
    from runtime.sim.metrics import METRICS
    from runtime.stability.in_flight import COLUMNS

    if name in TABLE_COLUMNS:
        return TABLE_COLUMNS[name]
    for metric, cols in runner.LIST_COLUMNS:
        if name in cols:
            unit, meaning = METRICS[metric]
            return f"`{metric}` for the channel {name[len(metric) + 1:]}: {meaning}" + (f" [{unit}]" if unit else "")
    if name in runner.SCALAR_COLUMNS:
        unit, meaning = METRICS[name]
        return meaning + (f" [{unit}]" if unit else "")
    for q, meaning in COLUMNS.items():
        if name.startswith(q + "_d"):
            return f"{meaning}; {name[len(q) + 1:].replace('_', ', axis ')}"
    for prefix, what in (("pass_", "true when the criterion {c} holds"),
                         ("margin_", "the criterion {c}'s normalised margin: (limit − value)/limit, +1 or −∞ for a "
                                     "pass/fail one")):
        if name.startswith(prefix):
            return what.format(c=f"`{name[len(prefix):]}`")
    if spec is not None:
        for d in spec.dispersions:
            if name == d.column:
                return (f"the value flown of the dispersion of `{d.key}`" if not name.endswith("(factor)") else
                        f"the sampled factor of `{d.key}` (the value flown is the base's times it)")
    return ""


def columns_page() -> str:
    """The campaign table's columns (``campaign.parquet``, ``CampaignResult.table``), by family."""
    from runtime.campaign import runner
    from runtime.sim.metrics import METRICS
    from runtime.stability.in_flight import AXES, COLUMNS, GROUPS

    rows = [[f"`{k}`", v] for k, v in TABLE_COLUMNS.items()]
    rows += [["`<key>` (each dispersion's key)", "the value the run flew for that dispersed key, in the scenario "
              "file's units"], ["`<key> (factor)`", "a dispersion of a factor key on a base that sets it: the "
              "sampled factor (the value flown is the base's times it)"]]
    for metric, cols in runner.LIST_COLUMNS:
        unit, meaning = METRICS[metric]
        rows.append([", ".join(f"`{c}`" for c in cols), meaning + (f" [{unit}]" if unit else "")])
    for k in runner.SCALAR_COLUMNS:
        unit, meaning = METRICS[k]
        rows.append([f"`{k}`", meaning + (f" [{unit}]" if unit else "")])
    groups = "/".join(d for _, d in GROUPS)
    for q, meaning in COLUMNS.items():
        per_axis = q not in ("design_dv", "inside_design")
        rows.append([f"`{q}_<{groups}>" + (f"_<{'/'.join(AXES)}>`" if per_axis else "`"), meaning])
    rows += [["`pass_<criterion>`", "true when that criterion of the spec holds"],
             ["`margin_<criterion>`", "its normalised margin: (limit − value)/limit for a limit, +1 or −∞ for a "
              "pass/fail criterion"]]
    return "\n".join(["# Campaign table columns", "", "A row per run and controller (`campaign.parquet`, "
                      "`runtime.run_campaign(...).table`); generated from the code that writes the rows. An "
                      "undefined value is null.", "", *_table(["column", "meaning"], rows), ""])


def fmu_variables_page() -> str:
    """The FMUs' variables with the nominal scenario's start values."""
    from runtime.embedded.fmu_description import variables_page
    from runtime.sim.scenario import load

    return variables_page(load("nominal"))


PAGES = {"cli.md": cli_page, "scenario.md": scenario_page, "spec.md": spec_page, "vehicle.md": vehicle_page,
         "c_api.md": c_api_page, "metrics.md": metrics_page, "campaign_columns.md": columns_page,
         "fmu_variables.md": fmu_variables_page}


def write(out: Path) -> list[Path]:
    """Write every page into ``out``, and the gallery's notebooks (with their outputs, as
    ``make notebooks`` ran them) into ``out/gallery``; returns their paths."""
    import shutil

    from runtime.tools.notebooks import notebooks

    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, fn in PAGES.items():
        p = out / name
        p.write_text(fn())
        paths.append(p)
    gallery = out / "gallery"
    shutil.rmtree(gallery, ignore_errors=True)
    gallery.mkdir()
    for nb in notebooks():
        paths.append(Path(shutil.copy(nb, gallery / nb.name)))
    return paths


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m runtime.tools.docs_pages", description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, metavar="DIR")
    args = ap.parse_args(argv)
    for p in write(Path(args.out)):
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
