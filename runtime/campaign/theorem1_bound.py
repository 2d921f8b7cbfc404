"""A campaign's Theorem 1 certificate of the observer that flew, and each run judged against it.

The certificate (:func:`certificate`, opt-in: ``campaign --theorem1-bound``, ``run_campaign(...,
theorem1_bound=True)``): per controller of the spec and NESO group, the certified bound of the
*sampled* observer (:func:`runtime.stability.bounds.noisy_sampled_bound`: the generated one-period
error map of eq. (12), its period T and RK4 sub-steps) at the group's flown (β1, β2, a, δ), at the
design rate bound dv for which the flown exponent a is optimal (eq. 28,
:func:`runtime.stability.in_flight.design_dv`), and with the measurement error bound n̄ of the
campaign's sensors (:func:`runtime.campaign.spec.sensor_error`: 3σ + |bias|, 0 for perfect
sensors). It costs seconds to minutes per group, so it is computed once on the client, never on a
worker, and kept in the campaign folder as ``theorem1_bound.json`` (strict JSON, written whole or not
at all after each group), each group's entry keyed by everything it depends on (:func:`inputs`: the
observer parameters, dv, T, sub-steps, n̄, and the source of the prover): a resumed campaign reuses
it, a changed spec, controller or prover computes the changed entries again, and so does a damaged or
hand-edited entry (:func:`_consistent`): a cached bound is never judged against unless it is one the
prover wrote for those inputs.

The judgement (:func:`judge`, post hoc from the table's existing columns, no new column): a run of a
group *meets the hypotheses* when it flew the certified observer (its ``design_dv_<d>`` is the
certificate's, and where the spec disperses the group's observer parameters, its (β1, β2, a, δ) are:
:func:`flew_certified`) and every channel's ``ddot_peak_<d>_<axis>``
is at most dv; it is *inside* when every channel's ``obs_error_peak_<d>_<axis>`` (the telemetry's
measured |z1 − y| after the observers' convergence) is at most the certificate's measured bound
X1 + n̄. A certificate whose verdict is not "holds" gives no bound: its counts and shares are null,
with the verdict and its detail said.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from runtime import strict_json
from runtime.campaign import runner
from runtime.campaign import spec as cs
from runtime.campaign.spec import CampaignSpec
from runtime.errors import InputError, OutputWriteError
from runtime.stability import in_flight

#: The certificate's file in a campaign folder.
FILE = "theorem1_bound.json"
#: The layout of :data:`FILE` (a file of another layout is computed again).
VERSION = 1
#: The modules whose source the certificate is a function of (its prover), hashed into each key.
PROVER_MODULES = ("runtime.stability.bounds", "runtime.stability.invariant", "runtime.stability.interval_graph",
                  "runtime.stability.interval", "runtime.stability.design", "model.interface", "model.invariant",
                  "model.neso", "model.integrators", "model.theorem1")
#: The runs outside the bound though they met the hypotheses that a summary lists, at most.
MAX_LISTED = 10
#: The certificate function (:func:`runtime.stability.bounds.noisy_sampled_bound`'s signature).
Certify = Callable[..., dict[str, Any]]


def check_flag(value: object, name: str = "theorem1_bound") -> bool:
    """``value`` of the opt-in flag ``name``: True or False, else :class:`InputError` naming it."""
    if not isinstance(value, (bool, np.bool_)):
        raise InputError(f"{name} must be True or False (compute the campaign's certified noisy sampled bound of "
                         f"Theorem 1, or not), got {value!r}")
    return bool(value)


def prover_digest() -> str:
    """sha256 of the source of :data:`PROVER_MODULES`: a change to the prover computes the bound again."""
    import importlib
    import inspect

    h = hashlib.sha256()
    for name in PROVER_MODULES:
        h.update(inspect.getsource(importlib.import_module(name)).encode())
    return h.hexdigest()


def inputs(spec: CampaignSpec) -> dict[str, dict[str, dict[str, Any]]]:
    """Per controller of ``spec`` and NESO group (``d1``, ``d2``), what its certificate depends on: the
    flown (β1, β2, a, δ) of the spec's nominal flight by that controller
    (:func:`runtime.campaign.runner.nominal_scenario`), its design dv (NaN where condition 9 fails), the
    flown period [s] and the generated sub-steps, n̄ of the spec's sensors [rad, rad/s], the largest sensor
    delay [periods] and the prover's digest."""
    from runtime.stability.bounds import GROUP_SUBSTEPS

    noise = cs.sensor_error(spec)
    delay = cs.sensor_delay(spec)
    prover = prover_digest()
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for ctrl in spec.controllers:
        sc = runner.nominal_scenario(spec, ctrl)
        out[ctrl] = {}
        for g, ((_, d), (b1, b2, a, dl)) in enumerate(zip(in_flight.GROUPS, in_flight.group_parameters(sc.params))):
            out[ctrl][d] = {"beta1": b1, "beta2": b2, "a": a, "delta": dl, "dv": in_flight.design_dv(b1, b2, a, dl),
                            "period": float(sc.period), "substeps": int(GROUP_SUBSTEPS[g]), "noise": float(noise[g]),
                            "sensor_delay": float(delay), "prover_sha256": prover}
    return out


