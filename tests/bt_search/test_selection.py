"""The final choice on validation worlds."""

from __future__ import annotations

from bt_search.evaluation.evaluator import Evaluation, training_seeds
from bt_search.search.selection import select, validation_seeds


def test_validation_seeds_are_disjoint_and_deterministic() -> None:
    train = training_seeds(5, 16)
    val = validation_seeds(5, 64, train)
    assert len(set(val)) == 64 and not set(val) & set(train)
    assert val == validation_seeds(5, 64, train)
    assert all(s >= 10**9 for s in val)  # never a held-out seed like 100000


def test_select_rescores_the_top_candidates() -> None:
    def ev(text: str, reward: float, failed: bool = False) -> Evaluation:
        return Evaluation(text, reward, (reward,), text, failed)

    cache = {e.tree: e for e in [
        ev("? ( -> ( [5] ) )", 0.9),  # a lucky score: its true value is 0
        ev("? ( -> ( (0) [0] ) -> ( [1] ) )", 0.6),  # truly 10/16
        ev("? ( -> ( [1] ) )", 0.3),
        ev("? ( -> ( [3] ) )", 1.0, failed=True),  # failed evaluations are never chosen
    ]}
    sel = select(cache, "multiplication", {}, 0, [1], 2, 2)
    assert sel is not None
    assert sel.tree == "? ( -> ( (0) [0] ) -> ( [1] ) )"
    assert sel.validation_reward == 10 / 16 and sel.training_reward == 0.6
    assert [c[0] for c in sel.candidates] == ["? ( -> ( [5] ) )",
                                              "? ( -> ( (0) [0] ) -> ( [1] ) )"]
    assert sel.reference_reward is None


def test_select_scores_a_reference_on_the_same_worlds() -> None:
    cache = {"? ( -> ( [1] ) )": Evaluation("? ( -> ( [1] ) )", 0.3, (0.3,), "? ( -> ( [1] ) )")}
    sel = select(cache, "multiplication", {}, 0, [1], 2, 2,
                 reference="? ( -> ( (0) [0] ) -> ( [1] ) )")
    assert sel is not None and sel.reference_reward == 10 / 16
    assert sel.tree == "? ( -> ( [1] ) )"  # the reference is scored, never chosen
    assert [c[0] for c in sel.candidates] == ["? ( -> ( [1] ) )"]
