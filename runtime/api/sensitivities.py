"""Which uncertainty matters: the Sobol indices of a spec's robustness margin and metrics
(:func:`sensitivity`, :class:`Sensitivity`; ``python -m runtime sensitivity``)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from runtime import atomic_files, strict_json
from runtime.api._common import ScenarioName, SpecLike, _given_folder, _numbers, _spec
from runtime.campaign.engine import check_engine
from runtime.display import Shown

if TYPE_CHECKING:
    from matplotlib.figure import Figure


@dataclass(repr=False)
class Sensitivity(Shown):
    """Variance-based global sensitivity of a spec (``python -m runtime sensitivity``,
    :mod:`runtime.clearance.sensitivity`).

    Attributes
    ----------
    spec : str
        The campaign spec's name.
    controller : str
        The controller flown.
    base_runs : int
        The design's base points N (the runs: N · (inputs + 2)).
    evaluations : int
        The runs flown.
    inputs : list of str
        The dispersed quantities (the spec's continuous dispersions), by their table columns.
    outputs : dict
        Per output (``robustness`` and each metric): ``indices``, per input its ``first`` and
        ``total`` Sobol index with their bootstrap ``first_interval`` and ``total_interval`` (90 %);
        or ``undefined_runs`` where the output is undefined in some runs, or ``constant`` (its value)
        where it is the same in every run.
    pass_rate_A : float
        The spec's pass rate over the design's independent draws (its first N runs).
    out : Path or None
        The folder of ``sensitivity.json`` and ``sensitivity.md``.
    raw : dict
        The ``sensitivity.json`` content.
    """

    spec: str
    controller: str
    base_runs: int
    evaluations: int
    inputs: list[str]
    outputs: dict[str, Any]
    pass_rate_A: float
    out: Path | None = None
    raw: dict[str, Any] = field(repr=False, default_factory=dict)

    def _summary(self) -> tuple[str, list[tuple[str, str]]]:
        rows = []
        for name, r in self.outputs.items():
            if "indices" not in r:
                rows.append((name, f"undefined in {r['undefined_runs']} runs" if "undefined_runs" in r
                             else f"{r['constant']:.4g} in every run"))
                continue
            top = sorted(r["indices"].items(), key=lambda kv: -kv[1]["total"])[:3]
            rows.append((name, ", ".join(f"{k} S_T {v['total']:.2f}" for k, v in top)))
        return f"{self.spec} ({self.controller}): Sobol indices from {self.evaluations} runs", rows

    def plot(self, output: str = "robustness", top: int = 8, ax: Any = None) -> Figure:
        """The ``top`` inputs of ``output`` by total index: first and total order as bars with their
        90 % bootstrap intervals; ``ax``: a matplotlib axes (default: a new figure)."""
        import numpy as np

        from runtime.errors import InputError
        from runtime.plots import result_figures as rf

        if output not in self.outputs or "indices" not in self.outputs[output]:
            raise InputError(f"output must be one of {[k for k, v in self.outputs.items() if 'indices' in v]}, "
                             f"got {output!r}")
        fig, (axes,) = rf.axes_for(ax, 1, (9, 4.8))
        ranked = sorted(self.outputs[output]["indices"].items(), key=lambda kv: -kv[1]["total"])[:top]
        x = np.arange(len(ranked))
        for k, (key, label) in enumerate((("first", "first order S"), ("total", "total order S_T"))):
            v = np.array([r[key] for _, r in ranked])
            lo = np.array([r[f"{key}_interval"][0] for _, r in ranked])
            hi = np.array([r[f"{key}_interval"][1] for _, r in ranked])
            axes.bar(x + (k - 0.5) * 0.38, v, width=0.38, label=label,
                     yerr=np.vstack([np.maximum(v - lo, 0), np.maximum(hi - v, 0)]), capsize=3)
        axes.set_xticks(x, [n for n, _ in ranked], rotation=25, ha="right", fontsize=8)
        axes.set_xlabel("dispersed quantity (its table column) [-]")
        axes.set_ylabel(f"Sobol index of {output} [-]")
        axes.set_title(f"{self.spec} ({self.controller}): {self.evaluations} runs, 90 % bootstrap intervals",
                       fontsize=10)
        axes.grid(True, axis="y", alpha=0.3)
        axes.legend(fontsize=8)
        return fig


def sensitivity(spec: SpecLike = "standard", controller: str = "neso", base_runs: int = 256,
                metrics: Sequence[str] | None = None, out: str | Path | None = None, workers: int | None = None,
                scheduler: str | None = None, *, scenario: ScenarioName | None = None,
                overrides: Mapping[str, Any] | None = None) -> Sensitivity:
    """The Sobol indices (first and total order, Martinez's estimator, bootstrap intervals) of the
    spec's robustness margin and ``metrics`` (``python -m runtime sensitivity``).

    Parameters
    ----------
    spec : str, Path or CampaignSpec
        The campaign spec whose continuous dispersions are the inputs.
    controller : str
        One of the spec's controllers (default ``"neso"``).
    base_runs : int
        The design's base points N, 8 to 100,000: N · (inputs + 2) runs (default 256).
    metrics : sequence of str, optional
        Campaign table columns beside the robustness margin (default: the bank settling time and
        the sideslip peak).
    out : str or Path, optional
        A folder for ``sensitivity.json`` and ``sensitivity.md`` (default: none written).
    workers, scheduler
        Where the runs fly, as :func:`run_campaign` takes them.
    scenario, overrides
        Another base scenario and changes to it, as :func:`run_campaign` takes them.

    Returns
    -------
    Sensitivity

    Examples
    --------
    >>> s = runtime.sensitivity("standard", base_runs=16, workers=1, overrides={"duration_s": 12.0})
    >>> s.evaluations, sorted(s.outputs)
    (288, ['bank_settling_time_s', 'robustness', 'sideslip_peak_deg'])
    """
    return _sensitivity(spec, controller, base_runs, metrics, out, workers, scheduler, scenario, overrides, None)


def _sensitivity(spec: SpecLike, controller: str, base_runs: int, metrics: Sequence[str] | None,
                 out: str | Path | None, workers: int | None, scheduler: str | None, scenario: ScenarioName | None,
                 overrides: Mapping[str, Any] | None, progress: Any) -> Sensitivity:
    from runtime.clearance import sensitivity as sn

    base_runs, workers, overrides = _numbers(base_runs, workers, overrides)
    check_engine(workers, scheduler)
    s = _spec(spec, None, scenario, overrides)
    with _given_folder(out, "out", "sensitivity") as folder:
        res = sn.sensitivity(s, controller, base_runs, sn.DEFAULT_METRICS if metrics is None else list(metrics),
                             workers, scheduler, progress=progress)
        if folder is not None:
            strict_json.write(folder / "sensitivity.json", res)
            atomic_files.write_text(folder / "sensitivity.md", sn.markdown(res))
    return Sensitivity(res["spec"], res["controller"], res["base_runs"], res["evaluations"], res["inputs"],
                       res["outputs"], res["pass_rate_A"], folder, res)
