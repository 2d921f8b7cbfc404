"""The runtime leaves matplotlib's backend to its user: a notebook's inline backend stays."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]

PROBE = """
import matplotlib
matplotlib.use("pdf")  # a backend the runtime would not choose
import matplotlib.pyplot as plt
import runtime
from matplotlib.figure import Figure
f = runtime.fly("nominal", overrides={"duration_s": 2.0})
fig = f.plot()
f.save(OUT)
assert isinstance(fig, Figure), type(fig)
assert matplotlib.get_backend() == "pdf", matplotlib.get_backend()
assert plt.get_fignums() == [], plt.get_fignums()  # no figure of the runtime's in pyplot's list
print("ok")
"""


def test_flying_plotting_and_saving_leave_the_backend_and_pyplot_alone(tmp_path: Path) -> None:
    code = f"OUT = {str(tmp_path / 'run')!r}\n" + PROBE
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=False)
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stderr
    assert sorted(p.name for p in (tmp_path / "run").glob("fig*.png"))  # the figures were written
