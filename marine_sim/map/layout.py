"""The immutable part of one world (:class:`Layout`), drawn from the world seed's layout
stream (:func:`marine_sim.dynamics.streams.streams`).

A layout (roadmap, entity placement, initial heading, obstacles) is drawn from the world
seed's *layout* stream and shared by the episodes of that seed. With obstacles
(:mod:`marine_sim.map.obstacles`) it is laid out in free space: roadmap waypoints keep
:data:`NODE_CLEARANCE` plus the vehicle's waypoint radius from every obstacle and its edges
:data:`EDGE_CLEARANCE` (:meth:`~marine_sim.map.roadmap.Roadmap.build`); base, comms centre and
drop-off must lie that far out too (else :class:`~bt_search.errors.ScenarioError`); each
entity closer than :data:`ENTITY_CLEARANCE` is placed again, drawn after everything else
(so the roadmap's samples, the heading and the inert mines are those of the same world
without obstacles).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bt_search.errors import ScenarioError
from marine_sim.dynamics.body import VEHICLE_RADIUS
from marine_sim.map.entities import MINE, Placement
from marine_sim.map.obstacles import Obstacles
from marine_sim.map.roadmap import Roadmap
from marine_sim.params import MarineParams

__all__ = ["EDGE_CLEARANCE", "ENTITY_CLEARANCE", "NODE_CLEARANCE", "Layout", "check_zones"]

NODE_CLEARANCE = VEHICLE_RADIUS
"""m: a roadmap waypoint (and a lane point) keeps this plus the waypoint radius from every
obstacle: the pilot turns for the next waypoint that far before it."""
EDGE_CLEARANCE = VEHICLE_RADIUS + 1.0
"""m: a roadmap edge keeps this from every obstacle."""
ENTITY_CLEARANCE = VEHICLE_RADIUS + 2.0
"""m: an entity's centre keeps this from every obstacle (the vehicle can reach it)."""
_TRIES = 200


@dataclass(frozen=True)
class Layout:
    """The immutable part of one world: roadmap, where the entities are (and which mines are
    inert: ``round(entities.inert_share * mines)`` of them, drawn last, only when the share
    is > 0), the vehicle's initial heading, the obstacles (None: none)."""

    roadmap: Roadmap
    placement: Placement
    heading: float
    obstacles: Obstacles | None = None

    @classmethod
    def generate(cls, params: MarineParams, rng: np.random.Generator) -> Layout:
        special = {"base": (params.base.x, params.base.y),
                   "comms": (params.comms.x, params.comms.y),
                   "drop_off": (params.drop_off.x, params.drop_off.y)}
        obstacles = check_zones(params)
        clearance = (NODE_CLEARANCE + params.vehicle.waypoint_radius, EDGE_CLEARANCE)
        roadmap = Roadmap.build(params.roadmap, params.width, params.height, special, rng,
                                obstacles, clearance)
        placement = Placement.sample(params.entities, params.width, params.height, rng)
        heading = float(rng.uniform(-math.pi, math.pi))
        share = params.entities.inert_share
        if share > 0.0:
            mines = [i for i, k in enumerate(placement.kinds) if k == MINE]
            inert = rng.permutation(len(mines))[:round(share * len(mines))]
            placement = Placement(placement.kinds, placement.xs, placement.ys,
                                  frozenset(mines[int(j)] for j in inert))
        if obstacles is not None:
            placement = _clear_of(placement, obstacles, params, rng)
        return cls(roadmap, placement, heading, obstacles)


def check_zones(params: MarineParams) -> Obstacles | None:
    """The obstacles of ``params`` (None: none), once base, comms centre and drop-off are
    found clear of them (:data:`NODE_CLEARANCE` plus the waypoint radius; else
    ScenarioError naming the zone). :func:`marine_sim.task.make_task` checks the family's
    own values, each world's layout its drawn ones."""
    if not params.obstacles:
        return None
    obstacles = Obstacles(params.obstacles)
    clearance = NODE_CLEARANCE + params.vehicle.waypoint_radius
    for name in ("base", "comms", "drop_off"):
        zone = getattr(params, name)
        if not obstacles.free(zone.x, zone.y, clearance):
            raise ScenarioError(
                f"task_params.{name}: ({zone.x:g}, {zone.y:g}) lies within {clearance:g} m of "
                "an obstacle (task_params.obstacles); keep zones clear of them")
    return obstacles


def _clear_of(placement: Placement, obstacles: Obstacles, params: MarineParams,
              rng: np.random.Generator) -> Placement:
    """``placement`` with each entity within :data:`ENTITY_CLEARANCE` of an obstacle placed
    again: the first of up to :data:`_TRIES` uniform draws (over the area less the margin)
    that is clear and keeps ``min_separation``, else the first clear one."""
    e = params.entities
    m = min(e.margin, 0.45 * params.width, 0.45 * params.height)
    xs, ys = list(placement.xs), list(placement.ys)
    sep2 = e.min_separation ** 2
    for i in range(len(xs)):
        if obstacles.free(xs[i], ys[i], ENTITY_CLEARANCE):
            continue
        cand = rng.random((_TRIES, 2)) * np.array([params.width - 2 * m,
                                                   params.height - 2 * m]) + m
        free = [(float(x), float(y)) for x, y in cand
                if obstacles.free(float(x), float(y), ENTITY_CLEARANCE)]
        if not free:
            raise ScenarioError("task_params.obstacles: they leave no room for the entities "
                                f"(none of {_TRIES} spots drawn is {ENTITY_CLEARANCE:g} m clear)")
        spaced = [p for p in free
                  if all((p[0] - xs[j]) ** 2 + (p[1] - ys[j]) ** 2 >= sep2
                         for j in range(len(xs)) if j != i)]
        xs[i], ys[i] = (spaced or free)[0]
    return Placement(placement.kinds, tuple(xs), tuple(ys), placement.inert)
