"""The pick-and-place state machine: a mobile robot fetches cubes from pick tables and puts
them on the place table.

State: localised or not, head ``up``/``down``, arm ``stretched``/``tucked``/``pick``/``place``,
the robot's pose (one of a few named 2-D poses, or half way between two after a failed move),
the cube held. Feedback, which the cost reads: the localisation estimate and its error, each
cube's 3-D pose and its distance from the goal (and the smallest so far), the robot's
distance from each cube (and the smallest so far), the elapsed time and the summed
probability of the failures that happened.

Every transition returns whether it succeeded and adds its duration. With ``deterministic``
no failure is drawn; sensor noise (the estimate, the held cube's pose) is drawn in both modes
from the world's generator, or set to the middle of its interval when ``noise`` is off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

Pose = tuple[float, ...]

SPAWN: Pose = (2.40, -11.0)
PICK_TABLES: tuple[Pose, ...] = ((-1.148, -6.1), (-2.32, -10.52), (-0.54, -0.545))
PLACE_TABLE: Pose = (2.6009, -1.7615)
ESTIMATE_START: Pose = (-0.03343, -0.0321)
CUBE_SPAWNS: tuple[Pose, ...] = ((-1.13053, -6.65365, 0.8625), (-2.32, -11.07, 0.865),
                                 (-1.086, -0.545, 0.866))
CUBE_GOAL: Pose = (3.1509, -1.7615, 0.8625)
SPEED = 0.3
"""Robot speed (m/s): a move lasts the distance travelled over it."""
REACH = 0.8
"""A cube nearer than this (m) to the robot can be picked."""
HOLD_OFFSET = 0.3
"""How far ahead of the robot (m) a held cube is, along the robot's heading."""
DURATION = {"localise": 7.0, "head": 2.0, "arm": 3.0, "pick": 12.0, "place": 5.0}
"""Seconds each transition takes (moves take distance / SPEED)."""


@dataclass(frozen=True)
class Probabilities:
    """Failure probabilities of the stochastic mode (the peer's defaults)."""

    pick: float = 0.2
    place: float = 0.1
    localise: float = 0.2
    drop: float = 0.05
    """Of dropping the held cube during a move."""
    lost: float = 0.1
    """Of losing the localisation during a move."""


def distance(a: Pose, b: Pose) -> float:
    """Euclidean distance over the coordinates of ``a`` (``b`` may have more)."""
    return math.sqrt(sum((a[i] - b[i]) ** 2 for i in range(len(a))))


def _heading(pose: Pose) -> tuple[float, float]:
    if pose == SPAWN:
        return (0.0, 1.0)
    if pose in (PICK_TABLES[0], PICK_TABLES[1]):
        return (0.0, -1.0)
    if pose == PICK_TABLES[2]:
        return (-1.0, 0.0)
    return (1.0, 0.0)


