"""The vehicle as data: a typed, validated description loaded from a TOML file.

The equations in ``model/`` read every vehicle number from a :class:`Vehicle`; nothing about a
particular airframe is written in code. Shipped vehicles live in ``model/vehicles/<name>.toml``
(``b1`` is the baseline of docs/plant.md §7.1); a user adds another by writing a file with the
same keys (docs/howto/vehicle.md) and passing its path.

Units: SI; the file states degrees only where its key ends in ``_deg``. Coefficient tables are
per rad, in Chinese body axes (x1 forward, y1 up, z1 right), referenced to ``moment_area_m2``
with ``span_m`` (roll, yaw) or ``chord_m`` (pitch); damping derivatives use ω̄ = ω·l/(2V).
"""

from __future__ import annotations

import hashlib
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from model import datafiles
from model.units import DEG2RAD

VEHICLE_DIR = Path(__file__).resolve().parent / "vehicles"

#: The 15 coefficient tables of docs/plant.md §7.3, in the order the model stacks them.
TABLES = (
    "mz_a", "mz_dz", "mz_wz",
    "mx_b", "mx_dx", "mx_dy", "mx_wx", "mx_wy",
    "my_b", "my_dy", "my_dx", "my_wy", "my_wx",
    "cz_b", "cz_dy",
)
#: The control-derivative tables that ``control_effectiveness`` multiplies (docs/plant.md §7.1).
CONTROL_TABLES = ("mx_dx", "mx_dy", "my_dx", "my_dy", "mz_dz", "cz_dy")


class VehicleError(ValueError):
    """A vehicle name or file that cannot be used; the message names the file and the field."""


@dataclass(frozen=True)
class LiftFit:
    """CL = c0 + c_alpha·α[deg] + c_mach·exp(k_mach·Ma)  (CAV-H fit, docs/plant.md §7.1)."""

    c0: float
    c_alpha: float
    c_mach: float
    k_mach: float


@dataclass(frozen=True)
class DragFit:
    """CD = c0 + c_alpha2·α[deg]² + c_mach·exp(k_mach·Ma)  (CAV-H fit, docs/plant.md §7.1)."""

    c0: float
    c_alpha2: float
    c_mach: float
    k_mach: float


@dataclass(frozen=True)
class Vehicle:
    """One airframe: mass properties, reference geometry, limits and aerodynamic data.

    Attributes are SI and radians (converted from the file's ``_deg`` keys at load time).
    ``tables[name]`` is a tuple of rows (one per ``table_alpha`` breakpoint [rad]) of values at
    the ``table_mach`` breakpoints.
    """

    name: str
    description: str
    mass: float  # [kg]
    inertia: tuple[float, float, float]  # Jx1, Jy1, Jz1 [kg·m²]
    force_area: float  # S [m²], lift and drag
    moment_area: float  # S_m [m²], moments and side force
    chord: float  # c [m]
    span: float  # b [m]
    deflection_max: tuple[float, float, float]  # [rad]
    alpha_min: float  # [rad]
    alpha_max: float  # [rad]
    lift: LiftFit
    drag: DragFit
    balance_alpha: float  # α_b [rad]
    control_effectiveness: float  # [-]
    table_alpha: tuple[float, ...]  # [rad]
    table_mach: tuple[float, ...]  # [-]
    tables: dict[str, tuple[tuple[float, ...], ...]]
    digest: str  # sha256 of the file's bytes, recorded in the generated manifest
    source: str = ""  # the file it was read from (what its own library is generated from)


def _get(d: dict[str, Any], key: str, where: str, src: str) -> Any:
    if not isinstance(d, dict):
        raise VehicleError(f"{src}: '{where}' must be a table")
    if key not in d:
        raise VehicleError(f"{src}: missing field '{where}.{key}'" if where else f"{src}: missing field '{key}'")
    return d[key]


