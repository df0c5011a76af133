"""Checking values a user hands in, with messages that name the key path and what is allowed.

Used by the scenario loader and by tasks validating their ``task_params``. Every check
raises :class:`~bt_search.errors.ScenarioError` with a message like
``learning.rounds: expected a positive integer, got -3``.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping
from typing import Any

from bt_search.errors import ScenarioError


def type_name(value: object) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int):
        return "an integer"
    if isinstance(value, float):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return type(value).__name__


def show(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    close = difflib.get_close_matches(word, list(choices), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def check_keys(mapping: Mapping[str, Any], allowed: Iterable[str], where: str) -> None:
    """Reject unknown keys, suggesting the closest allowed one."""
    allowed = list(allowed)
    for key in mapping:
        if key not in allowed:
            prefix = f"{where}." if where else ""
            raise ScenarioError(
                f"{prefix}{key}: unknown key{did_you_mean(str(key), allowed)}; allowed keys: "
                f"{', '.join(sorted(allowed))}"
            )


def check_mapping(value: object, where: str) -> Mapping[str, Any]:
    if not isinstance(value, dict):
        raise ScenarioError(f"{where}: expected a mapping, got {type_name(value)} {show(value)}")
    for key in value:
        if not isinstance(key, str):
            raise ScenarioError(f"{where}: keys must be strings, got {show(key)}")
    return value


def check_number(
    value: object,
    where: str,
    *,
    minimum: float | None = None,
    maximum: float | None = None,
    exclusive_minimum: bool = False,
    integer: bool = False,
) -> float:
    """A finite number (or integer) within the bounds; booleans are not numbers."""
    kind = "an integer" if integer else "a number"
    ok_type = isinstance(value, int) if integer else isinstance(value, int | float)
    if isinstance(value, bool) or not ok_type:
        bounds = _bounds(minimum, maximum, exclusive_minimum)
        raise ScenarioError(f"{where}: expected {kind}{bounds}, got {type_name(value)} "
                            f"{show(value)}")
    assert isinstance(value, int | float)
    if not math.isfinite(value):
        raise ScenarioError(f"{where}: expected a finite number, got {show(value)}")
    low_bad = minimum is not None and (value <= minimum if exclusive_minimum else value < minimum)
    high_bad = maximum is not None and value > maximum
    if low_bad or high_bad:
        bounds = _bounds(minimum, maximum, exclusive_minimum)
        raise ScenarioError(f"{where}: expected {kind}{bounds}, got {show(value)}")
    return float(value) if not integer else value


def check_int(value: object, where: str, *, minimum: int | None = None,
              maximum: int | None = None) -> int:
    is_int = isinstance(value, int) and not isinstance(value, bool)
    if minimum == 1 and not (is_int and value >= 1):  # type: ignore[operator]
        raise ScenarioError(f"{where}: expected a positive integer, got {show(value)}")
    return int(check_number(value, where, minimum=minimum, maximum=maximum, integer=True))


def check_probability(value: object, where: str) -> float:
    return check_number(value, where, minimum=0.0, maximum=1.0)


def check_bool(value: object, where: str) -> bool:
    if not isinstance(value, bool):
        raise ScenarioError(f"{where}: expected true or false, got {type_name(value)} "
                            f"{show(value)}")
    return value


def check_str(value: object, where: str, choices: Iterable[str] | None = None) -> str:
    if not isinstance(value, str) or not value:
        raise ScenarioError(f"{where}: expected a non-empty string, got {type_name(value)} "
                            f"{show(value)}")
    if choices is not None:
        choices = list(choices)
        if value not in choices:
            raise ScenarioError(f"{where}: unknown value {value!r}{did_you_mean(value, choices)}; "
                                f"allowed: {', '.join(choices)}")
    return value


def _bounds(minimum: float | None, maximum: float | None, exclusive: bool) -> str:
    if minimum is not None and maximum is not None:
        return f" in [{_fmt(minimum)}, {_fmt(maximum)}]"
    if minimum is not None:
        return f" {'>' if exclusive else '>='} {_fmt(minimum)}"
    if maximum is not None:
        return f" <= {_fmt(maximum)}"
    return ""


def _fmt(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else str(x)
