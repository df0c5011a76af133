"""Holding runtimes to each other tick by tick: a run's record and where two records differ.

A :class:`Run` records what a runner did: per call (each tick, each halt) the root's status
and the ordered leaf ticks and halts it caused, and at the end the activated nodes.
:func:`record_run` ticks a tree a number of times and halts it; :class:`Recorder` records,
instead, every runner :func:`~bt_search.runtime.runner.build_runner` builds inside a
``with`` block, so a task's own episodes can be recorded without the task's help.
:func:`first_difference` says where two runs part, in words for an error message. The
differential tests and :func:`bt_search.tasks.checker.check_task` both use these.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

from bt_search.runtime.leaf import Leaf, LeafFactory, Status
from bt_search.runtime.runner import TreeRunner, build_runner, building_through
from bt_search.tree.model import Kind, Path, Tree

Event = tuple[str, Path]
"""``("tick", path)`` or ``("halt", path)`` of one leaf."""

Call = tuple[str, Status | None, tuple[Event, ...]]
"""One call of the runner: ``("tick", root status, events)`` or ``("halt", None, events)``."""


class LeafError(Exception):
    """A leaf that broke the leaf contract (a condition returned RUNNING, a tick returned
    no :class:`~bt_search.runtime.leaf.Status`, a factory made no leaf)."""


@dataclass
class Run:
    """What one runner did: its calls in order and the nodes it activated."""

    calls: list[Call] = field(default_factory=list)
    activated: frozenset[Path] = frozenset()

    @property
    def statuses(self) -> list[Status | None]:
        """The root status of every tick."""
        return [status for kind, status, _ in self.calls if kind == "tick"]


class _Logged:
    """A leaf that logs its ticks and halts, and checks what its tick returns."""

    def __init__(self, leaf: Leaf, kind: Kind, name: str, path: Path, log: list[Event]):
        self.leaf, self.kind, self.name, self.path, self.log = leaf, kind, name, path, log

    def tick(self) -> Status:
        self.log.append(("tick", self.path))
        status = self.leaf.tick()
        if not isinstance(status, Status):
            raise LeafError(f"{self.kind.value} {self.name!r} ticked {status!r}; expected a "
                            "Status (SUCCESS, FAILURE or RUNNING)")
        if self.kind is Kind.CONDITION and status is Status.RUNNING:
            raise LeafError(f"condition {self.name!r} returned RUNNING; a condition returns "
                            "SUCCESS or FAILURE only")
        return status

    def halt(self) -> None:
        self.log.append(("halt", self.path))
        self.leaf.halt()


def logging_factory(tree: Tree, factory: LeafFactory, log: list[Event]) -> LeafFactory:
    """``factory`` with every leaf it makes logging into ``log`` (by its path in ``tree``).
    Every runtime makes the leaves in pre-order, which this relies on and checks."""
    made = iter([(p, n) for p, n in tree.nodes() if n.kind.is_leaf])

    def logged(kind: Kind, name: str) -> Leaf:
        path, node = next(made)
        if (node.kind, node.name) != (kind, name):
            raise LeafError(f"leaves are not made in pre-order: {kind.value} {name!r} asked "
                            f"for where the tree has {node.kind.value} {node.name!r}")
        leaf = factory(kind, name)
        if not isinstance(leaf, Leaf):
            raise LeafError(f"the leaf factory made {leaf!r} for {kind.value} {name!r}; "
                            "expected a Leaf (tick() and halt())")
        return _Logged(leaf, kind, name, path, log)

    return logged


class _Recording:
    """A runner whose calls are written into ``run``."""

    def __init__(self, tree: Tree, factory: LeafFactory, runtime: str, run: Run):
        self.log: list[Event] = []
        self.run = run
        self.runner: TreeRunner = build_runner(tree, logging_factory(tree, factory, self.log),
                                               runtime)

    def _done(self, kind: str, status: Status | None) -> None:
        self.run.calls.append((kind, status, tuple(self.log)))
        self.log.clear()

    def tick(self) -> Status:
        status = self.runner.tick()
        self._done("tick", status)
        return status

    def halt(self) -> None:
        self.runner.halt()
        self._done("halt", None)

    def activated(self) -> frozenset[Path]:
        self.run.activated = self.runner.activated()
        return self.run.activated


def record_run(tree: Tree, factory: LeafFactory, runtime: str, ticks: int) -> Run:
    """Tick ``tree``, its leaves made by ``factory``, ``ticks`` times in ``runtime``, then
    halt it: the record of it."""
    run = Run()
    runner = _Recording(tree, factory, runtime, run)
    for _ in range(ticks):
        runner.tick()
    runner.halt()
    runner.activated()
    return run


class Recorder:
    """Records every runner built (by :func:`~bt_search.runtime.runner.build_runner`) inside
    ``with recorder.recording():`` in this thread: ``runs``, in the order they were built."""

    def __init__(self) -> None:
        self.runs: list[Run] = []
        self._runners: list[_Recording] = []

    def _build(self, tree: Tree, factory: LeafFactory, runtime: str) -> TreeRunner:
        runner = _Recording(tree, factory, runtime, Run())
        self.runs.append(runner.run)
        self._runners.append(runner)
        return runner

    @contextmanager
    def recording(self) -> Iterator[Recorder]:
        """Record within the block; at its end every run's activated nodes are read."""
        try:
            with building_through(self._build):
                yield self
        finally:
            for runner in self._runners:
                runner.activated()


def _event_text(events: tuple[Event, ...]) -> str:
    return " ".join(f"{kind} {'/'.join(map(str, path)) or 'root'}" for kind, path in events) \
        or "none"


def first_difference(reference: Run, other: Run) -> str | None:
    """Where ``other`` first differs from ``reference`` ("root status at tick 3: RUNNING vs
    FAILURE"), or None when they are the same run."""
    ticks = 0
    for (kind, status, events), (o_kind, o_status, o_events) in zip(
            reference.calls, other.calls, strict=False):
        ticks += kind == "tick"
        what = f"tick {ticks}" if kind == "tick" else f"the halt after tick {ticks}"
        if kind != o_kind:
            return f"at {what}: {kind} vs {o_kind}"
        if events != o_events:
            return f"leaf events at {what}: {_event_text(events)} vs {_event_text(o_events)}"
        if status != o_status:
            name = "none" if status is None else status.value
            o_name = "none" if o_status is None else o_status.value
            return f"root status at {what}: {name} vs {o_name}"
    if len(reference.calls) != len(other.calls):
        return (f"number of ticks and halts: {len(reference.calls)} vs {len(other.calls)}")
    if reference.activated != other.activated:
        return (f"activated nodes: {len(reference.activated)} vs {len(other.activated)}, "
                f"{sorted(reference.activated ^ other.activated)[:3]} in one only")
    return None
