"""Backend selection: which evaluator serves a vehicle, and whether the library was generated for it.

The generated library holds one vehicle's data; its manifest records that vehicle file's sha256.
A vehicle whose file has that content is served by the C library; any other is evaluated by
CasADi's VM from the same symbolic model (or refused, when the C backend was asked for).
"""

from __future__ import annotations

from model.vehicle import Vehicle, load_vehicle
from runtime.backend import binding
from runtime.backend.evaluators import CasadiPlant, CPlant, Plant
from runtime.errors import InputError

#: The open-loop backends: the C library when it was generated for the vehicle, or always C, or always VM.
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
        raise InputError(f"{what}: {mismatch(lib, veh)}; regenerate with that vehicle or use the casadi backend")


def make_plant(vehicle: str, backend: str) -> Plant:
    """The C plant when it was generated for this vehicle (or when asked), else CasADi's."""
    if backend not in PLANT_BACKENDS:
        raise InputError(f"--backend must be one of {PLANT_BACKENDS}, got {backend!r}")
    veh = load_vehicle(vehicle)
    if backend == "casadi":
        return CasadiPlant(veh)
    lib = binding.load(auto_build=True)
    if generated_for(lib, veh):
        return CPlant(lib)
    if backend == "c":
        require_generated_for(lib, veh, "--backend c")
    return CasadiPlant(veh)
