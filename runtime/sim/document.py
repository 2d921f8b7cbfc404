"""A scenario document (its parsed TOML) addressed by key, for the campaign's dispersions and for
one-off overrides (``runtime.fly(..., overrides=...)``, ``run --set KEY=VALUE``).

A key is ``name`` (a top-level key: ``duration_s``, ``controller``), ``table.name``
(``plant.moment_scale``, ``disturbance.form``) or ``table.name[i]`` for one element of a list
(``controller_params.cmd_accel_rad_s2[0]``, ``actuator.tau_s[2]``). Values are in the units the
scenario file uses, which each key's suffix says (``_deg``, ``_s``, ``_rad_s``, ``_rad_s2``). A key
the document does not give starts from the schema's default where there is one (:func:`default`).
The document is then parsed like any file, so every value is checked by the one validation layer.
"""

from __future__ import annotations

import functools
import re
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from model import controller_params as cp
from model import datafiles
from model.layout import PLANT_PARAM, PLANT_PARAM_DEFAULT
from runtime.errors import InputError
from runtime.sim import scenario as scn

#: ``[table.]name[index]``.
KEY = re.compile(r"^(?:([a-z_]+)\.)?([A-Za-z_0-9]+)(?:\[([0-9]+)\])?$")
#: Three-element lists of the scenario schema a key may address before the document gives them
#: (they start at these values; plant and controller parameters start at their defaults).
LIST_DEFAULTS = {("actuator", "tau_s"): [0.0] * 3, ("actuator", "rate_limit_rad_s"): [0.0] * 3,
                 ("actuator", "bias_deg"): [0.0] * 3, ("sensor", "bias_deg"): [0.0] * 3,
                 ("sensor", "rate_bias_rad_s"): [0.0] * 3, ("sensor", "noise_deg"): [0.0] * 3,
                 ("sensor", "rate_noise_rad_s"): [0.0] * 3}
#: Scalars of the scenario schema a key may address before the document gives them.
SCALAR_DEFAULTS = {("sensor", "delay"): 0}

Path_ = tuple[str | None, str, int | None]


@functools.lru_cache(maxsize=1024)
def _key_parts(key: str) -> Path_ | None:
    m = KEY.match(key)
    return None if m is None else (m.group(1), m.group(2), None if m.group(3) is None else int(m.group(3)))


def parse_key(key: str, what: str = "key") -> Path_:
    """(table or None, name, index or None) of ``key``; refused by name when it is not of the form."""
    parts = _key_parts(key) if isinstance(key, str) else None  # a campaign parses its keys for every run
    if parts is None:
        raise InputError(f"{what} must look like \"duration_s\", \"plant.moment_scale\" or "
                         f"\"controller_params.cmd_accel_rad_s2[0]\", got {key!r}")
    return parts


def copy_document(doc: Any) -> Any:
    """A copy of a parsed document that shares nothing mutable with it: its tables and lists copied,
    its scalars (numbers, strings, booleans, dates: immutable) shared. ``copy.deepcopy``'s result
    at two fifths of its cost (a campaign copies its base document for every run)."""
    if isinstance(doc, dict):
        return {k: copy_document(v) for k, v in doc.items()}
    if isinstance(doc, list):
        return [copy_document(v) for v in doc]
    return doc


def default(table: str | None, name: str) -> Any:
    """The schema's default of a key a document may leave out (None: it has none)."""
    if table == "plant" and name in PLANT_PARAM:
        return PLANT_PARAM_DEFAULT[PLANT_PARAM.index(name)]
    if (table, name) in LIST_DEFAULTS:
        return list(LIST_DEFAULTS[(table, name)])  # type: ignore[index]
    if (table, name) in SCALAR_DEFAULTS:
        return SCALAR_DEFAULTS[(table, name)]  # type: ignore[index]
    if table == "controller_params" and name in cp.BY_KEY:
        vals = [float(v) for v in cp.DEFAULT[cp.slice_of(cp.BY_KEY[name].name)]]
        return vals if len(vals) > 1 else vals[0]
    return None


