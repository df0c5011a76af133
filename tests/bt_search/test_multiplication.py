"""The multiplication-of-conditions task, with hand-computed expectations."""

from __future__ import annotations

import pytest

from bt_search.errors import ScenarioError
from bt_search.tasks.multiplication import MultiplicationTask, make_task
from bt_search.tree.model import parse

TASK = MultiplicationTask()


@pytest.mark.parametrize("runtime", ["fast", "py_trees"])
@pytest.mark.parametrize(
    ("text", "expected"),
    [
        # optimal: every one of the 16 subsets answered correctly
        ("? ( -> ( (0) [0] ) -> ( (2) (3) [6] ) -> ( (2) [2] ) -> ( (3) [3] ) -> ( [1] ) )", 1.0),
        # (0) true in 8 of 16 subsets, and then 0 is right
        ("? ( -> ( (0) [0] ) )", 8 / 16),
        # plus [1]: right for {} and {1}; wrong for the other 6 subsets without 0
        ("? ( -> ( (0) [0] ) -> ( [1] ) )", 10 / 16),
        # [1] alone: right for {} and {1} only
        ("? ( -> ( [1] ) )", 2 / 16),
        # the first ticked action is always 5, never a product of {0..3}
        ("? ( -> ( [5] ) -> ( (0) [0] ) )", 0.0),
        # no action ever ticked when (1) fails; 4 is never right either
        ("? ( -> ( (1) [4] ) )", 0.0),
        # ! (0) then 1: right for {} and {1}; (0) true -> falls to [0]: 8 right
        ("? ( -> ( ! ( (0) ) ? ( (2) (3) [1] ) ) -> ( [0] ) )", 10 / 16),
    ],
)
def test_hand_computed_rewards(runtime: str, text: str, expected: float) -> None:
    assert TASK.episode(parse(text), 0, runtime).reward == pytest.approx(expected)


def test_reward_is_independent_of_seed_and_activation_is_recorded() -> None:
    tree = parse("? ( -> ( (0) [0] ) -> ( [1] ) -> ( [2] ) )")
    a, b = TASK.episode(tree, 0), TASK.episode(tree, 12345)
    assert a.reward == b.reward
    # [2] is never reached: [1] always runs first
    assert (2,) not in a.activated and (1, 0) in a.activated


def test_parameters() -> None:
    small = make_task({"conditions": [2, 3], "actions": [1, 2, 3, 6]})
    assert small.episode(parse("? ( -> ( (2) (3) [6] ) -> ( (2) [2] ) -> ( (3) [3] ) "
                               "-> ( [1] ) )")).reward == 1.0
    with pytest.raises(ScenarioError, match=r"task_params.conditions\[1\]"):
        make_task({"conditions": [1, -2]})
    with pytest.raises(ScenarioError, match="unknown key"):
        make_task({"condition": [1]})
