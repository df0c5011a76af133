"""The pick-and-place cost of one episode (lower is better; the task's reward is -cost).

``cost = length·L + depth·D + cube_distance·(Σ cube-goal distances)² + localisation·e²
+ robot_cube_distance·(Σ robot-cube distances)² + min_cube_distance·(Σ smallest cube-goal
distances)² + min_robot_cube_distance·(Σ smallest robot-cube distances)²
+ robot_distance·d_place² + time·t + failure·(Σ probabilities of the failures that happened)``,
and, unless every cube is on the goal, ``+ task_completion - subtask·(cubes on the goal)
- pick·(1 if a cube is held)``. ``L`` is the tree's node count, ``D`` its depth.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from bt_search.tasks.pickplace.world import World


@dataclass(frozen=True)
class Weights:
    """The cost weights (the peer's defaults)."""

    length: float = 0.5
    depth: float = 0.0
    time: float = 0.1
    failure: float = 0.0
    task_completion: float = 300.0
    subtask: float = 100.0
    pick: float = 50.0
    cube_distance: float = 10.0
    localisation: float = 1.0
    robot_cube_distance: float = 2.0
    robot_distance: float = 0.0
    min_robot_cube_distance: float = 0.0
    min_cube_distance: float = 0.0

    def to_dict(self) -> dict[str, float]:
        return asdict(self)


def cost_terms(world: World, length: int, depth: int, w: Weights) -> dict[str, float]:
    """Each weighted term of the cost, by name; their sum is the cost."""
    terms = {
        "length": w.length * length,
        "depth": w.depth * depth,
        "cube_distance": w.cube_distance * sum(world.cube_goal_distance) ** 2,
        "localisation": w.localisation * world.localisation_error ** 2,
        "robot_cube_distance": w.robot_cube_distance * sum(world.robot_cube_distance) ** 2,
        "min_cube_distance": w.min_cube_distance * sum(world.min_cube_goal_distance) ** 2,
        "min_robot_cube_distance": (w.min_robot_cube_distance
                                    * sum(world.min_robot_cube_distance) ** 2),
        "robot_distance": w.robot_distance * world.robot_place_distance ** 2,
        "time": w.time * world.elapsed,
        "failure": w.failure * world.failure_probability,
        "task": 0.0,
    }
    if not world.done():
        placed = sum(d == 0.0 for d in world.cube_goal_distance)
        terms["task"] = (w.task_completion - w.subtask * placed
                         - w.pick * (world.held is not None))
    return terms


def cost(world: World, length: int, depth: int, w: Weights) -> float:
    """The episode's cost: the sum of :func:`cost_terms`."""
    return sum(cost_terms(world, length, depth, w).values())
