"""The marine task's 8 conditions: SUCCESS or FAILURE from the world's state, no side effects.

Each is a :class:`Condition` bound to one :class:`~marine_sim.world.World`; what each tests
is listed in :mod:`marine_sim.behaviours`. :data:`CONDITIONS` maps their names to them.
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
        return SUCCESS if self.world.targets() else FAILURE


class MineFound(Condition):
    def tick(self) -> Status:
        return SUCCESS if self.world.mines() else FAILURE


class IsArmed(Condition):
    def tick(self) -> Status:
        return SUCCESS if self.world.mines() else FAILURE


class ObjectFound(Condition):
    def tick(self) -> Status:
        return SUCCESS if self.world.objects() else FAILURE


class CarryingObject(Condition):
    def tick(self) -> Status:
        return SUCCESS if self.world.carrying >= 0 else FAILURE


class LikelyTargetFound(Condition):
    def tick(self) -> Status:
        return SUCCESS if self.world.likely() else FAILURE


CONDITIONS: dict[str, type[Condition]] = {
    "in_comms": InComms, "target_found": TargetFound, "at_surface": AtSurface,
    "mine_found": MineFound, "is_armed": IsArmed, "object_found": ObjectFound,
    "carrying_object": CarryingObject, "likely_target_found": LikelyTargetFound,
}
"""Condition name -> its leaf class."""