def is_factor(table: str | None, name: str) -> bool:
    """True for a factor key: a plant parameter that multiplies a vehicle quantity (its default 1, the
    vehicle as it is), so that a campaign disperses it relative to the base's value."""
    return table == "plant" and name in PLANT_PARAM and "_scale" in name \
        and PLANT_PARAM_DEFAULT[PLANT_PARAM.index(name)] == 1.0


def current(doc: dict[str, Any], key: str, where: str, error: type[InputError] = InputError) -> Any:
    """What ``doc`` gives ``key`` (the whole list for an indexed key), else the schema's default;
    ``error`` (its message starting with ``where``) when there is neither or the index is missing."""
    table, name, i = parse_key(key)
    t = doc if table is None else doc.get(table, {})
    if not isinstance(t, dict):
        raise error(f"{where} key '{key}': [{table}] is not a table in the scenario")
    cur = t.get(name, default(table, name))
    if cur is None and table == "controller_params" and name in cp.RENAMED:
        raise error(f"{where} key '{key}': {name} is written {cp.RENAMED[name]} (its unit, "
                    f"{cp.ENTRY[name].unit}, in its name)")
    if cur is None:
        place = "at the top level" if table is None else f"in [{table}]"
        raise error(f"{where} key '{key}': the scenario has no '{name}' {place} and it has no default")
    if i is not None and (not isinstance(cur, list) or i >= len(cur)):
        raise error(f"{where} key '{key}': {name} has no element {i}")
    return cur


def plain(value: Any) -> Any:
    """``value`` with numpy scalars and arrays as the Python numbers and lists a TOML file gives
    (``np.float32(2.0)`` is the number 2.0, an array a list), so that a value is taken as a
    number whatever made it; anything else as it is."""
    if isinstance(value, np.generic) or (isinstance(value, np.ndarray) and value.ndim == 0):
        return value.item()
    if isinstance(value, (np.ndarray, list, tuple)):
        return [plain(v) for v in value]
    return value


def apply(doc: dict[str, Any], key: str, value: Any, op: str = "set", where: str = "override",
          error: type[InputError] = InputError) -> None:
    """Set ``key`` of ``doc`` to ``value`` (``op`` "set"; a number set on a list sets every element)
    or multiply its current value by ``value`` ("scale": each element of a list), in place; an
    indexed key changes one element."""
    table, name, i = parse_key(key)
    value = plain(value)
    t0 = doc if table is None else doc.get(table, {})
    if op == "set" and i is None and isinstance(t0, dict) and name not in t0 and default(table, name) is None:
        # a key the document leaves out and the schema has no default for (``disturbance.omega_rad_s``
        # of a constant disturbance): set, it replaces nothing; the parser judges it
        (doc if table is None else doc.setdefault(table, {}))[name] = value
        return
    cur = current(doc, key, where, error)
    t = doc if table is None else doc.setdefault(table, {})
    if i is None:
        if op == "scale":
            t[name] = [float(c) * value for c in cur] if isinstance(cur, list) else float(cur) * value
        elif isinstance(cur, list) and isinstance(value, (int, float)) and not isinstance(value, bool):
            t[name] = [value] * len(cur)
        else:
            t[name] = value
    else:
        lst = list(cur)
        lst[i] = float(lst[i]) * value if op == "scale" else value
        t[name] = lst


def load(name_or_path: str | Path) -> dict[str, Any]:
    """A shipped scenario's or a scenario file's document (malformed TOML refused by name)."""
    p = datafiles.resolve(name_or_path, scn.SCENARIO_DIR, "scenario", scn.ScenarioError)
    data, _ = datafiles.read_toml(p, scn.ScenarioError)
    return copy_document(scn.with_vehicle_beside(data, p))


def value_of(text: str) -> Any:
    """A ``--set`` value: a TOML value (``0.07``, ``[1, 2, 3]``, ``"sine"``, ``true``), else the bare text."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def overridden(name_or_path: str | Path, overrides: dict[str, Any]) -> scn.Scenario:
    """The scenario with each ``key: value`` of ``overrides`` set, parsed (and so checked) like a file."""
    doc = load(name_or_path)
    for key, value in overrides.items():
        apply(doc, key, value, where="override")
    return scn.parse(doc, f"{Path(str(name_or_path)).name} with {', '.join(overrides) or 'no overrides'}")
