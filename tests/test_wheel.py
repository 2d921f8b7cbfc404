"""Packaging: a wheel installed outside the checkout carries the scenarios, the generated code and the
harness sources, and its command line works from there."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_an_installed_wheel_trims_and_flies(tmp_path: Path) -> None:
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
    assert list((tmp_path / "cache" / "hgv-neso-control").glob("libhgv.so")), "the library is built in the cache"
