"""Clearance beyond Monte Carlo, on the campaign engine.

- ``worst_case``: the worst point of a spec's dispersion box by differential evolution and a compass
  search, its evaluations, its scenario file.
- ``envelope``: the maneuver from the level-glide trim over an altitude × speed grid (points
  without trim marked), optionally a campaign per point, and its heat maps.
- ``margins``: the sampled-data loop linearised at trim points and broken at each actuator: the
  eigenvalues, gain, phase and disk margins, the Nichols exclusion region.
- ``tune``: the controller parameters the paper leaves open, tuned for a campaign's success lower
  bound and checked on held-out samples.
- ``variants``: controller configurations (scenarios) side by side on the same campaign samples, with
  their tracking cost in the undispersed manoeuvre.
- ``rare_event``: a controller's failure probability under a spec by subset simulation (OpenTURNS),
  the runs' random streams a sampled input (or held at run 0's), its spread over repeats and the
  failure samples found.
- ``sensitivity``: which uncertainty matters: Sobol indices (first and total order, OpenTURNS) of a
  spec's robustness margin and metrics, validated on the Ishigami function.
- ``region``: where the cleared region ends: the largest scale of a spec's box about its centre (whole,
  and each key alone) that still meets the requirement, by sequential verdicts on held-out samples.
"""
