"""The recipe "my vehicle differs: does it clear, and what should I fly?", flown for real.

``python -m runtime.tools.recipe --page docs/howto/your-vehicle.md`` runs the recipe's commands
(:data:`STEPS`, in a temporary folder: their ``results/`` paths are relative) at full size and
writes the page: each command, its printed output, and what it answers, read from the files it
wrote, stamped with the machine and the date. The tests run the same commands at a few runs
(:func:`commands` with ``small=True``) and check what each answers, and that the recipe's Python
script (:data:`SCRIPT`) gives the same numbers.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import shlex
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

#: The vehicle change of the question: a rudder 30 % weaker (everything it makes: its roll and yaw
#: moments and its side force) and actuators with a 20 ms lag.
CHANGE = ("plant.rudder_scale=0.7", "actuator.tau_s=0.02")
#: The requirement and its one-sided confidence.
REQUIREMENT, CONFIDENCE = 0.9973, 0.90
#: The held-out samples' root seed (one the shipped specs and the tuning never drew).
HELD_OUT_SEED = 20270101
#: The held-out check's runs per variant (at 90 % confidence, 850 runs without a failure are the
#: fewest that can meet 99.73 %; 3000 leave room for a few failures).
HELD_OUT_RUNS = 3000


@dataclass(frozen=True)
class Step:
    """One command of the recipe: its question, its arguments (after ``python -m runtime``) and
    the arguments that make it small in the tests."""

    question: str
    args: tuple[str, ...]
    small: tuple[str, ...]


def _with_change(*args: str) -> tuple[str, ...]:
    return (*args, *(a for c in CHANGE for a in ("--set", c)))


STEPS = (
    Step("Does the paper's controller clear on your vehicle?",
         _with_change("campaign", "standard", "--out", "results/mine"), ("--runs", "20")),
    Step("Does a shipped configuration clear it?",
         _with_change("variants", "standard", "--scenario", "nominal", "--scenario", "cleared", "--scenario",
                      "governed", "--out", "results/which"), ("--runs", "20")),
    Step("Tune the best of them for your vehicle (every parameter that shapes the commands)",
         _with_change("tune", "standard", "--parameters", "shaping", "--scenario", "cleared", "--out",
                      "results/tuned"), ("--runs", "20", "--candidates", "2")),
    Step("Check the tuned configuration on samples the tuning never saw, with its tracking cost",
         _with_change("variants", "standard", "--seed", str(HELD_OUT_SEED), "--runs", str(HELD_OUT_RUNS),
                      "--scenario", "cleared", "--scenario", "results/tuned/tuned.toml", "--out", "results/check"),
         ("--runs", "20")),
)


def commands(small: bool = False) -> list[list[str]]:
    """Each step's arguments (after ``python -m runtime``); ``small``: with the tests' sizes (a
    later ``--runs`` takes the place of an earlier one)."""
    return [[*s.args, *(s.small if small else ())] for s in STEPS]


def shown(args: list[str]) -> str:
    """A command as the page shows it."""
    return "python -m runtime " + " ".join(shlex.quote(a) for a in args)


def run(folder: Path, small: bool = False) -> list[tuple[str, float]]:
    """Run every step in ``folder`` (its working directory): each one's printed output and seconds."""
    out = []
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    for args in commands(small):
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "runtime", *args], cwd=folder, capture_output=True, text=True,
                              env=env, check=False)
        if proc.returncode != 0:
            raise RuntimeError(f"{shown(args)} exited {proc.returncode}: {proc.stderr.strip()}")
        out.append((proc.stdout.rstrip(), time.perf_counter() - t0))
    return out


#: The recipe as one Python script (the same samples and seeds as the commands).
SCRIPT = Path(__file__).resolve().parents[2] / "examples" / "your_vehicle_question.py"


def run_script(folder: Path, small: bool = False) -> tuple[str, float]:
    """:data:`SCRIPT` run in ``folder/python`` (its own ``results/``): its printed output and seconds;
    ``small``: at the tests' 20 runs."""
    here = folder / "python"
    here.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, str(SCRIPT), *(["20", "20", "2"] if small else [])], cwd=here,
                          capture_output=True, text=True, env=env, check=False)
    if proc.returncode != 0:
        raise RuntimeError(f"{SCRIPT.name} exited {proc.returncode}: {proc.stderr.strip()}")
    return proc.stdout.rstrip(), time.perf_counter() - t0


def _verdict(passed: int, runs: int) -> tuple[float, bool]:
    from runtime.campaign.statistics import lower_bound

    lb = lower_bound(passed, runs, CONFIDENCE)
    return lb, lb >= REQUIREMENT


