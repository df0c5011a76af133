"""What the learner needs to know about a learning problem (a scenario satisfies it)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol

from bt_search.grammar.declared import GrammarSpec
from bt_search.grammar.groups import Group
from bt_search.search.settings import LearningConfig
from bt_search.tasks.base import Task


class LearningProblem(Protocol):
    """The task to learn for (its id, parameters and the built task), the capabilities the
    grammar is built from, the run seed and the learning settings.
    :class:`bt_search.scenario.loader.Scenario` is one."""

    @property
    def name(self) -> str: ...

    @property
    def task(self) -> Task: ...

    @property
    def task_id(self) -> str: ...

    @property
    def task_params(self) -> Mapping[str, Any]: ...

    @property
    def seed(self) -> int: ...

    @property
    def groups(self) -> tuple[Group, ...]: ...

    @property
    def default_action(self) -> str | None: ...

    @property
    def learning(self) -> LearningConfig: ...

    @property
    def grammar(self) -> GrammarSpec | None:
        """The grammar the problem declares (None: the paper's Table I)."""
