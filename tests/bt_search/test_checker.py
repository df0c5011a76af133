"""check_task, the plug-in author's checker: a good plug-in passes, each breach of the Task
contract fails with a message naming the tree, seed, runtime and field; the shipped tasks
pass."""

from __future__ import annotations

import numpy as np
import pytest

import bt_search
from bt_search.errors import TaskCheckError
from bt_search.grammar.groups import Group
from bt_search.runtime.leaf import Leaf, Status
from bt_search.runtime.runner import build_runner
from bt_search.tasks.base import EpisodeResult
from bt_search.tasks.checker import available_runtimes, check_task
from bt_search.tasks.registry import make
from bt_search.tree.model import Kind, Tree


class _Lamp:
    """A lamp that is off; ``switch_on`` takes two ticks, ``lamp_on`` says whether it is on."""

    def __init__(self) -> None:
        self.on = False
        self.progress = 0


class _SwitchOn:
    def __init__(self, lamp: _Lamp) -> None:
        self.lamp = lamp

    def tick(self) -> Status:
        self.lamp.progress += 1
        if self.lamp.progress >= 2:
            self.lamp.on = True
            return Status.SUCCESS
        return Status.RUNNING

    def halt(self) -> None:
        self.lamp.progress = 0


class _Wait:
    def tick(self) -> Status:
        return Status.RUNNING

    def halt(self) -> None:
        return None


class _LampOn:
    def __init__(self, lamp: _Lamp, running: bool = False) -> None:
        self.lamp, self.running = lamp, running

    def tick(self) -> Status:
        if self.running:
            return Status.RUNNING
        return Status.SUCCESS if self.lamp.on else Status.FAILURE

    def halt(self) -> None:
        return None


class LampTask:
    """A small plug-in task: 5 ticks; reward 1 if the lamp is on, minus 0.1 for every tick
    of ``switch_on`` since it was last halted."""

    groups = (Group("lamp", ("switch_on", "wait"), ("lamp_on",)),)
    default_action: str | None = "wait"
    manual_tree: Tree | None = bt_search.parse("? ( (lamp_on) [switch_on] )")

    def leaf(self, lamp: _Lamp, kind: Kind, name: str) -> Leaf:
        if kind is Kind.CONDITION:
            return _LampOn(lamp)
        return _SwitchOn(lamp) if name == "switch_on" else _Wait()

    def episode(self, tree: Tree, seed: int, runtime: str = "fast") -> EpisodeResult:
        lamp = _Lamp()
        runner = build_runner(tree, lambda kind, name: self.leaf(lamp, kind, name), runtime)
        for _ in range(5):
            runner.tick()
        runner.halt()
        return EpisodeResult(float(lamp.on) - 0.1 * lamp.progress, runner.activated(),
                             {"on": float(lamp.on)})


class NoisyLamp(LampTask):
    """Its reward is drawn from an unseeded source: not deterministic."""

    def episode(self, tree: Tree, seed: int, runtime: str = "fast") -> EpisodeResult:
        result = super().episode(tree, seed, runtime)
        return EpisodeResult(result.reward + float(np.random.default_rng().random()),
                             result.activated, result.info)


class RuntimeLamp(LampTask):
    """Scores py_trees episodes differently: the runtimes disagree."""

    def episode(self, tree: Tree, seed: int, runtime: str = "fast") -> EpisodeResult:
        result = super().episode(tree, seed, runtime)
        return EpisodeResult(result.reward + (runtime == "py_trees"), result.activated)


class RunningCondition(LampTask):
    """Its condition returns RUNNING."""

    def leaf(self, lamp: _Lamp, kind: Kind, name: str) -> Leaf:
        return _LampOn(lamp, running=True) if kind is Kind.CONDITION else super().leaf(
            lamp, kind, name)


class UnbuildableLeaf(LampTask):
    """Declares ``wait`` but cannot build it."""

    def leaf(self, lamp: _Lamp, kind: Kind, name: str) -> Leaf:
        if name == "wait":
            raise KeyError(name)
        return super().leaf(lamp, kind, name)


class UndeclaredDefault(LampTask):
    """Its default action is in no group."""

    default_action = "sleep"


def test_a_good_plug_in_passes() -> None:
    check_task(LampTask())
    bt_search.check_task(LampTask(), trees=2, seed=3, runtimes=("fast", "py_trees"))


@pytest.mark.parametrize(("task", "message"), [
    (NoisyLamp(), r"check_task: not deterministic: tree '\? \( \[switch_on\] \)', seed \d+, "
                  r"runtime fast, run twice: reward .* vs "),
    (RuntimeLamp(), r"check_task: runtimes disagree: tree '\? \( \[switch_on\] \)', seed "
                    r"\d+: fast vs py_trees: reward 0.5 vs 1.5"),
    (RunningCondition(), r"runtime fast: the episode raised LeafError: condition 'lamp_on' "
                         "returned RUNNING"),
    (UnbuildableLeaf(), r"tree '\? \( \[wait\] \)', seed \d+, runtime fast: the episode "
                        "raised KeyError: 'wait'"),
    (UndeclaredDefault(), "default action 'sleep' is in no group"),
    (object(), "object is not a Task: it has no groups, default_action, manual_tree, episode"),
])
def test_a_broken_plug_in_fails_naming_what(task: object, message: str) -> None:
    with pytest.raises(TaskCheckError, match=message) as info:
        check_task(task)
    assert "\n" not in str(info.value)


def test_a_tick_level_disagreement_is_named() -> None:
    """The same reward but a different tick: the record says which tick and leaf."""

    class Stubborn(LampTask):
        def leaf(self, lamp: _Lamp, kind: Kind, name: str) -> Leaf:
            made = super().leaf(lamp, kind, name)
            if self.runtime == "py_trees" and name == "switch_on":
                return _Wait()
            return made

        def episode(self, tree: Tree, seed: int, runtime: str = "fast") -> EpisodeResult:
            self.runtime = runtime
            result = super().episode(tree, seed, runtime)
            return EpisodeResult(0.0, result.activated)

    with pytest.raises(TaskCheckError, match=r"fast vs py_trees: root status at tick 2: "
                                             "SUCCESS vs RUNNING"):
        check_task(Stubborn())


@pytest.mark.parametrize(("task_id", "params", "trees"), [
    ("multiplication", {}, 5),
    ("pickplace", {"scenario": 1}, 3),
    ("pickplace", {"scenario": 3}, 3),
    ("marine", {}, 1),
])
def test_the_shipped_tasks_pass(task_id: str, params: dict[str, object], trees: int) -> None:
    check_task(make(task_id, params), trees=trees)


def test_btcpp_is_checked_when_installed() -> None:
    pytest.importorskip("behaviortreepy")
    assert available_runtimes() == ("fast", "py_trees", "btcpp")
