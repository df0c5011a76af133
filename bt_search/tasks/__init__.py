"""Tasks: the contract a domain (simulator) keeps, its registry and its checker.

Public here (for plug-in authors): :class:`Task`, :class:`EpisodeResult`,
:class:`CalibratedTask`, :data:`TaskFactory`, :data:`ParamsSchema`, :func:`register`,
:func:`make` and :func:`check_task`. The built-in tasks' modules are internal.
"""

from bt_search.tasks.base import CalibratedTask, EpisodeResult, ParamsSchema, Task, TaskFactory
from bt_search.tasks.checker import check_task
from bt_search.tasks.registry import make, register

__all__ = ["CalibratedTask", "EpisodeResult", "ParamsSchema", "Task", "TaskFactory",
           "check_task", "make", "register"]
