"""The commands that are no campaign, computed and their files written, for the command line and the
Python API alike: the atmosphere (``atmosphere``), the open-loop plant run (``plant``), the Theorem 1
verification (``verify``) and the realisation study (``realisation``). ``names``: how the messages
name the settings, the command line's flags (:data:`runtime.validation.FLAGS`) or the API's arguments
(``ARGUMENTS``)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from model.layout import IDX, PLANT_PARAM, PLANT_PARAM_DEFAULT, STATE
from model.units import DEG2RAD
from model.vehicle import load_vehicle
from runtime import atomic_files, strict_json, validation
from runtime.display import Shown, number
from runtime.errors import InputError
from runtime.sim.open_loop_run import Result as OpenLoopResult
from runtime.sim.open_loop_run import Schedule, simulate
from runtime.sim.trim import level_glide

if TYPE_CHECKING:
    from matplotlib.figure import Figure


@dataclass(frozen=True, repr=False)
class Atmosphere(Shown):
    """The US76 atmosphere at one altitude (``python -m runtime atmosphere``; the generated C's
    ``hgv_atmosphere``).

    Attributes
    ----------
    altitude_m : float
        The geometric altitude [m], 0 <= altitude_m <= 86 km (the model's top).
    density_kg_m3 : float
        The air density [kg/m³].
    pressure_Pa : float
        The static pressure [Pa].
    temperature_K : float
        The temperature [K].
    speed_of_sound_m_s : float
        The speed of sound [m/s].
    """

    altitude_m: float
    density_kg_m3: float
    pressure_Pa: float
    temperature_K: float
    speed_of_sound_m_s: float

    def _summary(self) -> tuple[str, list[tuple[str, str]]]:
        return (f"US76 at {self.altitude_m:g} m", [
            ("density", number(self.density_kg_m3, "kg/m³")), ("pressure", number(self.pressure_Pa, "Pa")),
            ("temperature", number(self.temperature_K, "K")),
            ("speed of sound", number(self.speed_of_sound_m_s, "m/s"))])

    def plot(self) -> Figure:
        """The model's profile from 0 to its top (density, log scale, and temperature against altitude),
        with this altitude marked: the generated C evaluated at 173 altitudes."""
        from runtime.backend import binding
        from runtime.plots import subplots

        f = binding.load(auto_build=True)["hgv_atmosphere"]
        z = np.linspace(0.0, validation.Z_TOP, 173)
        rho, temp = np.empty(z.size), np.empty(z.size)
        for k, zk in enumerate(z):
            res = f(altitude=float(zk))
            rho[k], temp[k] = float(res["density"][0]), float(res["temperature"][0])
        fig, (left, right) = subplots(1, 2, figsize=(9, 4.5), sharey=True)
        left.semilogx(rho, z / 1000.0, label="US76 (the model)")
        left.plot(self.density_kg_m3, self.altitude_m / 1000.0, "o", color="tab:red", label=f"{self.altitude_m:g} m")
        left.set_xlabel("density [kg/m³]")
        left.set_ylabel("altitude [km]")
        right.plot(temp, z / 1000.0, label="US76 (the model)")
        right.plot(self.temperature_K, self.altitude_m / 1000.0, "o", color="tab:red", label=f"{self.altitude_m:g} m")
        right.set_xlabel("temperature [K]")
        right.set_ylabel("altitude [km]")
        for ax in (left, right):
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(loc="best", fontsize=8)
        fig.suptitle("the atmosphere", fontsize=10)
        return fig


def atmosphere(altitude: float, name: str = "altitude") -> Atmosphere:
    """US76 at ``altitude`` [m] (refused by ``name`` outside the model), from the generated C."""
    from runtime.backend import binding

    z = validation.altitude(name, _number(name, altitude))
    res = binding.load(auto_build=True)["hgv_atmosphere"](altitude=z)
    return Atmosphere(z, float(res["density"][0]), float(res["pressure"][0]), float(res["temperature"][0]),
                      float(res["speed_of_sound"][0]))


#: Where an open-loop run starts: the level-glide trim at the flight condition, or Table 2's state.
STARTS = ("trim", "table2")


def _number(name: str, value: object) -> float:
    """A real number (not a bool, not a string), finite."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{name} must be a number, got {value!r}")
    return validation.finite(name, float(value))