class World:
    """One episode's state machine; ``cube_spawns`` are where its cubes start."""

    def __init__(self, cube_spawns: tuple[Pose, ...], rng: np.random.Generator, *,
                 deterministic: bool, noise: bool = True,
                 probabilities: Probabilities = Probabilities()):
        self.rng, self.deterministic, self.noise = rng, deterministic, noise
        self.p = probabilities
        self.spawns = cube_spawns
        self.localised = False
        self.head = "down"
        self.arm = "stretched"
        self.pose: Pose = SPAWN
        self.held: int | None = None
        self.visited = [False, False, False]
        self.manipulating = False
        self.moving = False
        self.estimate: Pose = ESTIMATE_START
        self.cubes: list[Pose] = list(cube_spawns)
        self.cube_goal_distance = [distance(c, CUBE_GOAL) for c in self.cubes]
        self.robot_cube_distance = [distance(SPAWN, c) for c in self.cubes]
        self.min_cube_goal_distance = list(self.cube_goal_distance)
        self.min_robot_cube_distance = list(self.robot_cube_distance)
        self.robot_place_distance = distance(SPAWN, PLACE_TABLE)
        self.localisation_error = distance(ESTIMATE_START, SPAWN)
        self.elapsed = 0.0
        self.failure_probability = 0.0

    # --- draws ---------------------------------------------------------------------------
    def _chance(self) -> float:
        """The draw a transition's failures are decided on (1.0, no failure, if deterministic)."""
        return 1.0 if self.deterministic else float(self.rng.random())

    def _uniform(self, low: float, high: float) -> float:
        return float(self.rng.uniform(low, high)) if self.noise else (low + high) / 2

    def _near(self, pose: Pose) -> Pose:
        """A good localisation estimate of ``pose`` (within 0.1 m in x and y)."""
        return (pose[0] + self._uniform(0.0, 0.1), pose[1] + self._uniform(0.0, 0.1))

    # --- feedback ------------------------------------------------------------------------
    def update_feedback(self) -> None:
        """Refresh the estimate, the held cube's pose and every distance."""
        if self.localised:
            self.estimate = self._near(self.pose)
        else:  # the estimate drifts away from the last one
            self.estimate = (self.estimate[0] + self._uniform(1.5, 2.5),
                             self.estimate[1] + self._uniform(1.5, 2.5))
        self.localisation_error = distance(self.estimate, self.pose)
        if self.held is not None:
            hx, hy = _heading(self.pose)
            self.cubes[self.held] = (
                self.pose[0] + HOLD_OFFSET * hx + self._uniform(-0.1, 0.1),
                self.pose[1] + HOLD_OFFSET * hy + self._uniform(-0.1, 0.1),
                self._uniform(1.3, 1.4))
        for i, cube in enumerate(self.cubes):
            self.cube_goal_distance[i] = distance(cube, CUBE_GOAL)
            self.min_cube_goal_distance[i] = min(self.min_cube_goal_distance[i],
                                                 self.cube_goal_distance[i])
            self.robot_cube_distance[i] = distance(self.pose, cube)
            self.min_robot_cube_distance[i] = min(self.min_robot_cube_distance[i],
                                                  self.robot_cube_distance[i])
        self.robot_place_distance = distance(self.pose, PLACE_TABLE)

    def _drop_held(self) -> None:
        """The held cube goes back to where it started."""
        assert self.held is not None
        self.cubes[self.held] = self.spawns[self.held]
        self.held = None

    # --- transitions ---------------------------------------------------------------------
    def localise(self) -> bool:
        """Fails (the filter does not converge) with probability ``p.localise``."""
        if self._chance() < self.p.localise:
            self.localised = False
            self.failure_probability += self.p.localise
        else:
            self.localised = True
        self.update_feedback()
        self.elapsed += DURATION["localise"]
        return self.localised

    def ready_to_move(self) -> bool:
        return self.localised and self.head == "up" and self.arm in ("tucked", "pick")

    def move_to(self, target: Pose) -> bool:
        """Drive to ``target`` if ready to move. A move with a cube drops it with probability
        ``p.drop``; a move loses the localisation with probability ``p.lost``; either stops
        the robot half way. The time is the distance from the estimate to where it ends."""
        start = self.estimate
        success = False
        if self.pose == target:
            success = True
        elif self.ready_to_move():
            chance = self._chance()
            drop = self.p.drop if self.held is not None else 0.0
            lost = self.p.lost
            half = ((target[0] + start[0]) / 2, (target[1] + start[1]) / 2)
            if chance < drop * lost:  # cube dropped and localisation lost
                self.pose, self.estimate, self.localised = half, self._near(half), False
                self._drop_held()
                self.failure_probability += drop * lost
            elif chance < drop:  # cube dropped
                self.pose = half
                self._drop_held()
                self.failure_probability += (1.0 - lost) * drop
            elif chance < drop + lost * (1.0 - drop):  # localisation lost
                self.pose, self.estimate, self.localised = half, self._near(half), False
                self.failure_probability += lost * (1.0 - drop)
            else:
                success = True
                self.pose, self.estimate = target, self._near(target)
        self.elapsed += distance(self.pose, start) / SPEED
        self.update_feedback()
        return success

    def move_arm(self, configuration: str) -> bool:
        """Always succeeds; a held cube falls back to where it started."""
        self.arm = configuration
        self.elapsed += DURATION["arm"]
        if self.held is not None:
            self._drop_held()
        self.update_feedback()
        return True

    def ready_to_pick(self) -> bool:
        return (self.localised and self.head == "down" and self.arm == "tucked"
                and self.pose in (*PICK_TABLES, PLACE_TABLE))

    def pick(self) -> bool:
        """Picks the nearest cube if ready and one is within reach; fails with ``p.pick``."""
        success = False
        chance = self._chance()
        if self.ready_to_pick() and min(self.robot_cube_distance) < REACH:
            if chance < self.p.pick:
                self.failure_probability += self.p.pick
            else:
                success = True
                distances = self.robot_cube_distance
                self.held = distances.index(min(distances))
                self.arm = "pick"
        self.update_feedback()
        self.elapsed += DURATION["pick"]
        return success

    def ready_to_place(self) -> bool:
        at_pick_table = self.arm == "tucked" and self.pose in PICK_TABLES
        at_place_table = self.arm == "pick" and self.pose == PLACE_TABLE
        return self.localised and self.head == "down" and (at_pick_table or at_place_table)

    def place(self) -> bool:
        """Puts the held cube down if ready (on the goal at the place table, back where it
        started at a pick table); fails with ``p.place``, keeping the cube."""
        success = False
        chance = self._chance()
        if self.ready_to_place() and self.held is not None:
            if chance < self.p.place:
                self.failure_probability += self.p.place
            else:
                success = True
                self.arm = "place"
                if self.pose == PLACE_TABLE:
                    self.cubes[self.held] = CUBE_GOAL
                    self.held = None
                else:
                    self._drop_held()
        self.update_feedback()
        self.elapsed += DURATION["place"]
        return success

    def move_head(self, position: str) -> bool:
        """Always succeeds (no feedback update, as in the peer)."""
        self.head = position
        self.elapsed += DURATION["head"]
        return True

    # --- what the conditions read --------------------------------------------------------
    def placed(self, cube: int) -> bool:
        return cube < len(self.cubes) and self.cubes[cube] == CUBE_GOAL and self.held is None

    def done(self) -> bool:
        return sum(self.cube_goal_distance) == 0.0
