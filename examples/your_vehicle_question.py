"""My rudder is 30 % weaker and my actuators have a 20 ms lag: does the paper's controller still meet
99.73 % at 90 % confidence, and which configuration should I fly? The recipe of
docs/howto/your-vehicle.md as one Python script (the same samples and seeds as its commands, so
the same numbers).

    python examples/your_vehicle_question.py [RUNS [HELD_OUT_RUNS [CANDIDATES]]]

RUNS: runs per campaign (default: the spec's, 1000); HELD_OUT_RUNS: the final check's (default
3000); CANDIDATES: the parameter sets the tuning tries (default 12). The tuned configuration is
written to results/tuned/tuned.toml. The workers are processes that import this script again,
hence the ``__main__`` guard.
"""

from __future__ import annotations

import sys

import runtime

#: The vehicle change: everything the rudder makes 30 % weaker, each actuator's time constant 20 ms.
CHANGE = {"plant.rudder_scale": 0.7, "actuator.tau_s": 0.02}
#: Samples the shipped specs and the tuning never drew.
HELD_OUT_SEED = 20270101


def main(runs: int | None, held_out_runs: int, candidates: int) -> None:
    paper = runtime.run_campaign("standard", runs=runs, overrides=CHANGE).controllers["neso"]
    print(f"the paper's controller: {paper.passed}/{paper.runs}, lower bound {paper.lower_bound:.2%}, "
          f"meets the requirement: {paper.meets_requirement}")
    shipped = runtime.variants(["nominal", "cleared", "governed"], "standard", runs=runs, overrides=CHANGE)
    for v in shipped.variants:
        print(f"  shipped {v.variant}: {v.passed}/{v.runs}, lower bound {v.lower_bound:.2%}")
    tuned = runtime.tune("standard", candidates, runs, parameters="shaping", scenario="cleared", overrides=CHANGE,
                         out="results/tuned")
    print(f"tuned (held-out seed {tuned.held_out_seed}): {tuned.held_out_tuned.passed}/{tuned.held_out_tuned.runs}; "
          f"written to {tuned.scenario_file}")
    check = runtime.variants(["cleared", str(tuned.scenario_file)], "standard", seed=HELD_OUT_SEED, runs=held_out_runs,
                             overrides=CHANGE)
    for v in check.variants:
        print(f"  new samples, {v.variant}: {v.passed}/{v.runs}, lower bound {v.lower_bound:.2%}, meets: "
              f"{v.meets_requirement}; bank settling {v.nominal['bank_settling_time_s']:.3g} s, sideslip peak "
              f"{v.nominal['sideslip_peak_deg']:.3g} deg")


if __name__ == "__main__":
    args = sys.argv[1:]
    main(int(args[0]) if args else None, int(args[1]) if len(args) > 1 else 3000,
         int(args[2]) if len(args) > 2 else 12)
