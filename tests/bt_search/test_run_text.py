"""The learn summary's text: a learned tree below the manual design on validation is said."""

from __future__ import annotations

import dataclasses

from bt_search.io.run_text import summary_lines
from bt_search.search.summary import RunResult
from bt_search.tree.model import parse

BASE = RunResult(tree=parse("? ( -> ( [a] ) )"), reward=9.0, method="mcdags-sa", seed=0,
                 scenario="s", evaluations=40, rounds=1, stopped="budget",
                 training_seeds=(1, 2), reconstructed=None, manual_reward=10.0,
                 normalized_reward=0.9, search_best_tree=parse("? ( -> ( [a] ) )"),
                 search_best_reward=9.0, validated=True, validation_reward=9.0,
                 validation_episodes=8, validation_candidates=(("? ( -> ( [a] ) )", 9.0, 0.5),),
                 manual_validation_reward=10.0)


def _warned(result: RunResult) -> bool:
    return any(line.startswith("below the manual design") for line in summary_lines(result, 1.0))


def test_a_tree_below_the_manual_design_on_validation_is_flagged() -> None:
    assert _warned(BASE)
    assert not _warned(dataclasses.replace(BASE, validation_reward=10.5, normalized_reward=1.05))
    assert not _warned(dataclasses.replace(BASE, validated=False))  # no validation: no claim
