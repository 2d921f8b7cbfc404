"""Simulation: scenarios and runs of the plant, open and closed loop.

- ``scenario``: closed-loop scenario files (``scenarios/*.toml``) validated into a ``Scenario``.
- ``document``: a scenario's document addressed by key (``plant.moment_scale``, ``cmd_accel[0]``):
  defaults, set and scale; the campaign's dispersions and the overrides use it.
- ``open_loop_run``: the plant under a piecewise-constant deflection schedule.
- ``closed_loop_run``: a scenario flown three ways that must agree (whole run, stepped, CasADi), and
  flown into its summary alone (the generated whole-run summary), from inputs made apart.
- ``reference_run``: a scenario flown in the continuous-time reference (fine RK4 in CasADi's VM).
- ``realisation_study``: each discrete realisation against the reference at T = 0.02, 0.01, 0.005 s.
- ``substep_study``: the plant's RK4 steps per period against the reference (nominal and single changes).
- ``trim``: the level-glide trim of a vehicle.
- ``run_summary``: a run's summary: the fold's settings, the fold over a recorded run, its status.
- ``metrics``: rise, settling, overshoot, steady-state error and peaks of a closed-loop run.
- ``timeseries_csv``: runs as CSV columns, units in the names, read back exactly.
- ``values``: equality of scenarios and results that hold arrays (element by element, NaN equal).
"""
