"""The ``btcpp`` runtime: a tree run in the real BehaviorTree.CPP engine via ``behaviortreepy``."""

from __future__ import annotations

from typing import Any

from bt_search.errors import BtSearchError, UserInputError
from bt_search.runtime.leaf import Leaf, LeafFactory, Status
from bt_search.tree.btcpp_xml import leaf_ids, render_xml
from bt_search.tree.model import Kind, Path, Tree

__all__ = ["BtCppRunner", "BtCppUnavailableError"]


class BtCppUnavailableError(UserInputError):
    """The ``btcpp`` runtime was asked for but ``behaviortreepy`` is not installed."""


_STATUS_NAMES = ("SUCCESS", "FAILURE", "RUNNING")


def _import_behaviortreepy() -> Any:
    try:
        import behaviortreepy
    except ImportError as e:
        raise BtCppUnavailableError(
            "the 'btcpp' runtime needs the BehaviorTree.CPP binding behaviortreepy: "
            "pip install 'bt-search[test]'") from e
    return behaviortreepy


class _Dispatch:
    """Routes the engine's callbacks to our leaves by instance name; records what happens.

    Kept apart from the runner (the callbacks hold this, not the runner) so that when a
    runner is dropped, setting ``detached`` silences the halts BehaviorTree.CPP's tree
    destructor sends, which the other runtimes do not.
    """

    def __init__(self, leaves: list[Leaf], to_bt: dict[Status, Any]):
        self.leaves = leaves
        self.to_bt = to_bt
        self.failure = to_bt[Status.FAILURE]
        self.ticked = [False] * len(leaves)
        self.error: BaseException | None = None
        self.detached = False

    def tick(self, node: Any) -> Any:
        if self.error is not None or self.detached:
            return self.failure
        try:
            index = int(node.name())
            self.ticked[index] = True
            return self.to_bt[self.leaves[index].tick()]
        except BaseException as e:  # the binding would print it and return FAILURE
            self.error = e
            return self.failure

    def halt(self, node: Any) -> None:
        if self.error is not None or self.detached:
            return
        try:
            self.leaves[int(node.name())].halt()
        except BaseException as e:
            self.error = e

    def reraise(self) -> None:
        error, self.error = self.error, None
        if error is not None:
            raise error


class BtCppRunner:
    """Runs a tree in BehaviorTree.CPP (via ``behaviortreepy``): the ``btcpp`` runtime.

    The engine executes the XML of :func:`to_btcpp_xml`, with one addition: every leaf gets
    an instance name (``name="7"``, its index in pre-order) so that the one callback
    registered per ID can reach the :class:`~bt_search.runtime.leaf.Leaf` made for that node.
    Actions are stateful action nodes (``on_start``/``on_running`` tick the leaf, ``on_halted``
    halts it); conditions are simple conditions. An exception raised by a leaf is re-raised
    by :meth:`tick` (the binding would otherwise print it and return FAILURE). ``xml`` holds
    the XML the engine runs.

    ``activated()``: the engine reports ticks of leaves only; a control node or Inverter is
    ticked exactly when its first child is (each one always ticks its first child), so the
    ticked set is the ticked leaves closed under taking parents.
    """

    def __init__(self, tree: Tree, factory: LeafFactory):
        bt = _import_behaviortreepy()
        to_bt = {s: getattr(bt.NodeStatus, s.value) for s in Status}
        self._from_bt = {getattr(bt.NodeStatus, s.value): s for s in Status}
        leaf_nodes = [(p, n) for p, n in tree.nodes() if n.kind.is_leaf]
        self._leaf_paths = [p for p, _ in leaf_nodes]
        index = {p: i for i, p in enumerate(self._leaf_paths)}
        self._dispatch = dispatch = _Dispatch(
            [factory(n.kind, n.name) for _, n in leaf_nodes], to_bt)
        self.xml = render_xml(tree, instance_name=lambda p: str(index[p]))
        self._factory = bt.BehaviorTreeFactory()
        for (kind, _), node_id in leaf_ids(tree).items():
            if kind is Kind.CONDITION:
                self._factory.register_simple_condition(node_id, dispatch.tick)
            else:
                self._factory.register_simple_stateful_action(
                    node_id, dispatch.tick, dispatch.tick, dispatch.halt)
        self._tree = self._factory.create_tree_from_text(self.xml)

    def tick(self) -> Status:
        """Tick the root exactly once and return its status."""
        # not tick_once(): that ticks again at once if a node emitted a wake-up signal
        result = self._tree.tick_exactly_once()
        self._dispatch.reraise()
        status = self._from_bt.get(result)
        if status is None:
            raise BtSearchError(f"BehaviorTree.CPP returned {result!r}, expected one of "
                                f"{', '.join(_STATUS_NAMES)}")
        return status

    def halt(self) -> None:
        """Halt the running action, if any (``Tree::haltTree``)."""
        self._tree.halt_tree()
        self._dispatch.reraise()

    def activated(self) -> frozenset[Path]:
        out: set[Path] = set()
        for path, hit in zip(self._leaf_paths, self._dispatch.ticked, strict=True):
            if hit:
                out.update(path[:k] for k in range(len(path) + 1))
        return frozenset(out)

    def __del__(self) -> None:
        dispatch = getattr(self, "_dispatch", None)
        if dispatch is not None:
            dispatch.detached = True
