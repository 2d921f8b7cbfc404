"""Pure CasADi symbolics of the HGV attitude-control problem (no I/O but the data files, no compilation).

- ``units``: degree/radian conversions.
- ``layout``: every vector by name: plant state, inputs, parameters, controller state and telemetry.
- ``datafiles``: a shipped name or a path resolved to a data file, TOML read with a named error.
- ``vehicle``: the vehicle as validated data (``vehicles/*.toml``).
- ``atmosphere``: US Standard Atmosphere 1976.
- ``aerodynamics``: forces, moments and control effectiveness from the vehicle's fits and tables.
- ``frames``: frame rotations and body Euler angles.
- ``integrators``: the one explicit integrator (RK4 with sub-steps).
- ``actuator_sensor``: the loop around the plant: actuator lag, rate limit and bias; sensor bias,
  noise and transport delay.
- ``plant``: the 12-state equations of motion, the saturation, the lumped uncertainties (eq. 32).
- ``neso``: Han's fal, the NESO (eq. 7), its error dynamics (eq. 12) and discrete step.
- ``theorem1``: Theorem 1's design quantities p1, p2, p3 and Remark 1's δ.
- ``lyapunov``: V1..V4, the regions G0..G4 and dV/dt (eq. 13).
- ``invariant``: a smooth Lyapunov candidate of the observer error, eq. (12) with measurement error, and
  the sampled observer's one-period error map.
- ``controller_params``: the controller's parameter table and the conditions it must meet.
- ``controller``: the NESO-assisted backstepping variable-structure law (eqs. 36-52).
- ``reference``: the continuous-time reference closed loop (plant and controller as one ODE, law sampled).
- ``run_summary``: a closed-loop run's reductions (peaks, counts, crossings) as a fold over its periods.
- ``interface``: every named ``ca.Function``, the generated list, the flight-software input ranges.

``codegen`` turns the interface into C; ``runtime`` drives it.
"""
