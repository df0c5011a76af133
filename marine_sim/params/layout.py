"""What a world lays out: zones, entities and the roadmap (``task_params.comms``, ``base``,
``drop_off``, ``entities``, ``roadmap``), and their reading."""

from __future__ import annotations

from dataclasses import dataclass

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
              with_radius: bool) -> Zone:
    """The zone under ``key``: its centre inside the area, a radius > 0 if ``with_radius``
    (else 0)."""
    s = root.section(key, ("x", "y", "radius") if with_radius else ("x", "y"))
    x = s.num("x", default.x, maximum=width)
    y = s.num("y", default.y, maximum=height)
    r = s.positive("radius", default.radius) if with_radius else 0.0
    return Zone(x, y, r)


def read_entities(root: Section) -> EntityParams:
    """The ``entities`` section of ``root`` (each count at most 10000)."""
    d = EntityParams()
    s = root.section("entities", ("targets", "mines", "objects", "clutter", "radius", "margin",
                                  "min_separation"))
    return EntityParams(
        targets=s.count("targets", d.targets), mines=s.count("mines", d.mines),
        objects=s.count("objects", d.objects), clutter=s.count("clutter", d.clutter),
        radius=s.positive("radius", d.radius), margin=s.num("margin", d.margin),
        min_separation=s.num("min_separation", d.min_separation),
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
