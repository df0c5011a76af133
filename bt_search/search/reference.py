"""The improvement reference: the reward Algorithm 2's backward-edge gate compares against.

The paper adds backward edges when a rollout's f > 0: its rewards count what a tree achieved,
so doing nothing scores 0. A task with costs (every f < 0) declares its own reference
(``learning.improvement_reference``): ``zero`` (the paper's, the default), ``idle`` (the
reward of the task's do-nothing tree, :func:`~bt_search.tasks.base.idle_tree`, on the
training worlds) or a number.
"""

from __future__ import annotations

from bt_search.errors import UserInputError
from bt_search.search.types import EvaluateBatch
from bt_search.tasks.base import idle_tree


def reference_reward(setting: str | float, task: object, task_id: str,
                     evaluate: EvaluateBatch) -> float:
    """The reference by ``setting``; for ``idle``, the do-nothing tree is evaluated with
    ``evaluate`` (a distinct evaluation like any other: 0 if the budget is already spent)."""
    if not isinstance(setting, str):
        return setting
    if setting == "zero":
        return 0.0
    idle = idle_tree(task)
    if idle is None:
        raise UserInputError(f"learning.improvement_reference: idle needs a task that declares "
                             f"its do-nothing tree (idle_tree); {task_id!r} does not: give a "
                             "number")
    got = evaluate([str(idle)])
    return got[0].reward if got else 0.0
