"""Backend selection: which evaluator serves a vehicle, and the library generated for it.

A generated library holds one vehicle's data; its manifest records that vehicle file's sha256.
The committed library serves the vehicle it was generated for (B1); any other vehicle file is
served by a library of its own, generated and compiled once on first use and cached
(:func:`library_for`, :mod:`codegen.vehicle_library`). CasADi's VM evaluates a vehicle only when
it is asked for (``backend="casadi"``), never in the place of the C.
"""

from __future__ import annotations

from pathlib import Path

from model.vehicle import Vehicle, VehicleError, load_vehicle
from runtime import paths
from runtime.backend import binding
from runtime.backend.evaluators import CasadiPlant, CPlant, Plant
from runtime.errors import InputError

#: The open-loop backends: "auto" and "c" the vehicle's generated C (:func:`library_for`), "casadi" CasADi's VM.
PLANT_BACKENDS = ("auto", "c", "casadi")


def generated_for(lib: binding.Library, veh: Vehicle) -> bool:
    """True when ``lib`` was generated from a vehicle file with exactly ``veh``'s content."""
    return bool(lib.manifest["vehicle"]["sha256"] == veh.digest)


def mismatch(lib: binding.Library, veh: Vehicle) -> str:
    """Why ``lib`` cannot serve ``veh``, in words (names alike but contents different is said so)."""
    built = lib.manifest["vehicle"]["name"]
    if built == veh.name:
        return (f"the library was generated for a vehicle file named {built} whose content differs from "
                f"this one's (sha256 {lib.manifest['vehicle']['sha256'][:12]} vs {veh.digest[:12]})")
    return f"the library was generated for vehicle {built}, not {veh.name}"


def require_generated_for(lib: binding.Library, veh: Vehicle, what: str) -> None:
    """Raise :class:`InputError` when ``lib`` was not generated for ``veh`` (``what`` asked for C)."""
    if not generated_for(lib, veh):
        raise InputError(f"{what}: {mismatch(lib, veh)}; fly it with its own library "
                         "(runtime.backend.selection.library_for)")


#: The folders of the vehicles' libraries this process has found, by vehicle file content.
_FOUND: dict[str, tuple[Path, Path]] = {}


def library_for(veh: Vehicle) -> binding.Library:
    """This thread's library for ``veh`` (:func:`runtime.backend.binding.load`): the committed one
    when it was generated for that vehicle file's content, else the vehicle's own, generated and
    compiled into ``paths.vehicle_libraries()`` on first use (one line on standard error, about
    10 s) and loaded from there afterwards."""
    lib = binding.load(auto_build=True)
    if generated_for(lib, veh):
        return lib
    found = _FOUND.get(veh.digest)
    if found is None:
        from codegen.vehicle_library import library_for as build_for

        try:
            got = build_for(Path(veh.source), veh.digest, veh.name, lib.manifest["model_sha256"],
                            paths.vehicle_libraries())
        except ValueError as exc:
            raise VehicleError(f"{veh.source}: {exc}") from None
        found = _FOUND[veh.digest] = (got.library, got.generated)
    return binding.load(*found)


def make_plant(vehicle: str, backend: str) -> Plant:
    """The C plant of the vehicle (:func:`library_for`), or CasADi's when ``backend`` is "casadi"."""
    if backend not in PLANT_BACKENDS:
        raise InputError(f"--backend must be one of {PLANT_BACKENDS}, got {backend!r}")
    veh = load_vehicle(vehicle)
    if backend == "casadi":
        return CasadiPlant(veh)
    return CPlant(library_for(veh))
