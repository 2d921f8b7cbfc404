"""``python -m codegen.misra.subset --out DIR``: the five generated functions the flight-software
wrapper calls (:data:`FUNCTIONS`), written by CasADi with the project's options
(:data:`codegen.generate.CODEGEN_OPTS`) into ``DIR/hgv_embedded.c`` and ``.h``.

They are the generated code an embedded target runs, in the same C CasADi writes for them inside
``generated/hgv.c`` (the file there holds every function the runtime uses, the unrolled whole-run
loops among them, which cppcheck's MISRA analysis cannot get through in a CI's time). This
module only writes the file: :mod:`runtime.embedded.evidence` analyses it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import casadi as ca

from codegen import registry
from codegen.generate import CODEGEN_OPTS

#: The generated functions ``hgv_fsw.c`` calls.
FUNCTIONS = ("hgv_controller_init", "hgv_controller_step", "hgv_init_check", "hgv_input_check", "hgv_param_check")
#: The file's name (CasADi's prefix of its functions' helpers).
C_NAME = "hgv_embedded.c"


def write(out: Path) -> Path:
    """Write the subset into ``out``; returns the C file."""
    out.mkdir(parents=True, exist_ok=True)
    funcs = registry.by_name()
    cg = ca.CodeGenerator(C_NAME, CODEGEN_OPTS)
    for name in FUNCTIONS:
        cg.add(funcs[name])
    cg.generate(str(out) + "/")  # a prefix: the trailing slash matters
    return out / C_NAME


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m codegen.misra.subset", description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True, help="the folder of hgv_embedded.c and .h")
    print(write(ap.parse_args(argv).out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