def _key(inp: dict[str, Any]) -> str:
    """An entry's key: its inputs as canonical strict JSON (a NaN dv as null)."""
    return json.dumps(strict_json.strict(inp), sort_keys=True, allow_nan=False)


def _not_certified(inp: dict[str, Any], why: str) -> dict[str, Any]:
    # an undefined dv (no design: NaN in the inputs) as None, as the file and the API give every undefined number
    return {"verdict": "not applicable", "detail": why, "dv": inp["dv"] if math.isfinite(inp["dv"]) else None,
            "noise": inp["noise"],
            "period": inp["period"], "substeps": inp["substeps"], "x1_bound": None, "x2_bound": None,
            "measured_x1_bound": None, "seconds": 0.0, "wall_seconds": 0.0}


def _certify(inp: dict[str, Any], certify: Certify) -> dict[str, Any]:
    """One group's certificate (JSON-ready), or "not applicable" with the reason where the prover's
    hypotheses cannot hold for every run (no design dv: condition 9 fails; a sensor delay: the
    measurement error is then more than the noise and bias that n̄ bounds)."""
    if not math.isfinite(inp["dv"]):
        b1, b2 = inp["beta1"], inp["beta2"]
        return _not_certified(inp, f"the flown (β1, β2, a) meet no design dv: condition (9)'s β1²/2 > β2 fails "
                                   f"(β1²/2 = {b1 * b1 / 2.0:g} <= β2 = {b2:g})")
    if inp["sensor_delay"] > 0:
        return _not_certified(inp, f"a run's sensor is delayed ({inp['sensor_delay']:g} period): the measured "
                                   "error is then more than the noise and bias n̄ bounds")
    t0 = time.perf_counter()
    d = certify(inp["beta1"], inp["beta2"], inp["a"], inp["delta"], inp["dv"], inp["substeps"], inp["period"],
                inp["noise"])
    d = {**d, "wall_seconds": time.perf_counter() - t0}  # the whole call (``seconds``: the sampled proof's)
    if d.get("verdict") != "holds":  # the attempt's extent is not a bound: never judged against
        d = {**d, "x1_bound": None, "x2_bound": None, "measured_x1_bound": None}
    return d


