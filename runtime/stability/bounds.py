"""The bound that holds, per NESO group: continuous, sampled (the shipped period and sub-steps, the largest
certified period), and with the measurement error of a campaign's sensors (``verify``'s invariant part).

Each certificate is searched in floating point and then proved (:mod:`runtime.stability.invariant`):
the level c found is proved at c·m for m of :data:`MARGINS` from the widest down, as long as each
proves, so a verdict is "holds" with the bound of the smallest set proved; where even the widest does
not prove, a sampled proof tries the wider levels of :data:`WIDER` from the narrowest up with a larger
budget, and otherwise the verdict is the :data:`MARGINS` widest attempt's "fails" (with its
counterexample) or "unknown". The continuous bound is cross-checked by the
resonant adversary of eq. (12) (:mod:`runtime.stability.bound_sim`), the sampled one by the adversary of the sampled map
(:func:`runtime.stability.invariant.simulate_sampled`): a simulated peak outside a bound proved
"holds" is an engine disagreement.
"""

from __future__ import annotations

import math
import time
from typing import Any

from model import controller_params as cp
from runtime.stability import invariant as inv

#: The levels tried above the float search's, from the widest down: a wide set proves fast (much
#: margin), and the search stops at the first level that does not prove, keeping the smallest that
#: did; an attempt that does not prove spends its whole box budget, so at most one such is paid.
MARGINS = (2.0, 1.5, 1.25, 1.1, 1.02)
#: The controller's period [s] and each paper group's sub-steps, as generated.
PERIOD = float(cp.ENTRY["period"].default[0])
GROUP_SUBSTEPS = (cp.SUBSTEPS["neso1"], cp.SUBSTEPS["neso2"])
#: Bisection steps of the largest certified period.
PERIOD_STEPS = 5
#: The level tried at each period of the bisection: the question there is whether some set of the
#: candidate is proved invariant at T, not the smallest one (each T costs one proof, not the ladder).
PERIOD_MARGINS = (MARGINS[0],)


#: The wider levels a sampled proof tries, from the narrowest up with a larger item budget
#: (:data:`runtime.stability.invariant.MAX_ITEMS_WIDE`), when none of :data:`MARGINS` proves: a set
#: wide against the measurement error's effect over a period proves where a narrow one's enclosure
#: excess stays above its level (group 2 at `realism`'s sensors). The first that proves is kept.
WIDER = (8.0, 32.0, 128.0)


def _prove(kind: str, ch: inv.Channel, eps: float, c: float, period: float | None = None,
           substeps: int | None = None, margins: tuple[float, ...] = MARGINS, wider: bool = True
           ) -> inv.Certificate:
    proved: inv.Certificate | None = None
    first: inv.Certificate | None = None
    for m in margins:
        if kind == "continuous":
            cert = inv.prove_continuous(ch, eps, c * m)
        else:
            assert period is not None and substeps is not None
            cert = inv.prove_sampled(ch, eps, c * m, period, substeps)
        cert.extra["level_factor"] = m
        if cert.verdict != "holds":
            if proved is not None:
                return proved
            first = cert
            break
        proved = cert
    if proved is not None:
        return proved
    assert first is not None
    if kind != "sampled" or not wider:
        return first
    assert period is not None and substeps is not None
    for m in WIDER:
        cert = inv.prove_sampled(ch, eps, c * m, period, substeps, max_items=inv.MAX_ITEMS_WIDE)
        cert.extra["level_factor"] = m
        if cert.verdict == "holds":
            cert.extra["narrower"] = f"at {margins[0]:g} times the float level: {first.verdict} ({first.detail})"
            return cert
    return first


def continuous(ch: inv.Channel) -> tuple[inv.Certificate, float, float]:
    """(certificate, ε, float level) of the continuous-time bound; "unknown" (ε and the level NaN) where
    the float search finds no level of the candidate whose boundary points inward (a measurement error
    too large for the gains, say)."""
    try:
        eps, _ = inv.best_continuous(ch)
        c = inv.continuous_level(ch, eps)
    except ValueError as exc:
        return _unknown("continuous", ch, f"the float search found no candidate level: {exc}"), math.nan, math.nan
    return _prove("continuous", ch, eps, c), eps, c


def _unknown(kind: str, ch: inv.Channel, detail: str, period: float | None = None,
             substeps: int | None = None) -> inv.Certificate:
    return inv.Certificate(kind, "unknown", math.nan, math.nan, math.inf, math.inf, math.inf, 0, 0.0, period=period,
                           substeps=substeps, noise=ch.noise, detail=detail)


