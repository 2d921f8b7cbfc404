"""``python -m codegen.jsbsim [VEHICLE ...]``: write each vehicle's JSBSim aircraft into
``generated/jsbsim/<name>/<name>.xml`` (default: the shipped B1), byte for byte the same from the
same vehicle file. A vehicle file of one's own goes to a ``--out`` of one's own: the default folder
holds the shipped vehicles' committed aircraft, which a file of the same vehicle name would replace."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from codegen.jsbsim.aircraft import AIRCRAFT_NAME, aircraft_xml
from model.vehicle import VEHICLE_DIR, VehicleError, load_vehicle

#: Where the committed JSBSim aircraft live (JSBSim's ``aircraft/`` layout: a folder per aircraft).
OUT = Path(__file__).resolve().parents[2] / "generated" / "jsbsim"


def write(vehicle: str | Path = "b1", out: Path = OUT) -> Path:
    """Write ``vehicle``'s aircraft file under ``out``; returns its path. Raises VehicleError when the
    vehicle's name is no plain folder name (a "/" or ".." would write outside ``out``) or when a
    vehicle file that is not a shipped one would replace a committed aircraft (``out`` the default)."""
    veh = load_vehicle(vehicle)
    name = veh.name.lower()
    if not AIRCRAFT_NAME.fullmatch(name):
        raise VehicleError(f"{veh.source}: the vehicle's name {veh.name!r} is the aircraft's folder and file name: "
                           "give it letters, digits, '_' and '-' only")
    shipped = Path(veh.source).resolve().parent == Path(VEHICLE_DIR).resolve()
    if not shipped and Path(out).resolve() == OUT.resolve():
        raise VehicleError(f"{veh.source} is not a shipped vehicle: its aircraft would replace the committed "
                           f"{OUT / name / (name + '.xml')}; give --out a folder of your own")
    folder = out / name
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.xml"
    path.write_text(aircraft_xml(veh), encoding="utf-8")
    return path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m codegen.jsbsim", description=__doc__)
    ap.add_argument("vehicles", nargs="*", default=["b1"], help="vehicle names or files (default: b1)")
    ap.add_argument("--out", type=Path, default=OUT, help="the folder of the aircraft folders")
    args = ap.parse_args(argv)
    for v in args.vehicles:
        try:
            print(write(v, args.out))
        except VehicleError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        except OSError as exc:
            print(f"error: --out {args.out}: cannot write the aircraft of {v}: {exc.strerror or exc}", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
