"""The fast runtime drives the same marine episodes as py_trees: identical returns, reward
figures and activated nodes on 20 worlds for the manual tree and for 20 random grammar trees."""

from __future__ import annotations

import pathlib

import numpy as np
import yaml

from bt_search.grammar.core import make_grammar
from bt_search.grammar.rollout import random_tree
from marine_sim.task import GROUPS, make_task

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_fast_and_py_trees_give_identical_marine_episodes() -> None:
    with open(ROOT / "scenarios" / "marine.yaml", encoding="utf-8") as f:
        task = make_task(yaml.safe_load(f)["task_params"])
    grammar = make_grammar("structured", GROUPS, "coverage")
    rng = np.random.default_rng(20)
    cases = [(task.manual_tree, 100000 + k) for k in range(20)]
    cases += [(random_tree(grammar, rng), 200000 + k) for k in range(20)]
    for tree, seed in cases:
        assert tree is not None
        fast = task.episode(tree, seed, "fast")
        ref = task.episode(tree, seed, "py_trees")
        assert fast.reward == ref.reward, (str(tree), seed)
        assert fast.info == ref.info, (str(tree), seed)
        assert fast.activated == ref.activated, (str(tree), seed)
