"""Robustness campaigns: Monte Carlo over the plant, actuator and sensor uncertainty.

- ``spec``: campaign spec files (TOML), validated: dispersions, sampler, runs, seed, criteria.
- ``sampling``: the samples (random, Latin hypercube, scrambled Sobol) and each run's seeds.
- ``runner``: one run's scenario document, its flight and its table row (metrics, criteria).
- ``engine``: batches on local processes or a Dask cluster, Parquet parts, resume, the manifest.
- ``statistics``: exact (Clopper-Pearson) bounds of a success rate and a sequential campaign's verdict.
- ``report``: success rates with Clopper-Pearson intervals, failure drivers, envelopes, worst runs exported.
- ``theorem1_bound``: the certified noisy sampled bound of the observer that flew, cached, each run judged against it.
- ``rate_sweep``: the campaign with plant parameters ramped at increasing rates, success against rate.

The shipped specs are in ``specs/`` (``standard.toml``, ``realism.toml``).
"""
