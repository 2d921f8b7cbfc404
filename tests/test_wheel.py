"""Packaging: a wheel installed outside the checkout carries the scenarios, the generated code and the
harness sources, its command line works from there, and every example runs against it alone."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import sysconfig
import venv
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.slow  # the wheel build and a fresh library build: `make test-slow`


@dataclass
class WheelEnv:
    py: Path
    site: str
    work: Path
    env: dict[str, str]
    cache: Path


@pytest.fixture(scope="module")
def wheel_env(tmp_path_factory: pytest.TempPathFactory) -> WheelEnv:
    """A fresh virtual environment holding the project from its wheel only (the dependencies are this
    interpreter's), and a working folder outside the checkout."""
    tmp_path = tmp_path_factory.mktemp("wheel")
    wheels = tmp_path / "wheels"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w",
                    str(wheels), str(ROOT)], check=True, capture_output=True)
    (wheel,) = wheels.glob("*.whl")
    env_dir = tmp_path / "env"
    venv.EnvBuilder(with_pip=False).create(env_dir)
    py = env_dir / "bin" / "python"
    site = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          check=True, capture_output=True, text=True).stdout.strip()
    # the dependencies come from this interpreter's site-packages (nothing is downloaded); the project itself
    # only from the wheel: the checkout's editable finder is not processed from a plain path entry
    (Path(site) / "deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", site, str(wheel)],
                   check=True, capture_output=True)
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("HGV_LIBRARY", "PYTHONPATH")}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    return WheelEnv(py, site, work, env, tmp_path / "cache")


