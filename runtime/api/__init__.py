"""The Python API: a function for every command of ``python -m runtime``, the same code the command
line runs, each returning a typed result (a dataclass whose fields say their units).

>>> import runtime
>>> f = runtime.fly("nominal", overrides={"duration_s": 2.0})
>>> f.metrics["status"], len(f.to_pandas())        # a column per signal, its unit in its name
('ok', 100)

The commands and their functions: ``atmosphere`` :func:`atmosphere`, ``trim`` :func:`trim`,
``plant`` :func:`plant`, ``run`` :func:`fly`, ``compare`` :func:`compare`, ``realisation``
:func:`realisation`, ``design-neso`` :func:`design_neso`, ``verify`` :func:`verify`, ``campaign``
:func:`run_campaign`, ``rate-sweep`` :func:`rate_sweep`, ``worst-case`` :func:`worst_case`,
``envelope`` :func:`envelope`, ``margins`` :func:`margins`, ``tune`` :func:`tune`, ``variants``
:func:`variants`, ``rare-event`` :func:`rare_event`, ``sensitivity`` :func:`sensitivity`, ``clearance-region``
:func:`clearance_region`,
``jsbsim-agreement`` :func:`jsbsim_agreement`,
``jsbsim-fly`` :func:`jsbsim_flight`, ``jsbsim-campaign`` :func:`jsbsim_campaign`, ``jsbsim-airframe``
:func:`jsbsim_airframe`.
A function takes its command's options under
their Python names (``--per-level`` is ``per_level``, ``--set KEY=VALUE`` is
``overrides={KEY: VALUE}``, ``--format`` is ``figure_format``), and its messages name those.

A function that writes figures (:meth:`Flight.save`, :func:`plant`, :func:`compare`, :func:`verify`,
:func:`run_campaign`, :func:`rate_sweep`, :func:`worst_case`, :func:`envelope`, :func:`margins`)
takes ``figure_format`` ("png", the default, "svg" or "pdf": the files' suffix, which the reports
and the returned file lists name) and ``dpi`` (1 to 1200; default None: each figure's own, 80 to
110 dpi) (:mod:`runtime.figure_format`).

Overrides address a scenario's keys as in :mod:`runtime.sim.document` (``duration_s``,
``plant.moment_scale``, ``controller_params.cmd_accel_rad_s2[0]``), in the units the scenario file uses;
the result is checked like any scenario file. Every function refuses bad input with
:class:`runtime.errors.InputError`, whose message names the argument and the condition.

A requirement on a campaign's success rate is judged by the one-sided Clopper-Pearson lower bound
at a confidence: ``requirement`` (default 0.9973) and ``confidence`` (default 0.90) are arguments of
every function that judges one, and each result states both beside its verdict
(``meets_requirement``).

Campaign workers are separate processes that import the calling script again (Python's
``forkserver`` start method, ``spawn`` where there is none):
in a script, call :func:`run_campaign` and the clearance functions under ``if __name__ == "__main__":``
(a notebook needs nothing). Without the guard the call stops with a :class:`WorkerStartError`
that says so, or use ``workers=1``, which runs in this process. A script read from standard input
(``python - < script``) cannot be imported again: the call stops with a :class:`WorkerStartError`
that says to save it to a file (or to use ``workers=1``).

The modules (each name is imported here, and from ``runtime``):

- ``flights``: a closed-loop flight (:func:`load_scenario`, :func:`fly`, :class:`Flight`).
- ``open_loop``: the vehicle without the controller (:func:`atmosphere`, :func:`trim`, :func:`plant`).
- ``paper``: the paper's cases compared (:func:`compare`) and the realisation study (:func:`realisation`).
- ``theorem1``: Theorem 1's NESO design (:func:`design_neso`) and its check (:func:`verify`).
- ``campaigns``: Monte Carlo campaigns (:func:`run_campaign`) and the rate sweep (:func:`rate_sweep`).
- ``failures``: the worst point (:func:`worst_case`) and the failure probability (:func:`rare_event`).
- ``flight_conditions``: the envelope over a grid (:func:`envelope`) and the linear margins (:func:`margins`).
- ``configurations``: a tuning (:func:`tune`) and configurations side by side (:func:`variants`).
- ``jsbsim_checks``: the plant checked against JSBSim (:func:`jsbsim_agreement`), the controller flown in it
  (:func:`jsbsim_flight`, :func:`jsbsim_campaign`).
- ``jsbsim_airframe``: JSBSim's X-15 flown by the controller (:func:`jsbsim_airframe`).
- ``sensitivities``: which uncertainty matters, by Sobol indices (:func:`sensitivity`).
- ``regions``: where the cleared region ends, the box scaled about its centre (:func:`clearance_region`).
- ``_common``: what the functions share: argument types and checks, the output folder, typed results.
"""

from runtime.analysis_files import Atmosphere
from runtime.api.campaigns import (
    CampaignResult,
    ControllerRate,
    RateSweep,
    RateSweepRow,
    Theorem1Bound,
    rate_sweep,
    run_campaign,
)
from runtime.api.configurations import Tuning, TuningScore, Variant, Variants, tune, variants
from runtime.api.failures import RareEvent, RareEventRepeat, WorstCase, rare_event, worst_case
from runtime.api.flight_conditions import (
    ChannelMargins,
    Envelope,
    EnvelopeCell,
    MarginPoint,
    Margins,
    envelope,
    margins,
)
from runtime.api.flights import Flight, fly, load_scenario
from runtime.api.jsbsim_airframe import JSBSimAirframe, jsbsim_airframe
from runtime.api.jsbsim_checks import (
    JSBSimAgreement,
    JSBSimCampaign,
    JSBSimFlight,
    jsbsim_agreement,
    jsbsim_campaign,
    jsbsim_flight,
)
from runtime.api.open_loop import OpenLoop, Trim, atmosphere, plant, trim
from runtime.api.paper import Comparison, Realisation, compare, realisation
from runtime.api.regions import ClearanceRegion, RegionLine, clearance_region
from runtime.api.sensitivities import Sensitivity, sensitivity
from runtime.api.theorem1 import Design, Verification, VerifiedGroup, design_neso, verify
from runtime.campaign.engine import WorkerStartError

#: The names ``runtime`` exposes (``runtime.API``, the same list; a test keeps them equal).
__all__ = ["Flight", "CampaignResult", "ControllerRate", "WorstCase", "Envelope", "EnvelopeCell", "Margins",
           "MarginPoint", "ChannelMargins", "Tuning", "TuningScore", "Variants", "Variant", "RareEvent",
           "RareEventRepeat", "RateSweep", "RateSweepRow", "OpenLoop", "Comparison", "Realisation", "Verification",
           "VerifiedGroup", "Atmosphere", "Trim", "Design", "JSBSimAgreement", "JSBSimFlight", "JSBSimCampaign",
           "JSBSimAirframe", "Sensitivity", "WorkerStartError", "load_scenario", "fly", "run_campaign", "worst_case",
           "envelope", "margins", "tune", "variants", "rare_event", "rate_sweep", "atmosphere", "trim", "plant",
           "compare", "realisation", "design_neso", "verify", "jsbsim_agreement", "jsbsim_flight", "jsbsim_campaign",
           "jsbsim_airframe", "sensitivity", "ClearanceRegion", "RegionLine", "clearance_region", "Theorem1Bound"]
