"""Clearance beyond Monte Carlo, on the campaign engine.

- ``worst_case``: the worst point of a spec's dispersion box by differential evolution and a compass
  search, its evaluations, its scenario file.
"""
