"""Write ``generated/``: hgv.c, hgv.h, hgv_layout.h and MANIFEST.json, byte-reproducibly.

Usage: ``python -m codegen.generate [--out DIR] [--vehicle NAME_OR_FILE]``. The committed
``generated/`` is this command's output for the default vehicle; ``make check-generated`` and a
test regenerate into a temporary folder and compare byte for byte.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import sys
from pathlib import Path
from typing import Any

import casadi as ca

from codegen import registry
from model import controller_params as cp
from model import interface, layout
from model.vehicle import Vehicle, load_vehicle

ROOT = Path(__file__).resolve().parent.parent
GENERATED = ROOT / "generated"
C_NAME = "hgv.c"  # the file stem "hgv" makes CasADi prefix every helper symbol with hgv_
CODEGEN_OPTS: dict[str, Any] = {"with_header": True, "static_aux": True, "verbose": False}
#: Sources whose hash the manifest records: every equation and the generator itself.
HASHED = ("model/*.py", "model/vehicles/*.toml", "codegen/*.py")


def source_hash(root: Path = ROOT) -> str:
    """sha256 over the model sources, vehicle data and code generator (path + bytes, sorted)."""
    h = hashlib.sha256()
    files = sorted({p for pattern in HASHED for p in root.glob(pattern)})
    for p in files:
        h.update(p.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(p.read_bytes())
        h.update(b"\0")
    return h.hexdigest()


def _io(f: ca.Function, inputs: bool) -> list[dict[str, Any]]:
    n = f.n_in() if inputs else f.n_out()
    out = []
    for i in range(n):
        sp = f.sparsity_in(i) if inputs else f.sparsity_out(i)
        if not sp.is_dense():
            raise ValueError(f"{f.name()}: {'input' if inputs else 'output'} {i} is sparse; densify it")
        name = f.name_in(i) if inputs else f.name_out(i)
        out.append({"name": name, "shape": [sp.size1(), sp.size2()]})
    return out


def layout_header() -> str:
    """``hgv_layout.h``: index macros of the vectors of :mod:`model.layout`, for C users."""
    lines = [
        "/* hgv_layout.h: vector layouts of the HGV model (written by codegen.generate from",
        " * model/layout.py; do not edit by hand). Units SI, angles rad. */",
        "#ifndef HGV_LAYOUT_H",
        "#define HGV_LAYOUT_H",
        "",
        f"#define HGV_NX {layout.NX} /* plant state */",
    ]
    for i, (name, unit) in enumerate(zip(layout.STATE, layout.STATE_UNITS)):
        lines.append(f"#define HGV_X_{name.upper()} {i} /* [{unit}] */")
    lines += [f"#define HGV_PLANT_SUBSTEPS {interface.PLANT_SUBSTEPS} /* plant RK4 steps per controller period in the "
              "closed loop (model/interface.py) */"]
    lines += ["", f"#define HGV_NU {layout.NU} /* deflections [rad] */"]
    lines += [f"#define HGV_U_{n.upper()} {i}" for i, n in enumerate(layout.DEFLECTION)]
    lines += ["", f"#define HGV_ND {layout.ND} /* disturbance moments [N*m] */"]
    lines += [f"#define HGV_MD_{n[2:].upper()} {i}" for i, n in enumerate(layout.DISTURBANCE)]
    lines += ["", f"#define HGV_NP {layout.NP} /* plant parameters */"]
    for i, (n, d, r, doc) in enumerate(
        zip(layout.PLANT_PARAM, layout.PLANT_PARAM_DEFAULT, layout.PLANT_PARAM_RANGE, layout.PLANT_PARAM_DOC)
    ):
        lines.append(f"#define HGV_P_{n.upper()} {i} /* default {d!r}, range [{r[0]!r}, {r[1]!r}]: {doc} */")
    lines += ["", "/* Controller parameter vector (model/controller_params.py): offset, size, range, default. */",
              f"#define HGV_NCP {cp.NPARAM}"]
    for e in cp.TABLE:
        lines.append(f"#define HGV_CP_{e.name.upper()} {cp.OFFSET[e.name]} /* size {e.size}, [{e.lo!r}, {e.hi!r}] "
                     f"{e.unit}: {e.doc.replace('*/', '* /')} */")
        lines.append(f"#define HGV_CP_{e.name.upper()}_SIZE {e.size}")
    defaults = ", ".join(repr(float(v)) for v in cp.DEFAULT)
    lines += [f"#define HGV_CP_DEFAULTS {{{defaults}}}", "",
              "/* Codes of hgv_param_check (0: valid; k: condition k violated, the first one). */",
              f"#define HGV_NPC {len(cp.CONDITIONS)}"]
    for k, c in enumerate(cp.CONDITIONS, start=1):
        lines.append(f"/* {k:3d}: {c.label}: {c.text.replace('*/', '* /')} */")
    lines += ["", "/* Bits of hgv_input_check's mask: input i outside [lo, hi] or not finite. */",
              f"#define HGV_NINPUT {len(interface.INPUTS)}"]
    for i, (name, lo, hi) in enumerate(interface.INPUTS):
        lines.append(f"#define HGV_IN_{name.replace('.', '_').upper()} {i} /* [{lo!r}, {hi!r}] */")
    lines += ["",
              "/* Controller state and telemetry (model/layout.py). */",
              f"#define HGV_NCS {layout.NCONTROLLER_STATE}"]
    for name, sl in layout.CONTROLLER_STATE_SLICES.items():
        lines.append(f"#define HGV_CS_{name.upper()} {sl.start}")
    lines.append(f"#define HGV_NTELEMETRY {layout.NCONTROLLER_TELEMETRY}")
    for name, sl in layout.CONTROLLER_TELEMETRY_SLICES.items():
        lines.append(f"#define HGV_TM_{name.upper()} {sl.start} /* size {sl.stop - sl.start} */")
    lines += ["", "#endif /* HGV_LAYOUT_H */", ""]
    return "\n".join(lines)


def header_work_sizes(h_text: str, name: str) -> dict[str, int]:
    """The ``<name>_SZ_ARG/RES/IW/W`` macros of the generated header (what the C code needs)."""
    sizes = {}
    for key in ("ARG", "RES", "IW", "W"):
        m = re.search(rf"^#define {re.escape(name)}_SZ_{key} (\d+)$", h_text, re.MULTILINE)
        if m is None:
            raise ValueError(f"generated header lacks {name}_SZ_{key}")
        sizes["sz_" + key.lower()] = int(m.group(1))
    return sizes


def manifest(funcs: list[ca.Function], veh: Vehicle, c_text: bytes, h_text: bytes) -> dict[str, Any]:
    """The manifest: what was generated, from what, and how big it is.

    Work sizes come from the generated header's macros, which is what the C code needs (the
    Function's own ``sz_w`` counts the VM's work vector, which the C code keeps on the stack).
    """
    header = h_text.decode()
    return {
        "casadi_version": ca.CasadiMeta.version(),
        "casadi_int": "long long int",
        "casadi_real": "double",
        "codegen_options": CODEGEN_OPTS,
        "vehicle": {"name": veh.name, "sha256": veh.digest},
        "model_sha256": source_hash(),
        "files": {
            C_NAME: hashlib.sha256(c_text).hexdigest(),
            "hgv.h": hashlib.sha256(h_text).hexdigest(),
        },
        "layout": {
            "state": list(layout.STATE),
            "deflection": list(layout.DEFLECTION),
            "disturbance": list(layout.DISTURBANCE),
            "plant_param": list(layout.PLANT_PARAM),
            "plant_param_default": list(layout.PLANT_PARAM_DEFAULT),
        },
        "functions": [
            {
                "name": f.name(),
                "inputs": _io(f, True),
                "outputs": _io(f, False),
                "n_instructions": int(f.n_instructions()),
                **header_work_sizes(header, f.name()),
            }
            for f in funcs
        ],
    }


def generate(out_dir: Path = GENERATED, vehicle: str | Path = registry.DEFAULT_VEHICLE) -> list[Path]:
    """Generate every registry Function into ``out_dir``; return the files written."""
    out_dir.mkdir(parents=True, exist_ok=True)
    veh = load_vehicle(vehicle)
    funcs = registry.functions(veh)
    cg = ca.CodeGenerator(C_NAME, CODEGEN_OPTS)
    for f in funcs:
        cg.add(f)
    cg.generate(str(out_dir) + "/")  # the argument is a prefix: the trailing slash matters
    c_path, h_path = out_dir / C_NAME, out_dir / "hgv.h"
    lay_path, man_path = out_dir / "hgv_layout.h", out_dir / "MANIFEST.json"
    lay_path.write_text(layout_header())
    man = manifest(funcs, veh, c_path.read_bytes(), h_path.read_bytes())
    man_path.write_text(json.dumps(man, indent=2, sort_keys=True) + "\n")
    return [c_path, h_path, lay_path, man_path]


def main(argv: list[str] | None = None) -> int:
    """``python -m codegen.generate``: write the generated files."""
    ap = argparse.ArgumentParser(prog="python -m codegen.generate", description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=GENERATED, help="output folder (default: generated/)")
    ap.add_argument("--vehicle", default=registry.DEFAULT_VEHICLE, help="vehicle name or TOML file")
    args = ap.parse_args(argv)
    for p in generate(args.out, args.vehicle):
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
