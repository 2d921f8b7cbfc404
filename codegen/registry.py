"""The one registry of the Functions generated into ``generated/hgv.c``.

It reads :func:`model.interface.generated_functions` (the list lives beside the builders), rebuilds
each SX Function with common-subexpression elimination and appends the whole-run function, the
whole-run summary, the whole-run flight (histories and summary in one call) and the fold over a
recorded run. Order
matters only for the layout of the generated file; every entry becomes an exported C function named
after the Function (all names start with ``hgv_``).
"""

from __future__ import annotations

import casadi as ca

from model import interface
from model.vehicle import Vehicle, load_vehicle

#: The vehicle whose data are compiled into the committed ``generated/`` code.
DEFAULT_VEHICLE = "b1"


def _with_cse(f: ca.Function) -> ca.Function:
    """Rebuild an SX ``f`` with common-subexpression elimination (fewer instructions, same values)."""
    if not f.is_a("SXFunction"):
        return f
    ins = f.sx_in()
    return ca.Function(f.name(), ins, f.call(ins), f.name_in(), f.name_out(), {"cse": True})


def functions(vehicle: Vehicle | None = None) -> list[ca.Function]:
    """All generated Functions for ``vehicle`` (default: :data:`DEFAULT_VEHICLE`)."""
    veh = vehicle if vehicle is not None else load_vehicle(DEFAULT_VEHICLE)
    out = [_with_cse(f) for f in interface.generated_functions(veh)]
    # the whole run and its summary map the (CSE'd) closed-loop step; they are MX Functions with a
    # loop in C
    step = out[-1]
    out.append(interface.closed_loop_run_function(step))
    out.append(interface.closed_loop_summary_function(step))
    out.append(interface.closed_loop_summary_function(step, histories=True))
    out.append(interface.recorded_summary_function(interface.RUN_STEPS, "hgv_recorded_summary"))
    for f in out:
        if not f.name().startswith("hgv_"):
            raise ValueError(f"generated function '{f.name()}' must be prefixed 'hgv_'")
    return out


def by_name(vehicle: Vehicle | None = None) -> dict[str, ca.Function]:
    """The registry as a name → Function mapping."""
    return {f.name(): f for f in functions(vehicle)}
