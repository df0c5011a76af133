"""marine_sim: the physics-grounded marine target search and response domain.

The simulator core: a pymunk world with a water current (:mod:`~marine_sim.dynamics.current`), a
drifting, crabbing vehicle (:mod:`~marine_sim.dynamics.vehicle`), a PRM roadmap
(:mod:`~marine_sim.map.roadmap`), entities as sensor shapes (:mod:`~marine_sim.map.entities`), a
noisy sonar (:mod:`~marine_sim.sensing.sonar`) with a Bayesian belief
(:mod:`~marine_sim.sensing.contacts`), the lane sweep (:mod:`~marine_sim.map.sweep`), the episode's
world (:mod:`~marine_sim.world`), the leaf logic (:mod:`~marine_sim.behaviours`), the episode loop
(:mod:`~marine_sim.episode`), traces (:mod:`~marine_sim.trace`) and the ``marine`` task
(:mod:`~marine_sim.task`; parameters in :mod:`~marine_sim.params`)::

    from marine_sim import make_task
    task = make_task({"current": {"speed": 0.5}})
    task.episode(task.manual_tree, seed=100000).reward

Pictures of episodes are drawn by the :mod:`marine_sim.render` subpackage (the
``bt_search.renderers`` entry point ``marine``); the core never imports it.
"""

import bt_search.native  # noqa: F401 (first: the compiled build or the source)
from marine_sim.params import MarineParams, parse_params
from marine_sim.task import GROUPS, MANUAL_TREE_TEXT, MarineTask, make_task
from marine_sim.trace import Frame, Recorder, TraceRecorder
from marine_sim.world import World

__all__ = ["GROUPS", "MANUAL_TREE_TEXT", "Frame", "MarineParams", "MarineTask", "Recorder",
           "TraceRecorder", "World", "make_task", "parse_params"]
