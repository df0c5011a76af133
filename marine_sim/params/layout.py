"""What a world lays out: zones, entities and the roadmap (``task_params.comms``, ``base``,
``drop_off``, ``entities``, ``roadmap``), and their reading.

A zone's ``x``, ``y`` and ``radius`` and each entity count may be ranges ``[lo, hi]`` drawn
per world (:mod:`~marine_sim.params.family`): a zone's region is the rectangle of its ``x``
and ``y`` ranges.
"""

from __future__ import annotations

from dataclasses import dataclass

from marine_sim.params.family import Ranges
from marine_sim.params.reader import Section

__all__ = ["EntityParams", "RoadmapParams", "Zone", "read_entities", "read_roadmap", "read_zone"]


@dataclass(frozen=True)
class Zone:
    """A circle in the world (m)."""

    x: float
    y: float
    radius: float = 0.0


@dataclass(frozen=True)
class EntityParams:
    targets: int = 5
    mines: int = 5
    objects: int = 5
    clutter: int = 8
    radius: float = 1.0
    margin: float = 30.0
    min_separation: float = 20.0
    inert_share: float = 0.0
    """The share of the mines that are inert (``round(share * mines)`` of them per world)."""

    def counts(self) -> tuple[int, int, int, int]:
        """Counts in :data:`~marine_sim.params.KINDS` order."""
        return (self.targets, self.mines, self.objects, self.clutter)


@dataclass(frozen=True)
class RoadmapParams:
    waypoints: int = 100
    k_nearest: int = 6
    margin: float = 20.0
    visit_radius: float = 25.0


def read_zone(root: Section, key: str, default: Zone, width: float, height: float,
              with_radius: bool, ranges: Ranges) -> Zone:
    """The zone under ``key``: its centre inside the area, a radius > 0 if ``with_radius``
    (else 0); ranged values go to ``ranges``."""
    s = root.section(key, ("x", "y", "radius") if with_radius else ("x", "y"))
    x = ranges.take((key, "x"), s.span("x", default.x, maximum=width))
    y = ranges.take((key, "y"), s.span("y", default.y, maximum=height))
    r = (ranges.take((key, "radius"), s.span("radius", default.radius, positive=True))
         if with_radius else 0.0)
    return Zone(x, y, r)


_COUNTS = ("targets", "mines", "objects", "clutter")


def read_entities(root: Section, ranges: Ranges) -> EntityParams:
    """The ``entities`` section of ``root`` (each count at most 10000, or a range of such);
    ranged counts go to ``ranges``."""
    d = EntityParams()
    s = root.section("entities", (*_COUNTS, "radius", "margin", "min_separation",
                                  "inert_share"))
    counts = {k: int(ranges.take(("entities", k), s.span(k, float(getattr(d, k)),
                                                         maximum=10_000, integer=True), True))
              for k in _COUNTS}
    return EntityParams(
        **counts, radius=s.positive("radius", d.radius), margin=s.num("margin", d.margin),
        min_separation=s.num("min_separation", d.min_separation),
        inert_share=s.prob("inert_share", d.inert_share),
    )


def read_roadmap(root: Section) -> RoadmapParams:
    """The ``roadmap`` section of ``root`` (1..2000 waypoints, 1..100 neighbours)."""
    d = RoadmapParams()
    s = root.section("roadmap", ("waypoints", "k_nearest", "margin", "visit_radius"))
    return RoadmapParams(
        waypoints=s.count("waypoints", d.waypoints, minimum=1, maximum=2000),
        k_nearest=s.count("k_nearest", d.k_nearest, minimum=1, maximum=100),
        margin=s.num("margin", d.margin), visit_radius=s.positive("visit_radius", d.visit_radius),
    )
