"""The marine task: the Task protocol, scenario files, tracing, and what trees earn."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from bt_search.grammar.groups import Group
from bt_search.tasks.base import Task
from bt_search.tree.model import parse
from marine_sim.task import MANUAL_TREE_TEXT, make_task
from marine_sim.trace import TraceRecorder

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
MARINE_FILES = sorted(SCENARIOS.glob("marine*.yaml"))
HELD_OUT = range(100000, 100050)
COVERAGE = parse("? ( -> ( [coverage] ) )")
RANDOM_WALK = parse("? ( -> ( [random_walk] ) )")


def _load(path: Path) -> dict:
    with open(path, encoding="utf-8") as f:
        return yaml.safe_load(f)


def test_task_satisfies_the_protocol() -> None:
    task = make_task({})
    assert isinstance(task, Task)
    assert [g.name for g in task.groups] == ["comms", "mines", "objects", "likely",
                                             "random_walk", "shortest_path", "coverage"]
    assert task.groups[0] == Group("comms", ("go_to_comms", "report"),
                                   ("in_comms", "target_found", "at_surface"))
    assert task.groups[2] == Group("objects", ("pick_up", "take_to_drop_off"),
                                   ("object_found", "carrying_object"))
    assert task.default_action == "coverage"
    assert task.manual_tree == parse(MANUAL_TREE_TEXT)
    assert str(task.manual_tree) == MANUAL_TREE_TEXT


def test_episode_result_and_activated_nodes() -> None:
    task = make_task({})
    r = task.episode(task.manual_tree, 100000)
    paths = {p for p, _ in task.manual_tree.nodes()}
    assert () in r.activated and r.activated <= paths
    task.manual_tree.prune(r.activated)  # a valid reconstruction b'
    for key in ("reports", "disarms", "pickups", "deliveries", "steps", "ticks", "sim_time"):
        assert key in r.info
    assert r.reward == 3 * (r.info["reports"] + r.info["disarms"] + r.info["pickups"]) + \
        2 * r.info["deliveries"]


@pytest.mark.parametrize("path", MARINE_FILES, ids=lambda p: p.name)
def test_scenario_files_validate_and_run(path: Path) -> None:
    data = _load(path)
    assert data["task"] == "marine"
    task = make_task(data.get("task_params") or {})
    groups = [Group(g["name"], tuple(g["actions"]), tuple(g.get("conditions") or ()))
              for g in data["groups"]]
    assert tuple(groups) == task.groups
    assert data["default_action"] == task.default_action
    r = task.episode(task.manual_tree, 100000)
    assert math.isfinite(r.reward)


def test_there_are_harder_scenarios() -> None:
    names = {p.name for p in MARINE_FILES}
    assert {"marine.yaml", "marine-crosscurrent.yaml", "marine-harbour.yaml"} <= names


def test_trace_records_every_tick() -> None:
    task = make_task({})
    rec = TraceRecorder()
    r = task.episode(task.manual_tree, 100001, recorder=rec)
    assert rec.result == r
    assert len(rec.frames) == r.info["ticks"]
    last = rec.frames[-1]
    assert last.reward == r.reward
    assert {f.action for f in rec.frames} >= {"coverage"}
    assert len(last.entities) == 23
    assert any(f.detections for f in rec.frames)
    assert rec.current_at(10.0, 10.0, 0.0) == pytest.approx((0.0, 0.3))
    assert rec.roadmap_edges and len(rec.roadmap_points) == 103
    assert all(math.isfinite(f.x) and math.isfinite(f.y) for f in rec.frames)


def test_manual_tree_beats_single_planners_on_held_out_worlds() -> None:
    with open(SCENARIOS / "marine.yaml", encoding="utf-8") as f:
        task = make_task(yaml.safe_load(f)["task_params"])
    manual = [task.episode(task.manual_tree, s) for s in HELD_OUT]
    coverage = [task.episode(COVERAGE, s).reward for s in HELD_OUT]
    walk = [task.episode(RANDOM_WALK, s).reward for s in HELD_OUT]
    mean = sum(r.reward for r in manual) / len(manual)
    assert mean > 5.0
    assert mean > 5 * max(sum(coverage) / len(coverage), sum(walk) / len(walk), 0.5)
    for source in ("reports", "disarms", "pickups", "deliveries"):
        assert sum(r.info[source] > 0 for r in manual) >= 3, source
