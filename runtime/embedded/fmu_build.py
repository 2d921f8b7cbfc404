"""Build the controller and the plant as FMI 2.0 co-simulation FMUs.

``python -m runtime.embedded.fmu_build --out build/fmu [--scenario nominal] [--cc gcc]`` writes
``hgv_controller.fmu`` and ``hgv_plant.fmu`` (``make fmu``). Each holds

* ``modelDescription.xml``, written by :mod:`runtime.embedded.fmu_description` from the project's
  layout and parameter tables with the scenario's start values;
* ``binaries/linux64/<model identifier>.so``, compiled here through :mod:`codegen.build` (the
  generated C with the library's flags :data:`codegen.build.CFLAGS`, the same arithmetic as
  ``libhgv.so`` and the SIL; the FMI glue and the wrapper with those flags plus ``-pedantic
  -Wconversion -Wshadow``, every warning an error), exporting the ``fmi2*`` functions only;
* ``sources/``: every C file and header it is built from, listed in ``<SourceFiles>``, so that an
  importer can build it for its own platform (the FMI headers come from the importer).

The archives are byte-reproducible: fixed entry order, timestamps and permissions, no build path in
the stripped library, a GUID derived from the content (:func:`runtime.embedded.fmu_description.guid_of`).
The FMI 2.0 headers are fmpy's (``fmpy/c-code``): building needs the ``fmu`` extra.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import sys
import tempfile
import zipfile
from pathlib import Path

from codegen import build as cb
from runtime import paths
from runtime.embedded import fmu_description as fd
from runtime.sim.scenario import load

#: The FMI glue's C (this package's ``fmu`` folder).
FMU_C = Path(__file__).resolve().parent / "fmu"
#: The glue's and the wrapper's flags: the library's, plus the wrapper's strict gate.
GLUE_FLAGS = (*cb.CFLAGS, "-pedantic", "-Wconversion", "-Wshadow")
#: The FMI platform folder of the binaries this builder writes.
PLATFORM = "linux64"
#: The only symbols the libraries export (a linker version script): the FMI API.
EXPORTS = "{ global: fmi2*; local: *; };\n"
#: Every entry's timestamp in the archives (the zip format's earliest).
ZIP_TIME = (1980, 1, 1, 0, 0, 0)
#: What ``--help`` and a missing fmpy name.
FMPY_MISSING = "fmpy is not installed (pip install '.[fmu]'): its FMI 2.0 headers are needed to build the FMUs"


def fmi_headers() -> Path:
    """The folder of the FMI 2.0 headers (fmpy's ``c-code``)."""
    try:
        import fmpy
    except ImportError as exc:  # pragma: no cover - the extra is installed by make test
        raise cb.BuildError(FMPY_MISSING) from exc
    return Path(fmpy.__file__).resolve().parent / "c-code"


def source_path(name: str, config: Path) -> Path:
    """Where source file ``name`` of an FMU's ``sources/`` comes from (``config``: the generated
    ``hgv_fmu_config.h``)."""
    if name == "hgv_fmu_config.h":
        return config
    if name in ("hgv.c", "hgv.h", "hgv_layout.h"):
        return paths.GENERATED / name
    if name in ("hgv_fsw.c", "hgv_fsw.h"):
        return paths.HARNESS / name
    return FMU_C / name


def _hgv_object(tmp: Path, cc: str | None) -> Path:
    """``hgv.c`` compiled with :data:`codegen.build.CFLAGS`: cached in a checkout
    (:func:`codegen.build.generated_object`), compiled into ``tmp`` in an installed wheel."""
    if paths.GENERATED == paths.ROOT / "generated":
        return cb.generated_object(cb.CFLAGS, [], cc, paths.GENERATED)
    return cb.compile_object(paths.GENERATED / "hgv.c", tmp / "hgv.o", [], cb.CFLAGS, cc, paths.GENERATED)


def _zip(out: Path, members: list[tuple[str, bytes, int]]) -> None:
    """Write ``members`` (name, bytes, mode) into the archive ``out`` reproducibly and atomically."""
    out.parent.mkdir(parents=True, exist_ok=True)
    fd_, tmp_name = tempfile.mkstemp(prefix=out.name + ".", suffix=".tmp", dir=out.parent)
    os.close(fd_)
    try:
        with zipfile.ZipFile(tmp_name, "w") as z:
            for name, data, mode in sorted(members):
                info = zipfile.ZipInfo(name, date_time=ZIP_TIME)
                info.compress_type = zipfile.ZIP_DEFLATED
                info.create_system = 3  # Unix: the permissions below are read
                info.external_attr = (0o100000 | mode) << 16
                z.writestr(info, data, compresslevel=9)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp_name, 0o666 & ~umask)  # what a plain open() would give, not mkstemp's 0600
        os.replace(tmp_name, out)
    finally:
        Path(tmp_name).unlink(missing_ok=True)


