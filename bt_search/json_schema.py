"""JSON Schema fragments that describe mode (:mod:`bt_search.sections`) assembles: the
dialect, defaults tagged with the key path they were read from, bounded numbers, and plain
JSON values."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

__all__ = ["DIALECT", "DescribedFloat", "DescribedInt", "Json", "described", "nullable",
           "number_schema", "plain"]

DIALECT = "https://json-schema.org/draft/2020-12/schema"
"""The JSON Schema dialect of every schema made here."""

Json = dict[str, Any]


class DescribedFloat(float):
    """A float default returned in describe mode; ``key_path``: the key it was read from."""

    key_path: str


class DescribedInt(int):
    """An int default returned in describe mode; ``key_path``: the key it was read from."""

    key_path: str


def described(value: float, key_path: str) -> Any:
    """``value`` (an int stays an int) remembering ``key_path``, so a bound taken from it is
    described as that key rather than frozen at its default."""
    made: DescribedFloat | DescribedInt = (
        DescribedInt(value) if isinstance(value, int) else DescribedFloat(value))
    made.key_path = key_path
    return made


def number_schema(minimum: float | None, maximum: float | None, exclusive: bool,
                  integer: bool) -> Json:
    """The schema of a bounded number; a bound read from another key becomes a note."""
    out: Json = {"type": "integer" if integer else "number"}
    notes = []
    for bound, word, name in ((minimum, "more than" if exclusive else "at least",
                               "exclusiveMinimum" if exclusive else "minimum"),
                              (maximum, "at most", "maximum")):
        if bound is None:
            continue
        path = getattr(bound, "key_path", None)
        if path is None:
            out[name] = plain(bound)
        else:
            notes.append(f"{word} {path}")
    if notes:
        out["note"] = f"({', '.join(notes)})"
    return out


def nullable(schema: Json) -> Json:
    """``schema`` that also allows null."""
    return {**schema, "type": [schema["type"], "null"]}


def plain(value: Any) -> Any:
    """``value`` as plain JSON types (described defaults are float and int subclasses)."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        return int(value) if value.is_integer() and abs(value) < 2**53 else float(value)
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    raise TypeError(f"not a JSON value: {value!r}")
