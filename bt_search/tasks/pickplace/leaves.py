"""The pick-and-place behaviours and conditions, as leaves over a :class:`World`.

Every action takes two ticks, as in the peer: a fresh action (never ticked, or reset) returns
RUNNING first and runs its transition on the next tick, returning SUCCESS or FAILURE. After
that it keeps returning that result without running again, unless it is fresh (its last
tick did not return RUNNING, or it was halted since) and its *reset rule* holds, which
starts it over. Moves set the world's ``moving`` flag while they run, the arm actions
``manipulating``; a halt leaves the flag set (the peer's behaviours have no terminate).

==================  ===========================  ===================================
name                transition                   reset rule (when fresh)
==================  ===========================  ===================================
localise            localise                     not localised
up / down           head up / down               (not manipulating / not moving) and
                                                 the head is not already there
tuck                arm tucked                   arm not tucked
move_pick<i>        move to pick table i         not at pick table i
move_place          move to the place table      not at the place table
pick                pick (marks the table        no cube held
                    visited)
place               place                        a cube held
==================  ===========================  ===================================

Conditions: ``have_block`` (a cube is held), ``cube<i>_placed`` (cube i is on the goal and
not held), ``task_done`` (every cube is on the goal), ``table<i>_visited`` (a pick was tried
at pick table i).
"""

from __future__ import annotations

from collections.abc import Callable

from bt_search.runtime.leaf import Leaf, Status
from bt_search.tasks.pickplace.world import PICK_TABLES, PLACE_TABLE, World
from bt_search.tree.model import Kind

TABLES = range(len(PICK_TABLES))
ACTIONS = ("localise", "up", "down", "tuck", *(f"move_pick{i}" for i in TABLES),
           "move_place", "pick", "place")
CONDITIONS = ("have_block", *(f"cube{i}_placed" for i in TABLES), "task_done",
              *(f"table{i}_visited" for i in TABLES))


class Action:
    """An action with the peer's two-tick, remembered-result semantics (module docstring).

    ``flag`` names the world flag (``moving`` or ``manipulating``) set while it runs.
    """

    def __init__(self, world: World, run: Callable[[], bool], reset: Callable[[], bool],
                 flag: str | None = None):
        self.world, self.run, self.reset, self.flag = world, run, reset, flag
        self.state: Status | None = None
        self.fresh = True

    def tick(self) -> Status:
        if self.fresh and self.reset():
            self.state = None
        if self.state is None:
            self.state = Status.RUNNING
            self._set_flag(True)
        elif self.state is Status.RUNNING:
            self.state = Status.SUCCESS if self.run() else Status.FAILURE
            self._set_flag(False)
        self.fresh = self.state is not Status.RUNNING
        return self.state

    def halt(self) -> None:
        self.fresh = True

    def _set_flag(self, value: bool) -> None:
        if self.flag is not None:
            setattr(self.world, self.flag, value)


class Condition:
    """A condition: SUCCESS when ``test()`` holds, else FAILURE."""

    def __init__(self, test: Callable[[], bool]):
        self.test = test

    def tick(self) -> Status:
        return Status.SUCCESS if self.test() else Status.FAILURE

    def halt(self) -> None:
        return None


def make_leaf(world: World, kind: Kind, name: str) -> Leaf:
    """The leaf named ``name`` over ``world``; ValueError for a name the task does not offer."""
    if kind is Kind.CONDITION:
        return Condition(_condition_test(world, name))
    return _action(world, name)


def _condition_test(w: World, name: str) -> Callable[[], bool]:
    if name == "have_block":
        return lambda: w.held is not None
    if name == "task_done":
        return w.done
    for i in TABLES:
        if name == f"cube{i}_placed":
            return lambda i=i: w.placed(i)  # type: ignore[misc]
        if name == f"table{i}_visited":
            return lambda i=i: w.visited[i]  # type: ignore[misc]
    raise ValueError(f"unknown pick-and-place condition {name!r}; known: {', '.join(CONDITIONS)}")


def _action(w: World, name: str) -> Action:
    if name == "localise":
        return Action(w, w.localise, lambda: not w.localised)
    if name in ("up", "down"):
        blocker = "manipulating" if name == "up" else "moving"
        return Action(w, lambda: w.move_head(name),
                      lambda: not getattr(w, blocker) and w.head != name)
    if name == "tuck":
        return Action(w, lambda: w.move_arm("tucked"), lambda: w.arm != "tucked",
                      "manipulating")
    if name == "pick":
        return Action(w, lambda: _pick(w), lambda: w.held is None, "manipulating")
    if name == "place":
        return Action(w, w.place, lambda: w.held is not None, "manipulating")
    targets = {"move_place": PLACE_TABLE, **{f"move_pick{i}": PICK_TABLES[i] for i in TABLES}}
    if name in targets:
        target = targets[name]
        return Action(w, lambda: w.move_to(target), lambda: w.pose != target, "moving")
    raise ValueError(f"unknown pick-and-place action {name!r}; known: {', '.join(ACTIONS)}")


def _pick(w: World) -> bool:
    ok = w.pick()
    if w.pose in PICK_TABLES:
        w.visited[PICK_TABLES.index(w.pose)] = True
    return ok
