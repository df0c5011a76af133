"""The things in the water: targets, mines, objects of interest and clutter.

Each entity is a pymunk *sensor* circle on the space's static body, with a ShapeFilter
category per kind (:data:`CATEGORIES`), so the sensor finds them with spatial queries
masked to :data:`ENTITY_MASK` and nothing ever collides. Placement is seeded: uniform over
the area less a margin, keeping ``min_separation`` between entities when there is room.

Per-episode state (:class:`Entities`): a target is *pending* until reported, a mine *armed*
until disarmed, an object *on the seabed*, then *carried* (its shape leaves the space, the
sensor no longer sees it), then *delivered*; clutter never changes. Some mines may be *inert*
(:attr:`Placement.inert`): the sonar sees them as mines, disarming one earns nothing, and an
inert mine set aside is in state *done* (described as ``inert``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from marine_sim.params import KINDS, EntityParams

TARGET, MINE, OBJECT, CLUTTER = 0, 1, 2, 3
CATEGORIES = (0x1, 0x2, 0x4, 0x8)
"""ShapeFilter category of each kind, in :data:`~marine_sim.params.KINDS` order."""
ENTITY_MASK = 0xF

PENDING, DONE, DELIVERED = 0, 1, 2
"""Entity states: pending (target unreported, mine armed, object on the seabed); done
(reported, disarmed, carried); delivered (objects only)."""
STATE_NAMES = (
    ("unreported", "reported", "reported"),
    ("armed", "disarmed", "disarmed"),  # an inert mine: ("armed", "inert", "inert")
    ("on_seabed", "carried", "delivered"),
    ("clutter", "clutter", "clutter"),
)


@dataclass(frozen=True)
class Placement:
    """Where the entities of one world are (immutable; shared by its episodes)."""

    kinds: tuple[int, ...]
    xs: tuple[float, ...]
    ys: tuple[float, ...]
    inert: frozenset[int] = frozenset()
    """Indices of the inert mines."""

    @classmethod
    def sample(cls, params: EntityParams, width: float, height: float,
               rng: np.random.Generator) -> Placement:
        counts = params.counts()
        kinds = [k for k, c in enumerate(counts) for _ in range(c)]
        n = len(kinds)
        m = min(params.margin, 0.45 * width, 0.45 * height)
        sep2 = params.min_separation ** 2
        tries = 30
        cand = rng.random((n, tries, 2)) * np.array([width - 2 * m, height - 2 * m]) + m
        pts = np.empty((n, 2))
        for i in range(n):
            c = cand[i]
            if i:
                d2 = ((c[:, None, :] - pts[None, :i, :]) ** 2).sum(axis=2).min(axis=1)
                ok = np.flatnonzero(d2 >= sep2)
                c = c[ok[0] if len(ok) else tries - 1]
            else:
                c = c[0]
            pts[i] = c
        xs = [float(v) for v in pts[:, 0]]
        ys = [float(v) for v in pts[:, 1]]
        order = rng.permutation(n)  # interleave kinds so ids carry no information
        return cls(tuple(kinds[i] for i in order), tuple(xs[i] for i in order),
                   tuple(ys[i] for i in order))


class Entities:
    """The entities of one episode: their shapes in the space and their states."""

    def __init__(self, placement: Placement, radius: float, space: pymunk.Space):
        self.kinds = list(placement.kinds)
        self.xs = list(placement.xs)
        self.ys = list(placement.ys)
        self.state = [PENDING] * len(self.kinds)
        self.inert = placement.inert
        self.version = 0  # bumped when an entity leaves the space
        self.space = space
        self.shapes: list[pymunk.Circle] = []
        for k, x, y in zip(self.kinds, self.xs, self.ys, strict=True):
            shape = pymunk.Circle(space.static_body, radius, offset=(x, y))
            shape.sensor = True
            shape.filter = pymunk.ShapeFilter(categories=CATEGORIES[k])
            self.shapes.append(shape)
        space.add(*self.shapes)
        self.index: dict[pymunk.Shape, int] = {s: i for i, s in enumerate(self.shapes)}
        self.by_kind: tuple[list[int], ...] = tuple(
            [i for i, k in enumerate(self.kinds) if k == kind] for kind in range(len(KINDS)))

    def __len__(self) -> int:
        return len(self.kinds)

    def count(self, kind: int) -> int:
        return len(self.by_kind[kind])

    def nearest_pending(self, kind: int, x: float, y: float, radius: float) -> int:
        """The pending entity of ``kind`` nearest to ``(x, y)`` within ``radius``, or -1."""
        best, best_d = -1, radius
        for i in self.by_kind[kind]:
            if self.state[i] == PENDING:
                d = math.hypot(self.xs[i] - x, self.ys[i] - y)
                if d <= best_d:
                    best, best_d = i, d
        return best

    def nearest(self, kinds: tuple[int, ...], x: float, y: float, radius: float) -> int:
        """The entity of one of ``kinds`` (any state) nearest to ``(x, y)`` within ``radius``,
        or -1."""
        best, best_d = -1, radius
        for kind in kinds:
            for i in self.by_kind[kind]:
                d = math.hypot(self.xs[i] - x, self.ys[i] - y)
                if d <= best_d:
                    best, best_d = i, d
        return best

    def take(self, i: int) -> None:
        """Lift an object out of the water: it leaves the space and the sensor's view."""
        self.state[i] = DONE
        self.space.remove(self.shapes[i])
        self.version += 1

    def describe(self) -> tuple[tuple[str, float, float, str], ...]:
        """``(kind, x, y, state)`` of every entity, for traces and pictures."""
        inert = self.inert
        return tuple((KINDS[k], x, y, "inert" if s and i in inert else STATE_NAMES[k][s])
                     for i, (k, x, y, s) in enumerate(zip(self.kinds, self.xs, self.ys,
                                                          self.state, strict=True)))