def _mapping(name: str, value: object) -> dict[str, float]:
    """``value`` as a dict of names to numbers; InputError naming ``name`` when it is not one."""
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise InputError(f"{name} must be a mapping of names to numbers, got {value!r}")
    return {str(k): _number(f"{name} {k}", v) for k, v in value.items()}


def initial_state(start: str, altitude: float | None, speed: float | None, initial: Mapping[str, float],
                  vehicle: str, names: Mapping[str, str] = validation.FLAGS) -> tuple[np.ndarray, np.ndarray]:
    """(x0, trim deflection [rad]) for ``start`` "trim" | "table2" with the ``initial`` states set
    (a state of :data:`model.layout.STATE` in SI and radians, or ``NAME_deg`` in degrees).

    The flight condition defaults to Table 2's (50 km, 5000 m/s); ``trim`` starts wings level on the
    level-glide trim there.
    """
    from runtime.paper.reference import table2_state

    if start not in STARTS:
        raise InputError(f"{names['start_state']} must be one of {list(STARTS)}, got {start!r}")
    x0 = table2_state()
    if altitude is not None:
        x0[IDX["H"]] = _number(names["altitude"], altitude)
    if speed is not None:
        x0[IDX["V"]] = _number(names["speed"], speed)
    trim_delta = np.zeros(3)
    if start == "trim":
        trim = level_glide(load_vehicle(vehicle), x0[IDX["H"]], x0[IDX["V"]])
        x0 = trim.state()
        trim_delta[2] = trim.delta_z
    for k, v in initial.items():
        name = k.removesuffix("_deg")
        if name not in IDX:
            raise InputError(f"{names['initial']}: unknown state '{k}'; use one of {list(STATE)} (an angle as "
                             "NAME_deg in degrees)")
        x0[IDX[name]] = v * DEG2RAD if k.endswith("_deg") else v
    return x0, trim_delta


def schedule(deflections: Sequence[tuple[float, Sequence[float]]], base: np.ndarray,
             name: str = "--deflection") -> Schedule:
    """The deflection schedule: ``base`` [rad] from t = 0, then each (t [s], (dx, dy, dz) [deg]) added
    to ``base`` from t on."""
    if not isinstance(deflections, (list, tuple)):
        raise InputError(f"{name} must be a list of (t_s, (dx_deg, dy_deg, dz_deg)), got {deflections!r}")
    segs = []
    for item in deflections:
        if not isinstance(item, (list, tuple)) or len(item) != 2 or not isinstance(item[1], (list, tuple)):
            raise InputError(f"{name} entries must be (t_s, (dx_deg, dy_deg, dz_deg)), got {item!r}")
        t, d = _number(f"{name} time", item[0]), [_number(f"{name} deflection", v) for v in item[1]]
        if len(d) != 3:
            raise InputError(f"{name} at t = {t:g} s must give 3 deflections DX,DY,DZ, got {len(d)}")
        segs.append((t, list(base + np.radians(d))))
    return Schedule.build(segs, initial=base)


