"""Embedding the controller outside this package's own runtime (the FMUs; the wrapper, PIL and fuzzing tools are in runtime.harness and runtime.tools).

- ``fmu_description``: the FMUs' variables, ``modelDescription.xml`` and C configuration, from the layout and parameter tables.
- ``fmu_build``: compiles and zips the controller and plant FMUs (``python -m runtime.embedded.fmu_build``, ``make fmu``).
- ``fmu_cosim``: fmpy as the master: the two FMUs in closed loop, the golden vectors through the controller FMU.
- ``fmu/``: the FMI 2.0 glue in C (controller, plant, their shared part).
"""
