"""Theorem 1: the NESO design (:func:`design_neso`, :class:`runtime.stability.design.Design`) and the check
of its region conditions (:func:`verify`, :class:`Verification`, :class:`VerifiedGroup`)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from runtime import validation
from runtime.api._common import _figures, _given_folder, _numbers, _typed
from runtime.display import Shown, number
from runtime.errors import InputError
from runtime.figure_format import writing_as
from runtime.stability import design as neso_design

if TYPE_CHECKING:
    from matplotlib.figure import Figure


@dataclass(frozen=True, repr=False)
class Design(Shown, neso_design.Design):
    def _summary(self) -> tuple[str, list[tuple[str, str]]]:
        return (f"β1 = {self.beta1:g}, β2 = {self.beta2:g}, dv = {number(self.dv)} ({self.mode})", [
            ("a", number(self.a)), ("δ", f"{number(self.delta)} ({self.delta_source})"),
            ("p1, p2, p3", f"{number(self.p1)}, {number(self.p2)}, {number(self.p3)}"),
            ("r0", number(self.r0)), ("(9)", self.eq9_detail), ("(11)/(29)", "holds" if self.eq11 else "fails")])

    def plot(self, ax: Any = None) -> Figure:
        """p1(a), p2(a), p3(a) with a* at their crossing (the paper's Fig. 3); ``ax``: a matplotlib
        axes to draw on (default: a new figure)."""
        from runtime.plots import result_figures as rf
        from runtime.plots.theorem1_figures import design_panel

        fig, (axes,) = rf.axes_for(ax, 1, (6.5, 4.5))
        design_panel(axes, {"name": "design", "beta1": self.beta1, "beta2": self.beta2, "dv": self.dv,
                            "delta": self.delta, "a": self.a, "p1": self.p1, "r0_theorem": self.r0})
        return fig


# the fields documented where they are defined (this class adds the display and plot())
Design.__doc__ = neso_design.Design.__doc__


def design_neso(beta1: float, beta2: float, dv: float | None = None, a: float | None = None,
                delta: float | None = None) -> Design:
    """Theorem 1's NESO design (Remark 1) or, for an existing design, what the theorem guarantees
    (``python -m runtime design-neso``).

    Parameters
    ----------
    beta1, beta2 : float
        The observer gains β1 [1/s] and β2 [1/s²].
    dv : float, optional
        The bound of abs(ḋ), the disturbance's rate: with it alone, Remark 1's design (the optimal a*, δ).
    a : float, optional
        fal's exponent of an existing design, 0 < a < 1 (with ``delta``; with ``dv`` too, the
        guarantee at that dv, else the dv that makes ``a`` optimal).
    delta : float, optional
        fal's linear-zone width (default in design mode: Remark 1's).

    Returns
    -------
    Design

    Raises
    ------
    runtime.stability.design.Eq9Error
        Condition (9) fails (an :class:`~runtime.errors.InputError` with its ``detail``).

    Examples
    --------
    >>> d = runtime.design_neso(30.0, 50.0, dv=0.0871)
    >>> d.mode, d.eq9, 0.0 < d.a < 1.0, d.r0 == max(d.p1, d.p2, d.p3)
    ('design', True, True, True)
    """
    from runtime.stability.design import from_settings

    beta1, beta2, dv, a, delta = _numbers(beta1, beta2, dv, a, delta)
    d = from_settings(beta1, beta2, dv, a, delta, validation.ARGUMENTS)
    return Design(**{f.name: getattr(d, f.name) for f in dataclasses.fields(d)})


@dataclass
class VerifiedGroup:
    """One NESO group's Theorem 1 check.

    Attributes
    ----------
    name : str
    beta1, beta2 : float
        The gains.
    dv, a, delta : float or None
        The design's disturbance-rate bound, exponent and linear-zone width.
    r0 : float or None
        The radius checked (the theorem's, just above it, or the claimed one).
    eq9 : bool
        Whether condition (9) holds (False: the regions were not checked).
    eq11 : bool or None
    verdict : str
        "holds", "fails" or "not applicable", over every region.
    regions : dict
        Region ("G1" ... "G4") → its ``verdict``, ``sup`` of dV/dt and its cases.
    errors : list of str
        Disagreements between the two engines (none expected).
    statement : str
        The check in one sentence.
    """

    name: str
    beta1: float
    beta2: float
    dv: float | None
    a: float | None
    delta: float | None
    r0: float | None
    eq9: bool
    eq11: bool | None
    verdict: str
    regions: dict[str, Any] = field(repr=False)  # every case of every region: ``verdict`` sums them
    errors: list[str]
    statement: str


@dataclass(repr=False)
class Verification(Shown):
    """Theorem 1's Lyapunov conditions in the regions G1..G4 (``python -m runtime verify``).

    Attributes
    ----------
    groups : list of VerifiedGroup
    holds : bool
        Every region of every group holds and the engines agree (the command's exit status 0).
    report : Path or None
        The folder of ``verify.json``, ``verify.md`` and the figures.
    raw : dict
        The ``verify.json`` content.

    Examples
    --------
    >>> v = runtime.verify(beta1=30.0, beta2=50.0, a=0.75, delta=1.5e-4, simulate=False)
    >>> v.holds, [g.verdict for g in v.groups]
    (True, ['holds'])
    """

    groups: list[VerifiedGroup]
    holds: bool
    report: Path | None
    raw: dict[str, Any] = field(repr=False, default_factory=dict)

    def _summary(self) -> tuple[str, list[tuple[str, str]]]:
        rows = [(g.name, f"{g.verdict}; a = {number(g.a)}, δ = {number(g.delta)}, dv = {number(g.dv)}"
                 + (f"; {'; '.join(g.errors)}" if g.errors else "")) for g in self.groups]
        return f"Theorem 1's region conditions {'hold' if self.holds else 'do NOT all hold'}", rows

    def plot(self) -> Figure:
        """The regions G0..G4 of eq. (13) in each group's normalised error plane (the paper's Fig. 1),
        a panel per group that was checked."""
        from runtime.plots import result_figures as rf
        from runtime.plots.theorem1_figures import regions_panel

        groups = [g for g in self.raw.get("groups", []) if g.get("regions")]
        if not groups:
            raise InputError("this Verification checked no group's regions: nothing to plot")
        fig, axes = rf.axes_for(None, len(groups), (6.5 * len(groups), 5.5))
        for ax, g in zip(axes, groups):
            regions_panel(ax, g)
        return fig


def verify(paper: bool = False, beta1: float | None = None, beta2: float | None = None, dv: float | None = None,
           a: float | None = None, delta: float | None = None, r0: float | None = None, simulate: bool = True,
           report: str | Path | None = None, figure_format: str = "png", dpi: int | None = None,
           invariant: bool = False, period: float | None = None, substeps: int | None = None,
           noise: float | None = None, largest_period: bool = True) -> Verification:
    """Check Theorem 1's region conditions (``python -m runtime verify``).

    Parameters
    ----------
    paper : bool
        The paper's two NESO groups (then no ``beta1``/``beta2``).
    beta1, beta2 : float, optional
        A group's gains, with ``dv`` (a design) or ``a`` and ``delta`` (an existing design).
    dv, a, delta : float, optional
        As :func:`design_neso` takes them.
    r0 : float, optional
        A claimed radius, checked instead of the theorem's.
    simulate : bool
        The dynamic cross-check of G0 (``--no-simulate`` is ``simulate=False``).
    report : str or Path, optional
        A folder for ``verify.json``, ``verify.md``, ``regions.png`` and ``design.png``.
    figure_format : str
        The figures' format with ``report``: "png", "svg" or "pdf" (``--format``; the files' suffix).
    dpi : int, optional
        Their resolution in dots per inch, 1 to 1200 (``--dpi``; default: each figure's own, 110).
    invariant : bool
        Also prove the invariant-set bounds (``--invariant``): continuous, sampled at ``period`` with the
        largest certified period, and with the measurement error; each group's ``raw`` entry
        ``invariant`` holds them (minutes for the paper's groups).
    period : float, optional
        The sampled bound's controller period [s] (``--period``; default the generated 0.02).
    substeps : int, optional
        A custom group's observer RK4 sub-steps per period (``--substeps``; default 1).
    noise : float, optional
        A custom group's measurement error bound n̄ >= 0 (``--noise``).
    largest_period : bool
        With ``invariant``: also bisect for the largest certified period (False: ``--no-largest-period``).

    Returns
    -------
    Verification
    """
    from runtime.analysis_files import verify as check
    from runtime.stability import report as vf

    paper, beta1, beta2, dv, a, delta, r0, simulate = _numbers(paper, beta1, beta2, dv, a, delta, r0, simulate)
    invariant, period, substeps, noise, largest_period = _numbers(invariant, period, substeps, noise, largest_period)
    if not isinstance(paper, bool) or not isinstance(simulate, bool):
        raise InputError(f"paper and simulate must be True or False, got {paper!r}, {simulate!r}")
    if not isinstance(invariant, bool):
        raise InputError(f"invariant must be True or False, got {invariant!r}")
    if not isinstance(largest_period, bool):
        raise InputError(f"largest_period must be True or False, got {largest_period!r}")
    vf.check_invariant_options(invariant, {"period": period is not None, "substeps": substeps is not None,
                                           "noise": noise is not None, "largest_period": not largest_period},
                               validation.ARGUMENTS)
    specs = vf.group_specs(paper, beta1, beta2, dv, a, delta, r0, validation.ARGUMENTS, substeps, noise)
    if period is not None:
        period = validation.in_range("period", period, 1e-4, 0.1, "s", "T")
    if invariant:
        from runtime.campaign.spec import with_sensor_errors

        specs = with_sensor_errors(specs)
    choice = _figures(figure_format, dpi)
    with _given_folder(report, "report", "verify") as folder, writing_as(choice):  # the folder removed again if refused
        res = check(specs, simulate, folder, invariant, period, largest_period)
    groups = [_typed(VerifiedGroup, g) for g in res["groups"]]
    return Verification(groups, vf.exit_status(res) == 0, folder, res)
