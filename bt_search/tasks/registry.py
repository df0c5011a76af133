"""Finding tasks by id: lazy ``"module:attr"`` entry points (like Gymnasium's ``register``).

Built in: ``multiplication``. Other packages register tasks through the
``[project.entry-points."bt_search.tasks"]`` table of their pyproject.toml (marine_sim
registers ``marine`` that way), so a third-party simulator plugs in the same way. The
target is a :data:`~bt_search.tasks.base.TaskFactory`: ``factory(task_params) -> Task``.

A task may also say what its ``task_params`` look like, for ``bt-search schema``: a
:data:`~bt_search.tasks.base.ParamsSchema` registered under the task's id in the
``[project.entry-points."bt_search.task_schemas"]`` table (marine_sim:
``marine = "marine_sim.params.marine:params_schema"``) or through :func:`register`.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from importlib.metadata import entry_points
from typing import Any

from bt_search.checks import did_you_mean
from bt_search.errors import UnknownTaskError
from bt_search.tasks.base import ParamsSchema, Task, TaskFactory

ENTRY_POINT_GROUP = "bt_search.tasks"
SCHEMA_ENTRY_POINT_GROUP = "bt_search.task_schemas"

_BUILT_IN = {"multiplication": "bt_search.tasks.multiplication:make_task",
             "pickplace": "bt_search.tasks.pickplace.task:make_task"}
_BUILT_IN_SCHEMAS = {"multiplication": "bt_search.tasks.multiplication:params_schema",
                     "pickplace": "bt_search.tasks.pickplace.task:params_schema"}
_registered: dict[str, str] = {}
_registered_schemas: dict[str, str | None] = {}


def register(task_id: str, target: str, schema: str | None = None) -> None:
    """Register ``task_id`` to the factory named by ``"module:attr"`` (imported on first use),
    and its :data:`~bt_search.tasks.base.ParamsSchema` named the same way (None: none, even
    if an entry point gave the id one)."""
    for name in (target, schema):
        if name is not None and ":" not in name:
            raise ValueError(f"expected 'module:attr', got {name!r}")
    _registered[task_id] = target
    _registered_schemas[task_id] = schema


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
    made: TaskFactory = _load(known[task_id])
    return made


def params_schema(task_id: str) -> dict[str, Any] | None:
    """The JSON Schema of task ``task_id``'s ``task_params`` (None: the task gives none)."""
    factory(task_id)  # an unknown id gets the same error as when building the task
    found: dict[str, str | None] = dict(_BUILT_IN_SCHEMAS)
    for ep in entry_points(group=SCHEMA_ENTRY_POINT_GROUP):
        found[ep.name] = ep.value
    found.update(_registered_schemas)
    target = found.get(task_id)
    if target is None:
        return None
    describe: ParamsSchema = _load(target)
    return dict(describe())


def _load(target: str) -> Any:
    module_name, _, attr = target.partition(":")
    return getattr(importlib.import_module(module_name), attr)


def make(task_id: str, params: Mapping[str, object] | None = None) -> Task:
    """Build the task ``task_id`` from its ``task_params``."""
    return factory(task_id)(dict(params or {}))
