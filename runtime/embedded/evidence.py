"""The evidence an integrator's reviewer asks for: line and branch coverage (gcov) of the wrapper
and the generated C under the programs that exercise them, and a MISRA C:2012 report
(cppcheck's MISRA addon) of the wrapper and the generated code.

``python -m runtime.embedded.evidence --out DIR [--corpus DIR]`` (``make evidence``: into
``docs/evidence``, which the embedding page includes) writes ``coverage.json``, ``misra.json`` and
``evidence.md``.

Coverage. The wrapper (``c/hgv_fsw.c``) and ``generated/hgv.c`` are compiled once with gcc's
``--coverage`` at -O0 and linked into three drivers whose counts add up: the golden replay (the
nominal 30 s through the wrapper's API, ``c/golden_replay.c``), the fault script
(``c/pil_faults.c``: every fault the wrapper handles) and the fuzz corpus replayed without libFuzzer
(``c/fuzz_replay.c`` over the corpus ``make fuzz`` grows, when one is given). gcov's JSON gives
each line's count and each branch's; the report names every uncovered branch of the wrapper (file,
line, function, source), and for the generated file the functions the wrapper reached with their
own coverage (the file holds every generated function; the wrapper calls five of them).

MISRA. cppcheck's addon reports rule numbers without the rule texts (MISRA's to license). The
wrapper is analysed as shipped. The generated code is analysed as the file of the five functions
the wrapper calls, written by CasADi with the project's options (:mod:`codegen.misra_subset`):
cppcheck's analysis of the whole 760 kB file, whose unrolled whole-run functions it walks value by
value, did not end in 15 minutes. Each rule the generated code deviates from has its one
justification in :data:`GENERATED_DEVIATIONS`; a rule found without one fails the report, as does
any finding in the wrapper without one in :data:`WRAPPER_DEVIATIONS`.
"""

from __future__ import annotations

import argparse
import gzip
import hashlib
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from codegen import build as cb
from runtime import atomic_files, paths, strict_json
from runtime.errors import HGVError

HARNESS = paths.HARNESS
GENERATED = paths.GENERATED
#: The wrapper's source and the generated file, as the reports name them.
WRAPPER = HARNESS / "hgv_fsw.c"
#: The generated functions the wrapper calls (the embeddable build's).
WRAPPER_CALLS = ("hgv_controller_init", "hgv_controller_step", "hgv_init_check", "hgv_input_check",
                 "hgv_param_check")
#: The coverage build: the programs' flags at -O0 (each line its own code), gcc's instrumentation.
COVERAGE_FLAGS = (*cb.PROGRAM_FLAGS, "-O0", "-g", "--coverage")
#: The drivers, each with its sources beside the wrapper and the generated file.
DRIVERS = {"golden_replay": ("golden_replay.c",), "pil_faults": ("pil_faults.c",),
           "fuzz_replay": ("fuzz_step.c", "fuzz_replay.c")}


def _run(cmd: list[str], what: str, cwd: Path | None = None) -> str:
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False, cwd=cwd)
    if proc.returncode != 0:
        raise HGVError(f"{what} exited {proc.returncode}: {(proc.stdout + proc.stderr)[-2000:]}")
    return proc.stdout