def _number(value: Any, field: str, src: str, *, positive: bool = False, nonneg: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise VehicleError(f"{src}: field '{field}' must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise VehicleError(f"{src}: field '{field}' must be finite, got {v}")
    if positive and v <= 0.0:
        raise VehicleError(f"{src}: field '{field}' must be > 0, got {v}")
    if nonneg and v < 0.0:
        raise VehicleError(f"{src}: field '{field}' must be >= 0, got {v}")
    return v


def _vector(value: Any, n: int, field: str, src: str, *, positive: bool = False) -> tuple[float, ...]:
    if not isinstance(value, list) or len(value) != n:
        raise VehicleError(f"{src}: field '{field}' must be a list of {n} numbers, got {value!r}")
    return tuple(_number(v, f"{field}[{i}]", src, positive=positive) for i, v in enumerate(value))


def _grid(value: Any, field: str, src: str, scale: float = 1.0) -> tuple[float, ...]:
    """The breakpoints of ``field``, strictly increasing in the file and once multiplied by
    ``scale`` (the model's unit: radians for a ``_deg`` grid), where the interpolation reads them."""
    if not isinstance(value, list) or len(value) < 2:
        raise VehicleError(f"{src}: field '{field}' must be a list of at least 2 breakpoints")
    g = tuple(_number(v, f"{field}[{i}]", src) for i, v in enumerate(value))
    if any(b <= a for a, b in zip(g, g[1:])):
        raise VehicleError(f"{src}: field '{field}' must be strictly increasing, got {list(g)}")
    for a, b in zip(g, g[1:]):
        if not b * scale > a * scale:
            raise VehicleError(f"{src}: field '{field}' must be strictly increasing in the model's unit too: "
                               f"breakpoints {a!r} and {b!r} are one number once converted (x {scale!r}); "
                               "space them further apart")
    return g


#: Every key each section of a vehicle file may hold (the tables of ``moments.tables`` beside).
SECTION_KEYS: dict[str, frozenset[str]] = {
    "mass": frozenset({"mass_kg", "inertia_kg_m2"}),
    "reference": frozenset({"force_area_m2", "moment_area_m2", "chord_m", "span_m"}),
    "limits": frozenset({"alpha_min_deg", "alpha_max_deg", "deflection_max_deg"}),
    "lift": frozenset({"c0", "c_alpha", "c_mach", "k_mach"}),
    "drag": frozenset({"c0", "c_alpha2", "c_mach", "k_mach"}),
    "moments": frozenset({"balance_alpha_deg", "control_effectiveness", "tables"}),
}


def _section(data: dict[str, Any], name: str, src: str) -> dict[str, Any]:
    """Section ``name``: present, a table, and holding no key outside :data:`SECTION_KEYS`."""
    t = _get(data, name, "", src)
    if not isinstance(t, dict):
        raise VehicleError(f"{src}: field '{name}' must be a table, got {t!r}")
    unknown = sorted(set(t) - SECTION_KEYS[name])
    if unknown:
        raise VehicleError(f"{src}: unknown field(s) {[f'{name}.{k}' for k in unknown]}; "
                           f"'{name}' holds {sorted(SECTION_KEYS[name])}")
    return t


def parse_vehicle(data: dict[str, Any], src: str, digest: str = "") -> Vehicle:
    """Validate a parsed vehicle mapping and build a :class:`Vehicle`.

    Raises :class:`VehicleError` naming the first missing or invalid field (``section.key``).
    Unknown keys are rejected at every depth (top level, each section: :data:`SECTION_KEYS`, the
    tables), and every value's type is checked, so a misspelt key cannot be silently ignored.
    """
    known = {"name", "description", "mass", "reference", "limits", "lift", "drag", "moments"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise VehicleError(f"{src}: unknown field(s) {unknown}; expected {sorted(known)}")
    name = _get(data, "name", "", src)
    if not isinstance(name, str) or not name:
        raise VehicleError(f"{src}: field 'name' must be a non-empty string")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise VehicleError(f"{src}: field 'description' must be a string, got {description!r}")
    mass_t, ref, lim, lift_t, drag_t, mom = (_section(data, k, src) for k in
                                             ("mass", "reference", "limits", "lift", "drag", "moments"))
    tab = _get(mom, "tables", "moments", src)
    if not isinstance(tab, dict):
        raise VehicleError(f"{src}: field 'moments.tables' must be a table, got {tab!r}")

    def num(t: dict[str, Any], sec: str, key: str, **kw: bool) -> float:
        return _number(_get(t, key, sec, src), f"{sec}.{key}", src, **kw)

    def vec(t: dict[str, Any], sec: str, key: str, n: int, **kw: bool) -> tuple[float, ...]:
        return _vector(_get(t, key, sec, src), n, f"{sec}.{key}", src, **kw)

    deg = DEG2RAD
    alpha_min, alpha_max = num(lim, "limits", "alpha_min_deg"), num(lim, "limits", "alpha_max_deg")
    if not alpha_min * deg < alpha_max * deg:  # in radians, as the model reads them (two denormals are one)
        raise VehicleError(f"{src}: field 'limits.alpha_min_deg' must be < 'limits.alpha_max_deg' (in radians too), "
                           f"got {alpha_min!r} and {alpha_max!r}")
    dmax = vec(lim, "limits", "deflection_max_deg", 3, positive=True)

    unknown_tab = sorted(set(tab) - set(TABLES) - {"alpha_deg", "mach"})
    if unknown_tab:
        raise VehicleError(f"{src}: unknown table(s) {unknown_tab} in 'moments.tables'")
    ta = _grid(_get(tab, "alpha_deg", "moments.tables", src), "moments.tables.alpha_deg", src, DEG2RAD)
    tm = _grid(_get(tab, "mach", "moments.tables", src), "moments.tables.mach", src)
    tables: dict[str, tuple[tuple[float, ...], ...]] = {}
    for t in TABLES:
        field = f"moments.tables.{t}"
        rows = _get(tab, t, "moments.tables", src)
        if not isinstance(rows, list) or len(rows) != len(ta):
            raise VehicleError(f"{src}: field '{field}' must have {len(ta)} rows (one per alpha_deg)")
        tables[t] = tuple(_vector(r, len(tm), f"{field}[{i}]", src) for i, r in enumerate(rows))

    inertia = vec(mass_t, "mass", "inertia_kg_m2", 3, positive=True)
    return Vehicle(
        name=name,
        description=description,
        mass=num(mass_t, "mass", "mass_kg", positive=True),
        inertia=(inertia[0], inertia[1], inertia[2]),
        force_area=num(ref, "reference", "force_area_m2", positive=True),
        moment_area=num(ref, "reference", "moment_area_m2", positive=True),
        chord=num(ref, "reference", "chord_m", positive=True),
        span=num(ref, "reference", "span_m", positive=True),
        deflection_max=(dmax[0] * deg, dmax[1] * deg, dmax[2] * deg),
        alpha_min=alpha_min * deg,
        alpha_max=alpha_max * deg,
        lift=LiftFit(*(num(lift_t, "lift", k) for k in ("c0", "c_alpha", "c_mach", "k_mach"))),
        drag=DragFit(*(num(drag_t, "drag", k) for k in ("c0", "c_alpha2", "c_mach", "k_mach"))),
        balance_alpha=num(mom, "moments", "balance_alpha_deg") * deg,
        control_effectiveness=num(mom, "moments", "control_effectiveness", positive=True),
        table_alpha=tuple(a * deg for a in ta),
        table_mach=tm,
        tables=tables,
        digest=digest,
        source=src,
    )


#: Vehicles already read, by (file, its modification time and size): a campaign's runs and every
#: step of one run ask for the same file many times, and parsing it costs about 8 ms.
_LOADED: dict[tuple[str, int, int], Vehicle] = {}
#: The file each name or path given to :func:`load_vehicle` resolved to, by the folder it was given in.
_RESOLVED: dict[tuple[str, str], Path] = {}


def load_vehicle(name_or_path: str | Path = "b1") -> Vehicle:
    """Load a shipped vehicle by name (``b1``, case-insensitive) or any vehicle file by path.

    A file read before and unchanged since (same modification time and size) is not parsed again.
    """
    asked = (os.getcwd(), str(name_or_path))  # a relative path means another file in another folder
    path = _RESOLVED.get(asked)
    try:
        # a name resolved before skips the resolution's path checks (a campaign asks once per run)
        if path is None:
            path = datafiles.resolve(name_or_path, VEHICLE_DIR, "vehicle", VehicleError).resolve()
        st = path.stat()
    except OSError:  # gone since: the full resolution names what is wrong
        _RESOLVED.pop(asked, None)
        path = datafiles.resolve(name_or_path, VEHICLE_DIR, "vehicle", VehicleError).resolve()
        st = path.stat()
    _RESOLVED[asked] = path
    key = (str(path), st.st_mtime_ns, st.st_size)
    if key not in _LOADED:
        data, raw = datafiles.read_toml(path, VehicleError)
        _LOADED[key] = parse_vehicle(data, str(path), hashlib.sha256(raw).hexdigest())
    return _LOADED[key]
