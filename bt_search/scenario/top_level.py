"""A scenario's top-level keys, read through a :class:`~bt_search.sections.Section`.

:func:`read_top_level` checks each key alone (the loader then checks ``groups`` and
``default_action`` against the task); run in describe mode it gives the top level's JSON
Schema (:func:`describe_top_level`, completed by :mod:`bt_search.scenario.schema`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from bt_search.errors import ScenarioError
from bt_search.search.settings import (
    EVALUATION_KEYS,
    LEARNING_KEYS,
    EvaluationConfig,
    LearningConfig,
    read_evaluation,
    read_learning,
)
from bt_search.sections import Section, describe

__all__ = ["GROUPS_SCHEMA", "GROUP_KEYS", "SCENARIO_KEYS", "UNSET", "TopLevel",
           "describe_top_level", "read_group", "read_top_level"]

SCENARIO_KEYS = ("name", "description", "task", "seed", "task_params", "groups",
                 "default_action", "learning", "evaluation")
"""The top-level keys of a scenario file."""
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
    return TopLevel(name or "", task_id or "", seed, task_params, learning, evaluation, groups,
                    default)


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


