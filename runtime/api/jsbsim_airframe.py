"""A second airframe that nobody here wrote: JSBSim's X-15 flown by the controller whose nominal
model is the vehicle file built from JSBSim's own aerodynamics (:func:`jsbsim_airframe`,
:class:`JSBSimAirframe`; :mod:`runtime.jsbsim.second_airframe`). JSBSim is an optional extra
(``pip install .[jsbsim]``)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from runtime import atomic_files, strict_json
from runtime.api._common import _given_folder
from runtime.display import Shown
from runtime.errors import InputError
from runtime.sim import values

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: The attitude channels [γV, β, α] and the surfaces [δx, δy, δz], for labels.
CHANNELS = ("bank angle γV", "sideslip β", "angle of attack α")
SURFACES = ("aileron δx", "rudder δy", "elevator δz")


def _s(v: float, unit: str) -> str:
    """A time or angle for a summary: 'never' for NaN (a run that never settles or rises)."""
    return "never" if not math.isfinite(v) else f"{v:.3g} {unit}"


@dataclass(repr=False)
class JSBSimAirframe(Shown):
    """JSBSim's X-15 flown by the controller, beside the vehicle file's own plant
    (``python -m runtime jsbsim-airframe``).

    Attributes
    ----------
    aircraft : str
        The JSBSim aircraft flown (``X15``).
    vehicle_file : str
        The vehicle file of its nominal model (``runtime/jsbsim/airframes/x15.toml``).
    cases : list of dict
        Per case: ``case``, ``scenario``, ``controller``, ``description``, the ``start`` and the
        ``command_deg``; the metrics of the flight on the model's plant (``model``) and in JSBSim
        (``jsbsim``): rise and settling times [s] (NaN: never), overshoots, the sideslip peak, the
        steady-state error over the last 5 s per channel [γV, β, α], the deflection peaks [deg] and
        the saturated fractions; ``attitude_difference_deg`` (the largest absolute difference of
        JSBSim from the model, per channel); ``model_error`` along JSBSim's flight
        (:func:`runtime.jsbsim.second_airframe.model_error`).
    out : Path or None
        The folder of ``airframe.json``, ``airframe.md`` and the figures.
    raw : dict
        The ``airframe.json`` content.
    series : dict
        Per case the two flights' samples (:class:`runtime.jsbsim.second_airframe.Flight`), for the plots.
    """

    __eq__ = values.fields_equal  # its arrays, tables and undefined (NaN) metrics compared by value

    aircraft: str
    vehicle_file: str
    cases: list[dict[str, Any]]
    out: Path | None
    raw: dict[str, Any] = field(repr=False, default_factory=dict)
    series: dict[str, Any] = field(repr=False, default_factory=dict)

    def _summary(self) -> tuple[str, list[tuple[str, str]]]:
        rows = []
        for c in self.cases:
            m, j = c["model"], c["jsbsim"]
            rows.append((c["case"], f"alpha settles in {_s(m['alpha_settling_time_s'], 's')} (model), "
                                    f"{_s(j['alpha_settling_time_s'], 's')} (JSBSim); steady alpha error "
                                    f"{m['steady_state_error_deg'][2]:.3g} / {j['steady_state_error_deg'][2]:.3g} deg; "
                                    f"elevator saturated {j['saturated_fraction'][2]:.0%} in JSBSim; largest "
                                    f"attitude difference {max(c['attitude_difference_deg']):.3g} deg"))
        return f"JSBSim's {self.aircraft} flown by the controller, beside its vehicle file's plant", rows

    def _case(self, case: str | None) -> str:
        names = [c["case"] for c in self.cases]
        if case is None:
            return names[0]
        if case not in names:
            raise InputError(f"case must be one of {names}, got {case!r}")
        return case

    def plot(self, ax: Any = None, case: str | None = None) -> Figure:
        """The attitude [γV, β, α] against the command in both plants, one panel per channel, for
        ``case`` (default: the first); ``ax``: three matplotlib axes (default: a new figure)."""
        from runtime.plots import result_figures as rf

        name = self._case(case)
        s = self.series[name]
        fig, axes = rf.axes_for(ax, 3, (12, 3.8))
        for k, a in enumerate(axes):
            a.plot(s["model"].t, s["model"].command[:, k] * 180 / math.pi, "k:", lw=1.0, label="command")
            a.plot(s["model"].t, s["model"].x[:, 6 + k] * 180 / math.pi, lw=1.6, label="model's plant")
            a.plot(s["jsbsim"].t, s["jsbsim"].x[:, 6 + k] * 180 / math.pi, "--", lw=1.2, label="JSBSim's X-15")
            a.set_xlabel("t [s]")
            a.set_ylabel(f"{CHANNELS[k]} [deg]")
            a.grid(True, alpha=0.3)
            a.legend(fontsize=7)
        fig.suptitle(f"{self.aircraft}, case {name}: attitude against the command", fontsize=10)
        return fig

    def plot_deflections(self, ax: Any = None, case: str | None = None) -> Figure:
        """The applied deflections [deg] in both plants against their limits, one panel per
        surface, for ``case`` (default: the first); ``ax``: three matplotlib axes."""
        from runtime.plots import result_figures as rf

        name = self._case(case)
        s = self.series[name]
        lim = self.raw["deflection_max_deg"]
        fig, axes = rf.axes_for(ax, 3, (12, 3.8))
        for k, a in enumerate(axes):
            a.plot(s["model"].t, s["model"].delta[:, k] * 180 / math.pi, lw=1.6, label="model's plant")
            a.plot(s["jsbsim"].t, s["jsbsim"].delta[:, k] * 180 / math.pi, "--", lw=1.2, label="JSBSim's X-15")
            for sign, label in ((1, "limit"), (-1, "_nolegend_")):
                a.axhline(sign * lim[k], color="tab:red", ls=":", lw=0.9, label=label)
            a.set_xlabel("t [s]")
            a.set_ylabel(f"{SURFACES[k]} [deg]")
            a.grid(True, alpha=0.3)
            a.legend(fontsize=7)
        fig.suptitle(f"{self.aircraft}, case {name}: deflections against their limits", fontsize=10)
        return fig

    def plot_uncertainty(self, ax: Any = None, case: str | None = None) -> Figure:
        """In JSBSim's flight, the rate-loop uncertainty d2 = ω̇ − B̄(Ω)δ [rad/s²] it really has
        against the NESO's estimate, one panel per body axis, for ``case`` (default: the first)."""
        from runtime.plots import result_figures as rf

        name = self._case(case)
        s = self.series[name]
        fig, axes = rf.axes_for(ax, 3, (12, 3.8))
        for k, a in enumerate(axes):
            a.plot(s["jsbsim"].t, s["d2_true_jsbsim"][:, k], lw=1.6, label="d2 of JSBSim's flight")
            a.plot(s["jsbsim"].t, s["jsbsim"].d2_hat[:, k], "--", lw=1.2, label="the NESO's estimate")
            a.set_xlabel("t [s]")
            a.set_ylabel(f"rate-loop uncertainty d2, {('x1', 'y1', 'z1')[k]} [rad/s²]")
            a.grid(True, alpha=0.3)
            a.legend(fontsize=7)
        fig.suptitle(f"{self.aircraft}, case {name}: the rate loop's uncertainty in JSBSim", fontsize=10)
        return fig


