"""The plant checked against JSBSim, a flight-dynamics engine written by others (an optional
extra: ``pip install .[jsbsim]``).

- ``engine``: the vehicle's aircraft in JSBSim: the model's state as its initial conditions, the
  deflections and disturbance as its properties, its state read back as the model's.
- ``agreement``: the same open-loop runs in both engines and their largest differences, each
  traced to its term (the integrator, the atmosphere).
- ``closed_loop``: the flight-software wrapper's controller closing the loop on JSBSim, beside
  the same scenario on the model's plant, its record folded into the model's metrics.
- ``campaign``: a campaign's samples flown on both plants, judged by the same criteria.
"""
