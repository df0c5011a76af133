"""The things in the water: targets, mines, objects of interest and clutter.

Each entity is a pymunk *sensor* circle with a ShapeFilter category per kind
(:data:`CATEGORIES`), so the sensor finds them with spatial queries masked to
:data:`ENTITY_MASK` and nothing ever collides. The circles lie on the static body of a space
of their own, the :class:`Seabed`, built once per placement and shared by every episode of
the world seed (the placement is immutable, so the same query always finds the same
entities: the seabed keeps each query's answer). Placement is seeded: uniform over the area
less a margin, keeping ``min_separation`` between entities when there is room.

Per-episode state (:class:`Entities`): a target is *pending* until reported, a mine *armed*
until disarmed, an object *on the seabed*, then *carried* (*lifted*: the episode's queries
leave it out, so the sensor no longer sees it), then *delivered*; clutter never changes. Some
mines may be *inert* (:attr:`Placement.inert`): the sonar sees them as mines, disarming one
earns nothing, and an inert mine set aside is in state *done* (described as ``inert``).
"""

from __future__ import annotations

import atexit
import math
import weakref
from dataclasses import dataclass, field

import numpy as np
import pymunk
from mypy_extensions import mypyc_attr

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
    _seabeds: dict[float, Seabed] = field(default_factory=dict, init=False, repr=False,
                                          compare=False, hash=False)

    def seabed(self, radius: float) -> Seabed:
        """The entities as circles of ``radius`` in a space of their own (built once)."""
        bed = self._seabeds.get(radius)
        if bed is None:
            bed = self._seabeds[radius] = Seabed(self.kinds, self.xs, self.ys, radius)
        return bed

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
        firsts: list[list[float]] = cand[:, 0].tolist()
        xs: list[float] = []
        ys: list[float] = []
        for i in range(n):
            # the first of the entity's candidates that keeps min_separation from every one
            # placed before it (the last when none does)
            cx, cy = firsts[i]
            if not _apart(cx, cy, xs, ys, sep2):
                rest: list[list[float]] = cand[i].tolist()
                cx, cy = rest[tries - 1]
                for t in range(1, tries - 1):
                    if _apart(rest[t][0], rest[t][1], xs, ys, sep2):
                        cx, cy = rest[t]
                        break
            xs.append(cx)
            ys.append(cy)
        order = rng.permutation(n)  # interleave kinds so ids carry no information
        return cls(tuple(kinds[i] for i in order), tuple(xs[i] for i in order),
                   tuple(ys[i] for i in order))


def _apart(x: float, y: float, xs: list[float], ys: list[float], sep2: float) -> bool:
    """Whether ``(x, y)`` lies at least ``sqrt(sep2)`` from every point of ``xs, ys``."""
    for j in range(len(xs)):
        dx, dy = x - xs[j], y - ys[j]
        if dx * dx + dy * dy < sep2:
            return False
    return True


