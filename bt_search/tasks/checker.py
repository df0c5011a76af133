"""The plug-in author's checker: :func:`check_task` (like Gymnasium's ``check_env``).

It runs a task's episodes the way the learner will and holds them to the
:class:`~bt_search.tasks.base.Task` contract:

- every action and condition of its groups (and its ``runnable_leaves``) can be built and
  ticked, alone under a fallback, in every runtime, and its default action is one of them;
- the runtimes agree tick by tick on the task's own leaves: for the manual design and a few
  random trees of its grammar, every runtime (``fast``, ``py_trees``, and ``btcpp`` when
  behaviortreepy is installed) gives the same root status every tick, the same leaf ticks
  and halts (:mod:`bt_search.runtime.differential`, as in the differential tests), and the
  same :class:`~bt_search.tasks.base.EpisodeResult`;
- episodes are deterministic: the same tree and seed give the same result twice (reward,
  activated nodes, info, and every tick).

The first failure raises :class:`~bt_search.errors.TaskCheckError` naming the tree, the
seed, the runtime and the field that differs.
"""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Sequence

import numpy as np

from bt_search.errors import GrammarError, TaskCheckError
from bt_search.grammar.core import make_grammar
from bt_search.grammar.rollout import random_tree
from bt_search.runtime.differential import Recorder, Run, first_difference
from bt_search.runtime.runner import RUNTIMES
from bt_search.tasks.base import EpisodeResult, Task, runnable_leaves
from bt_search.tree.model import Kind, Tree, action, condition, fallback

Episode = tuple[EpisodeResult, list[Run]]


def available_runtimes() -> tuple[str, ...]:
    """The runtimes this machine can run: ``fast``, ``py_trees``, and ``btcpp`` when its
    binding (behaviortreepy) is installed."""
    found = importlib.util.find_spec("behaviortreepy") is not None
    return tuple(r for r in RUNTIMES if r != "btcpp" or found)


def check_task(task: object, *, trees: int = 5, seed: int = 0,
               runtimes: Sequence[str] | None = None) -> None:
    """Check that ``task`` keeps the :class:`~bt_search.tasks.base.Task` contract (see the
    module docstring); raise :class:`~bt_search.errors.TaskCheckError` at the first breach.

    ``trees`` random trees of the task's grammar (drawn with ``numpy.random.default_rng(
    seed)``, each with its own world seed) are run besides the manual design and one tree per
    leaf; ``runtimes`` (default: :func:`available_runtimes`) are held to the first of them.
    """
    if not isinstance(task, Task):
        missing = [n for n in ("groups", "default_action", "manual_tree", "episode")
                   if not hasattr(task, n)]
        raise TaskCheckError(f"check_task: {type(task).__name__} is not a Task: it has no "
                             f"{', '.join(missing)}")
    chosen = tuple(available_runtimes() if runtimes is None else runtimes)
    for r in chosen:
        if r not in RUNTIMES:
            raise TaskCheckError(f"check_task: unknown runtime {r!r}; allowed: "
                                 f"{', '.join(RUNTIMES)}")
    if not chosen:
        raise TaskCheckError("check_task: runtimes: give at least one")
    try:
        grammar = make_grammar("structured", task.groups, task.default_action)
    except GrammarError as e:
        raise TaskCheckError(f"check_task: its groups and default action make no grammar: "
                             f"{e}") from None
    rng = np.random.default_rng(seed)
    for tree in _leaf_trees(task):
        _check_tree(task, tree, int(rng.integers(2**31)), chosen, leaf=True)
    cases = [] if task.manual_tree is None else [task.manual_tree]
    cases += [random_tree(grammar, rng) for _ in range(trees)]
    for tree in cases:
        _check_tree(task, tree, int(rng.integers(2**31)), chosen, leaf=False)


