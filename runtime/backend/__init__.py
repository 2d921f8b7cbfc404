"""Backends: how the runtime reaches the model, compiled or not.

- ``binding``: ctypes binding of ``libhgv.so``, checked against ``generated/MANIFEST.json`` at load.
- ``evaluators``: plant evaluators with one interface, the C library or CasADi's VM.
- ``selection``: which backend serves a vehicle (was the library generated for it?).
- ``fsw_binding``: ctypes access to the flight-software wrapper ``hgv_fsw``.
"""