@mypyc_attr(native_class=False)  # a plain class when compiled: _BUILT holds weak references
class Seabed:
    """The entities of one placement as pymunk sensor circles on the static body of a space
    of their own, and the answers of the box queries made so far.

    Immutable once built (its memo only grows), so every episode of the world seed shares
    it: copies and deep copies are the seabed itself; pickling rebuilds it. The space is
    built at the first query that is not in the memo, and let go at interpreter exit (before
    pymunk's own module is torn down, which a space freed later would need).
    """

    def __init__(self, kinds: tuple[int, ...], xs: tuple[float, ...], ys: tuple[float, ...],
                 radius: float):
        self._args = (kinds, xs, ys, radius)
        self._space: pymunk.Space | None = None
        self._index: dict[pymunk.Shape, int] = {}
        self.points = tuple(zip(xs, ys, kinds, strict=True))
        """``(x, y, kind)`` of each entity."""
        self.by_kind = tuple(tuple(i for i, k in enumerate(kinds) if k == kind)
                             for kind in range(len(KINDS)))
        """The indices of the entities of each kind."""
        self._boxes: dict[tuple[float, float, float, float],
                          tuple[tuple[int, ...], tuple[tuple[float, float, int], ...]]] = {}

    @property
    def space(self) -> pymunk.Space:
        """The space holding the entities' circles (and nothing else)."""
        if self._space is None:
            kinds, xs, ys, radius = self._args
            space = pymunk.Space()
            shapes = []
            for k, x, y in zip(kinds, xs, ys, strict=True):
                shape = pymunk.Circle(space.static_body, radius, offset=(x, y))
                shape.sensor = True
                shape.filter = pymunk.ShapeFilter(categories=CATEGORIES[k])
                shapes.append(shape)
            space.add(*shapes)
            self._index = {s: i for i, s in enumerate(shapes)}
            self._space = space
            _BUILT.add(self)
        return self._space

    def release(self) -> None:
        """Let go of the space (the next query that misses the memo builds it again)."""
        self._space = None
        self._index = {}
        _BUILT.discard(self)

    def query(self, x0: float, y0: float, x1: float,
              y1: float) -> tuple[tuple[int, ...], tuple[tuple[float, float, int], ...]]:
        """The entities whose circles touch the box ``[x0, x1] x [y0, y1]`` (a pymunk
        bounding-box query masked to :data:`ENTITY_MASK`, made once per box): their indices,
        ascending, and their ``(x, y, kind)``."""
        key = (x0, y0, x1, y1)
        found = self._boxes.get(key)
        if found is None:
            space = self.space
            index, points = self._index, self.points
            ids = tuple(sorted(index[s] for s in space.bb_query(
                pymunk.BB(x0, y0, x1, y1), _FILTER)))
            found = self._boxes[key] = (ids, tuple(points[i] for i in ids))
        return found

    def __copy__(self) -> Seabed:
        return self

    def __deepcopy__(self, memo: dict[int, object]) -> Seabed:
        return self

    def __reduce__(self) -> tuple[type[Seabed], tuple[object, ...]]:
        return (Seabed, self._args)


_FILTER = pymunk.ShapeFilter(mask=ENTITY_MASK)
_BUILT: weakref.WeakSet[Seabed] = weakref.WeakSet()
"""The seabeds holding a space now."""


@atexit.register
def _release_spaces() -> None:
    for bed in list(_BUILT):
        bed.release()


@mypyc_attr(allow_interpreted_subclasses=True)
class Entities:
    """The entities of one episode: their states, and which ones are lifted out of the water
    (on the placement's shared :class:`Seabed`)."""

    def __init__(self, placement: Placement, radius: float):
        self.kinds = list(placement.kinds)
        self.xs = list(placement.xs)
        self.ys = list(placement.ys)
        self.state = [PENDING] * len(self.kinds)
        self.inert = placement.inert
        self.seabed = placement.seabed(radius)
        self.lifted = bytearray(len(self.kinds))
        """1 for an entity out of the water: the sensor no longer sees it."""
        self.version = 0  # bumped when an entity is lifted
        self.by_kind = self.seabed.by_kind

    def within(self, x0: float, y0: float, x1: float,
               y1: float) -> tuple[tuple[float, float, int], ...]:
        """``(x, y, kind)`` of the entities in the water whose circles touch the box
        ``[x0, x1] x [y0, y1]``, by ascending index."""
        ids, points = self.seabed.query(x0, y0, x1, y1)
        if self.version:
            lifted = self.lifted
            return tuple(p for i, p in zip(ids, points, strict=True) if not lifted[i])
        return points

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
        """Lift an object out of the water: it leaves the sensor's view."""
        self.state[i] = DONE
        self.lifted[i] = 1
        self.version += 1

    def describe(self) -> tuple[tuple[str, float, float, str], ...]:
        """``(kind, x, y, state)`` of every entity, for traces and pictures."""
        inert = self.inert
        return tuple((KINDS[k], x, y, "inert" if s and i in inert else STATE_NAMES[k][s])
                     for i, (k, x, y, s) in enumerate(zip(self.kinds, self.xs, self.ys,
                                                          self.state, strict=True)))