def _leaf_trees(task: Task) -> list[Tree]:
    """One tree per declared leaf: ``? ( [a] )`` for an action, ``? ( (c) )`` for a
    condition."""
    actions = {a for g in task.groups for a in g.actions}
    conditions = {c for g in task.groups for c in g.conditions}
    more_actions, more_conditions = runnable_leaves(task)
    default = task.default_action
    if default is not None and default not in actions | more_actions:
        raise TaskCheckError(f"check_task: default action {default!r} is in no group; "
                             f"actions: {', '.join(sorted(actions))}")
    return ([fallback(action(a)) for a in sorted(actions | more_actions)]
            + [fallback(condition(c)) for c in sorted(conditions | more_conditions)])


def _episode(task: Task, tree: Tree, seed: int, runtime: str) -> Episode:
    """The episode's result and the record of every runner it built."""
    recorder = Recorder()
    try:
        with recorder.recording():
            result = task.episode(tree, seed, runtime)
    except Exception as e:
        raise TaskCheckError(f"check_task: tree '{tree}', seed {seed}, runtime {runtime}: the "
                             f"episode raised {type(e).__name__}: {e}") from e
    where = f"tree '{tree}', seed {seed}, runtime {runtime}"
    if not isinstance(result, EpisodeResult):
        raise TaskCheckError(f"check_task: {where}: episode returned {type(result).__name__}; "
                             "expected an EpisodeResult")
    if not isinstance(result.reward, (int, float)) or math.isnan(result.reward):
        raise TaskCheckError(f"check_task: {where}: reward {result.reward!r}; expected a "
                             "number (not NaN)")
    if not recorder.runs:
        raise TaskCheckError(f"check_task: {where}: the episode built no runner (build it "
                             "with bt_search.runtime.runner.build_runner)")
    return result, recorder.runs


def _difference(a: Episode, b: Episode) -> str | None:
    """The first field in which episode ``b`` differs from ``a``, or None."""
    (ra, runs_a), (rb, runs_b) = a, b
    if ra.reward != rb.reward:
        return f"reward {ra.reward!r} vs {rb.reward!r}"
    if ra.activated != rb.activated:
        return (f"activated nodes {sorted(ra.activated ^ rb.activated)[:3]} in one only")
    if dict(ra.info) != dict(rb.info):
        keys = sorted(set(ra.info) | set(rb.info))
        key = next(k for k in keys if ra.info.get(k) != rb.info.get(k))
        return f"info[{key!r}] {ra.info.get(key)!r} vs {rb.info.get(key)!r}"
    if len(runs_a) != len(runs_b):
        return f"runners built {len(runs_a)} vs {len(runs_b)}"
    for k, (x, y) in enumerate(zip(runs_a, runs_b, strict=True)):
        found = first_difference(x, y)
        if found is not None:
            return found if len(runs_a) == 1 else f"runner {k + 1}: {found}"
    return None


def _check_tree(task: Task, tree: Tree, seed: int, runtimes: tuple[str, ...],
                leaf: bool) -> None:
    first = runtimes[0]
    reference = _episode(task, tree, seed, first)
    if leaf:
        path, node = next((p, n) for p, n in tree.nodes() if n.kind.is_leaf)
        made = any(("tick", path) in events for run in reference[1]
                   for _, _, events in run.calls)
        if not made:
            raise TaskCheckError(f"check_task: {_kind(node.kind)} {node.name!r}: never "
                                 f"ticked in its episode (tree '{tree}', seed {seed}, "
                                 f"runtime {first})")
    again = _episode(task, tree, seed, first)
    found = _difference(reference, again)
    if found is not None:
        raise TaskCheckError(f"check_task: not deterministic: tree '{tree}', seed {seed}, "
                             f"runtime {first}, run twice: {found}")
    for runtime in runtimes[1:]:
        found = _difference(reference, _episode(task, tree, seed, runtime))
        if found is not None:
            raise TaskCheckError(f"check_task: runtimes disagree: tree '{tree}', seed "
                                 f"{seed}: {first} vs {runtime}: {found}")


def _kind(kind: Kind) -> str:
    return "action" if kind is Kind.ACTION else "condition"
