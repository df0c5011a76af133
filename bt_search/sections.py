"""Reading one mapping of a scenario with typed getters, and describing it as JSON Schema.

A :class:`Section` has two modes, and every rule about a key is written once, in the getter
call that reads it:

- *read* (``Section(value, where, allowed)``): keys outside ``allowed`` are refused; each
  getter returns the checked value under its key (the checks of :mod:`bt_search.checks`, so
  errors are one line naming ``where.key``), or its default when the key is absent;
- *describe* (:func:`describe`): the same getter calls record the key's JSON Schema (type,
  bounds, choices, default, a one-line description) and return the default, so running a
  section's reader in describe mode yields that section's schema.

In describe mode a number or count getter returns its default tagged with its key path
(:func:`bt_search.json_schema.described`): a bound taken from another key
(``s.num("x", 0.0, maximum=width)``) is then described as that key, not frozen at its
default. Rules between keys (a sum, an order, a physical limit) stay checks in the reader,
after the getters; describe mode runs them on the defaults, which pass.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from bt_search.checks import (
    check_bool,
    check_int,
    check_keys,
    check_mapping,
    check_number,
    check_probability,
    check_str,
    show,
    type_name,
)
from bt_search.errors import ScenarioError
from bt_search.json_schema import Json, described, nullable, number_schema, plain

__all__ = ["Section", "describe", "distribution", "join_path"]

def join_path(where: str, key: str) -> str:
    """The key path of ``key`` under ``where`` (``where`` empty: the top level)."""
    return f"{where}.{key}" if where else key


class Section:
    """One mapping at key path ``where`` (None: empty), refusing keys not in ``allowed``.

    Each getter returns the default when the key is absent and raises
    :class:`~bt_search.errors.ScenarioError` naming ``where.key`` when the value is bad; in
    describe mode (:meth:`describing`) it records the key's schema and returns the default.
    ``doc`` is the key's one-line description (else looked up in the describer's ``docs``).
    """

    def __init__(self, value: object, where: str, allowed: Sequence[str]):
        self.where = where
        self.allowed = tuple(allowed)
        self.data: Mapping[str, Any] = {} if value is None else check_mapping(value, where)
        check_keys(self.data, self.allowed, where)
        self.described: dict[str, _Entry] | None = None
        self.required: list[str] = []
        self.docs: Mapping[str, str] = {}
        self.nullable = True

    @classmethod
    def describing(cls, where: str, allowed: Sequence[str], *,
                   docs: Mapping[str, str] | None = None, nullable: bool = True) -> Section:
        """An empty section in describe mode (``docs``: key path -> description)."""
        made = cls(None, where, allowed)
        made.described = {}
        made.docs = docs or {}
        made.nullable = nullable
        return made

    def path(self, key: str) -> str:
        """The key path of ``key`` in this section."""
        return join_path(self.where, key)

    def has(self, key: str) -> bool:
        return key in self.data

    # --- scalar getters ------------------------------------------------------------------------
    def num(self, key: str, default: float, *, minimum: float | None = 0.0,
            maximum: float | None = None, positive: bool = False, doc: str = "") -> float:
        """A number in ``[minimum, maximum]`` (None: unbounded; ``positive``: > minimum)."""
        if self._note(key, number_schema(minimum, maximum, positive, False), default, doc):
            return described(float(default), self.path(key))
        if key not in self.data:
            return default
        return float(check_number(self.data[key], self.path(key), minimum=minimum,
                                  maximum=maximum, exclusive_minimum=positive))

    def num_or_none(self, key: str, *, minimum: float | None = 0.0, positive: bool = False,
                    doc: str = "") -> float | None:
        """Like :meth:`num`, or None when absent or null (no limit)."""
        if self._note(key, nullable(number_schema(minimum, None, positive, False)), None, doc):
            return None
        value = self.data.get(key)
        if value is None:
            return None
        return check_number(value, self.path(key), minimum=minimum, exclusive_minimum=positive)

    def span(self, key: str, default: float, *, minimum: float | None = 0.0,
             maximum: float | None = None, positive: bool = False, integer: bool = False,
             doc: str = "") -> tuple[float, float]:
        """A value or a range: a number (returned as ``(v, v)``) or a list ``[lo, hi]`` with
        ``lo <= hi``, each in ``[minimum, maximum]`` (``positive``: > minimum; ``integer``:
        whole numbers); a world seed draws a ranged value uniformly from it."""
        one = number_schema(minimum, maximum, positive, integer)
        note = one.pop("note", "")
        schema: Json = {"oneOf": [one, {"type": "array", "items": one, "minItems": 2,
                                        "maxItems": 2}]}
        schema["note"] = " ".join(x for x in (note, "(a number, or a range [lo, hi] drawn per "
                                          "world)") if x)
        if self._note(key, schema, default, doc):
            d = described(float(default), self.path(key))
            return (d, d)
        if key not in self.data:
            return (default, default)
        value, where = self.data[key], self.path(key)
        if not isinstance(value, list):
            v = float(check_number(value, where, minimum=minimum, maximum=maximum,
                                   exclusive_minimum=positive, integer=integer))
            return (v, v)
        if len(value) != 2:
            raise ScenarioError(f"{where}: expected a number or a range [lo, hi], got "
                                f"{type_name(value)} {show(value)}")
        lo, hi = (float(check_number(v, f"{where}[{i}]", minimum=minimum, maximum=maximum,
                                     exclusive_minimum=positive, integer=integer))
                  for i, v in enumerate(value))
        if lo > hi:
            raise ScenarioError(f"{where}: expected a range [lo, hi] with lo <= hi, got "
                                f"{show(value)}")
        return (lo, hi)

    def positive(self, key: str, default: float, *, doc: str = "") -> float:
        """A number > 0."""
        return self.num(key, default, minimum=0.0, positive=True, doc=doc)

    def prob(self, key: str, default: float, *, doc: str = "") -> float:
        """A probability in [0, 1]."""
        if self._note(key, number_schema(0.0, 1.0, False, False), default, doc):
            return described(float(default), self.path(key))
        if key not in self.data:
            return default
        return check_probability(self.data[key], self.path(key))

    def count(self, key: str, default: int, minimum: int = 0, maximum: int | None = 10_000, *,
              doc: str = "") -> int:
        """An integer in ``[minimum, maximum]`` (``maximum`` None: unbounded)."""
        if self._note(key, number_schema(minimum, maximum, False, True), default, doc):
            return described(default, self.path(key))
        if key not in self.data:
            return default
        return check_int(self.data[key], self.path(key), minimum=minimum, maximum=maximum)

    def count_or_none(self, key: str, *, minimum: int = 0, maximum: int | None = None,
                      doc: str = "") -> int | None:
        """Like :meth:`count`, or None when absent or null (no limit)."""
        if self._note(key, nullable(number_schema(minimum, maximum, False, True)), None, doc):
            return None
        value = self.data.get(key)
        if value is None:
            return None
        return check_int(value, self.path(key), minimum=minimum, maximum=maximum)

    def flag(self, key: str, default: bool, *, doc: str = "") -> bool:
        """A boolean."""
        if self._note(key, {"type": "boolean"}, default, doc):
            return default
        return check_bool(self.data.get(key, default), self.path(key))

    def text(self, key: str, default: str | None = None, *, doc: str = "") -> str | None:
        """A non-empty string (None when absent and no default)."""
        if self._note(key, {"type": "string", "minLength": 1}, default, doc):
            return default
        if key not in self.data:
            return default
        return check_str(self.data[key], self.path(key))

    def choice(self, key: str, default: str, choices: Iterable[str], *, doc: str = "") -> str:
        """One of ``choices``."""
        choices = list(choices)
        if self._note(key, {"type": "string", "enum": choices}, default, doc):
            return default
        return check_str(self.data.get(key, default), self.path(key), choices)

    def value(self, key: str, default: Any, schema: Json, *, doc: str = "") -> Any:
        """The raw value (checked by the caller, whose rules ``schema`` can only outline)."""
        if self._note(key, dict(schema), _UNSET, doc):
            return default
        return self.data.get(key, default)

    def require(self, *keys: str, message: str = "required key is missing") -> None:
        """Refuse the section if any of ``keys`` is absent (``path: message``)."""
        if self.described is not None:
            self.required += [k for k in keys if k not in self.required]
            return
        for key in keys:
            if key not in self.data:
                raise ScenarioError(f"{self.path(key)}: {message}")

    # --- nested getters ------------------------------------------------------------------------
    def section(self, key: str, allowed: Sequence[str], *, doc: str = "") -> Section:
        """The mapping under ``key`` (empty when absent or null)."""
        if self.described is not None:
            child = Section.describing(self.path(key), allowed, docs=self.docs)
            self._note(key, child, _UNSET, doc)
            return child
        return Section(self.data.get(key), self.path(key), allowed)

    def mapping(self, key: str, *, doc: str = "") -> Mapping[str, Any]:
        """Any mapping with string keys under ``key`` (empty when absent or null)."""
        if self._note(key, {"type": ["object", "null"]}, _UNSET, doc):
            return {}
        value = self.data.get(key)
        return {} if value is None else check_mapping(value, self.path(key))

    def items(self, key: str, allowed: Sequence[str], *, what: str,
              doc: str = "") -> Iterator[Section]:
        """The list under ``key`` (empty when absent or null), each item a mapping read as a
        section ``key[i]``; ``what`` names an item in the error for a non-list. In describe
        mode it yields one section, whose schema is the items'."""
        if self.described is not None:
            item = Section.describing(f"{self.path(key)}[]", allowed, docs=self.docs,
                                      nullable=False)
            self._note(key, {"type": ["array", "null"], "items": item}, _UNSET, doc)
            yield item
            return
        value = self.data.get(key)
        if value is None:
            return
        if not isinstance(value, list):
            raise ScenarioError(f"{self.path(key)}: expected a list of {what}, got "
                                f"{type_name(value)} {show(value)}")
        for i, item_value in enumerate(value):
            yield Section(item_value, f"{self.path(key)}[{i}]", allowed)

    def int_list(self, key: str, default: tuple[int, ...], *, minimum: int = 0,
                 doc: str = "") -> tuple[int, ...]:
        """A non-empty list of distinct integers >= ``minimum`` (absent or null: default)."""
        schema = {"type": ["array", "null"], "minItems": 1, "uniqueItems": True,
                  "items": {"type": "integer", "minimum": minimum}}
        if self._note(key, schema, list(default), doc):
            return default
        where, value = self.path(key), self.data.get(key)
        if value is None:
            return default
        if not isinstance(value, list) or not value:
            raise ScenarioError(f"{where}: expected a non-empty list of integers >= {minimum}, "
                                f"got {value!r}")
        out = tuple(check_int(v, f"{where}[{i}]", minimum=minimum) for i, v in enumerate(value))
        if len(set(out)) != len(out):
            raise ScenarioError(f"{where}: duplicate entries in {list(out)}")
        return out

    def distribution(self, key: str, names: Sequence[str], default: Sequence[float], *,
                     doc: str = "") -> tuple[float, ...]:
        """A mapping giving a probability for every one of ``names`` (no more, no fewer),
        summing to 1 (absent: ``default``); the probabilities in ``names`` order."""
        if self.described is not None:
            child = Section.describing(self.path(key), names, docs=self.docs, nullable=False)
            child.require(*names)
            for n in names:
                child.prob(n, 0.0)
            self._note(key, child, dict(zip(names, default, strict=True)),
                       doc or "probabilities summing to 1")
            return tuple(default)
        if key not in self.data:
            return tuple(default)
        return distribution(self.data[key], self.path(key), names)

    # --- describe mode -------------------------------------------------------------------------
    def _note(self, key: str, schema: Json | Section, default: Any, doc: str) -> bool:
        """In describe mode, record ``key``'s schema and say so; in read mode, False."""
        if self.described is None:
            return False
        if key not in self.allowed:
            raise ValueError(f"{self.path(key)}: read by the section's reader but not in its "
                             "allowed keys")
        note = schema.pop("note", "") if isinstance(schema, dict) else ""
        doc = " ".join(x for x in (doc or self.docs.get(self.path(key), ""), note) if x)
        self.described[key] = _Entry(schema, default, doc)
        return True

    def schema(self) -> Json:
        """The JSON Schema of what the getters recorded (describe mode only)."""
        if self.described is None:
            raise ValueError(f"{self.where or 'the top level'}: not in describe mode")
        props: Json = {}
        for key in self.allowed:
            entry = self.described.get(key)
            if entry is None:
                props[key] = {"$comment": "not described by the section's reader"}
                continue
            prop = {"description": entry.doc} if entry.doc else {}
            prop.update(_resolve(entry.schema))
            types = prop.get("type", ())
            if not (entry.default is _UNSET or key in self.required
                    or (entry.default is None and "null" not in types)):
                prop["default"] = plain(entry.default)
            props[key] = prop
        out: Json = {"type": ["object", "null"] if self.nullable else "object",
                     "properties": props, "additionalProperties": False}
        if self.required:
            out["required"] = list(self.required)
        return out


