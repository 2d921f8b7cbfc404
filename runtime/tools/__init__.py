"""The project's own tools, run by the Makefile (what an integrator runs is in :mod:`runtime.embedded`).

- ``bench``: ``make bench``: plant step, closed-loop run, controller instructions, ``verify --paper``.
- ``docs_pages``: the documentation's reference pages generated from the code (``make docs``).
- ``inventories``: ``make inventories``: the intersphinx inventory of the CasADi objects the documentation
  names (``docs/_inventories/casadi.inv``; CasADi publishes none).
- ``results``: ``make results``: the documentation's results page from real runs.
- ``recipe``: ``make results``: the how-to "your vehicle differs" (docs/howto/your-vehicle.md) from
  its commands' real output.
- ``rare_event_validation``: subset simulation against Monte Carlo (on ``realism`` with the sensor
  noise sampled and held fixed), the results page's rare-event section (rewritable alone).
- ``wide_box``: the results page's wide-box section: the trade-off between clearing ``wide`` and the
  nominal tracking, the held-out boxes, the M7 cost and what limits it.
- ``invariant_page``: the results page's section on Theorem 1's bounds that hold (``verify --paper --invariant``).
- ``region_page``: the results page's section on where the cleared region ends (four cases, resumable
  searches in ``results/clearance-region/``).
- ``theorem1_bound_page``: the results page's section on Theorem 1 in flight against the certified noisy
  sampled bound (a held-out ``realism`` campaign, beside the share within r0).
- ``machine``: the machine a measured page names (processor, cores, system, Python).
- ``scale``: ``make scale``: 100,000-run campaigns, local and on Dask, with every process's peak memory.
- ``notebooks``: ``make notebooks``: the gallery's notebooks run and saved with their outputs.
"""
