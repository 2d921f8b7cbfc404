"""Where the cleared region ends: the largest scale k of a spec's dispersion box at which a
configuration still meets a success-rate requirement P at a confidence, on held-out samples.

**Scaling about the centre.** Every continuous dispersion is the law of ``c + k (X − c)``: the box
scaled by k about its centre c, so that k = 1 is the spec itself and k = 0 its centre.

- ``uniform``: c = (lo + hi) / 2, the half-width times k;
- ``loguniform``: the same in log space, c = √(lo · hi), lo' = c (lo / c)^k, hi' = c (hi / c)^k;
- ``normal``: c = the mean, the sd times k;
- ``truncnormal``: c = (lo + hi) / 2, the half-width times k, the mean moved with the box
  (c + k (mean − c)) and the sd times k (the affine image of the same law);
- ``fixed`` and ``choice``: unchanged at every k (no centre to scale about; a choice keeps its values).

A scaled spec is an ordinary :class:`runtime.campaign.spec.CampaignSpec` checked like a file
(:func:`runtime.campaign.spec.check`) and against its base scenario
(:func:`runtime.campaign.runner.check_spec`); a k it fails is refused naming the key. A box the
spec keeps strictly of one sign (a scale, an inertia, a rate limit, the plant's ``*_scale`` keys)
keeps that sign: the scenario's own checks accept a non-positive plant scale, which is no plant. A
box that reaches zero already (a lag from 0 s, the disturbance factor from 0) is left to the
scenario's checks: a negative lag is refused there; a disturbance factor below 0 is the moment
reversed, a disturbance of the other sign, and flies. The search's upper limit is the largest valid
k below ``k_max`` (:func:`largest_valid_k`), reported with the refusal that bounds it.

**The lines searched.** ``box``: every continuous dispersion scaled by k together; and per
continuous key alone (one at a time): that key scaled by k, every other continuous dispersion held
at its centre (a ``fixed`` at its value, a ``choice`` dispersed as the spec gives it). One at a time
about the centre separates each quantity's own reach from its interactions; the ``box`` line holds
them all.

**The verdict at a k** is a sequential campaign's (``campaign --until-bound``,
:func:`runtime.campaign.statistics.sequential_verdict`): the runs of the scaled spec in their
order, judged after every ``batch_size`` runs, "met" once the one-sided Clopper-Pearson lower
bound at the confidence reaches P, "cannot be met" once the upper bound falls below it, and
"unknown" when neither holds at the run cap (``runs``; default :func:`default_runs`, enough for a
pass with one failure). The verdict is that of the first batch boundary that decides, whatever the
workers; runs flown past it are not counted. A run that raised is counted apart (in no rate).

**Held-out samples.** The samples come from another root seed than the spec's (default
:func:`held_out_seed`, derived from it), the same at every k and on every line (common random
numbers: the k differ by their box alone, and a k sees the same samples whichever order the search
visits it).

**The search** per line: k = 1 first; while met, k doubles up to the upper limit (met there: the
boundary is at least the limit, "capped"); while not met, k halves down to the tolerance
(not met there: "below the tolerance"); then bisection between the largest k met and the smallest
not met until they are within the tolerance. An "unknown" counts as not met (never as a pass).
Monotonicity is not assumed: every k flown is kept with its counts, bounds and verdict, and a line
where a k not met lies below a k met is flagged ``monotone: false``.

The search writes ``region.json`` (strict JSON, every k of every line; written again, whole, after
every k, so that a rerun into the same folder with the same settings flies only the k not yet
flown), ``region.md`` and the figure ``region.png``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from runtime import atomic_files, strict_json
from runtime.campaign import runner
from runtime.campaign import spec as cs
from runtime.campaign.sampling import samples
from runtime.campaign.spec import CampaignSpec, Dispersion
from runtime.campaign.statistics import (
    CONFIDENCE,
    REQUIREMENT,
    clopper_pearson,
    lower_bound,
    runs_needed,
    sequential_verdict,
    upper_bound,
)
from runtime.errors import InputError

#: The line of every continuous dispersion scaled together.
BOX = "box"
#: The search's default tolerance on k [-] and its default upper limit [-].
TOLERANCE = 0.02
K_MAX = 4.0
#: The verdicts of a k: the two of a sequential campaign and the one of a run cap reached undecided.
MET, NOT_MET, UNKNOWN = "met", "cannot be met", "unknown"
#: The dispersions that have a centre to scale about.
SCALED = ("uniform", "loguniform", "normal", "truncnormal")
#: The spawn key of the held-out seed (:func:`held_out_seed`): "region" in ASCII.
_SEED_KEY = 0x726567696F6E
#: The runs a worker's task flies at least (the spec's ``batch_size`` when larger): the samples and the
#: verdict do not depend on it (the verdict is judged every :attr:`CampaignSpec.batch_size` runs of the
#: spec as given), only the tasks' overhead does.
FLY_BATCH = 100
#: The file names in the output folder.
JSON, MARKDOWN, FIGURE = "region.json", "region.md", "region.png"


def held_out_seed(spec_seed: int) -> int:
    """The default root seed of the search's samples, in [0, 2^63): from
    ``numpy.random.SeedSequence(spec_seed, spawn_key=(…,))``, so that its samples are none of the
    spec's own campaign (nor of ``tune``'s held-out root seed + 1)."""
    state = np.random.SeedSequence(spec_seed, spawn_key=(_SEED_KEY,)).generate_state(1, dtype=np.uint64)
    return int(state[0] >> np.uint64(1))


def default_runs(p: float, confidence: float) -> int:
    """The run cap per k by default: twice the failure-free runs that show p at ``confidence``
    (:func:`runtime.campaign.statistics.runs_needed`: 852 for 99.73 % at 90 %), enough for the
    requirement to be met with one failure (1,440 runs there)."""
    return 2 * runs_needed(p, confidence)


def centre(d: Dispersion) -> float | None:
    """The centre the dispersion is scaled about (None for ``fixed`` and ``choice``)."""
    a = d.args
    if d.dist in ("uniform", "truncnormal"):
        return 0.5 * (float(a["lo"]) + float(a["hi"]))
    if d.dist == "loguniform":
        return math.sqrt(float(a["lo"]) * float(a["hi"]))
    if d.dist == "normal":
        return float(a["mean"])
    return None


def scaled(d: Dispersion, k: float) -> Dispersion:
    """``d`` scaled by ``k`` (> 0) about its centre (the module's rules); ``fixed`` and ``choice`` as they are."""
    a, c = d.args, centre(d)
    if c is None:
        return d
    if d.dist == "uniform":
        h = 0.5 * (float(a["hi"]) - float(a["lo"]))
        args: dict[str, Any] = {"lo": c - k * h, "hi": c + k * h}
    elif d.dist == "loguniform":
        lc, h = math.log(c), 0.5 * (math.log(float(a["hi"])) - math.log(float(a["lo"])))
        args = {"lo": math.exp(lc - k * h), "hi": math.exp(lc + k * h)}
    elif d.dist == "normal":
        args = {"mean": c, "sd": k * float(a["sd"])}
    else:  # truncnormal: the affine image of the law
        args = {"mean": c + k * (float(a["mean"]) - c), "sd": k * float(a["sd"]),
                "lo": c - k * (c - float(a["lo"])), "hi": c + k * (float(a["hi"]) - c)}
    return Dispersion(d.key, d.op, d.dist, args)


def held(d: Dispersion) -> Dispersion:
    """``d`` held at its centre (``fixed``); ``fixed`` and ``choice`` as they are."""
    c = centre(d)
    return d if c is None else Dispersion(d.key, d.op, "fixed", {"value": c})


def lines(spec: CampaignSpec) -> list[str]:
    """The lines a search of ``spec`` follows: :data:`BOX`, then each continuous dispersion's key."""
    return [BOX, *(d.key for d in spec.dispersions if d.dist in SCALED)]


def _one_sign(lo: float, hi: float) -> int:
    return 1 if lo > 0 else -1 if hi < 0 else 0


def _sign_refusal(d: Dispersion, s: Dispersion, k: float) -> str | None:
    """Why ``s`` (``d`` scaled by k) is no box of the quantity: ``d``'s box strictly of one sign and
    ``s``'s reaching zero or beyond; None when it keeps the sign."""
    sign = _one_sign(*d.bounds())
    if sign == 0 or _one_sign(*s.bounds()) == sign:
        return None
    lo, hi = s.bounds()
    return (f"k = {k:g} makes dispersion key '{d.key}' reach {lo if sign > 0 else hi:g} (its box at k = 1, "
            f"[{d.bounds()[0]:g}, {d.bounds()[1]:g}], keeps it {'positive' if sign > 0 else 'negative'}: a scale, "
            "an inertia or a rate limit cannot reach zero or change sign)")


def scaled_spec(spec: CampaignSpec, k: float, line: str = BOX, flag: str = "k") -> CampaignSpec:
    """``spec`` with its box scaled by ``k`` along ``line`` (:data:`BOX`, or one continuous
    dispersion's key: that one scaled, every other continuous one at its centre), checked as a spec
    file and against its base scenario; InputError naming the key and the condition when ``k``
    makes an invalid box (``flag``: how the message names k)."""
    if isinstance(k, bool) or not isinstance(k, (int, float)) or not math.isfinite(k) or not k > 0:
        raise InputError(f"{flag} must be a finite number > 0 (the box's scale about its centre), got {k!r}")
    if line != BOX and line not in lines(spec)[1:]:
        raise InputError(f"line must be {BOX!r} or one of the spec's continuous dispersions {lines(spec)[1:]}, "
                         f"got {line!r}")
    out = []
    for d in spec.dispersions:
        s = scaled(d, float(k)) if line in (BOX, d.key) else held(d)
        if s is not d and s.dist != "fixed":
            why = _sign_refusal(d, s, float(k))
            if why is not None:
                raise InputError(f"{spec.source}: {why}")
        out.append(s)
    new = dataclasses.replace(spec, dispersions=out, pinned="",
                              description=f"{spec.description} (box × {float(k):g} about its centre, line {line})")
    try:
        checked = cs.check(new)
        runner.check_spec(checked)
    except InputError as exc:
        raise InputError(f"{flag} = {float(k):g} on line {line!r} makes an invalid spec: {exc}") from None
    return dataclasses.replace(checked, source=spec.source, text=spec.text)


def largest_valid_k(spec: CampaignSpec, line: str, k_max: float, tolerance: float) -> tuple[float, str | None]:
    """The search's upper limit on ``line``: ``k_max`` when the box is valid there, else the largest
    valid k found by bisection between 1 (the spec) and ``k_max`` to a quarter of ``tolerance``,
    with the refusal of the smallest invalid k found (naming the key)."""
    try:
        scaled_spec(spec, k_max, line)
        return k_max, None
    except InputError as exc:
        reason = str(exc)
    lo, hi = 1.0, k_max
    while hi - lo > 0.25 * tolerance:
        mid = 0.5 * (lo + hi)
        try:
            scaled_spec(spec, mid, line)
            lo = mid
        except InputError as exc:
            hi, reason = mid, str(exc)
    return lo, reason


@dataclasses.dataclass
class Point:
    """One k flown: the runs counted (up to the verdict's batch), their passes, the runs that raised,
    the rate, the two-sided Clopper-Pearson interval and the one-sided bounds at the confidence,
    the verdict (:data:`MET`, :data:`NOT_MET`, :data:`UNKNOWN`), the box flown and the failed runs
    by criterion (a run may fail several)."""

    k: float
    runs: int
    passed: int
    raised: int
    rate: float | None
    clopper_pearson: tuple[float, float]
    lower_bound: float
    upper_bound: float
    verdict: str
    box: list[dict[str, Any]]
    failures_by_criterion: dict[str, int] = dataclasses.field(default_factory=dict)

    def document(self) -> dict[str, Any]:
        return {**dataclasses.asdict(self), "clopper_pearson": list(self.clopper_pearson)}


def decide(outcomes: Sequence[bool | None], batch: int, p: float, confidence: float, start: int = 0
           ) -> tuple[str | None, int]:
    """The sequential verdict on ``outcomes`` (each run's pass, None for a run that raised) at the
    first boundary of ``batch`` runs from ``start`` that decides, and the runs up to it; (None,
    runs so far) when none does. A boundary is every multiple of ``batch``, and the last run."""
    n = len(outcomes)
    ends = list(range(batch * (start // batch + 1), n + 1, batch))
    if n and (not ends or ends[-1] != n):
        ends.append(n)
    passed = np.cumsum([o is True for o in outcomes]) if n else np.zeros(0)
    counted = np.cumsum([o is not None for o in outcomes]) if n else np.zeros(0)
    for e in ends:
        if e <= start:
            continue
        v = sequential_verdict(int(passed[e - 1]), int(counted[e - 1]), p, confidence)
        if v is not None:
            return v, e
    return None, n


def point(k: float, outcomes: Sequence[bool | None], verdict: str | None, confidence: float,
          box: list[dict[str, Any]], failed: Sequence[Sequence[str]] = ()) -> Point:
    """The :class:`Point` of ``outcomes`` at ``k`` (``verdict`` None: :data:`UNKNOWN`); ``failed``:
    per run the criteria it failed."""
    ok = sum(o is True for o in outcomes)
    raised = sum(o is None for o in outcomes)
    n = len(outcomes) - raised
    cp = clopper_pearson(ok, n, confidence) if n else (0.0, 1.0)
    return Point(float(k), n, ok, raised, ok / n if n else None, cp,
                 lower_bound(ok, n, confidence) if n else 0.0, upper_bound(ok, n, confidence) if n else 1.0,
                 verdict or UNKNOWN, box, {c: n for c, n in _count(failed).items() if n})


def _count(failed: Sequence[Sequence[str]]) -> dict[str, int]:
    out: dict[str, int] = {}
    for names in failed:
        for c in names:
            out[c] = out.get(c, 0) + 1
    return dict(sorted(out.items()))


def _box(s: CampaignSpec, line: str) -> list[dict[str, Any]]:
    """The dispersions of line ``line`` as flown at a k (all of them on :data:`BOX`)."""
    return [{"key": d.key, "dist": d.dist, **d.args} for d in s.dispersions if line in (BOX, d.key)]


#: Flies a scaled spec's runs ``first`` to ``first + n − 1``: per run its outcome (pass, or None:
#: raised) and the criteria it failed.
Flyer = Callable[[CampaignSpec, np.ndarray, int], list[tuple[bool | None, tuple[str, ...]]]]


def fly_point(s: CampaignSpec, k: float, line: str, fly: Flyer, p: float, confidence: float, look: int) -> Point:
    """The verdict at ``k``: the scaled spec ``s``'s runs in order, in rounds (two looks first,
    doubling up to twenty), until a look (every ``look`` runs, and the last run) decides or
    ``s.runs`` (the cap) are flown."""
    values = samples(s)
    outcomes: list[bool | None] = []
    failed: list[tuple[str, ...]] = []
    size, checked = 2 * look, 0
    verdict: str | None = None
    while len(outcomes) < s.runs:
        first = len(outcomes)
        for ok, names in fly(s, values[first:first + size], first):
            outcomes.append(ok)
            failed.append(names)
        verdict, upto = decide(outcomes, look, p, confidence, checked)
        if verdict is not None:
            outcomes, failed = outcomes[:upto], failed[:upto]
            break
        checked = len(outcomes) - len(outcomes) % look
        size = min(2 * size, 20 * look)
    return point(k, outcomes, verdict, confidence, _box(s, line), failed)


def summarise(points: list[Point], cap: float, tolerance: float) -> dict[str, Any]:
    """A line's boundary from its points: ``k_met`` the largest k met (None: none), ``k_not_met``
    the smallest k above it not met and that k's verdict; ``capped`` (met at the upper limit),
    ``below_tolerance`` (not met down to the tolerance), ``monotone`` (no k not met below
    ``k_met``; those that are, in ``not_met_below_k_met``)."""
    by_k = sorted(points, key=lambda q: q.k)
    met = [q.k for q in by_k if q.verdict == MET]
    not_met = [q for q in by_k if q.verdict != MET]
    k_met = max(met) if met else None
    above = [q for q in not_met if k_met is None or q.k > k_met]
    first = above[0] if above else None
    below = [q for q in not_met if k_met is not None and q.k < k_met]
    return {"k_met": k_met, "k_not_met": first.k if first else None,
            "verdict_at_k_not_met": first.verdict if first else None,
            "capped": k_met is not None and k_met >= cap,
            "below_tolerance": k_met is None and bool(by_k) and by_k[0].k <= tolerance,
            "monotone": not below, "not_met_below_k_met": [q.k for q in below]}


def search_line(flown: Callable[[float], Point], cap: float, tolerance: float) -> None:
    """Bracket then bisect on k (the module's search) with ``flown(k)`` giving the point at k."""
    k = min(1.0, cap)
    lo: float | None = None
    hi: float | None = None
    while True:  # bracket
        if flown(k).verdict == MET:
            lo = k
            if k >= cap or (hi is not None):
                break
            k = min(2.0 * k, cap)
        else:
            hi = k
            if lo is not None or k <= tolerance:
                break
            k = max(0.5 * k, tolerance)
    if lo is None or hi is None:
        return
    while hi - lo > tolerance:  # bisection
        mid = 0.5 * (lo + hi)
        if flown(mid).verdict == MET:
            lo = mid
        else:
            hi = mid


def _key(k: float) -> str:
    return repr(float(k))


def _identity(base: CampaignSpec, look: int, controller: str, p: float, confidence: float, tolerance: float,
              k_max: float) -> dict[str, Any]:
    from runtime.backend.binding import read_manifest

    # the code that flies as well as the question: a search resumed after `make generate` changed the
    # model would mix verdicts of two models
    return {"spec_digest": base.digest, "model_sha256": read_manifest()["model_sha256"], "seed": base.seed,
            "runs_per_k": base.runs, "controller": controller, "look": look,
            "requirement": p, "confidence": confidence, "tolerance": tolerance, "k_max": k_max}


def check_settings(tolerance: object, k_max: object, names: dict[str, str]) -> tuple[float, float]:
    """The tolerance (0 < tolerance <= 0.5) and the upper limit (1 <= k_max <= 100), refused by name."""
    for name, v in ((names["tolerance"], tolerance), (names["k_max"], k_max)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(f"{name} must be a finite number, got {v!r}")
    assert isinstance(tolerance, (int, float)) and isinstance(k_max, (int, float))
    if not 0 < tolerance <= 0.5:
        raise InputError(f"{names['tolerance']} must satisfy 0 < {names['tolerance']} <= 0.5 (on k), got {tolerance!r}")
    if not 1 <= k_max <= 100:
        raise InputError(f"{names['k_max']} must satisfy 1 <= {names['k_max']} <= 100 (k = 1 is the spec's box), "
                         f"got {k_max!r}")
    return float(tolerance), float(k_max)


def held_out(spec: CampaignSpec, seed: int | None, runs: int | None, controller: str, p: float, confidence: float,
             names: dict[str, str]) -> CampaignSpec:
    """The spec the search scales: ``controller`` alone, the root ``seed`` (default
    :func:`held_out_seed`; refused when it is the spec's own: the samples are held out) and ``runs``
    per k (default :func:`default_runs`)."""
    if controller not in spec.controllers:
        raise InputError(f"{names['controller']} must be one of the spec's controllers {list(spec.controllers)}, "
                         f"got {controller!r}")
    seed = held_out_seed(spec.seed) if seed is None else seed
    if seed == spec.seed:
        raise InputError(f"{names['seed']} must differ from the spec's own root seed {spec.seed} (the search flies "
                         "held-out samples), got the same")
    out = cs.with_seed(spec, seed, names["seed"])
    out = cs.with_runs(out, default_runs(p, confidence) if runs is None else runs, names["runs"])
    if out.runs < runs_needed(p, confidence):  # even all passing, the bound stays below p: never "met"
        raise InputError(f"{names['runs']} must be at least {runs_needed(p, confidence)}, the runs without a "
                         f"failure that show {p:g} at {confidence:g} confidence, got {out.runs}: below it no k "
                         "can be met")
    return dataclasses.replace(out, controllers=(controller,), batch_size=max(out.batch_size, FLY_BATCH))


def region(spec: CampaignSpec, out: Path, controller: str = "neso", seed: int | None = None, runs: int | None = None,
           requirement: float = REQUIREMENT, confidence: float = CONFIDENCE, tolerance: float = TOLERANCE,
           k_max: float = K_MAX, workers: int | None = None, scheduler: str | None = None,
           names: dict[str, str] | None = None, progress: Callable[[str], None] | None = None,
           only: Sequence[str] | None = None) -> dict[str, Any]:
    """The search on every line of ``spec`` (or the lines ``only``), written into ``out``; returns
    ``region.json``'s document. ``names``: how messages name the settings (the command line's flags
    by default)."""
    from runtime.campaign.engine import Evaluator, folder_lock

    names = names or {"controller": "--controller", "seed": "--seed", "runs": "--runs", "tolerance": "--tolerance",
                      "k_max": "--k-max"}
    tolerance, k_max = check_settings(tolerance, k_max, names)
    base = held_out(spec, seed, runs, controller, requirement, confidence, names)
    todo = lines(base) if only is None else list(only)
    ident = _identity(base, spec.batch_size, controller, requirement, confidence, tolerance, k_max)
    path = out / JSON
    out.mkdir(parents=True, exist_ok=True)
    with folder_lock(out, "clearance-region"):
        old = _read(path)
        if old is not None and old.get("identity") != ident:
            diff = sorted(k for k in ident if (old.get("identity") or {}).get(k) != ident[k])
            raise InputError(f"--out {out} holds a clearance-region search of other settings ({', '.join(diff)} "
                             "differ): give another folder, or the same settings to resume it")
        known = {(q["line"], _key(q["k"])): q for q in (old or {}).get("points", [])}
        caps = {ln: largest_valid_k(base, ln, k_max, tolerance) for ln in todo}
        doc: dict[str, Any] = {"spec": spec.name, "spec_source": spec.source, "scenario": spec.scenario,
                               "set": dict(spec.overrides), "spec_seed": spec.seed, "seed": base.seed,
                               "seed_derived": seed is None, "controller": controller,
                               "requirement": {"p": requirement, "confidence": confidence},
                               "runs_per_k": base.runs, "batch": spec.batch_size, "tolerance": tolerance,
                               "k_max": k_max, "identity": ident, "complete": False,
                               "points": list(known.values()), "lines": []}
        with Evaluator(base, workers, scheduler) as ev:
            def fly(s: CampaignSpec, values: np.ndarray, first: int) -> list[tuple[bool | None, tuple[str, ...]]]:
                rows = ev.rows(values, controller, first, spec=s)
                return [(None, ()) if runner.raised(r.get("status")) else
                        (bool(r["passed"]), tuple(c for c in s.criteria if r.get(f"pass_{c}") is False))
                        for r in rows]

            for ln in todo:
                cap, reason = caps[ln]
                pts: dict[str, Point] = {}

                def flown(k: float, ln: str = ln, pts: dict[str, Point] = pts) -> Point:
                    key = (ln, _key(k))
                    if key in known:
                        q = known[key]
                        pts[key[1]] = Point(**{**{f: q[f] for f in Point.__dataclass_fields__ if f in q},
                                               "clopper_pearson": tuple(q["clopper_pearson"])})
                        return pts[key[1]]
                    pt = fly_point(scaled_spec(base, k, ln), k, ln, fly, requirement, confidence, spec.batch_size)
                    pts[key[1]] = pt
                    known[key] = {"line": ln, **pt.document()}
                    doc["points"] = list(known.values())
                    strict_json.write(path, doc)  # after every k: a rerun resumes from here
                    if progress is not None:
                        progress(f"{ln}: k = {k:.4g} {pt.verdict} ({pt.passed}/{pt.runs})")
                    return pt

                search_line(flown, cap, tolerance)
                ordered = sorted(pts.values(), key=lambda q: q.k)
                doc["lines"].append({"line": ln, "k_cap": cap, "cap_reason": reason,
                                     **summarise(ordered, cap, tolerance),
                                     "points": [q.document() for q in ordered]})
        doc["complete"] = True
        doc["non_monotone_lines"] = [r["line"] for r in doc["lines"] if not r["monotone"]]
        strict_json.write(path, doc)
        atomic_files.write_text(out / MARKDOWN, markdown(doc))
        from runtime.plots import figure_files

        fig = figure(doc)
        figure_files.save(fig, out / FIGURE, 100)
    return doc


def _read(path: Path) -> dict[str, Any] | None:
    import json

    if not path.exists():
        return None
    try:
        d = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return d if isinstance(d, dict) else None


def _k(v: float | None) -> str:
    return "n/a" if v is None else f"{v:.3f}"


def _tol(t: Any) -> str:
    return t if isinstance(t, str) else f"{t:g}"


def boundary_text(r: dict[str, Any]) -> str:
    """A line's boundary in words: "1.234 – 1.250", "≥ 3.320 (capped)", "< 0.020"."""
    if r["k_met"] is None:
        return f"< {_k(r['k_not_met'])}" + (" (not met at the tolerance)" if r["below_tolerance"] else "")
    if r["capped"]:
        return f"≥ {_k(r['k_met'])} (the upper limit)"
    return f"{_k(r['k_met'])} – {_k(r['k_not_met'])}"


def cap_text(reason: str) -> str:
    """A line's upper-limit refusal, short: "k = 3.344: `plant.static_scale_x` reaches -0.003 (kept
    positive)", or the refusal without the files' paths."""
    import re

    m = re.search(r"k = (\S+) makes dispersion key '([^']+)' reach (\S+) .*keeps it (positive|negative)", reason)
    if m:
        return f"k = {float(m[1]):.4g}: `{m[2]}` reaches {float(m[3]):.3g} (its box is kept {m[4]})"
    m = re.search(r"k = (\S+) on line .*invalid scenario at a point of their box \(.*\): (.*)$", reason)
    if m:  # the point's every value is in region.json; the table keeps the condition broken
        return f"k = {float(m[1]):.4g}: {m[2]}"
    return re.sub(r"\S+\.toml(?: \(run document\))?: ", "", reason)


def markdown(doc: dict[str, Any]) -> str:
    """The search as a table, a row per line: the boundary, the verdict above it, the upper limit and
    what bounds it, the k flown, the runs and whether the verdicts were monotone in k."""
    req = doc["requirement"]
    changed = "" if not doc.get("set") else " Base scenario changed by " + ", ".join(
        f"`{k} = {v!r}`" for k, v in doc["set"].items()) + "."
    lines_ = [f"Spec `{doc['spec']}` on `{Path(str(doc['scenario'])).stem}`, controller {doc['controller']}; "
              f"requirement {req['p'] * 100:g} % at one-sided {req['confidence'] * 100:g} %; held-out root seed "
              f"{doc['seed']}{' (derived from the spec' + chr(39) + 's)' if doc.get('seed_derived') else ''}, the same "
              f"samples at every k; at most {doc['runs_per_k']} runs per k, judged every {doc['batch']}; tolerance "
              f"{_tol(doc['tolerance'])} on k, upper limit {doc['k_max']:g}.{changed}", "",
              "| line | largest k met – smallest not met | verdict there (passed/runs; failed runs by criterion) "
              "| upper limit | k flown | runs | monotone |",
              "|---|---|---|---|---|---|---|"]
    for r in doc["lines"]:
        pts = r["points"]
        at = next((q for q in pts if q["k"] == r["k_not_met"]), None)
        there = "n/a" if at is None else f"{at['verdict']} ({at['passed']}/{at['runs']}" + "".join(
            f"; {c} {n}" for c, n in at.get("failures_by_criterion", {}).items()) + ")"
        cap = f"{r['k_cap']:.3f}" + ("" if r["cap_reason"] is None else " (bounded)")
        below = ", ".join(_k(k) for k in r["not_met_below_k_met"])
        monotone = "yes" if r["monotone"] else f"**no**: not met at {below}"
        lines_.append(f"| `{r['line']}` | {boundary_text(r)} | {there} | {cap} | {len(pts)} | "
                      f"{sum(q['runs'] + q['raised'] for q in pts)} | {monotone} |")
    bounded = [(r["line"], r["cap_reason"]) for r in doc["lines"] if r["cap_reason"]]
    if bounded:
        lines_ += ["", "Upper limits below the search's own, and why (the smallest invalid k found):", ""]
        lines_ += [f"- `{ln}`: {cap_text(why)}" for ln, why in bounded]
    return "\n".join(lines_) + "\n"


def figure(doc: dict[str, Any]) -> Any:
    """Two panels against k: the ``box`` line's pass rate and one-sided lower bound with the
    requirement; each key's lower bound (the keys whose line found a k not met; the others met up to
    their upper limit)."""
    from runtime.plots import result_figures as rf

    fig, (a, b) = rf.axes_for(None, 2, (13, 4.8))
    p = doc["requirement"]["p"]
    conf = doc["requirement"]["confidence"] * 100
    for r in doc["lines"]:
        ks = [q["k"] for q in r["points"]]
        if r["line"] == BOX:
            a.plot(ks, [100 * (q["rate"] if q["rate"] is not None else math.nan) for q in r["points"]], "o-",
                   label="pass rate")
            a.plot(ks, [100 * q["lower_bound"] for q in r["points"]], "s--", label=f"lower bound ({conf:g} %)")
        elif r["k_not_met"] is not None:
            b.plot(ks, [100 * q["lower_bound"] for q in r["points"]], ".-", label=r["line"])
    box = next((r for r in doc["lines"] if r["line"] == BOX), None)
    if box is not None and box["k_met"] is not None and box["k_not_met"] is not None:
        a.axvspan(box["k_met"], box["k_not_met"], color="tab:green", alpha=0.25,
                  label=f"boundary: {box['k_met']:.3f} – {box['k_not_met']:.3f}")
    for ax in (a, b):
        ax.axhline(100 * p, color="k", lw=0.8, ls=":", label=f"requirement {100 * p:g} %")
        ax.set_xlabel("box scale k about its centre [-]")
        ax.grid(True, alpha=0.3)
    a.set_ylabel("success rate [%]")
    a.set_title(f"{doc['spec']} on {Path(str(doc['scenario'])).stem}: the whole box", fontsize=10)
    b.set_ylabel(f"one-sided lower bound ({conf:g} %) [%]")
    b.set_title("each key alone (others at their centre; keys met up to their limit not drawn)", fontsize=9)
    a.legend(fontsize=8)
    b.legend(fontsize=6, ncol=2)
    return fig