def coverage(workdir: Path, corpus: Path | None = None) -> dict[str, Any]:
    """Line and branch coverage of the wrapper and the generated file under the golden replay, the
    fault script and (``corpus``: a folder of the fuzz target's inputs) the corpus replayed."""
    obj = workdir / "obj"
    objs = {name: cb.compile_object(src, obj / f"{name}.o", [HARNESS], COVERAGE_FLAGS)
            for name, src in (("hgv", GENERATED / "hgv.c"), ("hgv_fsw", WRAPPER))}
    inputs = sorted(p for p in corpus.iterdir() if p.is_file()) if corpus is not None and corpus.is_dir() else []
    runs: dict[str, str] = {}
    for name, sources in DRIVERS.items():
        if name == "fuzz_replay" and not inputs:
            continue
        own = [cb.compile_object(HARNESS / s, workdir / name / f"{Path(s).stem}.o", [HARNESS], COVERAGE_FLAGS)
               for s in sources]
        exe = workdir / name / name
        cb.compile_c([*map(str, own), str(objs["hgv_fsw"]), str(objs["hgv"]), "--coverage", "-o", str(exe), "-lm"],
                     f"linking {name}")
        args = {"golden_replay": [str(GENERATED / "golden_nominal.txt")], "pil_faults": [],
                "fuzz_replay": [str(p) for p in inputs]}[name]
        runs[name] = _run([str(exe), *args], name).strip().splitlines()[-1] if args or name == "pil_faults" else ""
    gcov_dir = workdir / "gcov"
    gcov_dir.mkdir(exist_ok=True)
    _run(["gcov", "--json-format", "--branch-probabilities", *(str(obj / f"{n}.gcda") for n in objs)], "gcov",
         cwd=gcov_dir)
    files: dict[str, Any] = {}
    for n in objs:
        with gzip.open(gcov_dir / f"{n}.gcov.json.gz", "rt") as fh:
            doc = json.load(fh)
        for f in doc["files"]:
            if Path(f["file"]).name in ("hgv.c", "hgv_fsw.c"):
                files[Path(f["file"]).name] = f
    return {"drivers": {"golden_replay": "the nominal 30 s through the wrapper's API (generated/golden_nominal.txt)",
                        "pil_faults": "the wrapper's fault-handling script",
                        "fuzz_replay": f"the fuzz corpus replayed ({len(inputs)} inputs)"},
            "runs": runs, "fuzz_inputs": len(inputs),
            "wrapper": _file_coverage(files["hgv_fsw.c"], WRAPPER, None),
            "generated": _file_coverage(files["hgv.c"], GENERATED / "hgv.c", WRAPPER_CALLS)}


def _file_coverage(f: dict[str, Any], source: Path, reached_from: tuple[str, ...] | None) -> dict[str, Any]:
    """A file's coverage from gcov's JSON: its lines and branches, every uncovered branch named
    (line, function, source text); for the generated file (``reached_from``: the functions the
    wrapper calls) the functions executed, with their own lines and branches, and those never run."""
    text = source.read_text(encoding="utf-8").splitlines()
    funcs = f["functions"]
    executed = {fn["name"] for fn in funcs if fn["execution_count"] > 0}
    lines = [ln for ln in f["lines"] if reached_from is None or ln.get("function_name") in executed]

    def summary(rows: list[dict[str, Any]]) -> dict[str, Any]:
        branches = [b for ln in rows for b in ln["branches"]]
        return {"lines": len(rows), "lines_covered": sum(ln["count"] > 0 for ln in rows),
                "branches": len(branches), "branches_covered": sum(b["count"] > 0 for b in branches)}

    uncovered = [{"line": ln["line_number"], "function": ln.get("function_name", ""),
                  "branches_not_taken": sum(b["count"] == 0 for b in ln["branches"]),
                  "source": text[ln["line_number"] - 1].strip()[:160]}
                 for ln in lines if any(b["count"] == 0 for b in ln["branches"])]
    out: dict[str, Any] = {"file": str(source.relative_to(paths.ROOT)), **summary(lines),
                           "uncovered_branches": uncovered}
    if reached_from is not None:
        out["functions_executed"] = sorted(executed)
        out["functions_not_executed"] = len(funcs) - len(executed)
        out["wrapper_calls"] = list(reached_from)
        out["per_function"] = {name: summary([ln for ln in f["lines"] if ln.get("function_name") == name])
                               for name in sorted(executed)}
    return out


