"""Running a tree: the runner protocol shared by the py_trees and the fast runtimes.

Semantics (DESIGN.md section 3, classic reactive behavior trees): a fallback ticks its
children left to right and returns the first SUCCESS or RUNNING, else FAILURE; a sequence
returns the first FAILURE or RUNNING, else SUCCESS; every tick starts again at the first
child; an action that was RUNNING and is no longer reached is halted, right after the node
that pre-empted it returns. Conditions return SUCCESS or FAILURE only.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from typing import Protocol

from bt_search.runtime.leaf import LeafFactory, Status
from bt_search.tree.model import Path, Tree

RUNTIMES = ("fast", "py_trees", "btcpp")


class TreeRunner(Protocol):
    """A tree bound to its leaves, ready to tick."""

    def tick(self) -> Status:
        """Tick the root once and return its status."""
        ...

    def halt(self) -> None:
        """Halt whatever is running (at the end of an episode)."""
        ...

    def activated(self) -> frozenset[Path]:
        """Paths of every node ticked at least once since the runner was built."""
        ...


BuildHook = Callable[[Tree, LeafFactory, str], TreeRunner]
"""What :func:`build_runner` hands its arguments to inside :func:`building_through`."""

_hook: ContextVar[BuildHook | None] = ContextVar("bt_search_build_hook", default=None)


@contextmanager
def building_through(hook: BuildHook) -> Iterator[None]:
    """Inside the block (in this thread or task), :func:`build_runner` returns what ``hook``
    returns for its arguments; ``hook`` itself may call :func:`build_runner` for the real
    runner. Internal: how :class:`~bt_search.runtime.differential.Recorder` records a task's
    episodes without the task's help."""
    token = _hook.set(hook)
    try:
        yield
    finally:
        _hook.reset(token)


def build_runner(tree: Tree, factory: LeafFactory, runtime: str = "fast") -> TreeRunner:
    """Bind ``tree`` to leaves made by ``factory`` in the chosen runtime."""
    hook = _hook.get()
    if hook is not None:
        token = _hook.set(None)
        try:
            return hook(tree, factory, runtime)
        finally:
            _hook.reset(token)
    if runtime == "fast":
        from bt_search.runtime.fast import FastRunner

        return FastRunner(tree, factory)
    if runtime == "py_trees":
        from bt_search.runtime.pytrees import PyTreesRunner

        return PyTreesRunner(tree, factory)
    if runtime == "btcpp":
        from bt_search.runtime.btcpp import BtCppRunner

        return BtCppRunner(tree, factory)
    raise ValueError(f"unknown runtime {runtime!r}: expected one of {', '.join(RUNTIMES)}")
