"""The runtime: everything that evaluates the model, drives the generated C and writes results.

The Python API (:mod:`runtime.api`) is here too, imported on first use: a function for every
command (``runtime.fly``, ``runtime.run_campaign``, ``runtime.margins``, ...) and their result
types (:data:`API` lists them).

Top-level modules (used by every subpackage):

- ``errors``: the exceptions the runtime raises on purpose, each naming the parameter or file.
- ``paths``: where the generated code, the library, the harness and the scenarios live.
- ``validation``: the one validation layer every entry point calls (ranges, finiteness, parameters).
- ``strict_json``: strict JSON for every JSON output (an undefined number is ``null``).
- ``atomic_files``: result files written whole or not at all (a temporary file renamed onto them).
- ``figure_format``: the figures' file format and resolution (``--format``, ``--dpi``): the choice,
  its check, and the context :func:`runtime.plots.figure_files.save` reads it from.
- ``table_columns``: a table's columns as numpy arrays, one at a time (no Python object per value).
- ``result_folders``: one command's results per folder (the claim a command makes on its ``--out``).
- ``display``: how a result shows itself: a one-line ``repr`` and a notebook table (``_repr_html_``).
- ``run_files``: a closed-loop scenario flown and its files written (CSV, metrics.json, figures).
- ``analysis_files``: the atmosphere, the open-loop run, the Theorem 1 verification and the
  realisation study, computed and their files written (the commands' and the API's code).

Subpackages, in the order they may import each other (a package imports only those before it):

- ``backend``: the ctypes binding of the library, the plant evaluators (C and CasADi), backend
  selection, the flight-software wrapper's binding.
- ``sim``: scenarios, open and closed loop, trim, metrics, CSV.
- ``stability``: Theorem 1: design, exact and interval arithmetic, the checker, the sampler, the
  observer-error bound simulation, the report.
- ``plots``: figures.
- ``paper``: the paper's reported numbers and the comparison report.
- ``campaign``: Monte Carlo campaigns: specs, sampling, the runs, the engine (local or Dask), the
  report, the rate sweep.
- ``clearance``: beyond Monte Carlo: the worst-case search, the flight envelope, linear margins,
  the tuning of the open parameters (Theorem 1 in flight is in ``stability``).
- ``jsbsim``: the plant checked against JSBSim, an engine written by others (an optional extra).
- ``api``: the Python API, the same code the command line runs: a package of a module per concern
  (flights, the open loop, the paper, Theorem 1, campaigns, clearance).
- ``cli``: the command line (parser and dispatch, one module per group of commands).
- ``tools``: ``make bench`` and the flight-software harness tools.
- ``embedded``: the controller and the plant as FMUs (built, described, co-simulated with fmpy).
- ``harness``: the C of the flight-software wrapper, the SIL, the golden replay, the fuzz target.
"""

from importlib import metadata as _metadata
from typing import Any as _Any


def _version() -> str:
    """The installed package's version (its metadata; ``pyproject.toml`` is its one home)."""
    try:
        return _metadata.version("hgv-neso-control")
    except _metadata.PackageNotFoundError:  # the sources on a path without being installed
        return "unknown (not installed)"


#: The package's version, from its installed metadata.
__version__ = _version()

#: The API's names, imported from :mod:`runtime.api` on first use (``python -m runtime`` stays light).
API = ("Flight", "CampaignResult", "ControllerRate", "WorstCase", "Envelope", "EnvelopeCell", "Margins", "MarginPoint",
       "ChannelMargins", "Tuning", "TuningScore", "Variants", "Variant", "RareEvent", "RareEventRepeat", "RateSweep",
       "RateSweepRow", "OpenLoop", "Comparison", "Realisation", "Verification", "VerifiedGroup", "Atmosphere", "Trim",
       "Design", "JSBSimAgreement", "JSBSimFlight", "JSBSimCampaign", "JSBSimAirframe", "Sensitivity",
       "WorkerStartError", "load_scenario", "fly", "run_campaign", "worst_case", "envelope", "margins", "tune",
       "variants", "rare_event", "rate_sweep", "atmosphere", "trim", "plant", "compare", "realisation", "design_neso",
       "verify", "jsbsim_agreement", "jsbsim_flight", "jsbsim_campaign", "jsbsim_airframe", "sensitivity",
       "ClearanceRegion", "RegionLine", "clearance_region", "Theorem1Bound")


#: ``from runtime import *`` and the names a notebook's tab completion offers.
__all__ = ["__version__", "API", *API]


def __getattr__(name: str) -> _Any:
    if name in API:
        from runtime import api

        return getattr(api, name)
    raise AttributeError(f"module 'runtime' has no attribute {name!r}")


def __dir__() -> list[str]:
    """The module's names and the API's (imported on first use, listed before it): what ``dir(runtime)``
    and tab completion show."""
    return sorted(set(globals()) | set(API))
