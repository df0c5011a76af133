"""Finding tasks by id: lazy ``"module:attr"`` entry points (like Gymnasium's ``register``).

Built in: ``multiplication``. Other packages register tasks through the
``[project.entry-points."bt_search.tasks"]`` table of their pyproject.toml (marine_sim
registers ``marine`` that way), so a third-party simulator plugs in the same way. The
target is a :data:`~bt_search.tasks.base.TaskFactory`: ``factory(task_params) -> Task``.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from importlib.metadata import entry_points

from bt_search.checks import did_you_mean
from bt_search.errors import UnknownTaskError
from bt_search.tasks.base import Task, TaskFactory

ENTRY_POINT_GROUP = "bt_search.tasks"

_BUILT_IN = {"multiplication": "bt_search.tasks.multiplication:make_task",
             "pickplace": "bt_search.tasks.pickplace.task:make_task"}
_registered: dict[str, str] = {}


def register(task_id: str, target: str) -> None:
    """Register ``task_id`` to the factory named by ``"module:attr"`` (imported on first use)."""
    if ":" not in target:
        raise ValueError(f"expected 'module:attr', got {target!r}")
    _registered[task_id] = target


def task_ids() -> dict[str, str]:
    """Every known task id with its ``"module:attr"`` target."""
    found = dict(_BUILT_IN)
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        found[ep.name] = ep.value
    found.update(_registered)
    return found


def factory(task_id: str) -> TaskFactory:
    """The factory for ``task_id``; an unknown id gets a "did you mean" error."""
    known = task_ids()
    if task_id not in known:
        raise UnknownTaskError(
            f"unknown task {task_id!r}{did_you_mean(task_id, known)}; known tasks: "
            f"{', '.join(sorted(known))}"
        )
    module_name, _, attr = known[task_id].partition(":")
    module = importlib.import_module(module_name)
    made: TaskFactory = getattr(module, attr)
    return made


def make(task_id: str, params: Mapping[str, object] | None = None) -> Task:
    """Build the task ``task_id`` from its ``task_params``."""
    return factory(task_id)(dict(params or {}))
