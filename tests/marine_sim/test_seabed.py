"""The seabed's memoized box queries answer as a fresh pymunk query would, and the sonar's
broad phase misses no entity in range."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pymunk

from marine_sim.map.entities import CATEGORIES, ENTITY_MASK, OBJECT, Entities
from marine_sim.task import make_task


def _fresh_query(entities: Entities, radius: float, box: tuple[float, ...]) -> list[int]:
    """The old formulation: the episode's entities in the water as circles in a new space."""
    space = pymunk.Space()
    shapes = {}
    for i, (x, y, k) in enumerate(entities.seabed.points):
        if not entities.lifted[i]:
            shape = pymunk.Circle(space.static_body, radius, offset=(x, y))
            shape.sensor = True
            shape.filter = pymunk.ShapeFilter(categories=CATEGORIES[k])
            space.add(shape)
            shapes[shape] = i
    return sorted(shapes[s] for s in space.bb_query(pymunk.BB(*box),
                                                     pymunk.ShapeFilter(mask=ENTITY_MASK)))


def test_within_matches_a_fresh_query_and_covers_every_entity_in_range() -> None:
    task = make_task()
    world = task.world(3)
    ents, radius = world.entities, world.params.entities.radius
    rng = np.random.default_rng(0)
    points = ents.seabed.points
    for step in range(300):
        if step == 150:  # lift the objects out of the water
            for i in ents.by_kind[OBJECT]:
                ents.take(i)
        x0, y0 = rng.uniform(-50, 600, 2)
        w, h = rng.uniform(0, 200, 2)
        box = (float(x0), float(y0), float(x0 + w), float(y0 + h))
        got = ents.within(*box)
        want = _fresh_query(ents, radius, box)
        assert got == tuple(points[i] for i in want)
        inside = [i for i, (x, y, _) in enumerate(points)
                  if box[0] <= x <= box[2] and box[1] <= y <= box[3] and not ents.lifted[i]]
        assert set(inside) <= set(want)
    assert ents.version == len(ents.by_kind[OBJECT])


def test_a_seabed_is_shared_by_copies_and_rebuilt_by_pickling() -> None:
    task = make_task()
    world = task.world(3)
    bed = world.entities.seabed
    assert task.world(3).entities.seabed is bed
    assert world.copy().entities.seabed is bed and copy.copy(bed) is bed
    again = pickle.loads(pickle.dumps(bed))
    box = (100.0, 100.0, 300.0, 300.0)
    assert again is not bed and again.query(*box) == bed.query(*box)
    bed.release()
    assert bed.query(0.0, 0.0, 50.0, 50.0) == again.query(0.0, 0.0, 50.0, 50.0)
