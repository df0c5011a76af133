"""Obstacles the vehicle can hit (``task_params.obstacles``) and what hitting one costs
(``task_params.collision``), and their reading.

``obstacles`` has two lists of shapes: ``boxes`` ``{x, y, width, height, angle_deg}`` (piers,
wrecks: ``width`` along the box's axis, ``height`` across it, centred at ``(x, y)``, the axis
``angle_deg`` counter-clockwise from east) and ``discs`` ``{x, y, radius}`` (shoals). Every
number of a shape may be a range ``[lo, hi]`` drawn per world
(:mod:`~marine_sim.params.family`). No obstacles (the default) is the world before 0.7: the
vehicle then collides with nothing. The geometry and the pymunk shapes are in
:mod:`marine_sim.map.obstacles`.
"""

from __future__ import annotations

from dataclasses import dataclass

from marine_sim.params.family import Ranges
from marine_sim.params.reader import Section

__all__ = ["CollisionParams", "Obstacle", "read_collision", "read_obstacles"]

_BOX = ("x", "y", "width", "height", "angle_deg")
_DISC = ("x", "y", "radius")


@dataclass(frozen=True)
class Obstacle:
    """A disc (``radius`` > 0) or a box (``width`` and ``height`` > 0, turned ``angle_deg``
    about its centre ``(x, y)``), in metres."""

    x: float
    y: float
    radius: float = 0.0
    width: float = 0.0
    height: float = 0.0
    angle_deg: float = 0.0

    @property
    def is_disc(self) -> bool:
        return self.radius > 0.0


@dataclass(frozen=True)
class CollisionParams:
    penalty: float = 0.0
    """Reward lost per collision (a contact beginning)."""
    end_episode: bool = False
    """The first collision ends the episode."""


def read_obstacles(root: Section, ranges: Ranges, width: float,
                   height: float) -> tuple[Obstacle, ...]:
    """The ``obstacles`` section of ``root``: its ``boxes`` ``{x, y, width, height[,
    angle_deg]}``, then its ``discs`` ``{x, y, radius}``, each centre inside the area; ranged
    values go to ``ranges`` (under the obstacle's index in that order)."""
    s = root.section("obstacles", ("boxes", "discs"))
    out: list[Obstacle] = []
    for item in s.items("boxes", _BOX, what="{x, y, width, height, angle_deg}"):
        item.require("x", "y", "width", "height",
                     message="missing (a box needs x, y, width and height)")
        x, y, at = _centre(item, ranges, len(out), width, height)
        w = ranges.take((*at, "width"), item.span("width", 1.0, positive=True))
        h = ranges.take((*at, "height"), item.span("height", 1.0, positive=True))
        a = ranges.take((*at, "angle_deg"), item.span("angle_deg", 0.0, minimum=None))
        out.append(Obstacle(x, y, 0.0, w, h, a))
    for item in s.items("discs", _DISC, what="{x, y, radius}"):
        item.require("x", "y", "radius", message="missing (a disc needs x, y and radius)")
        x, y, at = _centre(item, ranges, len(out), width, height)
        out.append(Obstacle(x, y, ranges.take((*at, "radius"),
                                              item.span("radius", 1.0, positive=True))))
    return tuple(out)


def _centre(item: Section, ranges: Ranges, i: int, width: float,
            height: float) -> tuple[float, float, tuple[str | int, ...]]:
    at: tuple[str | int, ...] = ("obstacles", i)
    return (ranges.take((*at, "x"), item.span("x", 0.0, maximum=width)),
            ranges.take((*at, "y"), item.span("y", 0.0, maximum=height)), at)


def read_collision(root: Section) -> CollisionParams:
    """The ``collision`` section of ``root``."""
    d = CollisionParams()
    s = root.section("collision", ("penalty", "end_episode"))
    return CollisionParams(penalty=s.num("penalty", d.penalty),
                           end_episode=s.flag("end_episode", d.end_episode))