def open_loop(out: Path | None, vehicle: str = "b1", backend: str = "auto", start: str = "trim",
              altitude: float | None = None, speed: float | None = None, initial: Mapping[str, float] | None = None,
              deflections: Sequence[tuple[float, Sequence[float]]] = (), about_trim: bool = False,
              disturbance: Sequence[float] | None = None, params: Mapping[str, float] | None = None,
              duration: float = 20.0, dt: float = 0.02, substeps: int = 1,
              names: Mapping[str, str] = validation.FLAGS) -> tuple[OpenLoopResult, dict[str, Any]]:
    """An open-loop run (``plant``): the result and its summary; with ``out``, ``timeseries.csv``,
    ``open_loop.png`` and ``summary.json`` written there (the summary's ``files``)."""
    from runtime.backend.selection import PLANT_BACKENDS, make_plant

    vehicle = validation.name_or_path(names["vehicle"], vehicle)  # type: ignore[assignment]
    p = list(PLANT_PARAM_DEFAULT)
    for k, v in _mapping(names["params"], params).items():
        if k not in PLANT_PARAM:
            raise InputError(f"{names['params']}: unknown plant parameter '{k}'; use one of {list(PLANT_PARAM)}")
        p[PLANT_PARAM.index(k)] = v
    validation.plant_params(p)
    if backend not in PLANT_BACKENDS:
        raise InputError(f"{names['backend']} must be one of {list(PLANT_BACKENDS)}, got {backend!r}")
    if not isinstance(about_trim, bool):
        raise InputError(f"{names['about_trim']} must be True or False, got {about_trim!r}")
    if about_trim and start != "trim":
        raise InputError(f"{names['about_trim']} needs {names['start_state']} trim")
    x0, trim_delta = initial_state(start, altitude, speed, _mapping(names["initial"], initial), vehicle, names)
    base = trim_delta if about_trim or not deflections else np.zeros(3)
    sched = schedule(deflections, base, names["deflections"])
    md = [0.0, 0.0, 0.0] if disturbance is None else list(validation.vector(names["disturbance"], disturbance, 3))
    plant = make_plant(vehicle, backend)
    res = simulate(plant, x0, sched, md, p, duration, dt, substeps)
    summary: dict[str, Any] = {
        "status": res.status,
        "stopped_at_s": res.stopped_at,
        "vehicle": res.vehicle,
        "backend": res.backend,
        "samples": int(res.t.size),
        "final_time_s": float(res.t[-1]),
        "final_state": {},
        "files": [],
    }
    from runtime.sim.timeseries_csv import result_columns, state_columns, write_csv

    cols = result_columns(res)
    summary["final_state"] = {k: float(v[-1]) for k, v in cols.items() if k in state_columns()}
    if out is not None:
        from runtime.plots.open_loop_figure import open_loop_figure

        summary["files"] = [str(write_csv(out / "timeseries.csv", cols)),
                            str(open_loop_figure(res, out / "open_loop.png"))]
        strict_json.write(out / "summary.json", summary)
    return res, summary


def verify(specs: list[Any], simulate_g0: bool = True, out: Path | None = None, invariant: bool = False,
           period: float | None = None, largest: bool = True) -> dict[str, Any]:
    """Theorem 1's region conditions for each group of ``specs``
    (:func:`runtime.stability.report.group_specs`) and, with ``invariant``, the bounds that hold
    (continuous, sampled at ``period`` [s] with the largest certified period when ``largest``, noisy);
    with ``out``, ``verify.json``, ``verify.md``, ``regions.png`` and ``design.png`` written there."""
    from runtime.stability import report as vf

    report = {"groups": [vf.check_group(s, simulate=simulate_g0, invariant=invariant, period=period, largest=largest)
                         for s in specs]}
    if out is not None:
        from runtime.plots.theorem1_figures import design_figure, regions_figure

        strict_json.write(out / "verify.json", report)
        atomic_files.write_text(out / "verify.md", vf.to_markdown(report))
        checked = [g for g in report["groups"] if g["regions"]]
        if checked:
            regions_figure(checked[0], out / "regions.png")
            design_figure(checked, out / "design.png")
    return report


def realisation(scenario: Any, periods: Sequence[float] | None, out: Path | None,
                names: Mapping[str, str] = validation.FLAGS) -> tuple[dict[str, Any], str]:
    """The realisation study (:func:`runtime.sim.realisation_study.study`) of ``scenario`` (a name, a
    file or a Scenario) at ``periods`` [s] (default 0.02, 0.01, 0.005): the result and its table;
    with ``out``, ``realisation.json`` and ``realisation.txt`` written there."""
    from runtime.sim import scenario as scn
    from runtime.sim.realisation_study import PERIODS, study, table

    sc = scn.check(scenario) if isinstance(scenario, scn.Scenario) else scn.load(scenario)
    if periods is not None and (not isinstance(periods, (list, tuple))
                                or not all(isinstance(T, (int, float)) and not isinstance(T, bool)
                                           and math.isfinite(T) for T in periods)):
        raise InputError(f"{names['periods']} must be a list of controller periods [s], got {periods!r}")
    if periods is not None and not periods:  # an empty list is no request for the default periods
        raise InputError(f"{names['periods']} must name at least one controller period [s], got {periods!r}")
    result = study(sc, tuple(float(T) for T in periods) if periods is not None else PERIODS, names["periods"])
    text = table(result)
    if out is not None:
        strict_json.write(out / "realisation.json", result)
        atomic_files.write_text(out / "realisation.txt", text + "\n")
    return result, text
