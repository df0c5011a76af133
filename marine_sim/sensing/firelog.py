"""What the conditions fired on: for the calibration figures of ``bt-search evaluate
--calibration`` (:meth:`marine_sim.task.MarineTask.calibration`).

A :class:`FireLog` bound to a world counts, per belief condition, the distinct contacts it
fired on (returned SUCCESS because of), how many of them were *real* and how many were
*located*, each judged when the condition first fired on the contact (any entity state: a
second contact on a reported target is real too):

- real: an entity of the condition's kind lies within ``work.match_radius`` of where the
  contact's detections truly came from (its estimate less the navigation error they were
  recorded with, :attr:`marine_sim.sensing.contacts.Contact.sx`): the belief is right about what is
  there;
- located: one lies within ``match_radius`` of the contact's estimate, where the vehicle
  believes it is: right about what and where. Where navigation is exact the two are one.

The kinds: ``target_found`` targets, ``mine_found`` mines (armed or inert), ``is_armed``
armed mines, ``object_found`` objects, ``likely_target_found`` any target, mine or object.
"""

from __future__ import annotations

from collections.abc import Iterable

from mypy_extensions import mypyc_attr

from marine_sim.map.entities import MINE, OBJECT, TARGET, Entities
from marine_sim.sensing.contacts import Contact

__all__ = ["CALIBRATED", "FireLog"]

CALIBRATED: dict[str, tuple[int, ...]] = {
    "target_found": (TARGET,), "mine_found": (MINE,), "is_armed": (MINE,),
    "object_found": (OBJECT,), "likely_target_found": (TARGET, MINE, OBJECT),
}
"""The conditions logged, and the kinds that make a contact they fire on real."""


@mypyc_attr(allow_interpreted_subclasses=True)
class FireLog:
    """Per condition: the contacts it fired on (each once), how many were real and how many
    located."""

    def __init__(self, entities: Entities, radius: float):
        self.entities = entities
        self.radius = radius
        self._seen: dict[str, set[int]] = {name: set() for name in CALIBRATED}
        self.fired: dict[str, int] = dict.fromkeys(CALIBRATED, 0)
        self.real: dict[str, int] = dict.fromkeys(CALIBRATED, 0)
        self.located: dict[str, int] = dict.fromkeys(CALIBRATED, 0)

    def note(self, name: str, contacts: Iterable[Contact]) -> None:
        """Condition ``name`` fired on ``contacts``: count the ones it had not fired on."""
        seen = self._seen[name]
        for c in contacts:
            if c.id in seen:
                continue
            seen.add(c.id)
            self.fired[name] += 1
            if self._there(name, c.x - c.sx, c.y - c.sy):
                self.real[name] += 1
            if self._there(name, c.x, c.y):
                self.located[name] += 1

    def _there(self, name: str, x: float, y: float) -> bool:
        """Whether an entity of condition ``name``'s kind lies within the radius of
        ``(x, y)`` (for ``is_armed``, an armed mine)."""
        i = self.entities.nearest(CALIBRATED[name], x, y, self.radius)
        return i >= 0 and not (name == "is_armed" and i in self.entities.inert)

    def counts(self) -> dict[str, tuple[int, int, int]]:
        """``condition -> (contacts fired on, real ones, located ones)``."""
        return {name: (self.fired[name], self.real[name], self.located[name])
                for name in CALIBRATED}
