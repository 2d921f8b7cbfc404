"""A 50-run Monte Carlo campaign of the ``standard`` spec from Python, read as a pandas table.

    python examples/campaign_from_python.py [RUNS]

The workers are processes that import this script again, hence the ``__main__`` guard.
"""

from __future__ import annotations

import sys

import runtime


def main(runs: int) -> None:
    c = runtime.run_campaign("standard", runs=runs)
    for ctrl, r in c.controllers.items():
        lo, hi = r.clopper_pearson
        print(f"{ctrl}: {r.passed}/{r.runs} passed, {c.confidence * 100:g} % interval [{lo:.3f}, {hi:.3f}]; "
              f"meets {c.requirement * 100:g} %: {r.meets_requirement}")
    neso = c.table[c.table["controller"] == "neso"]
    print("the three worst NESO runs by robustness:")
    print(neso.nsmallest(3, "robustness")[["run", "robustness", "status", "sideslip_peak_deg"]].to_string(index=False))


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 50)
