"""Build ``embed_controller.c`` with the generated C and the wrapper (through ``codegen/build.py``, the
one place the project calls a compiler) and run it.

    python examples/build_embedded_example.py [OUT]
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from runtime.embedded.gates import build_program

HERE = Path(__file__).resolve().parent


def main(out: Path) -> int:
    exe = build_program(out / "embed_controller", [HERE / "embed_controller.c"])
    proc = subprocess.run([str(exe)], capture_output=True, text=True, check=False)
    print(proc.stdout, end="")
    return proc.returncode


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("build/examples")))
