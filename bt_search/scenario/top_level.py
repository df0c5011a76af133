"""A scenario's top-level keys, read through a :class:`~bt_search.sections.Section`.

:func:`read_top_level` checks each key alone (the loader then checks ``groups`` and
``default_action`` against the task); run in describe mode it gives the top level's JSON
Schema (:func:`describe_top_level`, completed by :mod:`bt_search.scenario.schema`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from bt_search.checks import type_name
from bt_search.errors import GrammarError, ScenarioError
from bt_search.grammar.declared import EXTENDS, GrammarSpec, parse_lines
from bt_search.search.settings import (
    EVALUATION_KEYS,
    LEARNING_KEYS,
    EvaluationConfig,
    LearningConfig,
    read_evaluation,
    read_learning,
)
from bt_search.sections import Section, describe

__all__ = ["GRAMMAR_KEYS", "GROUPS_SCHEMA", "GROUP_KEYS", "SCENARIO_KEYS", "UNSET",
           "TopLevel", "describe_top_level", "read_grammar", "read_group", "read_top_level"]

SCENARIO_KEYS = ("name", "description", "task", "seed", "task_params", "groups",
                 "default_action", "grammar", "learning", "evaluation")
"""The top-level keys of a scenario file."""
GRAMMAR_KEYS = ("extends", "ordered", "depth", "productions")
"""The keys of ``grammar`` (:mod:`bt_search.grammar.declared`)."""
GROUP_KEYS = ("name", "actions", "conditions")
"""The keys of one item of ``groups``."""
UNSET: Any = object()
"""What :class:`TopLevel` holds for ``groups`` or ``default_action`` when the key is absent."""


@dataclass(frozen=True)
class TopLevel:
    """The top-level keys of a scenario, each checked alone (``groups`` and
    ``default_action`` raw: they are checked against the task)."""

    name: str
    task_id: str
    seed: int
    task_params: Mapping[str, Any]
    learning: LearningConfig
    evaluation: EvaluationConfig
    groups: Any
    default_action: Any
    grammar: GrammarSpec | None = None


def read_top_level(s: Section) -> TopLevel:
    """The top level of a scenario from the section ``s`` (its schema in describe mode)."""
    s.require("name", "task")
    name = s.text("name", "", doc="the scenario's name (run folders are named after it)")
    s.text("description", doc="what the scenario is for")
    task_id = s.text("task", "", doc="a registered task id")
    seed = s.count("seed", 0, 0, 2**32 - 1, doc="run seed: worlds, search, everything "
                   "derives from it")
    task_params = s.mapping("task_params", doc="the task's parameters, validated by the task")
    learning = read_learning(s.section("learning", LEARNING_KEYS, doc="how the search runs"))
    evaluation = read_evaluation(s.section("evaluation", EVALUATION_KEYS,
                                           doc="held-out evaluation worlds"))
    groups = s.value("groups", UNSET, GROUPS_SCHEMA, doc="the robot's capabilities in groups "
                     "(default: the task's groups)")
    default = s.value("default_action", UNSET, {"type": ["string", "integer", "null"],
                                                 "minLength": 1},
                      doc="an action of the groups, the tree's last resort (default: the "
                      "task's; null for none)")
    grammar = read_grammar(s.section("grammar", GRAMMAR_KEYS, doc="productions the scenario "
                                     "declares, beyond or instead of the paper's Table I"))
    return TopLevel(name or "", task_id or "", seed, task_params, learning, evaluation, groups,
                    default, grammar)


def read_grammar(g: Section) -> GrammarSpec | None:
    """The ``grammar`` section (None when absent; the productions are checked against the
    groups when the grammar is built)."""
    extends = g.choice("extends", "table-i", EXTENDS,
                       doc="table-i: add to the paper's Table I over the groups; none: the "
                       "productions are the whole grammar (they define <S>)")
    ordered = g.value("ordered", [], {**_NAMES, "type": ["array", "null"]},
                      doc="groups whose actions are listed in the order they can follow one "
                      "another (<seq:G> keeps that order)")
    depth = g.count("depth", 1, 0, 8, doc="how deep <seq:G>'s guarded blocks "
                    "? ( <Cv:G> -> ( ... ) ) may nest")
    productions = g.value("productions", None, {"type": "string", "minLength": 1,
                                                "examples": ["<s+> ::= <s> <s> <s+>"]},
                          doc="lines '<name> ::= symbols | symbols', one string (a YAML "
                          "block: 'productions: |')")
    if g.described is None and not g.data:
        return None
    g.require("productions", message="a grammar needs its productions: lines "
              "'<name> ::= symbols | symbols'")
    if g.described is not None:
        return None
    where = g.path("productions")
    if not isinstance(productions, str) or not productions.strip():
        raise ScenarioError(f"{where}: expected a string of lines '<name> ::= symbols', got "
                            f"{type_name(productions)}")
    if ordered is None:
        ordered = []
    if not isinstance(ordered, list) or not all(isinstance(x, str) for x in ordered):
        raise ScenarioError(f"{g.path('ordered')}: expected a list of group names")
    try:
        lines = parse_lines(productions, where)
    except GrammarError as e:
        raise ScenarioError(str(e)) from None
    return GrammarSpec(lines, extends, tuple(dict.fromkeys(ordered)), depth)


def describe_top_level() -> dict[str, Any]:
    """The JSON Schema of a scenario's top level, ``task_params`` any mapping: the reader
    :func:`read_top_level` run in describe mode."""
    return describe(read_top_level, "", SCENARIO_KEYS, nullable=False)


def read_group(g: Section, i: int, seen_names: set[str]) -> tuple[str, object, object]:
    """One item of ``groups``: its name, and its actions and conditions unchecked."""
    name = g.text("name", doc="the group's name (default g1, g2, ... by position)") or f"g{i + 1}"
    if name in seen_names:
        raise ScenarioError(f"{g.where}.name: duplicate group name {name!r}")
    seen_names.add(name)
    g.require("actions", message="a group needs at least one action")
    actions = g.value("actions", None, {**_NAMES, "minItems": 1},
                      doc="the task's actions in this group")
    conditions = g.value("conditions", None, {**_NAMES, "type": ["array", "null"]},
                         doc="the task's conditions in this group")
    return name, actions, conditions


_NAMES: dict[str, Any] = {"type": "array", "uniqueItems": True,
                          "items": {"type": ["string", "integer"], "minLength": 1}}
GROUPS_SCHEMA: dict[str, Any] = {
    "type": ["array", "null"], "minItems": 1,
    "items": describe(lambda g: read_group(g, 0, set()), "groups[]", GROUP_KEYS,
                      nullable=False)}
"""What ``groups`` looks like; which names a group may hold is the task's to say."""


