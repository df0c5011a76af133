"""Reward bookkeeping: each entity once, never negative, only under the task's rules."""

from __future__ import annotations

from marine_helpers import QUIET, believe, make_world, place

from marine_sim.task import make_task
from marine_sim.trace import TraceRecorder
from marine_sim.world import World

COMMS = (60.0, 540.0)


def _surface(world: World) -> None:
    world.vehicle.surface()
    world.step_physics(int(world.params.vehicle.surface_time_s / world.dt) + 1)
    world.sense()


def test_report_needs_the_surface_and_comms() -> None:
    world = make_world(QUIET, [("target", 300, 300)], start=COMMS)
    believe(world, "target", 300, 300)
    assert world.report() == 0  # submerged
    place(world, 300.0, 30.0)
    _surface(world)
    assert world.report() == 0  # at the surface, out of comms
    place(world, *COMMS)
    world.sense()
    assert world.report() == 1 and world.reward == 3.0
    assert world.report() == 0 and world.reward == 3.0


def test_two_contacts_on_one_target_earn_once() -> None:
    world = make_world(QUIET, [("target", 300, 300)], start=COMMS)
    believe(world, "target", 298, 300)
    believe(world, "target", 303, 301)
    _surface(world)
    assert world.report() == 1
    assert world.reward == 3.0 and world.false_reports == 1


def test_delivery_needs_a_pickup_and_counts_once() -> None:
    world = make_world(QUIET, [("object", 100, 100)], start=(100.0, 100.0))
    assert not world.deliver() and world.reward == 0.0
    c = believe(world, "object", 100, 100)
    assert world.pick_up(c) and world.reward == 3.0
    c2 = believe(world, "object", 100, 100)
    assert not world.pick_up(c2)  # hands full
    assert world.deliver() and world.reward == 5.0
    c3 = believe(world, "object", 100, 100)
    assert not world.pick_up(c3)  # it is gone
    assert not world.deliver()
    assert world.reward == 5.0 and world.finished


def test_disarming_clutter_or_nothing_earns_nothing() -> None:
    world = make_world(QUIET, [("clutter", 100, 100), ("mine", 400, 400)], start=(100, 100))
    assert not world.disarm(believe(world, "mine", 100, 100))
    place(world, 250.0, 250.0)
    assert not world.disarm(believe(world, "mine", 250, 250))
    assert world.reward == 0.0 and world.failed_disarms == 2
    place(world, 401.0, 400.0)
    assert world.disarm(believe(world, "mine", 400, 400))
    assert not world.disarm(believe(world, "mine", 400, 400))
    assert world.reward == 3.0 and world.finished


def test_rewards_add_up_and_never_exceed_the_world() -> None:
    task = make_task({})
    for seed in range(100010, 100016):
        r = task.episode(task.manual_tree, seed)
        i = r.info
        assert r.reward == 3 * (i["reports"] + i["disarms"] + i["pickups"]) + 2 * i["deliveries"]
        assert i["reports"] <= 5 and i["disarms"] <= 5 and i["deliveries"] <= i["pickups"] <= 5
        assert r.reward >= 0


def test_manual_tree_never_stalls() -> None:
    # a sequence that succeeds with no action running is only ever transient
    task = make_task({})
    for seed in range(100020, 100026):
        rec = TraceRecorder()
        task.episode(task.manual_tree, seed, recorder=rec)
        idle = longest = 0
        for frame in rec.frames:
            idle = idle + 1 if frame.action is None else 0
            longest = max(longest, idle)
        assert longest <= 2, seed
