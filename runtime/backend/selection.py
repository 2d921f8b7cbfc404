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
from runtime.errors import InputError, LibraryError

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
    10 s) and loaded from there afterwards; a cached one that cannot be loaded (removed or damaged
    since) is built again, once. Raises :class:`VehicleError` naming the file when its C cannot
    be generated and :class:`LibraryError` when it cannot be compiled."""
    lib = binding.load(auto_build=True)
    if generated_for(lib, veh):
        return lib
    found = _FOUND.get(veh.digest)
    if found is not None:
        try:
            return binding.load(*found)
        except LibraryError:  # removed or damaged since this process found it: built again below
            del _FOUND[veh.digest]
    model = lib.manifest["model_sha256"]
    try:
        return _load_own(veh, model, rebuild=False)
    except LibraryError:  # damaged in a way its folder's records do not show (a manifest edited by hand)
        return _load_own(veh, model, rebuild=True)


def _load_own(veh: Vehicle, model_sha256: str, rebuild: bool) -> binding.Library:
    """The vehicle's own library, built (again, with ``rebuild``) when needed, loaded and remembered."""
    from codegen.build import BuildError
    from codegen.vehicle_library import library_for as build_for

    try:
        got = build_for(Path(veh.source), veh.digest, veh.name, model_sha256, paths.vehicle_libraries(),
                        rebuild=rebuild)
    except ValueError as exc:
        raise VehicleError(f"{veh.source}: {exc}") from None
    except BuildError as exc:
        said = [ln for ln in str(exc).splitlines()[1:] if ln.strip()]
        said = [ln for ln in said if "error" in ln] or said  # the compiler's or linker's first error
        raise LibraryError(f"the C of vehicle {veh.name} ({veh.source}) could not be compiled into "
                           f"{paths.vehicle_libraries()}: {said[0] if said else exc}; fix what the compiler says "
                           "(a full disk: make room) and run the same command again") from None
    lib = binding.load(got.library, got.generated)
    _FOUND[veh.digest] = (got.library, got.generated)
    return lib


def make_plant(vehicle: str, backend: str) -> Plant:
    """The C plant of the vehicle (:func:`library_for`), or CasADi's when ``backend`` is "casadi"."""
    if backend not in PLANT_BACKENDS:
        raise InputError(f"--backend must be one of {PLANT_BACKENDS}, got {backend!r}")
    veh = load_vehicle(vehicle)
    if backend == "casadi":
        return CasadiPlant(veh)
    return CPlant(library_for(veh))