def answers(folder: Path) -> list[str]:
    """What each step answers, read from the files it wrote in ``folder``."""
    res = folder / "results"
    mine = json.loads((res / "mine" / "summary.json").read_text())["controllers"]["neso"]
    lb, ok = _verdict(mine["passed"], mine["runs"])
    out = [f"{'Yes' if ok else 'No'}: the paper's NESO controller passes {mine['passed']} of {mine['runs']} runs on "
           f"your vehicle; the one-sided {CONFIDENCE:.0%} lower bound of its success rate is {lb:.2%}, "
           f"{'at or above' if ok else 'below'} {REQUIREMENT:.2%}."]
    which = json.loads((res / "which" / "variants.json").read_text())["variants"]
    best = max(which, key=lambda v: v["passed"])
    meets = [v["variant"] for v in which if _verdict(v["passed"], v["runs"])[1]]
    out.append((f"{', '.join(meets)} meet{'s' if len(meets) == 1 else ''} the requirement." if meets else
                "None of them meets the requirement")
               + f"; the best is `{best['variant']}` ({best['passed']} of {best['runs']})"
               + (", the one tuned next." if best["variant"] == "cleared" else "; the next step tunes `cleared`."))
    tuned = json.loads((res / "tuned" / "tune.json").read_text())["held_out"]
    t, u = tuned["tuned"], tuned["in_use"]
    out.append(f"On the tuning's own held-out samples (seed {tuned['seed']}) the tuned parameters pass {t['passed']} "
               f"of {t['runs']} against {u['passed']} of {u['runs']} for `cleared` as it is; "
               "`results/tuned/tuned.toml` holds the tuned configuration, with your vehicle's changes in it.")
    check = {v["variant"]: v for v in json.loads((res / "check" / "variants.json").read_text())["variants"]}
    c = check["tuned"]
    lb, ok = _verdict(c["passed"], c["runs"])
    cost, base = c["nominal"], check["cleared"]["nominal"]
    out.append(f"{'Fly it' if ok else 'Not yet'}: on {c['runs']} new samples (seed {HELD_OUT_SEED}) the tuned "
               f"configuration passes {c['passed']}, lower bound {lb:.2%} ({'meets' if ok else 'misses'} "
               f"{REQUIREMENT:.2%} at {CONFIDENCE:.0%}). In the undispersed manoeuvre its bank settles in "
               f"{cost['bank_settling_time_s']:.3g} s against {base['bank_settling_time_s']:.3g} s for `cleared`, and "
               f"its sideslip peaks at {cost['sideslip_peak_deg']:.3g}° against {base['sideslip_peak_deg']:.3g}°.")
    return out


#: The page's title.
TITLE = "# Your vehicle differs: does it clear, and what should you fly?"


def page(outputs: list[tuple[str, float]], said: list[str], stamp: str, machine: str,
         script: tuple[str, float] | None = None) -> str:
    """The recipe page: the question, each step's command, output and answer."""
    change = ", ".join(f"`{c}`" for c in CHANGE)
    lines = [TITLE, "",
             "The question of a GNC engineer whose vehicle is not the paper's: *my rudder is 30 % weaker and my "
             "actuators have a 20 ms lag; does the paper's controller still meet 99.73 % at 90 % confidence, and "
             "which configuration should I fly?* Four commands answer it, with no file written by hand: the "
             f"change is {change} on each (`plant.rudder_scale` scales everything the rudder makes: its roll and "
             "yaw moments and its side force; `actuator.tau_s` is each actuator's time constant in seconds).", "",
             f"Measured on {stamp} on {machine}: `python -m runtime.tools.recipe --page docs/howto/your-vehicle.md` "
             "runs the commands and writes this page from their output (the tests run the same commands at 20 runs "
             "and check each answer). A vehicle file of your own instead of `--set` is `--scenario my.toml` on each "
             "command ({doc}`vehicle`).", ""]
    for i, (step, args, (text, seconds), answer) in enumerate(zip(STEPS, commands(), outputs, said), 1):
        lines += [f"## {i}. {step.question}", "", "```sh", shown(args), "```", "",
                  f"It took {seconds:.0f} s on this machine and printed:", "", "```text", text, "```", "",
                  answer, ""]
    if script is not None:
        text, seconds = script
        lines += ["## The same in Python", "", f"`examples/{SCRIPT.name}` asks the same question through the Python "
                  "API, on the same samples and seeds, so its numbers are the commands' (the tests check that they "
                  "are):", "", "```python", SCRIPT.read_text().rstrip(), "```", "",
                  f"It took {seconds:.0f} s and printed:", "", "```text", text, "```", ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the recipe and print the page, or write it with ``--page``."""
    ap = argparse.ArgumentParser(prog="python -m runtime.tools.recipe", description=__doc__.splitlines()[0])
    ap.add_argument("--page", type=Path, default=None, metavar="FILE", help="write the page there")
    opts = ap.parse_args(argv)
    from runtime.tools.machine import machine

    with tempfile.TemporaryDirectory() as tmp:
        outputs = run(Path(tmp))
        said = answers(Path(tmp))
        script = run_script(Path(tmp))
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    text = page(outputs, said, stamp, machine(), script)
    if opts.page is None:
        print(text)
    else:
        opts.page.write_text(text)
        print(f"wrote {opts.page}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