def _save(fig: Figure, path: Path) -> None:
    """``fig`` as a PNG at ``path``, whole or not at all, without the writer's version in it."""
    def write(tmp: Path) -> None:
        fig.savefig(tmp, format="png", dpi=100, bbox_inches="tight", metadata={"Software": None})

    atomic_files.replace_with(path, write)


def markdown(res: dict[str, Any]) -> str:
    """The flights as a Markdown table: per case and plant the metrics, then the model error."""
    def f(v: float, fmt: str = ".3g") -> str:
        return "never" if not math.isfinite(v) else format(v, fmt)

    lines = [f"JSBSim's {res['aircraft']} (its FCS removed, the model's planet, JSBSim's step "
             f"{res['jsbsim']['dt_s'] * 1000:.4g} ms) flown by the flight-software wrapper's C, beside the vehicle "
             f"file's own plant ({res['vehicle_file']}, sha256 {res['vehicle_sha256'][:16]}). Deflection limits "
             f"{', '.join(f'{v:.3g}' for v in res['deflection_max_deg'])} deg.", "",
             "| case | controller | plant | α rise [s] | α settling [s] | γV rise [s] | γV settling [s] | γV overshoot "
             "[deg] | β peak [deg] | steady error γV, β, α [deg] | peak δ x, y, z [deg] | saturated x, y, z |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in res["cases"]:
        for plant in ("model", "jsbsim"):
            m = c[plant]
            lines.append(f"| {c['case']} | {c['controller']} | {'model' if plant == 'model' else 'JSBSim'} | "
                         f"{f(m['alpha_rise_time_s'])} | {f(m['alpha_settling_time_s'])} | "
                         f"{f(m['bank_rise_time_s'])} | {f(m['bank_settling_time_s'])} | "
                         f"{f(m['bank_overshoot_deg'])} | "
                         f"{f(m['sideslip_peak_deg'])} | {', '.join(f(v) for v in m['steady_state_error_deg'])} | "
                         f"{', '.join(f(v) for v in m['max_deflection_deg'])} | "
                         f"{', '.join(f'{v:.0%}' for v in m['saturated_fraction'])} |")
    lines += ["", "| case | attitude difference γV, β, α [deg] | moment error x1, y1, z1 [N·m] (JSBSim's peak) | "
              "Ixz's ω̇ x1, y1, z1 [rad/s²] | lift error | d2 peak x1, y1, z1 [rad/s²] | NESO d2 error RMS [rad/s²] |",
              "|---|---|---|---|---|---|---|"]
    for c in res["cases"]:
        e = c["model_error"]
        lines.append(f"| {c['case']} | {', '.join(f(v) for v in c['attitude_difference_deg'])} | "
                     + ", ".join(f"{f(a)} ({f(b)})" for a, b in zip(e["moment_error_N_m"], e["moment_peak_N_m"]))
                     + f" | {', '.join(f(v) for v in e['inertia_coupling_rad_s2'])} | {e['lift_error']:.1%} | "
                     f"{', '.join(f(v) for v in e['d2_true_peak_rad_s2'])} | "
                     f"{', '.join(f(v) for v in e['d2_estimate_error_rms_rad_s2'])} |")
    return "\n".join(lines) + "\n"


def jsbsim_airframe(out: str | Path | None = None, aircraft: str = "X15",
                    cases: Sequence[str] | None = None) -> JSBSimAirframe:
    """JSBSim's X-15 flown by the controller beside its vehicle file's plant
    (``python -m runtime jsbsim-airframe``).

    Parameters
    ----------
    out : str or Path, optional
        A folder for ``airframe.json``, ``airframe.md`` and per case ``<case>_attitude.png``,
        ``<case>_deflections.png``, ``<case>_uncertainty.png`` (default: none written).
    aircraft : str
        The JSBSim aircraft (``X15``).
    cases : sequence of str, optional
        The cases flown (default all: ``manoeuvre``, ``manoeuvre-backstepping``, ``beyond-authority``).

    Returns
    -------
    JSBSimAirframe

    Examples
    --------
    >>> a = runtime.jsbsim_airframe(cases=["manoeuvre"])  # doctest: +SKIP
    >>> a.cases[0]["jsbsim"]["steady_state_error_deg"][2] < 0.05  # doctest: +SKIP
    True
    """
    return _airframe(out, aircraft, cases, {"out": "out", "aircraft": "aircraft", "cases": "cases"})


def _airframe(out: str | Path | None, aircraft: str, cases: Sequence[str] | None,
              names: dict[str, str]) -> JSBSimAirframe:
    """:func:`jsbsim_airframe`, its messages naming the arguments by ``names`` (the command line's flags)."""
    from runtime.jsbsim import second_airframe as sa

    if not isinstance(aircraft, str) or aircraft not in sa.AIRCRAFT:
        raise InputError(f"{names['aircraft']} must be one of {list(sa.AIRCRAFT)}, got {aircraft!r}")
    known = [c[0] for c in sa.CASES[aircraft]]
    if cases is not None:
        if isinstance(cases, str) or not isinstance(cases, (list, tuple)) or not cases \
                or not all(isinstance(c, str) for c in cases):
            raise InputError(f"{names['cases']} must be a list of case names from {known}, got {cases!r}")
        unknown = [c for c in cases if c not in known]
        if unknown:
            raise InputError(f"{names['cases']}: unknown case {unknown[0]!r}; use one of {known}")
    from runtime.jsbsim.engine import _jsbsim

    _jsbsim()  # JSBSim missing: refused before a folder is claimed or anything flies
    with _given_folder(out, names["out"], "jsbsim-airframe") as folder:
        res = sa.airframe_flight(aircraft, None if cases is None else tuple(cases))
        series = {c["case"]: c.pop("series") for c in res["cases"]}
        result = JSBSimAirframe(res["aircraft"], res["vehicle_file"], res["cases"], folder, res, series)
        if folder is not None:
            strict_json.write(folder / "airframe.json", res)
            atomic_files.write_text(folder / "airframe.md", markdown(res))
            for c in res["cases"]:
                for kind, draw in (("attitude", result.plot), ("deflections", result.plot_deflections),
                                   ("uncertainty", result.plot_uncertainty)):
                    _save(draw(case=c["case"]), folder / f"{c['case']}_{kind}.png")
    return result
