"""The project's exception hierarchy.

Every error a user can cause by what they hand in (a scenario file, a tree, a command-line
argument) is a :class:`UserInputError`; the command line prints its message on one line and
exits with status 2. Messages name where the problem is (file, key path or text position),
the bad value, and what is allowed.
"""

from __future__ import annotations


class BtSearchError(Exception):
    """Base class of every error raised on purpose by bt_search."""


class UserInputError(BtSearchError):
    """Bad input from the user: printed on one line, exit status 2."""


class TreeSyntaxError(UserInputError):
    """Tree text that does not parse; the message names the position and the token."""

    def __init__(self, message: str, position: int | None = None, source: str | None = None):
        where = ""
        if source:
            where += f"{source}: "
        if position is not None:
            where += f"position {position}: "
        super().__init__(where + message)
        self.position = position


class ScenarioError(UserInputError):
    """A scenario file (or task parameters) that does not validate."""


class UnknownTaskError(ScenarioError):
    """A task id that is not registered."""


class RunFolderError(UserInputError):
    """A run folder that cannot be used (``learn``'s ``out``, ``resume``'s ``folder``).

    ``path`` and ``problem`` are kept apart so the command line can name its own flag
    (``--out PATH: ...``, ``--resume PATH: ...``)."""

    def __init__(self, path: str, problem: str):
        super().__init__(f"run folder {path}: {problem}")
        self.path, self.problem = path, problem


class GrammarError(UserInputError):
    """Groups or a tree that do not fit the grammar."""


class EvaluationError(BtSearchError, RuntimeError):
    """An episode failed where no failure may be scored (held-out evaluation: ``evaluate``,
    ``calibration``, ``transfer``, ``ablation``). A RuntimeError too, as it was before it
    had its own class. (During learning a failed evaluation is scored, not raised.)"""


class TaskCheckError(BtSearchError):
    """A task that breaks the Task contract (:func:`bt_search.tasks.checker.check_task`);
    the message names the tree, the seed, the runtime and what differs."""
