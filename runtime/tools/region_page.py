"""The results page's section on where the cleared region ends (``python -m runtime.tools.results
--section clearance-region``): the paper's configuration and ``cleared`` on ``standard`` and
``realism``, the whole box and each key alone, with their figures in ``docs/images/``.

The searches are written into ``results/clearance-region/<configuration>-<spec>/`` (``box/`` and
``keys/``), so that the section run again resumes them: it flies only what is not yet there."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from runtime.campaign.statistics import runs_needed

#: The four cases: (configuration, spec).
CASES = (("nominal", "standard"), ("cleared", "standard"), ("nominal", "realism"), ("cleared", "realism"))
#: The searches' settings on the page: the box to the default tolerance, each key to a coarser one
#: (the keys are many: 16 lines of `standard`, 31 of `realism`), two local workers.
BOX_TOLERANCE = 0.02
KEY_TOLERANCE = 0.05
WORKERS = 2
FOLDER = Path("results/clearance-region")
IMAGES = Path("docs/images")


def _merged(box: dict[str, Any], keys: dict[str, Any]) -> dict[str, Any]:
    """One document of the box's search and the keys' (their lines together), for the figure."""
    return {**box, "lines": [*box["lines"], *keys["lines"]],
            "tolerance": f"{box['tolerance']:g} on the box, {keys['tolerance']:g} per key"}


def section(quick: bool = False) -> list[str]:
    """The section's lines; ``quick``: `cleared` on `standard`, the box line only, on the fewest runs
    per k that can meet the requirement (852), bisected to 0.25,
    searched and drawn in a temporary folder (a check, not the page: nothing in ``results/`` or
    ``docs/images/`` is touched)."""
    import tempfile

    if quick:
        with tempfile.TemporaryDirectory() as tmp:
            return _section(True, Path(tmp) / "searches", Path(tmp) / "images")
    return _section(False, FOLDER, IMAGES)


def _section(quick: bool, folder: Path, images: Path) -> list[str]:
    import runtime
    from runtime.campaign import runner
    from runtime.clearance import region as rg
    from runtime.plots import figure_files

    head = ["## Where the cleared region ends (`python -m runtime clearance-region`)", "",
            "Each spec's dispersion box scaled about its centre by k (k = 1: the spec; a uniform's half-width, a "
            "normal's sd, a log-uniform's half-width in log space times k; `fixed` dispersions unchanged), the "
            "largest k at which the configuration still meets 99.73 % at one-sided 90 % on held-out samples (the "
            "root seed derived from the spec's, the same samples at every k). The verdict at a k is "
            "`campaign --until-bound`'s, judged every 20 runs, at most "
            f"{rg.default_runs(0.9973, 0.9)} runs per k (undecided there: unknown, counted as not met); bracketing "
            f"from k = 1, then bisection to {BOX_TOLERANCE} on the whole box and {KEY_TOLERANCE} per key. "
            "\"Each key alone\": that key scaled by k, every other dispersion at its centre (one at a time), so that "
            "a key's line is its own reach without the others' spread. A box the spec keeps strictly positive (the "
            "plant's scales, the inertia, a rate limit) stays positive, which bounds the search's upper limit (k "
            "< 3.33 for a ±30 % scale); an actuator lag from 0 s cannot widen beyond k = 1 (a negative lag is "
            "refused), and the disturbance factor U(0, 2) widens to negative factors, the moment reversed. A "
            "single failure in the first 20 runs already puts the one-sided upper bound below 99.73 % (0.9^(1/20) = "
            "99.47 %), so \"cannot be met\" at 19/20 is a verdict, not noise; the looks after every 20 runs "
            "hold each verdict at somewhat less than the nominal 90 %, as for `--until-bound`.", ""]
    lines = list(head)
    images.mkdir(parents=True, exist_ok=True)
    cases = [c for c in CASES if not quick or c == ("cleared", "standard")]
    # quick: the fewest runs that can meet the requirement, and a coarse bisection
    runs = runs_needed(0.9973, 0.9) if quick else None
    boxes = {(scenario, spec): runtime.clearance_region(  # every box first: the headline before the keys
        spec, out=folder / f"{scenario}-{spec}" / "box", scenario=scenario, keys=["box"], runs=runs,
        tolerance=0.25 if quick else BOX_TOLERANCE, workers=WORKERS).raw for scenario, spec in cases}
    for scenario, spec in cases:
        where = folder / f"{scenario}-{spec}"
        box = boxes[(scenario, spec)]
        keys = None if quick else runtime.clearance_region(
            spec, out=where / "keys", scenario=scenario, keys=rg.lines(runner.load(spec))[1:],
            tolerance=KEY_TOLERANCE, workers=WORKERS).raw
        doc = box if keys is None else _merged(box, keys)
        name = f"clearance_region_{scenario}_{spec}.png"
        fig = rg.figure(doc)
        figure_files.save(fig, images / name, 90)
        b = box["lines"][0]
        runs_flown = sum(q["runs"] + q["raised"] for r in doc["lines"] for q in r["points"])
        lines += [f"### `{scenario}` on `{spec}`", "",
                  f"The whole box: {rg.boundary_text(b)}. {runs_flown} runs in all; the box's k flown: "
                  + ", ".join(f"{q['k']:.3f} {q['verdict']} ({q['passed']}/{q['runs']})" for q in b["points"])
                  + ".", "", f"![{scenario} on {spec}: pass rate and lower bound against k](images/{name})", "",
                  rg.markdown(doc)]
        if b["k_met"] is None:
            low = b["points"][0]
            fixed = [d.key for d in runner.load(spec).dispersions if d.dist in ("fixed", "choice")]
            lines += [f"Not met at any k flown: at the smallest, k = {low['k']:.3f} (the box nearly at its centre), "
                      f"{low['passed']}/{low['runs']} passed, failed runs by criterion: "
                      + (", ".join(f"{c} {n}" for c, n in low["failures_by_criterion"].items()) or "none")
                      + ". What k does not scale stays: the box's centre and the spec's `fixed` dispersions ("
                      + (", ".join(f"`{x}`" for x in fixed) or "none") + ").", ""]
        nm = [r["line"] for r in doc["lines"] if not r["monotone"]]
        if nm:
            lines += [f"Not monotone in k (a k not met below a k met): {', '.join(f'`{x}`' for x in nm)}.", ""]
    return lines
