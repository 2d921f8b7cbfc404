"""The examples of the Python API's docstrings (:mod:`runtime.api`), each run as a doctest: an example
whose output is not what it shows fails here."""

from __future__ import annotations

import doctest
import importlib
import pkgutil
from pathlib import Path

import pytest

import runtime
from runtime import api

#: The package and its modules (a finder takes a module's own definitions only, not what it imports).
MODULES = [api, *(importlib.import_module(f"runtime.api.{m.name}") for m in pkgutil.iter_modules(api.__path__))]
#: Every docstring of the API that holds an example, by its name under ``runtime.api`` (``runtime.api.fly``).
FOUND = [t for m in MODULES for t in doctest.DocTestFinder().find(m, "runtime.api", globs={"runtime": runtime})
         if t.examples]
EXAMPLES = {t.name: t for t in FOUND}


def test_no_two_examples_share_a_name() -> None:
    assert len(EXAMPLES) == len(FOUND), sorted(t.name for t in FOUND)


def test_every_function_and_result_type_shows_an_example() -> None:
    missing = [n for n in api.__all__ if f"runtime.api.{n}" not in EXAMPLES
               and n not in ("WorkerStartError", "Atmosphere", "Trim", "Design", "ControllerRate", "EnvelopeCell",
                             "MarginPoint", "ChannelMargins", "TuningScore", "Variant", "RareEventRepeat",
                             "RateSweepRow", "VerifiedGroup", "OpenLoop", "Comparison", "Realisation", "Verification",
                             "CampaignResult", "WorstCase", "Envelope", "Margins", "Tuning", "Variants", "RareEvent",
                             "RateSweep", "Sensitivity", "JSBSimAgreement", "JSBSimFlight", "JSBSimCampaign",
                             "JSBSimAirframe", "ClearanceRegion", "RegionLine", "Theorem1Bound")]
    # a result type's example is its function's, and the reverse: each pair shows one between them
    pairs = {"worst_case": "WorstCase", "envelope": "Envelope", "margins": "Margins", "tune": "Tuning",
             "variants": "Variants", "rare_event": "RareEvent", "rate_sweep": "RateSweep", "plant": "OpenLoop",
             "compare": "Comparison", "realisation": "Realisation", "verify": "Verification",
             "run_campaign": "CampaignResult", "jsbsim_agreement": "JSBSimAgreement", "sensitivity": "Sensitivity",
             "jsbsim_flight": "JSBSimFlight", "jsbsim_campaign": "JSBSimCampaign", "jsbsim_airframe": "JSBSimAirframe",
             "clearance_region": "ClearanceRegion"}
    missing = [n for n in missing if not (n in pairs and f"runtime.api.{pairs[n]}" in EXAMPLES)]
    assert missing == []


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_the_example_runs_as_shown(name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # an example that writes a folder writes it here
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    out: list[str] = []
    result = runner.run(EXAMPLES[name], out=out.append)
    assert result.failed == 0, "".join(out)