def sampled(ch: inv.Channel, eps: float, c_cont: float, period: float, substeps: int,
            margins: tuple[float, ...] = MARGINS, wider: bool = True) -> inv.Certificate:
    """The sampled bound at ``period`` [s] and ``substeps`` (the shape ε of the continuous one), its level
    tried at the float search's times each of ``margins``."""
    if not math.isfinite(c_cont):
        return _unknown("sampled", ch, "no continuous-time candidate to start the sampled search from", period,
                        substeps)
    c = inv.sampled_level(ch, eps, c_cont, period, substeps)
    if c is None:
        return _unknown("sampled", ch, "no level of the candidate looks invariant under the sampled map", period,
                        substeps)
    return _prove("sampled", ch, eps, c, period, substeps, margins, wider)


def largest_period(ch: inv.Channel, eps: float, c_cont: float, substeps: int, shipped: float,
                   steps: int = PERIOD_STEPS) -> dict[str, Any]:
    """The largest period T (bisection, ``substeps`` fixed, h = T/substeps) at which the sampled bound is
    proved (one proof per period, at :data:`PERIOD_MARGINS`), with the bound at each period tried (its
    growth with T; a bound at 2× the float level, so wider than the shipped period's smallest)."""
    tried: list[dict[str, Any]] = []

    def ok(T: float) -> bool:
        cert = sampled(ch, eps, c_cont, T, substeps, PERIOD_MARGINS, wider=False)
        e = _entry(cert, 1.0)
        tried.append({"period": T, "h": T / substeps, "verdict": cert.verdict, "x1_bound": e["x1_bound"],
                      "x2_bound": e["x2_bound"]})
        return cert.verdict == "holds"

    lo, hi = shipped, 2.0 * shipped
    if not ok(lo):
        return {"largest_period": None, "largest_h": None, "tried": tried,
                "detail": "not proved at the shipped period"}
    while ok(hi):
        lo, hi = hi, 2.0 * hi
        if hi > 1.0:
            break
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        if ok(mid):
            lo = mid
        else:
            hi = mid
    tried.sort(key=lambda r: r["period"])
    at_hi = next((r["verdict"] for r in tried if r["period"] == hi), "not tried")
    return {"largest_period": lo, "largest_h": lo / substeps, "first_unproved": hi, "first_unproved_verdict": at_hi,
            "tried": tried, "detail": f"proved at T = {lo:.6g} s (h = {lo / substeps:.6g} s); at {hi:.6g} s the "
                                      f"proof's verdict is {at_hi}" + (" (its budget ran out: not a proved failure)"
                                                                       if at_hi == "unknown" else "")}


def noisy_sampled_bound(beta1: float, beta2: float, a: float, delta: float, dv: float, substeps: int,
                        period: float = PERIOD, noise: float = 0.0) -> dict[str, Any]:
    """The sampled observer's bound alone (the in-flight judgement's): the certificate of the one-period
    error map at ``period`` [s] and ``substeps`` with |ḋ| ≤ ``dv`` and |n| ≤ ``noise``, JSON-ready, with
    ``measured_x1_bound`` = X1 + n̄, the bound of the telemetry's |z1 − y| = |x̃1 − n|."""
    ch = inv.Channel(beta1, beta2, a, delta, dv, noise)
    cert, eps, c = continuous(ch)
    sc = sampled(ch, eps, c, period, substeps)
    d = _entry(sc, 1.0)
    d.pop("x1_over_r0")
    d["dv"] = dv
    d["measured_x1_bound"] = sc.x1_bound + noise if sc.verdict == "holds" else None
    return d


def noise_sweep(beta1: float, beta2: float, a: float, delta: float, dv: float, substeps: int, noises: list[float],
                period: float = PERIOD) -> list[dict[str, Any]]:
    """The bounds as a function of the measurement error bound n̄ (input-to-state style): per n̄ of
    ``noises``, the continuous and the sampled certificates (JSON-ready, in the channel's unit)."""
    out = []
    for noise in noises:
        ch = inv.Channel(beta1, beta2, a, delta, dv, noise)
        cert, eps, c = continuous(ch)
        sc = sampled(ch, eps, c, period, substeps)
        out.append({"noise": noise, "continuous": _entry(cert, 1.0), "sampled": _entry(sc, 1.0)})
    return out


