"""The marine episode loop: one tree runner in one fresh world, tick by tick.

:func:`play` is the only copy of the loop. :meth:`marine_sim.task.MarineTask.episode` runs it
plain, :meth:`~marine_sim.task.MarineTask.profile_episode` with a :class:`Clock`, and the
renderer's episode record (``marine_sim.render.record``) with a recorder and a runner whose
leaves count their ticks::

    world = task.world(seed)
    result = play(world, build_runner(tree, leaf_factory(world), "fast"))

Every tick period it takes a sonar look (:meth:`World.sense`), ticks the tree once, hands a
:class:`~marine_sim.trace.Frame` to the recorder (if any) and, unless nothing is left to
earn, steps the physics until the next tick. After at most ``params.n_ticks`` ticks the tree
is halted.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from mypy_extensions import mypyc_attr

from bt_search.runtime.runner import TreeRunner
from bt_search.tasks.base import EpisodeResult
from marine_sim.trace import Recorder, make_frame
from marine_sim.world import World

__all__ = ["Clock", "play"]


@dataclass
@mypyc_attr(allow_interpreted_subclasses=True)
class Clock:
    """Seconds an episode spent in its three parts; :func:`play` adds to them."""

    sensing: float = 0.0
    """Sonar looks and visit marking (:meth:`World.sense`)."""
    tree: float = 0.0
    """Ticking the tree (the leaves' logic and planning included)."""
    physics: float = 0.0
    """Vehicle forces and ``space.step`` (:meth:`World.step_physics`)."""


def play(world: World, runner: TreeRunner, recorder: Recorder | None = None,
         clock: Clock | None = None) -> EpisodeResult:
    """Run ``runner`` (bound to ``world``'s leaves) in the fresh ``world`` to its end.

    ``recorder`` gets ``start(world)``, one frame per tick (taken right after the tree was
    ticked) and ``end(world, result)``; ``clock`` has the time spent per part added to it.
    Neither changes the episode: the result is the same with or without them.
    """
    if recorder is not None:
        recorder.start(world)
    spt = world.params.steps_per_tick
    timed = clock is not None
    perf = time.perf_counter
    a = b = c = 0.0
    for _ in range(world.params.n_ticks):
        if timed:
            a = perf()
        world.sense()
        if timed:
            b = perf()
        world.running_action = None
        runner.tick()
        if clock is not None:
            c = perf()
            clock.sensing += b - a
            clock.tree += c - b
        if recorder is not None:
            recorder.frame(make_frame(world))
        if world.finished:
            break
        world.step_physics(spt)
        if clock is not None:
            clock.physics += perf() - c
    runner.halt()
    result = EpisodeResult(world.reward, runner.activated(), world.info())
    if recorder is not None:
        recorder.end(world, result)
    return result
