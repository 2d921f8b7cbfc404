"""Hypothesis strategies that mutate a parsed TOML document: rename a key at any depth, replace a
value at any depth with one of another type or out of range, delete a key (shared by the scenario
and vehicle parser property tests)."""

from __future__ import annotations

import copy
from typing import Any

from hypothesis import strategies as st

Path_ = tuple[str, ...]


def key_paths(doc: dict[str, Any], prefix: Path_ = ()) -> list[Path_]:
    """Every key's path in ``doc``, tables included, depth first."""
    out: list[Path_] = []
    for k, v in doc.items():
        out.append((*prefix, k))
        if isinstance(v, dict):
            out.extend(key_paths(v, (*prefix, k)))
    return out


def _parent(doc: dict[str, Any], path: Path_) -> dict[str, Any]:
    d = doc
    for k in path[:-1]:
        d = d[k]
    return d


#: Values of every TOML type and the awkward numbers.
HOSTILE_VALUES = st.one_of(
    st.text(max_size=8), st.booleans(), st.integers(-10**30, 10**30),
    st.sampled_from([float("nan"), float("inf"), -float("inf"), 1e308, -1e308, 5e-324, 0.0, -0.0, -1.0]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=12),
    st.lists(st.text(max_size=3), max_size=3),
    st.dictionaries(st.text(max_size=5), st.integers(), max_size=3),
)


@st.composite
def misspelt(draw: st.DrawFn, doc: dict[str, Any]) -> tuple[dict[str, Any], str]:
    """``doc`` with one key at any depth renamed to a name no schema knows; the new name."""
    d = copy.deepcopy(doc)
    path = draw(st.sampled_from(key_paths(d)))
    parent = _parent(d, path)
    new = path[-1] + draw(st.sampled_from(["_", "s", "_x", "2"]))
    parent[new] = parent.pop(path[-1])
    return d, new


@st.composite
def retyped(draw: st.DrawFn, doc: dict[str, Any]) -> dict[str, Any]:
    """``doc`` with the value at one path (any depth) replaced by a hostile value."""
    d = copy.deepcopy(doc)
    path = draw(st.sampled_from(key_paths(d)))
    _parent(d, path)[path[-1]] = draw(HOSTILE_VALUES)
    return d


@st.composite
def element_retyped(draw: st.DrawFn, doc: dict[str, Any]) -> dict[str, Any]:
    """``doc`` with one element of one list value replaced by a hostile value."""
    d = copy.deepcopy(doc)
    lists = [p for p in key_paths(d) if isinstance(_parent(d, p)[p[-1]], list) and _parent(d, p)[p[-1]]]
    path = draw(st.sampled_from(lists))
    seq = _parent(d, path)[path[-1]]
    i = draw(st.integers(0, len(seq) - 1))
    if isinstance(seq[i], list) and seq[i] and draw(st.booleans()):
        seq[i][draw(st.integers(0, len(seq[i]) - 1))] = draw(HOSTILE_VALUES)
    else:
        seq[i] = draw(HOSTILE_VALUES)
    return d


@st.composite
def deleted(draw: st.DrawFn, doc: dict[str, Any]) -> dict[str, Any]:
    """``doc`` without one key (any depth)."""
    d = copy.deepcopy(doc)
    path = draw(st.sampled_from(key_paths(d)))
    del _parent(d, path)[path[-1]]
    return d


def any_mutation(doc: dict[str, Any]) -> st.SearchStrategy[dict[str, Any]]:
    """``doc`` with one value retyped (at any depth, or one list element) or one key deleted."""
    return st.one_of(retyped(doc), element_retyped(doc), deleted(doc))
