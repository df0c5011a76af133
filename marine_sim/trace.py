"""Recording an episode for pictures and analysis, at no cost when not recording.

Pass a :class:`Recorder` to :meth:`marine_sim.task.MarineTask.episode`. It is told about
the world once (:meth:`Recorder.start`: area, roadmap, comms, drop-off, the current field
``world.current.at(x, y, t)``), then gets one :class:`Frame` per tick, taken right after the
tree was ticked, then the result (:meth:`Recorder.end`). Without a recorder the loop only
tests ``recorder is not None`` once per tick.

:class:`TraceRecorder` keeps everything in memory::

    trace = TraceRecorder()
    task.episode(tree, seed=3, recorder=trace)
    trace.frames[-1].reward, trace.current_at(100.0, 200.0, 0.0), trace.roadmap_edges
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

from bt_search.tasks.base import EpisodeResult
from marine_sim.params import KINDS, LABELS

if TYPE_CHECKING:
    from marine_sim.dynamics.current import CurrentField
    from marine_sim.params import MarineParams
    from marine_sim.world import World


@dataclass(frozen=True, slots=True)
class Frame:
    """The state of the world at one tick."""

    time: float
    x: float
    y: float
    """Where the vehicle truly is."""
    heading: float
    vx: float
    vy: float
    depth: float
    """1 submerged .. 0 at the surface."""
    depth_state: str
    action: str | None
    """The action that returned RUNNING this tick (None: none)."""
    waypoints: tuple[tuple[float, float], ...]
    detections: tuple[tuple[float, float, str, str], ...]
    """This tick's detections: ``(x, y, label, true kind or "false_alarm")``."""
    contacts: tuple[tuple[float, float, float, float, float, float, bool], ...]
    """``(x, y, P(nothing), P(target), P(mine), P(object), handled)`` per contact."""
    entities: tuple[tuple[str, float, float, str], ...]
    """``(kind, x, y, state)`` per entity."""
    reward: float
    carrying: bool
    est_x: float
    est_y: float
    """Where the vehicle believes it is (``x``, ``y`` unless its navigation drifts:
    :mod:`marine_sim.dynamics.navigation`); its detections and contacts are in this frame."""


def make_frame(world: World) -> Frame:
    """Snapshot ``world`` (costly: only called when recording)."""
    v = world.vehicle
    body = v.body
    vx, vy = body.velocity
    return Frame(
        time=world.time, x=world.true_x, y=world.true_y, heading=body.angle, vx=vx, vy=vy,
        depth=v.depth, depth_state=v.depth_state.value, action=world.running_action,
        waypoints=tuple(v.waypoints[v.index:]),
        detections=tuple((x, y, LABELS[label], KINDS[kind] if kind >= 0 else "false_alarm")
                         for x, y, label, kind in world.sensor.last_detections),
        contacts=tuple((c.x, c.y, *c.probabilities(), c.done) for c in world.sensor.contacts),
        entities=world.entities.describe(), reward=world.reward, carrying=world.carrying >= 0,
        est_x=world.x, est_y=world.y,
    )


class Recorder(Protocol):
    """Receives an episode as it runs."""

    def start(self, world: World) -> None: ...

    def frame(self, frame: Frame) -> None: ...

    def end(self, world: World, result: EpisodeResult) -> None: ...


@dataclass
class TraceRecorder:
    """Keeps a whole episode in memory."""

    params: MarineParams | None = None
    current: CurrentField | None = None
    roadmap_points: tuple[tuple[float, float], ...] = ()
    roadmap_edges: tuple[tuple[int, int], ...] = ()
    frames: list[Frame] = field(default_factory=list)
    result: EpisodeResult | None = None

    def start(self, world: World) -> None:
        self.params = world.params
        self.current = world.current
        rm = world.roadmap
        self.roadmap_points = tuple(zip(rm.xs, rm.ys, strict=True))
        self.roadmap_edges = tuple(rm.edges)
        self.frames = []

    def frame(self, frame: Frame) -> None:
        self.frames.append(frame)

    def end(self, world: World, result: EpisodeResult) -> None:
        self.result = result

    def current_at(self, x: float, y: float, t: float) -> tuple[float, float]:
        """The water velocity (at depth) at a point and time of the recorded world."""
        if self.current is None:
            raise RuntimeError("nothing recorded yet")
        return self.current.at(x, y, t)
