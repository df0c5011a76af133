"""The fast runtime: a tree compiled to plain Python closures.

Same semantics as the py_trees conversion (a differential test holds them to identical
per-tick root statuses, leaf tick and halt sequences and activated nodes), without
py_trees' per-node bookkeeping and logging. Each composite remembers which child returned
RUNNING last tick; when a different child decides the tick, that running child's subtree is
halted right away, which is where py_trees stops it too.
"""

from __future__ import annotations

from collections.abc import Callable

from bt_search.runtime.leaf import Leaf, LeafFactory, Status
from bt_search.tree.model import Kind, Path, Tree

_SUCCESS = Status.SUCCESS
_FAILURE = Status.FAILURE
_RUNNING = Status.RUNNING

TickFn = Callable[[], Status]
HaltFn = Callable[[], None]


class FastRunner:
    """A compiled tree: ``tick()`` runs it once, ``activated()`` lists the ticked nodes.

    Compiling needs no recursion (the leaves are made in pre-order, then the closures from
    the leaves up); a tick recurses one call per level (at most
    :data:`~bt_search.tree.model.MAX_DEPTH`).
    """

    def __init__(self, tree: Tree, factory: LeafFactory):
        nodes = list(tree.nodes())
        self._paths: list[Path] = [p for p, _ in nodes]
        self._hit: list[bool] = [False] * len(nodes)
        leaves = [factory(n.kind, n.name) if n.kind.is_leaf else None for _, n in nodes]
        compiled: dict[Path, tuple[TickFn, HaltFn]] = {}
        for index in range(len(nodes) - 1, -1, -1):  # every child before its parent
            path, node = nodes[index]
            children = [compiled.pop((*path, i)) for i in range(len(node.children))]
            compiled[path] = self._compile(node, index, leaves[index], children)
        self._tick, self._halt = compiled[()]

    def tick(self) -> Status:
        return self._tick()

    def halt(self) -> None:
        self._halt()

    def activated(self) -> frozenset[Path]:
        return frozenset(p for p, h in zip(self._paths, self._hit, strict=True) if h)

    def _compile(self, node: Tree, index: int, leaf: Leaf | None,
                 children: list[tuple[TickFn, HaltFn]]) -> tuple[TickFn, HaltFn]:
        hit = self._hit
        kind = node.kind
        if kind is Kind.CONDITION:
            assert leaf is not None
            cond_tick = leaf.tick

            def tick_condition() -> Status:
                hit[index] = True
                return cond_tick()

            return tick_condition, _no_halt
        if kind is Kind.ACTION:
            assert leaf is not None
            act_tick, act_halt = leaf.tick, leaf.halt
            running = [False]

            def tick_action() -> Status:
                hit[index] = True
                s = act_tick()
                running[0] = s is _RUNNING
                return s

            def halt_action() -> None:
                if running[0]:
                    running[0] = False
                    act_halt()

            return tick_action, halt_action
        if kind is Kind.NOT:
            child_tick = children[0][0]

            def tick_not() -> Status:
                hit[index] = True
                s = child_tick()
                if s is _SUCCESS:
                    return _FAILURE
                if s is _FAILURE:
                    return _SUCCESS
                return s

            return tick_not, _no_halt
        ticks = [c[0] for c in children]
        halts = [c[1] for c in children]
        # a fallback continues on FAILURE, a sequence on SUCCESS
        go_on = _FAILURE if kind is Kind.FALLBACK else _SUCCESS
        done = go_on
        state = [-1]  # index of the child that returned RUNNING on the last tick, or -1

        def tick_composite() -> Status:
            hit[index] = True
            for i, child_tick in enumerate(ticks):
                s = child_tick()
                if s is not go_on:
                    r = state[0]
                    if r != -1 and r != i:
                        halts[r]()
                    state[0] = i if s is _RUNNING else -1
                    return s
            state[0] = -1
            return done

        def halt_composite() -> None:
            r = state[0]
            if r != -1:
                state[0] = -1
                halts[r]()

        return tick_composite, halt_composite


def _no_halt() -> None:
    return None