def describe(reader: Callable[[Section], object], where: str, allowed: Sequence[str], *,
             docs: Mapping[str, str] | None = None, nullable: bool = True) -> Json:
    """The JSON Schema of the mapping ``reader`` reads (at key path ``where``, keys
    ``allowed``): ``reader`` run once on a section in describe mode."""
    section = Section.describing(where, allowed, docs=docs, nullable=nullable)
    reader(section)
    return section.schema()


def distribution(value: object, where: str, names: Sequence[str]) -> tuple[float, ...]:
    """The probabilities ``value`` gives ``names`` (each one given, summing to 1), in order."""
    section = Section(value, where, names)
    missing = [n for n in names if n not in section.data]
    if missing:
        raise ScenarioError(f"{where}: missing {', '.join(missing)}: give a probability for each "
                            f"of {', '.join(names)}")
    probs = tuple(section.prob(n, 0.0) for n in names)
    if abs(sum(probs) - 1.0) > 1e-6:
        raise ScenarioError(f"{where}: probabilities must sum to 1, got {sum(probs):.6g}")
    return probs


_UNSET: Any = object()


@dataclass
class _Entry:
    """What describe mode recorded for one key."""

    schema: Json | Section
    default: Any
    doc: str


def _resolve(entry: Json | Section) -> Json:
    if isinstance(entry, Section):
        return entry.schema()
    return {k: _resolve(v) if isinstance(v, Section) else v for k, v in entry.items()}