def certificate(spec: CampaignSpec, out: Path | None, certify: Certify | None = None,
                progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """The campaign's certificate (module docstring) per controller and group, each entry its inputs
    (:func:`inputs`) with its certificate's keys and ``cached`` (True: read from ``out``'s
    :data:`FILE`); computed where ``out`` holds no entry of the same inputs, and the file written again
    (atomically) after each group computed, so that an interrupted computation keeps the groups done.
    ``out`` None: nothing kept. ``certify``: the certificate function (default
    :func:`runtime.stability.bounds.noisy_sampled_bound`); ``progress``: told each group it computes."""
    if certify is None:
        from runtime.stability.bounds import noisy_sampled_bound as certify
    assert certify is not None
    want = inputs(spec)
    path = None if out is None else out / FILE
    known = _read(path) if path is not None else {}
    kept: dict[str, dict[str, Any]] = {}
    res: dict[str, Any] = {"file": FILE if out is not None else None, "controllers": {}}
    for ctrl, groups in want.items():
        res["controllers"][ctrl] = {}
        for d, inp in groups.items():
            k = _key(inp)
            cached = k in known  # read from the folder (an entry computed here for another controller is not)
            if not cached and k not in kept:
                if progress is not None:
                    progress(f"{ctrl} {d}")
                kept[k] = _certify(inp, certify)
                if path is not None:
                    _write(path, {**{kk: known[kk] for kk in known if kk in _keys(want)}, **kept}, want)
            cert = kept.get(k, known.get(k))
            assert cert is not None
            res["controllers"][ctrl][d] = {**strict_json.strict(inp), **cert, "cached": cached}
    return res


def _keys(want: dict[str, dict[str, dict[str, Any]]]) -> set[str]:
    return {_key(inp) for groups in want.values() for inp in groups.values()}


#: The verdicts a certificate entry can carry (the prover's three, and :func:`_not_certified`'s).
VERDICTS = ("holds", "fails", "unknown", "not applicable")


def _non_finite(token: str) -> float:
    raise ValueError(f"{token} is not strict JSON")


def _read(path: Path) -> dict[str, dict[str, Any]]:
    """The entries of a certificate file by key; none when it is missing, unreadable, not strict JSON (a
    bare NaN or Infinity) or of another layout, and none of an entry that is not one :func:`_certify`
    writes (:func:`_consistent`): a damaged or hand-edited entry is computed again, never judged against."""
    try:
        doc = json.loads(path.read_text(), parse_constant=_non_finite)
    except (OSError, UnicodeDecodeError, ValueError):  # json.JSONDecodeError is a ValueError
        return {}
    if not isinstance(doc, dict) or doc.get("version") != VERSION or not isinstance(doc.get("entries"), list):
        return {}
    out = {}
    for e in doc["entries"]:
        if isinstance(e, dict) and isinstance(e.get("inputs"), dict) and isinstance(e.get("certificate"), dict) \
                and _consistent(e["inputs"], e["certificate"]):
            out[_key(e["inputs"])] = e["certificate"]
    return out


def _number(v: object) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _consistent(inp: dict[str, Any], cert: dict[str, Any]) -> bool:
    """Whether ``cert`` is a certificate of the inputs ``inp`` as :func:`_certify` writes one: a known
    verdict; the dv, n̄, period and sub-steps of its inputs (the judgement takes the certificate's); where
    it holds, finite positive X1, X2 and measured bound X1 + n̄ (rel. 1e-9), else no bound at all."""
    if not isinstance(cert.get("verdict"), str) or cert["verdict"] not in VERDICTS:
        return False
    if any(k not in cert or cert[k] != inp.get(k) for k in ("dv", "noise", "period", "substeps")):
        return False
    bounds = [cert.get(k) for k in ("x1_bound", "x2_bound", "measured_x1_bound")]
    if cert["verdict"] != "holds":
        return all(b is None for b in bounds)
    if not all(_number(b) for b in bounds) or not _number(inp.get("noise")):
        return False
    x1, x2, measured = (float(b) for b in bounds)  # type: ignore[arg-type]  # numbers: checked above
    return x1 > 0.0 and x2 > 0.0 and math.isclose(measured, x1 + float(inp["noise"]), rel_tol=1e-9)


def _write(path: Path, entries: dict[str, dict[str, Any]], want: dict[str, dict[str, dict[str, Any]]]) -> None:
    """:data:`FILE`: the entries of the inputs ``want`` that are known, as strict JSON, whole or not at all."""
    by_key = {_key(inp): inp for groups in want.values() for inp in groups.values()}
    doc = {"version": VERSION, "entries": [{"inputs": by_key[k], "certificate": c} for k, c in entries.items()
                                           if k in by_key]}
    try:
        strict_json.write(path, doc)
    except OSError as exc:
        raise OutputWriteError(path, exc, "the campaign's table and parts are kept: make room (or make the file "
                                          "writable) and run the same command again, which flies no run again "
                                          "and computes only the bound's groups not yet written") from None


def flew_certified(spec: CampaignSpec, column: Callable[[str], np.ndarray], group: str,
                   cert: dict[str, Any]) -> np.ndarray | None:
    """Per run, whether it flew the certificate's observer parameters (β1, β2, a, δ) of NESO group
    ``group`` ("neso1", "neso2"): its sample of each dispersion of ``controller_params.<group>``
    (``column``: a table column's values for the runs judged, by name) applied to the base as
    :func:`runtime.campaign.runner.document_for` applies it. None where no dispersion but a fixed one
    addresses them (every run flies the nominal's, the certificate's). The design dv of eq. (28) does
    not tell: it is a function of β1, β2 and a, not of δ."""
    from runtime.sim import document

    mine = [(j, d) for j, d in enumerate(spec.dispersions) if d.path[:2] == ("controller_params", group)]
    if all(d.dist == "fixed" for _, d in mine):
        return None
    base = runner.base_document(spec)
    ops, factors = runner.flown_ops(spec, base), runner.column_factors(spec, base)
    samples = {j: np.asarray(column(d.column), dtype=np.float64) / factors[j]
               for j, d in mine if d.dist != "fixed"}
    want = [cert["beta1"], cert["beta2"], cert["a"], cert["delta"]]
    where = f"{spec.source}: dispersion"
    n = len(next(iter(samples.values())))
    out = np.zeros(n, dtype=bool)
    for r in range(n):
        doc = document.copy_document(base)
        for j, d in mine:
            v = float(d.args["value"]) if d.dist == "fixed" else float(samples[j][r])
            if not math.isfinite(v):
                break  # no value flown to compare: not the certified observer
            document.apply(doc, d.key, v, ops[j], where, cs.SpecError)
        else:
            out[r] = [float(x) for x in document.current(doc, f"controller_params.{group}", where, cs.SpecError)] \
                == want
    return out


def judge(cert: dict[str, Any], ddot: np.ndarray, obs: np.ndarray, design_dv: np.ndarray,
          runs: np.ndarray, r0: np.ndarray, flew: np.ndarray | None = None) -> dict[str, Any]:
    """One controller's runs of one group judged against its certificate ``cert`` (an entry of
    :func:`certificate`): ``ddot``, ``obs`` and ``r0`` (runs, 3) the table's ``ddot_peak``,
    ``obs_error_peak`` and ``r0`` of the group's channels (NaN: null), ``design_dv`` (runs,) its
    ``design_dv``, ``runs`` the run indices, ``flew`` (runs,) whether each flew the certified observer
    parameters (:func:`flew_certified`; None: every run did where its design dv is the certificate's). A
    run is judged when its three observer error peaks are
    finite (a run shorter than the convergence time has none). Shares are over the runs judged;
    everything counted is null when ``cert``'s verdict is not "holds" (no bound to judge against)."""
    bound = cert.get("measured_x1_bound") if cert.get("verdict") == "holds" else None
    head = {k: cert.get(k) for k in ("verdict", "detail", "dv", "noise", "period", "substeps", "x1_bound",
                                     "x2_bound", "measured_x1_bound", "seconds", "wall_seconds", "cached")}
    judged = np.all(np.isfinite(obs), axis=1)
    n = int(judged.sum())
    # the channels within r0 counted as the bound's: over every finite ratio of the runs judged
    with np.errstate(invalid="ignore"):
        within = obs <= r0
    r0_finite = judged[:, None] & np.isfinite(r0)
    k_r0 = int(np.all(within & r0_finite, axis=1)[judged].sum())
    head.update(runs_judged=n, runs_within_r0=k_r0, fraction_runs_within_r0=k_r0 / n if n else None)
    if bound is None:
        nulls = ("runs_flew_certified_observer", "runs_inside", "fraction_inside", "channels_inside",
                 "runs_hypotheses_met", "fraction_hypotheses_met", "runs_inside_given_hypotheses",
                 "fraction_inside_given_hypotheses", "outside_given_hypotheses")
        return {**head, **dict.fromkeys(nulls),
                "said": f"no share: the certificate's verdict is \"{cert.get('verdict')}\" ({cert.get('detail')})"}
    dv = float(cert["dv"])
    with np.errstate(invalid="ignore"):
        inside = np.all(obs <= bound, axis=1) & judged
        certified = (design_dv == dv) & (np.ones(len(runs), dtype=bool) if flew is None else flew)
        met = np.all(ddot <= dv, axis=1) & certified & judged  # NaN compares False: not met
    k_met = int(met.sum())
    outside = runs[met & ~inside]
    return {**head, "runs_flew_certified_observer": int((certified & judged).sum()),
            "runs_inside": int(inside.sum()), "fraction_inside": float(inside.sum()) / n if n else None,
            "channels_inside": float((obs[judged] <= bound).mean()) if n else None,
            "runs_hypotheses_met": k_met, "fraction_hypotheses_met": k_met / n if n else None,
            "runs_inside_given_hypotheses": int((inside & met).sum()),
            "fraction_inside_given_hypotheses": float((inside & met).sum()) / k_met if k_met else None,
            "outside_given_hypotheses": [int(r) for r in outside[:MAX_LISTED]], "said": None}
