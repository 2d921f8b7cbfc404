"""A closed-loop flight: :func:`load_scenario`, :func:`fly` and its result :class:`Flight`."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from runtime import validation
from runtime.api._common import _numbers, _overrides
from runtime.sim import document, values
from runtime.sim import scenario as scn
from runtime.sim.closed_loop_run import ClosedLoopResult
from runtime.sim.timeseries_csv import closed_loop_columns

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure


@dataclass
class Flight:
    """One closed-loop run (``python -m runtime run``): its scenario, its samples and its metrics.

    Attributes
    ----------
    scenario : runtime.sim.scenario.Scenario
        The scenario flown (with its overrides, checked).
    result : runtime.sim.closed_loop_run.ClosedLoopResult
        The samples: time [s], state (SI and rad), deflections [rad], telemetry.
    metrics : dict
        The ``metrics.json`` content (:doc:`/reference/metrics`): each key's unit in its name.

    Examples
    --------
    >>> f = runtime.fly("nominal", overrides={"duration_s": 2.0})
    >>> f.metrics["controller"], bool(f.result.t[-1] < 2.0)
    ('neso', True)
    """

    scenario: scn.Scenario
    result: ClosedLoopResult = field(repr=False)  # thousands of samples: ``to_pandas()`` shows them
    metrics: dict[str, Any] = field(repr=False)

    __eq__ = values.fields_equal  # the samples compared by their elements, an undefined (NaN) metric equal to itself

    def to_pandas(self) -> pd.DataFrame:
        """The time series as a table: a row per sample, the ``timeseries.csv`` columns (units in
        the names: ``t_s``, ``alpha_rad``, ``delta_x_rad``, ``x1r_gammaV_rad``, ...)."""
        import pandas as pd

        return pd.DataFrame(closed_loop_columns(self.result))

    def plot(self) -> Figure:
        """One figure of the run: the attitude against the command and the filtered reference, and
        the deflections against their limits (degrees over seconds)."""
        from runtime.plots.closed_loop_figures import overview

        return overview(self.result)

    def save(self, out: str | Path) -> Path:
        """Write ``timeseries.csv``, ``metrics.json`` and the paper's figures into ``out``; returns it."""
        from runtime.run_files import write_files

        return write_files(self.result, self.metrics, validation.output_dir("out", out))


def load_scenario(name_or_path: str | Path = "nominal", overrides: Mapping[str, Any] | None = None
                  ) -> scn.Scenario:
    """A shipped scenario by name or a scenario file, with ``overrides`` set and checked.

    Parameters
    ----------
    name_or_path : str or Path
        A shipped scenario (``nominal``, ``backstepping``, ``low-fast``, ``cleared``, ``governed``)
        or a scenario file.
    overrides : mapping, optional
        Scenario keys and their values, in the file's units.

    Returns
    -------
    runtime.sim.scenario.Scenario

    Examples
    --------
    >>> runtime.load_scenario("nominal", {"duration_s": 5.0}).duration
    5.0
    """
    ov = _overrides(_numbers(overrides))
    if not ov:
        return scn.load(name_or_path)
    return document.overridden(name_or_path, ov)


def fly(scenario: str | Path | scn.Scenario = "nominal", controller: str | None = None, backend: str = "run",
        overrides: Mapping[str, Any] | None = None) -> Flight:
    """Fly a scenario (``python -m runtime run``; its ``--out`` is :meth:`Flight.save`).

    Parameters
    ----------
    scenario : str, Path or runtime.sim.scenario.Scenario
        A shipped name, a file, or a Scenario, which is checked by its file's rules first
        (:func:`runtime.sim.scenario.check`).
    controller : str, optional
        "neso" or "backstepping" (default: the scenario's).
    backend : str
        "run" (the generated whole-run C call), "step" (the C step per period) or "casadi"
        (CasADi's own evaluation).
    overrides : mapping, optional
        Scenario keys and their values (see the module docstring); a name or a file only.

    Returns
    -------
    Flight

    Examples
    --------
    >>> f = runtime.fly("nominal", controller="backstepping", overrides={"duration_s": 2.0})
    >>> f.metrics["controller"], f.metrics["status"]
    ('backstepping', 'ok')
    """
    from runtime.run_files import fly_scenario

    return Flight(*fly_scenario(scenario, controller, backend, _overrides(_numbers(overrides)) or None))