#: cppcheck's value-flow bounds for the generated code (its default analysis of the controller step
#: did not end in 10 minutes): the rules that rest on value flow (2.2, dead code, among them) are
#: checked within them.
GENERATED_LIMITS = ("--performance-valueflow-max-time=5", "--valueflow-max-iterations=1")
#: Each MISRA C:2012 rule the generated code (CasADi's) deviates from, and why that is accepted.
GENERATED_DEVIATIONS = {
    "2.2": "dead code as cppcheck sees it: the size queries' `1*sizeof(...)` and CasADi's helpers' "
           "arguments that a function's pattern does not use; nothing executes without effect on a result.",
    "2.7": "unused parameters: every CasADi entry point has the same signature (arg, res, iw, w, mem) "
           "whether or not it needs the work vectors.",
    "8.4": "the exported functions are defined without their declaration in view: CasADi declares "
           "them in its header (hgv.h), which the generated file does not include.",
    "8.9": "constant tables at file scope used by one function: CasADi emits each table once, before "
           "the functions that read it.",
    "10.3": "integer constants assigned to casadi_real (`c=1;`, `a0=0;`): small integers, exact in double.",
    "10.4": "mixed integer and real operands in the interpolation's index computation "
            "(`(casadi_int)((x-g0)*(ng-1)/dg)`): the grid count is an exact integer, the result truncated "
            "on purpose and clamped to the grid.",
    "11.9": "`0` as the null pointer constant (`if (res[0]!=0)`): CasADi's style; the comparison is the same.",
    "12.1": "operator precedence left implicit in the interpolation's clamps (`ret>ng-2`).",
    "12.3": "the comma in declarations of several variables (`casadi_real g0, dg;`).",
    "13.3": "increment inside an expression in the lookup helper (`*coeff++ = c`): one side effect, "
            "sequenced by the assignment.",
    "13.4": "the result of an assignment used (`j = index[i] = casadi_low(...)`).",
    "14.4": "non-boolean controlling expressions (`if (corner[i])`, `if (arg[0])`): integer and pointer tests.",
    "15.5": "several returns in a function (the lookup helpers' early returns).",
    "15.6": "single statements as if bodies without braces (`if (ret<0) ret=0;`).",
    "16.3": "a switch clause without break at the end (the generated name queries' `default:`).",
    "16.6": "switch statements with one clause and default (the generated name and sparsity queries).",
    "17.8": "function parameters modified in the lookup helpers (`values += ...`).",
    "18.4": "pointer arithmetic on the tables' and work vectors' pointers (`grid + offset[i]`).",
    "20.10": "the `##` operator of CasADi's namespace macro (`_CASADI_NAMESPACE_CONCAT`).",
}
#: Each MISRA C:2012 rule the wrapper deviates from, and why.
WRAPPER_DEVIATIONS = {
    "2.5": "macros the wrapper does not use: those of the generated headers it includes (hgv.h, "
           "hgv_layout.h), which name every index and size of the interface for the integrator.",
    "15.5": "an early return per refusal (a NULL argument, a refused table, a faulted input): each "
            "refusal sits beside its check, and the status it sets is the one returned (advisory rule).",
    "21.15": "memcpy from the parameter table's bytes into a 32-bit word: reading the bytes as words is "
             "what the table's checksum is made of.",
}


def gcc_version() -> str:
    return _run([*cb.compiler(), "--version"], "the compiler's --version").splitlines()[0].strip()


def cppcheck_version() -> str:
    return _run(["cppcheck", "--version"], "cppcheck --version").strip()


def misra(source: Path, include: list[Path], workdir: Path, extra: tuple[str, ...] = ()) -> dict[str, Any]:
    """cppcheck's MISRA addon on ``source``: per rule its count and its first three places (line)."""
    workdir.mkdir(parents=True, exist_ok=True)
    src = workdir / source.name  # the dump and the addon's files beside a copy, not in the tree
    shutil.copyfile(source, src)
    proc = subprocess.run(["cppcheck", "--addon=misra", "--std=c99", "-q", *extra, *(f"-I{d}" for d in include),
                           "--template={line}:{id}", str(src)], capture_output=True, text=True, check=False,
                          cwd=workdir)
    rules: dict[str, dict[str, Any]] = {}
    for ln in (proc.stdout + proc.stderr).splitlines():
        line, _, rule_id = ln.partition(":")
        if not rule_id.startswith("misra-c2012-"):
            continue
        r = rules.setdefault(rule_id.removeprefix("misra-c2012-"), {"count": 0, "lines": []})
        r["count"] += 1
        if len(r["lines"]) < 3:
            r["lines"].append(int(line))
    if proc.returncode != 0 and not rules:
        raise HGVError(f"cppcheck's MISRA addon failed on {source.name}: {proc.stderr[-2000:]}")
    return dict(sorted(rules.items(), key=lambda kv: [int(x) for x in kv[0].split(".")]))


