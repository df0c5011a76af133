"""The fast runtime: a tree compiled to plain Python closures.

Same semantics as the py_trees conversion (a differential test holds them to identical
per-tick root statuses, leaf tick and halt sequences and activated nodes), without
py_trees' per-node bookkeeping and logging. Each composite remembers which child returned
RUNNING last tick; when a different child decides the tick, that running child's subtree is
halted right away, which is where py_trees stops it too.

What a tick costs is a call per node reached and little else:

- a composite calls its children's ``tick`` directly, leaves included (no wrapper per
  leaf), and halts its running child directly when a child before it decides the tick: a
  child that returned RUNNING on its last tick is running, so it needs no flag of its own
  (a running child that is reached again and finishes needs no halt; only an action at
  the root keeps a flag, for :meth:`FastRunner.halt`);
- activation is kept per composite as the highest child index any tick reached: a child
  was ticked exactly when its parent was and the parent got that far (a not-decorator's
  child whenever the decorator was), so :meth:`FastRunner.activated` rebuilds the set from
  those marks and whether the root was ever ticked.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Final

from bt_search.runtime.leaf import Leaf, LeafFactory, Status
from bt_search.tree.model import Kind, Path, Tree

_SUCCESS: Final = Status.SUCCESS
_FAILURE: Final = Status.FAILURE
_RUNNING: Final = Status.RUNNING

TickFn = Callable[[], Status]
HaltFn = Callable[[], None]


@functools.lru_cache(maxsize=1024)
def _plan(tree: Tree) -> tuple[tuple[Path, ...], tuple[Tree, ...], tuple[tuple[int, ...], ...]]:
    """The nodes of ``tree`` in pre-order: their paths, the nodes, each one's children's
    indices (trees are immutable values, so equal trees share one plan)."""
    nodes = list(tree.nodes())
    index = {p: i for i, (p, _) in enumerate(nodes)}
    children = tuple(tuple(index[(*p, j)] for j in range(len(n.children))) for p, n in nodes)
    return tuple(p for p, _ in nodes), tuple(n for _, n in nodes), children


class FastRunner:
    """A compiled tree: ``tick()`` runs it once, ``activated()`` lists the ticked nodes.

    Compiling needs no recursion (the leaves are made in pre-order, then the closures from
    the leaves up); a tick recurses one call per level (at most
    :data:`~bt_search.tree.model.MAX_DEPTH`).
    """

    def __init__(self, tree: Tree, factory: LeafFactory):
        paths, nodes, children = _plan(tree)
        self._paths = paths
        self._nodes = nodes
        self._children = children
        self._reached = [-1] * len(nodes)
        """Per composite: the highest child index a tick has reached (-1: none yet)."""
        self._ticked = False
        leaves = [factory(n.kind, n.name) if n.kind.is_leaf else None for n in nodes]
        compiled: list[tuple[TickFn, HaltFn] | None] = [None] * len(nodes)
        for index in range(len(nodes) - 1, -1, -1):  # every child before its parent
            compiled[index] = self._compile(nodes[index], index, leaves[index],
                                            [compiled[c] for c in children[index]])
        root = compiled[0]
        assert root is not None
        tick, halt = root
        leaf = leaves[0]
        if leaf is not None and nodes[0].kind is Kind.ACTION:
            tick, halt = _root_action(leaf)
        self._tick, self._halt = tick, halt

    def tick(self) -> Status:
        self._ticked = True
        return self._tick()

    def halt(self) -> None:
        self._halt()

    def activated(self) -> frozenset[Path]:
        if not self._ticked:
            return frozenset()
        out = []
        stack = [0]
        nodes, children, reached = self._nodes, self._children, self._reached
        while stack:
            k = stack.pop()
            out.append(self._paths[k])
            kids = children[k]
            if nodes[k].kind is Kind.NOT:
                stack.extend(kids)
            elif kids:
                stack.extend(kids[:reached[k] + 1])
        return frozenset(out)

    def _compile(self, node: Tree, index: int, leaf: Leaf | None,
                 children: list[tuple[TickFn, HaltFn] | None]) -> tuple[TickFn, HaltFn]:
        kind = node.kind
        if kind is Kind.CONDITION:
            assert leaf is not None
            return leaf.tick, _no_halt
        if kind is Kind.ACTION:
            assert leaf is not None
            return leaf.tick, leaf.halt  # halted only by a parent it returned RUNNING to
        ticks = [c[0] for c in children if c is not None]
        halts = [c[1] for c in children if c is not None]
        if kind is Kind.NOT:
            child_tick = ticks[0]

            def tick_not() -> Status:
                s = child_tick()
                if s is _SUCCESS:
                    return _FAILURE
                if s is _FAILURE:
                    return _SUCCESS
                return s

            return tick_not, _no_halt
        reached = self._reached
        last = len(ticks) - 1
        # a fallback continues on FAILURE, a sequence on SUCCESS
        go_on = _FAILURE if kind is Kind.FALLBACK else _SUCCESS
        done = go_on
        running = -1  # index of the child that returned RUNNING on the last tick, or -1

        numbered = tuple(enumerate(ticks))

        def tick_composite() -> Status:
            nonlocal running
            for i, child_tick in numbered:
                s = child_tick()
                if s is not go_on:
                    if i > reached[index]:
                        reached[index] = i
                    if running > i:  # not reached this tick: still running
                        halts[running]()
                    running = i if s is _RUNNING else -1
                    return s
            if last > reached[index]:
                reached[index] = last
            running = -1
            return done

        def halt_composite() -> None:
            nonlocal running
            r = running
            if r != -1:
                running = -1
                halts[r]()

        return tick_composite, halt_composite


def _root_action(leaf: Leaf) -> tuple[TickFn, HaltFn]:
    """A lone action's tick and halt: halted (by the runner) only while running."""
    act_tick, act_halt = leaf.tick, leaf.halt
    running = False

    def tick_action() -> Status:
        nonlocal running
        s = act_tick()
        running = s is _RUNNING
        return s

    def halt_action() -> None:
        nonlocal running
        if running:
            running = False
            act_halt()

    return tick_action, halt_action


def _no_halt() -> None:
    return None
