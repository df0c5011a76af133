"""Obstacles the vehicle can hit (``task_params.obstacles``) and what hitting one costs
(``task_params.collision``), and their reading.

``obstacles`` is a list of shapes: a *disc* ``{x, y, radius}`` (a shoal) or a *box*
``{x, y, width, height, angle_deg}`` (a pier, a wreck: ``width`` along its axis, ``height``
across it, centred at ``(x, y)``, the axis ``angle_deg`` counter-clockwise from east). Every
number of a shape may be a range ``[lo, hi]`` drawn per world
(:mod:`~marine_sim.params.family`). No obstacles (the default) is the world before 0.7: the
vehicle then collides with nothing. The geometry and the pymunk shapes are in
:mod:`marine_sim.obstacles`.
"""

from __future__ import annotations

from dataclasses import dataclass

from bt_search.errors import ScenarioError
from marine_sim.params.family import Ranges
from marine_sim.params.reader import Section

__all__ = ["CollisionParams", "Obstacle", "read_collision", "read_obstacles"]

_KEYS = ("x", "y", "radius", "width", "height", "angle_deg")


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
    """The ``obstacles`` list of ``root``: each a disc ``{x, y, radius}`` or a box
    ``{x, y, width, height[, angle_deg]}``, its centre inside the area; ranged values go to
    ``ranges``."""
    out = []
    for i, item in enumerate(root.items("obstacles", _KEYS,
                                        what="{x, y, radius} or {x, y, width, height}")):
        at = ("obstacles", i)
        item.require("x", "y", message="missing (an obstacle needs x and y)")
        x = ranges.take((*at, "x"), item.span("x", 0.0, maximum=width))
        y = ranges.take((*at, "y"), item.span("y", 0.0, maximum=height))
        if item.described is None and item.has("radius"):
            for k in ("width", "height", "angle_deg"):
                if item.has(k):
                    raise ScenarioError(f"{item.path(k)}: a disc (radius) has no {k}; a box "
                                        "has width, height and angle_deg instead")
            out.append(Obstacle(x, y, ranges.take((*at, "radius"),
                                                  item.span("radius", 1.0, positive=True))))
            continue
        if item.described is not None:
            item.span("radius", 1.0, positive=True)
        else:
            item.require("width", "height",
                         message="missing (a box needs width and height; a disc, radius)")
        w = ranges.take((*at, "width"), item.span("width", 1.0, positive=True))
        h = ranges.take((*at, "height"), item.span("height", 1.0, positive=True))
        a = ranges.take((*at, "angle_deg"), item.span("angle_deg", 0.0, minimum=None))
        out.append(Obstacle(x, y, 0.0, w, h, a))
    return tuple(out)


def read_collision(root: Section) -> CollisionParams:
    """The ``collision`` section of ``root``."""
    d = CollisionParams()
    s = root.section("collision", ("penalty", "end_episode"))
    return CollisionParams(penalty=s.num("penalty", d.penalty),
                           end_episode=s.flag("end_episode", d.end_episode))