def _justified(found: dict[str, Any], deviations: dict[str, str]) -> dict[str, Any]:
    return {rule: {**r, "justification": deviations.get(rule)} for rule, r in found.items()}


#: Where the generated code's MISRA report is kept (committed: ``make misra-generated`` writes it,
#: a few minutes; :func:`check_generated_report` holds it to the generated code of today).
GENERATED_REPORT = paths.ROOT / "docs" / "evidence" / "misra_generated.json"


def misra_generated(workdir: Path) -> dict[str, Any]:
    """The MISRA report of the generated functions the wrapper calls (:mod:`codegen.misra.subset`),
    each rule with its justification (:data:`GENERATED_DEVIATIONS`) and the subset's sha256."""
    from codegen.misra.subset import C_NAME, FUNCTIONS, write

    c = write(workdir / "subset")
    found = misra(c, [c.parent], workdir / "misra-generated", GENERATED_LIMITS)
    return {"file": f"{C_NAME}: the generated functions the wrapper calls ({', '.join(FUNCTIONS)})",
            "sha256": hashlib.sha256(c.read_bytes()).hexdigest(), "cppcheck": cppcheck_version(),
            "options": list(GENERATED_LIMITS), "rules": _justified(found, GENERATED_DEVIATIONS)}


def check_generated_report(workdir: Path, report: Path = GENERATED_REPORT) -> str | None:
    """Why the committed generated-code report is not today's (its subset's sha256 another), or None."""
    from codegen.misra.subset import write

    shown = report.relative_to(paths.ROOT) if report.is_relative_to(paths.ROOT) else report
    if not report.is_file():
        return f"{shown} is missing: run make misra-generated"
    got = hashlib.sha256(write(workdir / "subset-check").read_bytes()).hexdigest()
    kept = json.loads(report.read_text(encoding="utf-8"))["sha256"]
    return None if got == kept else (f"{shown} is of another generated code (sha256 {kept[:12]}, today's "
                                     f"{got[:12]}): run make misra-generated")


def _pct(k: int, n: int) -> str:
    return f"{k}/{n} ({100.0 * k / n:.1f} %)" if n else "0/0"


def markdown(cov: dict[str, Any], wrapper: dict[str, Any], generated: dict[str, Any]) -> str:
    """The evidence page: coverage, then the two MISRA reports, every finding with its justification."""
    import datetime
    import os
    import platform

    w, g = cov["wrapper"], cov["generated"]
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    where = f"{platform.machine()}, {os.cpu_count()} cores, {platform.system()}, {gcc_version()}"
    lines = ["# Evidence: coverage and MISRA C:2012", "",
             f"Written by `make evidence` (`python -m runtime.embedded.evidence`) on {stamp}, on {where}.", "",
             "## Coverage (gcc `--coverage`, gcov)", "",
             "The drivers, their counts added: " + "; ".join(
                 f"{name}: {cov['drivers'][name]}" for name in cov["drivers"]
                 if name in cov["runs"]) + ".", "",
             "| code | lines | branches |", "|---|---|---|",
             f"| the wrapper ({w['file']}) | {_pct(w['lines_covered'], w['lines'])} | "
             f"{_pct(w['branches_covered'], w['branches'])} |",
             f"| the generated functions executed ({len(g['functions_executed'])} of generated/hgv.c's "
             f"{len(g['functions_executed']) + g['functions_not_executed']}) | "
             f"{_pct(g['lines_covered'], g['lines'])} | "
             f"{_pct(g['branches_covered'], g['branches'])} |", "",
             "Per generated function executed: the five the wrapper calls (" + ", ".join(g["wrapper_calls"])
             + ") are entry points of a few lines each that call the law's functions (`hgv_fNN`) and CasADi's "
             "helpers, each counted apart:", "",
             "| function | lines | branches |", "|---|---|---|"]
    for name, s in g["per_function"].items():
        lines.append(f"| {name} | {_pct(s['lines_covered'], s['lines'])} | "
                     f"{_pct(s['branches_covered'], s['branches'])} |")
    lines += ["", "The wrapper's uncovered branches (each line, the branches of it never taken):", "",
              "| line | function | not taken | source |", "|---|---|---|---|"]
    lines += [f"| {u['line']} | {u['function']} | {u['branches_not_taken']} | `{u['source'].replace('|', '¦')}` |"
              for u in w["uncovered_branches"]]
    per: dict[str, int] = {}
    for u in g["uncovered_branches"]:
        per[u["function"]] = per.get(u["function"], 0) + u["branches_not_taken"]
    lines += ["", "The generated code's uncovered branches, per function (each one, with its line and source, "
              "in `coverage.json`): " + ", ".join(f"{k} {v}" for k, v in sorted(per.items(), key=lambda kv: -kv[1])),
              ""]
    for title, rep in (("the wrapper (runtime/embedded/c/hgv_fsw.c)", wrapper), ("the generated code", generated)):
        lines += [f"## MISRA C:2012: {title}", "", f"cppcheck's MISRA addon ({rep['cppcheck']}) on {rep['file']}"
                  + (f", with {' '.join(rep['options'])}" if rep["options"] else "") + ".", "",
                  "| rule | findings | first lines | justification |", "|---|---|---|---|"]
        lines += [f"| {rule} | {r['count']} | {', '.join(map(str, r['lines']))} | "
                  f"{r['justification'] or '**none: a finding to fix**'} |" for rule, r in rep["rules"].items()]
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"


