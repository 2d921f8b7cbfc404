"""Code generation: the only package that calls CasADi's code generator and the C compiler.

- ``registry``: the generated Functions (read from ``model.interface``), with CSE.
- ``generate``: writes ``generated/``: hgv.c, hgv.h, hgv_layout.h, MANIFEST.json.
- ``golden``: writes the golden vectors of a case file (``generated/golden_nominal.txt``).
- ``build``: every compiler call: the shared library and the harness programs.
- ``vehicle_library``: a vehicle file's own library, generated and compiled once and cached.
"""
