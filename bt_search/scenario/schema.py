"""The JSON Schema (draft 2020-12) of scenario files, for editors and other tools.

Made from the validator's own readers run in describe mode (:mod:`bt_search.sections`): the
top level (:func:`~bt_search.scenario.top_level.describe_top_level`, ``learning`` and
``evaluation`` included), and each registered task's ``task_params`` from the task's
:data:`~bt_search.tasks.base.ParamsSchema` hook (:func:`bt_search.tasks.registry.params_schema`),
chosen by ``task`` with one ``if``/``then`` per task id. A task without the hook gets any
mapping. What JSON Schema cannot say (rules between keys, names a task offers) stays in the
validator only.
"""

from __future__ import annotations

from typing import Any

from bt_search.json_schema import DIALECT
from bt_search.scenario.top_level import describe_top_level
from bt_search.tasks import registry

__all__ = ["SCHEMA_ID", "scenario_schema"]

SCHEMA_ID = "https://bt-search.invalid/scenario.schema.json"
"""The schema's ``$id`` (a name, not a place to fetch it from)."""


def scenario_schema(task_id: str | None = None) -> dict[str, Any]:
    """The scenario file schema: every registered task, or only ``task_id`` (then ``task``
    must be it). An unknown ``task_id`` raises
    :class:`~bt_search.errors.UnknownTaskError`."""
    ids = sorted(registry.task_ids()) if task_id is None else [task_id]
    params = {tid: registry.params_schema(tid) for tid in ids}
    top = describe_top_level()
    props = top["properties"]
    props["task"] = {**props["task"], "enum": ids}
    defs = {f"task_params.{tid}": {"description": f"task_params of the task {tid!r}", **p}
            for tid, p in params.items() if p is not None}
    if task_id is not None:
        if defs:
            props["task_params"] = {"description": props["task_params"].get("description", ""),
                                    "$ref": f"#/$defs/task_params.{task_id}"}
        body = top
    else:
        body = {**top, "allOf": [
            {"if": {"properties": {"task": {"const": tid}}, "required": ["task"]},
             "then": {"properties": {"task_params": {"$ref": f"#/$defs/task_params.{tid}"}}}}
            for tid in ids if f"task_params.{tid}" in defs]}
    title = "bt-search scenario" + (f" (task {task_id})" if task_id else "")
    return {"$schema": DIALECT, "$id": SCHEMA_ID, "title": title,
            "description": "A bt-search scenario file (YAML): the task, its parameters, the "
            "robot's groups, and the learning and evaluation settings.", **body, "$defs": defs}