def unjustified(rep: dict[str, Any]) -> list[str]:
    return [rule for rule, r in rep["rules"].items() if not r["justification"]]


def main(argv: list[str] | None = None) -> int:
    """``python -m runtime.embedded.evidence [--out DIR] [--corpus DIR]``: coverage and the wrapper's
    MISRA report, beside the committed report of the generated code (checked to be today's);
    ``misra-generated``: that report written again. Exit 1 when a finding has no justification or
    the generated code's report is stale."""
    ap = argparse.ArgumentParser(prog="python -m runtime.embedded.evidence", description=__doc__.splitlines()[0])
    ap.add_argument("what", nargs="?", choices=("report", "misra-generated"), default="report")
    ap.add_argument("--out", type=Path, default=Path("results/evidence"),
                    help="the report's folder (make evidence: docs/evidence)")
    ap.add_argument("--corpus", type=Path, default=None,
                    help="the fuzz target's corpus (make fuzz's: build/fuzz-corpus)")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="hgv-evidence-") as tmp:
        work = Path(tmp)
        if args.what == "misra-generated":
            rep = misra_generated(work)
            GENERATED_REPORT.parent.mkdir(parents=True, exist_ok=True)
            strict_json.write(GENERATED_REPORT, rep)
            print(f"{GENERATED_REPORT}: {sum(r['count'] for r in rep['rules'].values())} findings under "
                  f"{len(rep['rules'])} rules, unjustified: {unjustified(rep) or 'none'}")
            return 1 if unjustified(rep) else 0
        stale = check_generated_report(work)
        cov = coverage(work / "coverage", args.corpus)
        wrapper = {"file": "runtime/embedded/c/hgv_fsw.c", "cppcheck": cppcheck_version(), "options": [],
                   "rules": _justified(misra(WRAPPER, [HARNESS, GENERATED], work / "misra-wrapper"),
                                       WRAPPER_DEVIATIONS)}
    generated = json.loads(GENERATED_REPORT.read_text(encoding="utf-8")) if GENERATED_REPORT.is_file() else \
        {"file": "(missing)", "cppcheck": "", "options": [], "rules": {}}
    args.out.mkdir(parents=True, exist_ok=True)
    strict_json.write(args.out / "coverage.json", cov)
    strict_json.write(args.out / "misra.json", {"wrapper": wrapper, "generated": generated})
    atomic_files.write_text(args.out / "evidence.md", markdown(cov, wrapper, generated))
    w = cov["wrapper"]
    print(f"wrapper: lines {_pct(w['lines_covered'], w['lines'])}, "
          f"branches {_pct(w['branches_covered'], w['branches'])}"
          f"; MISRA findings unjustified: wrapper {unjustified(wrapper) or 'none'}, generated "
          f"{unjustified(generated) or 'none'}; report in {args.out}/evidence.md")
    if stale:
        print(f"error: {stale}", file=sys.stderr)
    return 1 if stale or unjustified(wrapper) or unjustified(generated) else 0


if __name__ == "__main__":
    sys.exit(main())
