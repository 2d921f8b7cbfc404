"""Theorem 1: the NESO's design and a sound check of its Lyapunov conditions (paper Section 2).

- ``design``: Remark 1's design procedure and its inverse (p1, p2, p3, r0, conditions 9 and 11).
- ``exact``: a CasADi SX algorithm evaluated on exact rationals.
- ``interval``: outward-rounded interval arithmetic.
- ``checker``: the rigorous engine: verdicts per region G1..G4 and branch of fal.
- ``sampler``: the independent second engine (sampling plus Nelder-Mead).
- ``bound_sim``: the observer-error dynamics (eq. 12) under an adversarial ḋ, against G0.
- ``interval_graph``: a CasADi SX Function evaluated in outward-rounded interval arithmetic on arrays of boxes.
- ``invariant``: sound invariant sublevel sets of the observer error, continuous and sampled, with noise.
- ``bounds``: per group the bounds that hold (continuous, sampled, largest period, noisy) for ``verify``.
- ``report``: one group checked by both engines, its statement, JSON and markdown.
- ``in_flight``: Theorem 1 along a flown run: the true ḋ, the radius at that rate, the observed errors.
"""
