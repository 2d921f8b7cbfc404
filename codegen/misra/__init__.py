"""The generated code as MISRA C:2012's analysis sees it.

- ``subset``: the generated functions the flight-software wrapper calls, written by CasADi alone
  into one file with the project's options (``python -m codegen.misra.subset --out DIR``).
"""
