"""The leaf logic of the marine task: 10 actions, 9 conditions, and the factory binding them.

Conditions are in :mod:`~marine_sim.behaviours.conditions`, the actions that go somewhere
and work there in :mod:`~marine_sim.behaviours.actions`, the exploring planners in
:mod:`~marine_sim.behaviours.explore`, and :func:`leaf_factory` with :data:`ACTIONS` in
:mod:`~marine_sim.behaviours.factory`; all are re-exported here.

Every leaf implements :class:`bt_search.runtime.leaf.Leaf` and is shared by all runtimes. An action
is *fresh* unless its previous tick returned RUNNING and no ``halt()`` came since; a fresh
action (re)plans. While RUNNING an action owns the vehicle's pilot; on SUCCESS, FAILURE or
``halt()`` it drops its plan and releases the pilot (the vehicle stops thrusting and drifts)
unless another action has taken it over in the meantime. Positions the leaves go to and
measure from are where the vehicle believes it is (with ``navigation.model: dead_reckoning``
a drifting estimate: :mod:`marine_sim.dynamics.navigation`). Depth: the search and work actions
dive (the sonar only works submerged); ``report`` and ``get_fix`` surface; ``go_to_comms``
keeps the depth.

Conditions (SUCCESS/FAILURE only, no side effects). "Believed" means a posterior of at least
``belief.found``; "likely" at least ``belief.likely``:

- ``in_comms``: the vehicle is inside the comms circle (truly: the radio link).
- ``at_surface``: the vehicle is fully surfaced.
- ``target_found``: a believed target not yet reported.
- ``mine_found``: a believed mine not yet disarmed.
- ``is_armed``: the nearest believed mine is armed. Without inspection (``work.inspect_s``
  0) the vehicle cannot tell an inert mine from afar and every believed, not yet disarmed
  mine counts as armed, so this holds exactly when ``mine_found`` does (``! (is_armed)``
  guards the transient tick after a disarm). With inspection it holds only once ``disarm``
  has inspected the nearest believed mine at close range and found it armed.
- ``object_found``: a believed object not yet picked up.
- ``carrying_object``: an object is on board.
- ``likely_target_found``: a contact not yet inspected whose P(target, mine or object) is at
  least ``likely`` but which is not yet believed to be any of them.
- ``fix_needed``: the vehicle's own 1-sigma position uncertainty exceeds
  ``navigation.fix_threshold_m`` (:attr:`marine_sim.dynamics.navigation.DeadReckoning.uncertainty`:
  from the time drifted since its last fix, its drift rates and its current model; it cannot
  know its true error). Never with ``navigation.model: exact``.

Actions (RUNNING while working, SUCCESS when done, FAILURE when not applicable):

- ``go_to_comms``: roadmap route to the comms centre; SUCCESS within 0.7 radius of it.
- ``report``: FAILURE with nothing to report or outside comms; else surfaces (steering to the
  comms centre), transmits for ``report_s`` at the surface, reports every believed target
  (rewarded per real one), SUCCESS.
- ``disarm``: FAILURE with no believed mine; else goes to the nearest one, holds within
  ``work_radius`` submerged for ``disarm_s`` and disarms: SUCCESS (+3) if an armed mine was
  there, FAILURE if not or if it was inert (the contact is set aside either way). With
  inspection (``work.inspect_s`` > 0) it first inspects the mine for ``inspect_s``: an inert
  mine or an empty spot is set aside at once (FAILURE), an armed one is disarmed for
  ``disarm_s`` more (an inspected contact remembers it is armed). It retargets if its contact
  stops being believed a mine on the way.
- ``pick_up``: the same for objects with ``pick_up_s``; FAILURE also when already carrying.
- ``take_to_drop_off``: FAILURE when not carrying; else goes to the drop-off, holds there for
  ``drop_off_s`` and delivers: SUCCESS (FAILURE when its navigation drifted and it held
  outside the true drop-off).
- ``go_to_likely_target``: FAILURE with no likely contact; else goes to the nearest one and
  marks it inspected once within ``inspect_range`` (where the sonar sees it well): SUCCESS;
  also SUCCESS when the contact resolves (found or dismissed) on the way. With the
  side-scan (``sensor.model: side_scan``), blind ahead and below, it instead runs two
  straight passes with the contact abeam, each from the aspect most unlike the contact's
  last observation, and marks it inspected after them
  (:class:`~marine_sim.behaviours.actions.GoToLikelyTarget`).
- ``random_walk``: from the nearest waypoint, to a random roadmap neighbour (not straight
  back unless at a dead end), and on; always RUNNING.
- ``shortest_path``: greedy exploration: the shortest roadmap path to the nearest unvisited
  waypoint (by path length), then the next; always RUNNING.
- ``coverage``: a systematic lawnmower: the next unvisited waypoint in the roadmap's
  boustrophedon order, reached along the roadmap; or, with ``coverage.pattern: lanes``, the
  next unswept point of straight lanes one swath apart (:mod:`marine_sim.map.sweep`), straight
  there; always RUNNING.
- ``get_fix``: with ``navigation.model: exact``, or when already fixed at the surface,
  SUCCESS at once (the position is known; it does not surface); else surfaces, keeping
  station where it came up, RUNNING until the GPS fix arrives (``fix_time_s`` at the
  surface), then SUCCESS. The next action that needs depth dives again; halted, it releases
  the pilot like any action and leaves the depth to the next one.

The three planners share the world's record of visited waypoints (any waypoint the vehicle
passes within ``roadmap.visit_radius``); when every waypoint is visited it starts afresh.
"""

from marine_sim.behaviours.actions import (
    Action,
    Disarm,
    GetFix,
    GoToComms,
    GoToLikelyTarget,
    PickUp,
    Report,
    TakeToDropOff,
)
from marine_sim.behaviours.conditions import (
    CONDITIONS,
    AtSurface,
    CarryingObject,
    Condition,
    FixNeeded,
    InComms,
    IsArmed,
    LikelyTargetFound,
    MineFound,
    ObjectFound,
    TargetFound,
)
from marine_sim.behaviours.explore import Coverage, Explore, RandomWalk, ShortestPath
from marine_sim.behaviours.factory import ACTIONS, leaf_factory

__all__ = ["ACTIONS", "CONDITIONS", "Action", "AtSurface", "CarryingObject", "Condition",
           "Coverage", "Disarm", "Explore", "FixNeeded", "GetFix", "GoToComms",
           "GoToLikelyTarget", "InComms", "IsArmed", "LikelyTargetFound", "MineFound",
           "ObjectFound", "PickUp", "RandomWalk", "Report", "ShortestPath", "TakeToDropOff",
           "TargetFound", "leaf_factory"]
