"""Embedding the controller: everything a flight-software integrator runs, in one package.

- ``c/`` (C, not a module): the flight-software wrapper (``hgv_fsw.c``, ``hgv_fsw.h``: static memory,
  explicit state, no stdio) and the programs around it: the SIL, the golden replay, the fuzz target,
  the footprint, the processor-in-the-loop firmware and its libm.
- ``gates``: the wrapper's gates: case files, the SIL, float against double, stack use, fuzzing,
  the footprint (``python -m runtime.embedded.gates``).
- ``pil``: processor in the loop on emulated Cortex-M7 and Cortex-M4F boards under QEMU (``make pil``).
- ``evidence``: coverage (gcov) of the wrapper and the generated C under the golden replay, the fault
  script and the fuzz corpus, and the MISRA C:2012 reports (``make evidence``).
- ``fmu_description``: the FMUs' variables, ``modelDescription.xml`` and C configuration, from the model's tables.
- ``fmu_build``: compiles and zips the controller and plant FMUs (``python -m runtime.embedded.fmu_build``).
- ``fmu_cosim``: fmpy as master: both FMUs in closed loop, the golden vectors through the controller FMU.
- ``fmu/`` (C, not a module): the FMI 2.0 glue of the controller and the plant and their shared part.
"""