def test_an_installed_wheel_trims_and_flies(wheel_env: WheelEnv) -> None:
    py, site, work, env = wheel_env.py, wheel_env.site, wheel_env.work, wheel_env.env
    where = subprocess.run([str(py), "-c", "import runtime, model; print(runtime.__file__, model.__file__)"],
                           cwd=work, env=env, check=True, capture_output=True, text=True).stdout
    assert str(ROOT) not in where and site in where, where
    trim = subprocess.run([str(py), "-m", "runtime", "trim", "--altitude", "50000", "--speed", "5000", "--json"],
                          cwd=work, env=env, check=True, capture_output=True, text=True)
    assert abs(json.loads(trim.stdout)["alpha_deg"] - 19.749) < 1e-3
    short = work / "short.toml"
    nominal = (Path(site) / "runtime" / "sim" / "scenarios" / "nominal.toml").read_text()
    short.write_text(nominal.replace("duration_s = 30.0", "duration_s = 2.0"))
    run = subprocess.run([str(py), "-m", "runtime", "run", "--scenario", str(short), "--out", str(work / "out"),
                          "--json"], cwd=work, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["status"] == "ok"
    assert (work / "out" / "metrics.json").is_file()
    assert list((wheel_env.cache / "hgv-neso-control").glob("libhgv.so")), "the library is built in the cache"


def test_the_wheel_s_hgv_command_is_the_command_line(wheel_env: WheelEnv) -> None:
    code = ("import sys; from importlib.metadata import entry_points; (ep,) = entry_points(group='console_scripts', "
            "name='hgv'); sys.argv = ['hgv', '--version']; ep.load()()")
    p = subprocess.run([str(wheel_env.py), "-c", code], cwd=wheel_env.work, env=wheel_env.env, capture_output=True,
                       text=True)
    assert p.returncode == 0 and p.stdout.strip().startswith("hgv-neso-control "), p.stderr
    assert subprocess.run([str(wheel_env.py), "-c", "import runtime; print(runtime.__version__)"], cwd=wheel_env.work,
                          env=wheel_env.env, capture_output=True, text=True).stdout.strip() == p.stdout.split()[1]


def test_an_installed_wheel_flies_a_vehicle_of_one_s_own_through_its_own_c(wheel_env: WheelEnv) -> None:
    py, site, work, env = wheel_env.py, wheel_env.site, wheel_env.work, wheel_env.env
    veh = work / "light.toml"
    veh.write_text((Path(site) / "model" / "vehicles" / "b1.toml").read_text().replace(
        "mass_kg = 907.185", "mass_kg = 850.0"))
    base = work / "light_run.toml"
    nominal = (Path(site) / "runtime" / "sim" / "scenarios" / "nominal.toml").read_text()
    base.write_text(nominal.replace("duration_s = 30.0", "duration_s = 2.0").replace('vehicle = "b1"',
                                                                                      f'vehicle = "{veh}"'))
    run = subprocess.run([str(py), "-m", "runtime", "run", "--scenario", str(base), "--out", str(work / "light"),
                          "--json"], cwd=work, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["backend"] == "run" and "generating and compiling" in run.stderr
    assert list((wheel_env.cache / "hgv-neso-control" / "vehicles").glob("*/libhgv.so"))  # in the user cache


EXAMPLES = [
    ("fly_with_a_changed_gain.py", ["{out}"], "1500 samples x"),
    ("campaign_from_python.py", ["50"], "neso: "),
    ("margins_at_the_paper_points.py", [], "GM up"),
    ("build_embedded_example.py", ["{out}"], "HGV_FSW_FAULT_INPUT"),
    ("your_vehicle_question.py", ["20", "20", "2"], "new samples, tuned: "),
    ("fmu_closed_loop.py", ["{out}"], "runtime.fly with the same change: largest difference 0 "),
]


def test_every_python_example_is_run() -> None:
    assert sorted(p.name for p in (ROOT / "examples").glob("*.py")) == sorted(e[0] for e in EXAMPLES)


@pytest.mark.parametrize("example,args,needle", EXAMPLES)
def test_each_example_runs_against_the_installed_wheel(wheel_env: WheelEnv, example: str, args: list[str],
                                                       needle: str, tmp_path: Path) -> None:
    argv = [a.replace("{out}", str(tmp_path)) for a in args]
    p = subprocess.run([str(wheel_env.py), str(ROOT / "examples" / example), *argv], cwd=wheel_env.work,
                       env=wheel_env.env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert needle in p.stdout, p.stdout
    if example == "fly_with_a_changed_gain.py":
        assert (tmp_path / "changed_gain.csv").is_file() and (tmp_path / "changed_gain.png").is_file()


def _notebooks() -> list[str]:
    from runtime.tools.notebooks import notebooks

    return [p.name for p in notebooks()]


@pytest.mark.parametrize("notebook", _notebooks())
def test_each_gallery_notebook_runs_in_a_kernel_of_the_wheel_and_shows_its_figures(wheel_env: WheelEnv,
                                                                                    notebook: str) -> None:
    pytest.importorskip("nbclient", reason="the gallery's notebooks need nbclient and ipykernel (the test extra)")
    import nbformat

    from runtime.tools.notebooks import GALLERY, execute, images

    saved = nbformat.read(GALLERY / notebook, as_version=4)
    ran = execute(GALLERY / notebook, str(wheel_env.py), wheel_env.env)  # a cell that raises fails the test
    assert images(ran) == images(saved)  # the figures it was saved with, each shown
    for cell in ran.cells:  # a figure the runtime returns is shown inline, once (the backend left alone)
        if cell.cell_type == "code" and cell.source.strip().endswith(".plot()"):
            assert sum("image/png" in o.get("data", {}) for o in cell.outputs) == 1, cell.source


def test_the_gallery_has_at_least_four_notebooks_and_the_first_shows_a_flight() -> None:
    import nbformat

    from runtime.tools.notebooks import GALLERY, images

    names = _notebooks()
    assert len(names) >= 4
    first = nbformat.read(GALLERY / names[0], as_version=4)
    assert images(first) >= 2 and any("matplotlib.get_backend() == backend" in c.source for c in first.cells)