def group_bounds(beta1: float, beta2: float, a: float, delta: float, dv: float, r0: float, substeps: int,
                 period: float = PERIOD, noise: float | None = None, resonant_x1: float | None = None,
                 find_largest: bool = True) -> dict[str, Any]:
    """The invariant part of one group's ``verify`` report (JSON-ready)."""
    t0 = time.perf_counter()
    ch = inv.Channel(beta1, beta2, a, delta, dv)
    out: dict[str, Any] = {"period": period, "substeps": substeps, "h": period / substeps}
    errors: list[str] = []
    cert, eps, c = continuous(ch)
    out["continuous"] = _entry(cert, r0)
    if resonant_x1 is not None:
        out["continuous"]["resonant_x1"] = resonant_x1
        out["continuous"]["resonant_x1_over_bound"] = (resonant_x1 / cert.x1_bound if cert.verdict == "holds"
                                                       else None)
        if cert.verdict == "holds" and resonant_x1 > cert.x1_bound:
            errors.append(f"continuous: the resonant adversary reaches |x1| = {resonant_x1:.6g} beyond the proved "
                          f"bound {cert.x1_bound:.6g}")
    sc = sampled(ch, eps, c, period, substeps)
    out["sampled"] = _entry(sc, r0)
    _cross_check("sampled", sc, ch, period, substeps, r0, out["sampled"], "resonant", errors)
    if find_largest:
        out["largest_period"] = largest_period(ch, eps, c, substeps, period)
    if noise is not None and noise > 0.0:
        chn = inv.Channel(beta1, beta2, a, delta, dv, noise)
        nc, neps, nlev = continuous(chn)
        out["noisy_continuous"] = _entry(nc, r0)
        ns = sampled(chn, neps, nlev, period, substeps)
        out["noisy_sampled"] = _entry(ns, r0)
        out["noise"] = noise
        _cross_check("noisy sampled", ns, chn, period, substeps, r0, out["noisy_sampled"], "adversary", errors)
        # what the flown telemetry sees: |z1 − y| = |x̃1 − n| ≤ X1 + n̄
        out["noisy_sampled"]["measured_x1_bound"] = ns.x1_bound + noise if ns.verdict == "holds" else None
    out["errors"] = errors
    out["seconds"] = time.perf_counter() - t0
    return out


def _cross_check(what: str, cert: inv.Certificate, ch: inv.Channel, period: float, substeps: int, r0: float,
                 entry: dict[str, Any], name: str, errors: list[str]) -> None:
    """The sampled adversary's peak (:func:`runtime.stability.invariant.simulate_sampled`) into ``entry``
    as ``<name>_x1`` and its share of the bound, and an engine disagreement into ``errors`` where a bound
    proved to hold is left, or the simulated error diverges (null peak)."""
    try:
        peak: float | None = inv.simulate_sampled(ch, period, substeps, _periods(ch, r0, period), r0)["x1"]
    except ValueError:
        peak = None
    held = cert.verdict == "holds"
    entry[f"{name}_x1"] = peak
    entry[f"{name}_x1_over_bound"] = peak / cert.x1_bound if held and peak is not None else None
    if held and (peak is None or peak > cert.x1_bound):
        errors.append(f"{what}: the adversary's error " + ("diverges" if peak is None else f"reaches |x1| = {peak:.6g}")
                      + f", beyond the proved bound {cert.x1_bound:.6g}")


def _periods(ch: inv.Channel, r0: float, period: float) -> int:
    from runtime.stability.bound_sim import _horizon

    t_end, _ = _horizon(ch.beta1, ch.beta2, ch.a, ch.delta, r0)
    return max(200, int(math.ceil(t_end / period)))


def _entry(cert: inv.Certificate, r0: float) -> dict[str, Any]:
    """The JSON form of a certificate: its bounds only where it holds (an unproved set bounds nothing;
    its extent stays as ``attempted_x1_extent``), no non-finite number."""
    d = cert.as_dict()
    held = cert.verdict == "holds"
    d["attempted_x1_extent"] = cert.x1_bound if math.isfinite(cert.x1_bound) else None
    if not held:
        d["x1_bound"] = d["x2_bound"] = None
    d["x1_over_r0"] = cert.x1_bound / r0 if held and math.isfinite(cert.x1_bound) else None
    for k in ("x1_bound", "x2_bound", "margin", "c"):
        if d[k] is not None and not math.isfinite(d[k]):
            d[k] = None
    return d
