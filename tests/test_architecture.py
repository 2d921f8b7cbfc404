"""The package structure: no import cycle, no arrow running back up the pipeline or the runtime's layers."""

from __future__ import annotations

import ast
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("model", "codegen", "runtime")
#: What runtime may take from model: the Functions it evaluates and the layouts (plus the vehicle
#: data, the parameter table and Theorem 1's closed-form formulas, which evaluate on floats).
RUNTIME_MAY_IMPORT = {"model.interface", "model.layout", "model.units", "model.vehicle", "model.datafiles",
                      "model.controller_params", "model.theorem1",
                      # the frames' matrices, evaluated to set and read JSBSim's attitude (runtime.jsbsim)
                      "model.frames"}
#: What runtime may call in codegen: the builds of a library (the committed one's or a vehicle's own),
#: the writer of a dispersed run's JSBSim aircraft (JSBSim reads the mass and inertia from its file only)
#: and of a shipped aircraft's bare copy (its FCS removed, :mod:`codegen.jsbsim.from_aircraft`), and the
#: writer of the generated functions the wrapper calls, which the MISRA report analyses (:mod:`codegen.misra.subset`).
RUNTIME_MAY_CALL = ("codegen.build", "codegen.vehicle_library", "codegen.jsbsim.aircraft",
                    "codegen.jsbsim.from_aircraft", "codegen.misra.subset")
#: The runtime's layers, lowest first: a module imports only from its own layer or a lower one.
RUNTIME_LAYERS = (
    ("runtime.errors", "runtime.paths", "runtime.validation", "runtime.strict_json", "runtime.table_columns",
     "runtime.atomic_files", "runtime.display", "runtime.figure_format", "runtime.result_folders"),
    ("runtime.backend",),
    ("runtime.sim",),
    ("runtime.stability",),
    ("runtime.plots",),
    ("runtime.run_files",),
    ("runtime.paper", "runtime.analysis_files"),
    ("runtime.campaign",),
    ("runtime.clearance",),
    ("runtime.jsbsim",),
    ("runtime.api",),
    ("runtime.cli", "runtime.tools", "runtime.embedded", "runtime.__main__", "runtime"),
)


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def project_imports(path: Path) -> set[str]:
    """The project modules ``path`` imports (at any depth of the file), resolved to module names."""
    me = module_name(path)
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                pkg = me.split(".")[: len(me.split(".")) - node.level + (1 if path.name == "__init__.py" else 0)]
                base = ".".join([*pkg, base]) if base else ".".join(pkg)
            names = [f"{base}.{a.name}" for a in node.names] + [base]
        for n in names:
            if n.split(".")[0] in PACKAGES:
                out.add(n)
    return out


def graph() -> dict[str, set[str]]:
    """Module → the project modules it imports (names that are packages' attributes resolved to modules)."""
    files = [p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")]
    mods = {module_name(p): p for p in files}
    out: dict[str, set[str]] = {}
    for name, p in mods.items():
        deps = set()
        for imp in project_imports(p):
            while imp and imp not in mods:
                imp = imp.rpartition(".")[0]
            if imp and imp != name and imp not in PACKAGES:
                deps.add(imp)
        out[name] = deps
    return out


def cycle(g: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``g`` as a list of modules, or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(g.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state and (c := visit(m)) is not None:
                return c
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(g):
        if n not in state and (c := visit(n)) is not None:
            return c
    return None


def layer(mod: str) -> int:
    for i, names in enumerate(RUNTIME_LAYERS):
        if any(mod == n or mod.startswith(n + ".") for n in names):
            return i
    raise AssertionError(f"{mod} is in no runtime layer: add it to RUNTIME_LAYERS")


def violations(g: dict[str, set[str]]) -> list[str]:
    """Every forbidden edge, named."""
    bad = []
    for src, deps in g.items():
        top = src.split(".")[0]
        for dst in deps:
            dtop = dst.split(".")[0]
            if top == "model" and dtop != "model":
                bad.append(f"{src} -> {dst}: model imports nothing of the project but model")
            elif top == "codegen" and dtop == "runtime":
                bad.append(f"{src} -> {dst}: codegen imports model only")
            elif top == "runtime" and dtop == "model" and dst not in RUNTIME_MAY_IMPORT:
                bad.append(f"{src} -> {dst}: runtime takes from model only {sorted(RUNTIME_MAY_IMPORT)}")
            elif top == "runtime" and dtop == "runtime" and layer(dst) > layer(src):
                bad.append(f"{src} -> {dst}: an arrow back up the runtime's layers")
            elif top == "runtime" and dtop == "codegen" and dst not in RUNTIME_MAY_CALL:
                bad.append(f"{src} -> {dst}: runtime calls codegen only to build (a library: the committed "
                           "one's or a vehicle's own; a dispersed run's JSBSim aircraft)")
    return sorted(bad)


def test_the_import_graph_has_no_cycle() -> None:
    c = cycle(graph())
    assert c is None, "import cycle: " + " -> ".join(c or [])


def test_no_import_runs_back_up() -> None:
    assert violations(graph()) == []


def test_the_checks_would_catch_a_cycle_and_a_wrong_direction() -> None:
    g = graph()
    g["runtime.sim.scenario"] = g["runtime.sim.scenario"] | {"runtime.cli.main"}
    g["model.plant"] = g["model.plant"] | {"runtime.validation"}
    assert cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    bad = violations(g)
    assert any(b.startswith("runtime.sim.scenario -> runtime.cli.main") for b in bad), bad
    assert any(b.startswith("model.plant -> runtime.validation") for b in bad), bad


@pytest.mark.parametrize("pkg", [p for p in PACKAGES] + ["runtime.backend", "runtime.sim", "runtime.stability",
                                                         "runtime.plots", "runtime.paper", "runtime.api",
                                                         "runtime.cli", "runtime.tools", "runtime.embedded"])
def test_every_package_docstring_lists_its_modules(pkg: str) -> None:
    folder = ROOT / pkg.replace(".", "/")
    doc = ast.get_docstring(ast.parse((folder / "__init__.py").read_text())) or ""
    for mod in sorted(p.stem for p in folder.glob("*.py") if p.stem not in ("__init__", "__main__")):
        assert f"``{mod}``" in doc, f"{pkg}/__init__.py does not list {mod}"


def test_no_file_names_the_shared_folder() -> None:
    listed = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=False).stdout.split()
    files = [ROOT / f for f in listed] or [p for pkg in (*PACKAGES, "docs") for p in (ROOT / pkg).rglob("*")]
    needle = "shared" + "/"  # spelt in two parts so that this file does not name it
    offenders = [str(p.relative_to(ROOT)) for p in files if p.is_file() and needle in p.read_text(errors="ignore")]
    assert offenders == []