def build(out: Path, scenario: str = "nominal", cc: str | None = None) -> dict[str, Path]:
    """Build both FMUs into ``out`` with ``scenario``'s start values; returns model identifier → path."""
    from runtime import __version__

    if not sys.platform.startswith("linux") or sys.maxsize <= 2**32:
        raise cb.BuildError(f"the FMU builder writes {PLATFORM} binaries only; on this platform build the FMUs "
                            "from their sources/ folder")
    sc = load(scenario)
    headers = fmi_headers()
    built: dict[str, Path] = {}
    with tempfile.TemporaryDirectory(prefix="hgv_fmu_") as tmp_name:
        tmp = Path(tmp_name)
        config = tmp / "include" / "hgv_fmu_config.h"
        config.parent.mkdir()
        variables = {m: fd.variables_of(m, sc) for m in (fd.CONTROLLER_ID, fd.PLANT_ID)}
        guids: dict[str, str] = {}
        for m, vs in variables.items():
            unsigned = fd.model_description(m, vs, "{}", __version__, sc.duration, sc.period)
            sources = [source_path(s, config) for s in (*fd.SOURCES[m], *fd.HEADERS[m]) if s != "hgv_fmu_config.h"]
            guids[m] = fd.guid_of(unsigned.encode(), *fd.read_sources(sources))
        config.write_text(fd.config_header(sc, guids))
        exports = tmp / "exports.map"
        exports.write_text(EXPORTS)
        hgv_o = _hgv_object(tmp, cc)
        include = [paths.HARNESS, FMU_C, config.parent, headers]
        for m, vs in variables.items():
            objs = [cb.compile_object(source_path(s, config), tmp / m / f"{s[:-2]}.o", include, GLUE_FLAGS, cc,
                                      paths.GENERATED) for s in fd.SOURCES[m] if s != "hgv.c"]
            lib = tmp / m / f"{m}.so"
            cb.compile_c(["-shared", "-s", f"-Wl,--version-script={exports}", str(hgv_o), *map(str, objs), "-o",
                          str(lib), "-lm"], f"linking {lib.name}", cc)
            description = fd.model_description(m, vs, guids[m], __version__, sc.duration, sc.period)
            members = [("modelDescription.xml", description.encode(), 0o644),
                       (f"binaries/{PLATFORM}/{m}.so", lib.read_bytes(), 0o755)]
            members += [(f"sources/{s}", source_path(s, config).read_bytes(), 0o644)
                        for s in (*fd.SOURCES[m], *fd.HEADERS[m])]
            target = out / f"{m}.fmu"
            _zip(target, members)
            built[m] = target
    return built


def main(argv: list[str] | None = None) -> int:
    """``python -m runtime.embedded.fmu_build``: both FMUs, their paths and sha256 printed."""
    ap = argparse.ArgumentParser(prog="python -m runtime.embedded.fmu_build", description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=paths.build_dir() / "fmu", help="folder of the .fmu files")
    ap.add_argument("--scenario", default="nominal", help="the scenario whose values the FMUs start from")
    ap.add_argument("--cc", default=None, help="C compiler (default: $CC or gcc)")
    args = ap.parse_args(argv)
    try:
        built = build(args.out, args.scenario, args.cc)
    except cb.BuildError as exc:
        print(exc, file=sys.stderr)
        return 1
    for path in built.values():
        print(f"wrote {path} (sha256 {hashlib.sha256(path.read_bytes()).hexdigest()})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
