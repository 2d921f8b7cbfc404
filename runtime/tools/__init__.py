"""Developer tools run by the Makefile.

- ``bench``: ``make bench``: plant step, closed-loop run, controller instructions, ``verify --paper``.
- ``harness``: the flight-software harness: case files, the SIL, float vs double, stack use, fuzzing.
"""
