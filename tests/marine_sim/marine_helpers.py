"""Building small, controlled marine worlds for the tests."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from bt_search.runtime.leaf import Leaf, Status
from marine_sim.dynamics.streams import navigation_stream, streams
from marine_sim.map.entities import Placement
from marine_sim.map.layout import Layout
from marine_sim.map.roadmap import Roadmap
from marine_sim.params import KINDS, MarineParams, parse_params
from marine_sim.sensing.contacts import CLUTTER_H, EMPTY, MINE_H, OBJECT_H, TARGET_H, Contact
from marine_sim.world import World

QUIET = {"current": {"speed": 0.0}, "sensor": {"max_range": 0}}
"""No current, no sonar: beliefs stay as the test sets them."""

HYPOTHESIS = {"target": TARGET_H, "mine": MINE_H, "object": OBJECT_H, "clutter": CLUTTER_H,
              "empty": EMPTY}


def merge(base: Mapping[str, object], extra: Mapping[str, object]) -> dict[str, object]:
    """Nested merge of two task_params mappings."""
    out = dict(base)
    for k, v in extra.items():
        old = out.get(k)
        out[k] = merge(old, v) if isinstance(v, Mapping) and isinstance(old, Mapping) else v
    return out


def make_world(task_params: Mapping[str, object] | None = None,
               entities: Sequence[tuple[str, float, float]] = (), seed: int = 0,
               start: tuple[float, float] | None = None, heading: float = 0.0) -> World:
    """A world with exactly the given entities ``(kind, x, y)``, on world ``seed``'s roadmap
    (kind ``"inert"``: an inert mine)."""
    params: MarineParams = parse_params(dict(task_params or {}))
    layout_rng, sensor_rng, walk_rng = streams(seed)
    special = {"base": (params.base.x, params.base.y), "comms": (params.comms.x, params.comms.y),
               "drop_off": (params.drop_off.x, params.drop_off.y)}
    roadmap = Roadmap.build(params.roadmap, params.width, params.height, special, layout_rng)
    placement = Placement(tuple(KINDS.index("mine" if k == "inert" else k) for k, _, _ in entities),
                          tuple(float(x) for _, x, _ in entities),
                          tuple(float(y) for _, _, y in entities),
                          frozenset(i for i, (k, _, _) in enumerate(entities) if k == "inert"))
    world = World(params, Layout(roadmap, placement, heading), sensor_rng, walk_rng,
                  navigation_stream(seed))
    if start is not None:
        place(world, *start)
    return world


def place(world: World, x: float, y: float) -> None:
    """Put the vehicle at rest at ``(x, y)``."""
    body = world.vehicle.body
    body.position = (x, y)
    body.velocity = (0.0, 0.0)
    world.space.reindex_shapes_for_body(body)
    world.x, world.y = x, y
    world.true_x, world.true_y = x, y


def believe(world: World, kind: str, x: float, y: float, p: float = 0.97) -> Contact:
    """Add a contact at ``(x, y)`` believed to be ``kind`` with probability ``p``."""
    probs = [(1.0 - p) / 4] * 5
    probs[HYPOTHESIS[kind]] = p
    sensor = world.sensor
    c = sensor.new_contact(x, y, 1.0, probs)
    sensor.classify(c)
    world.believed.changed()
    return c


def tick_once(world: World, leaf: Leaf) -> Status:
    """One tick period: sense, tick the leaf, step the physics."""
    world.sense()
    world.running_action = None
    status = leaf.tick()
    world.step_physics(world.params.steps_per_tick)
    return status


def run_leaf(world: World, leaf: Leaf, max_ticks: int = 2000) -> tuple[Status, int]:
    """Tick ``leaf`` until it stops running; returns its last status and the ticks taken."""
    status = Status.RUNNING
    for n in range(1, max_ticks + 1):
        status = tick_once(world, leaf)
        if status is not Status.RUNNING:
            return status, n
    return status, max_ticks


class VehicleStub:
    """What :meth:`marine_sim.dynamics.navigation.DeadReckoning.update` reads of a vehicle: whether
    it is at the surface, its depth, and how the current acts at depth (unscaled: surface
    factor 1)."""

    def __init__(self, at_surface: bool = False):
        self.at_surface = at_surface
        self.depth = 0.0 if at_surface else 1.0
        self.surface_factor = 1.0

    def at_depth(self, cx: float, cy: float, d: float) -> tuple[float, float]:
        return cx, cy
