"""Recording one marine episode for pictures: its trace, its result and per-node tick counts.

:func:`record_episode` runs a tree in world ``seed`` through the episode loop
:func:`marine_sim.episode.play`, like :meth:`marine_sim.task.MarineTask.episode` (so the
reward is the same), keeping a :class:`~marine_sim.trace.TraceRecorder` trace and counting,
for every node path, on how many ticks the node was reached: with ``runtime="py_trees"`` by
a visitor on the py_trees tree, with other runtimes by leaves that note their ticks (a node
being reached exactly when its leftmost leaf is). The result is an :class:`EpisodeRecord`,
which :mod:`marine_sim.render.png` and :mod:`marine_sim.render.gif` draw::

    record = record_episode(task, tree, seed=100000)          # trace + result + tick counts
    record.result.reward, record.frames[-1], record.counts[()]

Nothing here draws (no matplotlib); nothing in the simulator imports this module.
"""

from __future__ import annotations

import uuid
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import py_trees

from bt_search.runtime.leaf import Leaf, LeafFactory, Status
from bt_search.runtime.pytrees import PyTreesRunner
from bt_search.runtime.runner import TreeRunner, build_runner
from bt_search.tasks.base import EpisodeResult
from bt_search.tree.model import Kind, Path, Tree
from marine_sim.behaviours import leaf_factory
from marine_sim.episode import play
from marine_sim.params import MarineParams
from marine_sim.trace import Frame, TraceRecorder

if TYPE_CHECKING:
    from marine_sim.dynamics.current import CurrentField
    from marine_sim.task import MarineTask
    from marine_sim.world import World

__all__ = ["EpisodeRecord", "record_episode"]


@dataclass(frozen=True)
class EpisodeRecord:
    """One episode as rendered: its trace, its result and how often each node was ticked."""

    tree: Tree
    seed: int
    runtime: str
    params: MarineParams
    trace: TraceRecorder
    result: EpisodeResult
    counts: Mapping[Path, int]
    """Node path -> number of ticks on which the node was reached."""

    @property
    def frames(self) -> list[Frame]:
        return self.trace.frames

    @property
    def current(self) -> CurrentField:
        if self.trace.current is None:  # pragma: no cover - record_episode always starts it
            raise RuntimeError("the trace was never started")
        return self.trace.current


class _TickCounts:
    """Per-tick sets of reached node paths, summed over the episode."""

    def __init__(self, tree: Tree):
        nodes = list(tree.nodes())
        self.counts: dict[Path, int] = {p: 0 for p, _ in nodes}
        self.leaves = [(p, n.kind, n.name) for p, n in nodes if n.kind.is_leaf]
        leaf_index = {p: i for i, (p, _, _) in enumerate(self.leaves)}
        # under reactive semantics a node is reached exactly when its leftmost leaf is
        self._leftmost: list[tuple[Path, int]] = []
        for p, n in nodes:
            q, m = p, n
            while m.children:
                q, m = (*q, 0), m.children[0]
            self._leftmost.append((p, leaf_index[q]))
        self.now: set[Path] = set()
        self.leaf_hits: set[int] = set()

    def end_tick(self) -> None:
        if self.leaf_hits:
            hits = self.leaf_hits
            for p, i in self._leftmost:
                if i in hits:
                    self.counts[p] += 1
            hits.clear()
        for p in self.now:
            self.counts[p] += 1
        self.now.clear()


class _CountingLeaf:
    """Delegates to a leaf and notes that it was ticked."""

    __slots__ = ("_hits", "_index", "_leaf")

    def __init__(self, leaf: Leaf, index: int, hits: set[int]):
        self._leaf, self._index, self._hits = leaf, index, hits

    def tick(self) -> Status:
        self._hits.add(self._index)
        return self._leaf.tick()

    def halt(self) -> None:
        self._leaf.halt()


def _counting_factory(factory: LeafFactory, counts: _TickCounts, runtime: str) -> LeafFactory:
    made: list[int] = []

    def make(kind: Kind, name: str) -> Leaf:
        k = len(made)
        if k >= len(counts.leaves) or counts.leaves[k][1:] != (kind, name):
            raise RuntimeError(f"runtime {runtime!r} does not build its leaves in pre-order; "
                               "render with runtime='py_trees'")
        made.append(k)
        return _CountingLeaf(factory(kind, name), k, counts.leaf_hits)

    return make


class _TickVisitor(py_trees.visitors.VisitorBase):
    """Collects the paths of the behaviours reached in one tick."""

    def __init__(self, paths: Mapping[uuid.UUID, Path], now: set[Path]):
        super().__init__(full=False)
        self.paths = paths
        self.now = now

    def run(self, behaviour: py_trees.behaviour.Behaviour) -> None:
        path = self.paths.get(behaviour.id)
        if path is not None:
            self.now.add(path)


def _preorder(b: py_trees.behaviour.Behaviour) -> Iterator[py_trees.behaviour.Behaviour]:
    yield b
    for c in b.children:
        yield from _preorder(c)


def _attach_visitor(runner: PyTreesRunner, tree: Tree, counts: _TickCounts) -> None:
    paths: dict[uuid.UUID, Path] = {}
    behaviours = list(_preorder(runner.root))
    nodes = list(tree.nodes())
    if len(behaviours) != len(nodes):  # pragma: no cover - the conversion is one to one
        raise RuntimeError("py_trees conversion changed the tree's shape")
    for b, (path, node) in zip(behaviours, nodes, strict=True):
        if node.kind.is_leaf and b.name != node.name:  # pragma: no cover
            raise RuntimeError(f"py_trees behaviour {b.name!r} at {path} is not {node.name!r}")
        paths[b.id] = path
    runner.tree.visitors.append(_TickVisitor(paths, counts.now))


class _CountingRecorder:
    """Feeds the trace and closes each tick's counts (the episode loop sends one frame a tick)."""

    def __init__(self, trace: TraceRecorder, counts: _TickCounts):
        self.trace, self.counts = trace, counts

    def start(self, world: World) -> None:
        self.trace.start(world)

    def frame(self, frame: Frame) -> None:
        self.counts.end_tick()
        self.trace.frame(frame)

    def end(self, world: World, result: EpisodeResult) -> None:
        self.trace.end(world, result)


def record_episode(task: MarineTask, tree: Tree, seed: int,
                   runtime: str = "py_trees") -> EpisodeRecord:
    """Run ``tree`` in world ``seed`` exactly like :meth:`MarineTask.episode` (its loop),
    keeping the trace and each node's tick count (py_trees: a visitor; other runtimes:
    counting leaves, a node being reached exactly when its leftmost leaf is)."""
    world = task.world(seed)
    counts = _TickCounts(tree)
    runner: TreeRunner
    if runtime == "py_trees":
        runner = build_runner(tree, leaf_factory(world), runtime)
        if not isinstance(runner, PyTreesRunner):  # pragma: no cover
            raise RuntimeError("build_runner(..., 'py_trees') gave no PyTreesRunner")
        _attach_visitor(runner, tree, counts)
    else:
        runner = build_runner(tree, _counting_factory(leaf_factory(world), counts, runtime),
                              runtime)
    trace = TraceRecorder()
    result = play(world, runner, _CountingRecorder(trace, counts))
    return EpisodeRecord(tree, seed, runtime, world.params, trace, result, dict(counts.counts))
