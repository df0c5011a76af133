"""The pymunk calls of one episode, recorded and replayed: what pymunk itself costs.

A profiler cannot separate pymunk's own time from the Python around it (the vehicle's
forces between the steps, the sensor's bookkeeping around its queries) without slowing
both. Instead :meth:`PymunkCalls.attach` records, during an episode, every call the world
makes into pymunk, in order:

- each space step with its ``dt`` (through :attr:`marine_sim.vehicle.Vehicle.space_step`,
  the callable the world's step loop calls);
- each spatial query with its bounding box and filter (through
  :attr:`marine_sim.sensors.Sensor.bb_query`, the sensor's only pymunk call);
- each entity shape leaving the space (an object picked up, :meth:`Entities.take`), so that
  the replayed queries see the same shapes as the recorded ones.

:meth:`PymunkCalls.replay` then makes exactly those calls on a fresh world of the same seed
(the same bodies and shapes) in tight loops with no other Python around them, and times
steps and queries separately: the steps through pymunk's cffi
``lib.cpSpaceStep(space._space, dt)`` when pymunk has it (what the vehicle's fast path
calls), else ``Space.step``; the queries through ``Space.bb_query``. Between two removals
the steps run first, then the queries; the replayed vehicle gets no force, so it stays put
(its one dynamic shape costs a step about the same either way). The replay is pymunk's cost
with warm caches, so at most what the same calls cost inside the episode. Recording wraps
attributes of one world only: the plain episode path is unchanged, and the recorded
episode is the same episode (same seed, same result)::

    calls = PymunkCalls()
    world = task.world(seed)
    calls.attach(world)
    play(world, build_runner(tree, leaf_factory(world), "fast"))
    step_seconds, query_seconds = calls.replay(task.world(seed))
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial

import pymunk

from marine_sim.world import World

try:  # pymunk's own cffi bindings, the call under Space.step
    from pymunk._chipmunk_cffi import lib as _lib

    _SPACE_STEP = getattr(_lib, "cpSpaceStep", None)
except ImportError:  # pragma: no cover - another pymunk layout
    _SPACE_STEP = None

__all__ = ["PymunkCalls"]


@dataclass
class _Segment:
    """The calls between two shape removals, and the removal that ends them (-1: none)."""

    steps: list[float] = field(default_factory=list)
    queries: list[tuple[pymunk.BB, pymunk.ShapeFilter]] = field(default_factory=list)
    removed: int = -1


class PymunkCalls:
    """The space steps, bounding-box queries and shape removals of one recorded episode."""

    def __init__(self) -> None:
        self.segments: list[_Segment] = [_Segment()]

    @property
    def steps(self) -> int:
        """Space steps recorded."""
        return sum(len(s.steps) for s in self.segments)

    @property
    def queries(self) -> int:
        """Bounding-box queries recorded."""
        return sum(len(s.queries) for s in self.segments)

    @property
    def removals(self) -> int:
        """Entity shapes recorded leaving the space."""
        return sum(s.removed >= 0 for s in self.segments)

    def attach(self, world: World) -> None:
        """Record ``world``'s pymunk calls from now on (the world behaves as before)."""
        segments = self.segments
        vehicle, sensor, entities = world.vehicle, world.sensor, world.entities
        step, query, take = vehicle.space_step, sensor.bb_query, entities.take

        def recorded_step(dt: float) -> None:
            segments[-1].steps.append(dt)
            step(dt)

        def recorded_query(space: pymunk.Space, bb: pymunk.BB,
                           shape_filter: pymunk.ShapeFilter) -> list[pymunk.Shape]:
            segments[-1].queries.append((bb, shape_filter))
            return query(space, bb, shape_filter)

        def recorded_take(i: int) -> None:
            segments[-1].removed = i
            segments.append(_Segment())
            take(i)

        vehicle.space_step = recorded_step
        sensor.bb_query = recorded_query
        entities.take = recorded_take  # type: ignore[method-assign]

    def replay(self, world: World) -> tuple[float, float]:
        """Make the recorded calls on ``world`` (fresh, of the recorded episode's seed) and
        return the seconds spent in the steps and in the queries."""
        space, shapes = world.space, world.entities.shapes
        step: Callable[[float], None] = (partial(_SPACE_STEP, space._space)
                                         if _SPACE_STEP is not None and hasattr(space, "_space")
                                         else space.step)
        bb_query = pymunk.Space.bb_query
        perf = time.perf_counter
        stepping = querying = 0.0
        for seg in self.segments:
            a = perf()
            for dt in seg.steps:
                step(dt)
            b = perf()
            for bb, shape_filter in seg.queries:
                bb_query(space, bb, shape_filter)
            c = perf()
            stepping += b - a
            querying += c - b
            if seg.removed >= 0:
                space.remove(shapes[seg.removed])
        return stepping, querying
