"""The marine task's 8 conditions: SUCCESS or FAILURE from the world's state, no side effects.

Each is a :class:`Condition` bound to one :class:`~marine_sim.world.World`; what each tests
is listed in :mod:`marine_sim.behaviours`. :data:`CONDITIONS` maps their names to them.
The belief conditions tell the world's :class:`~marine_sim.firelog.FireLog`, when there is
one, which contacts they fired on.
"""

from __future__ import annotations

from bt_search.runtime.leaf import Status
from marine_sim.world import World

__all__ = ["CONDITIONS", "AtSurface", "CarryingObject", "Condition", "InComms", "IsArmed",
           "LikelyTargetFound", "MineFound", "ObjectFound", "TargetFound"]

SUCCESS, FAILURE = Status.SUCCESS, Status.FAILURE


class Condition:
    """A condition leaf on ``world``: :meth:`tick` tests it, :meth:`halt` does nothing."""

    __slots__ = ("world",)

    def __init__(self, world: World):
        self.world = world

    def tick(self) -> Status:
        raise NotImplementedError

    def halt(self) -> None:
        return None


class InComms(Condition):
    def tick(self) -> Status:
        return SUCCESS if self.world.in_comms() else FAILURE


class AtSurface(Condition):
    def tick(self) -> Status:
        return SUCCESS if self.world.vehicle.at_surface else FAILURE


class TargetFound(Condition):
    def tick(self) -> Status:
        w = self.world
        found = w.targets()
        if not found:
            return FAILURE
        if w.log is not None:
            w.log.note("target_found", found)
        return SUCCESS


class MineFound(Condition):
    def tick(self) -> Status:
        w = self.world
        found = w.mines()
        if not found:
            return FAILURE
        if w.log is not None:
            w.log.note("mine_found", found)
        return SUCCESS


class IsArmed(Condition):
    def tick(self) -> Status:
        w = self.world
        found = w.mines()
        if not found:
            return FAILURE
        if w.inspecting or w.log is not None:
            nearest = w.nearest(found)
            if nearest is None or (w.inspecting and not nearest.armed):
                return FAILURE
            if w.log is not None:
                w.log.note("is_armed", (nearest,))
        return SUCCESS


class ObjectFound(Condition):
    def tick(self) -> Status:
        w = self.world
        found = w.objects()
        if not found:
            return FAILURE
        if w.log is not None:
            w.log.note("object_found", found)
        return SUCCESS


class CarryingObject(Condition):
    def tick(self) -> Status:
        return SUCCESS if self.world.carrying >= 0 else FAILURE


class LikelyTargetFound(Condition):
    def tick(self) -> Status:
        w = self.world
        found = w.likely()
        if not found:
            return FAILURE
        if w.log is not None:
            w.log.note("likely_target_found", found)
        return SUCCESS


CONDITIONS: dict[str, type[Condition]] = {
    "in_comms": InComms, "target_found": TargetFound, "at_surface": AtSurface,
    "mine_found": MineFound, "is_armed": IsArmed, "object_found": ObjectFound,
    "carrying_object": CarryingObject, "likely_target_found": LikelyTargetFound,
}
"""Condition name -> its leaf class."""
