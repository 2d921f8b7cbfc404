"""Embedding the controller elsewhere: for now its FMUs (the wrapper's C, PIL and fuzzing stay in
``runtime/harness`` and ``runtime.tools``).

- ``fmu_description``: the FMUs' variables, ``modelDescription.xml`` and C configuration, from the model's tables.
- ``fmu_build``: compiles and zips the controller and plant FMUs (``python -m runtime.embedded.fmu_build``).
- ``fmu_cosim``: fmpy as master: both FMUs in closed loop, the golden vectors through the controller FMU.
- ``fmu/`` (C, not a module): the FMI 2.0 glue of the controller and the plant and their shared part.
"""
