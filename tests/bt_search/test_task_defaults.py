"""A task's own learning defaults (the optional ``learning_defaults`` hook): a marine
scenario that leaves ``learning`` out learns with the settings of the default learn
(docs/results/default-learn/README.md)."""

from __future__ import annotations

from bt_search.io.scenario_files import load_scenario_arg
from bt_search.scenario.loader import scenario_from_text
from bt_search.search.settings import LearningConfig
from bt_search.tasks.base import learning_defaults


def test_a_minimal_marine_scenario_gets_the_headline_settings() -> None:
    minimal = scenario_from_text("name: m\ntask: marine\n").learning
    shipped = load_scenario_arg("marine").learning
    for key in ("rounds", "samples_per_round", "episodes_per_evaluation", "sa_iterations",
                "validation_episodes", "validation_candidates", "method", "batch_size",
                "rotate_worlds", "climb_literals", "climb_evaluations",
                "initial_mcdags_rounds", "max_evaluations"):
        assert getattr(minimal, key) == getattr(shipped, key), key
    assert (minimal.rounds, minimal.samples_per_round, minimal.episodes_per_evaluation,
            minimal.validation_episodes, minimal.rotate_worlds) == (20, 100, 8, 64, 1)
    assert minimal.batch_size == 8
    assert (minimal.initial_mcdags_rounds, minimal.max_evaluations) == (3, 1200)


def test_given_keys_win_and_other_tasks_keep_bt_search_defaults() -> None:
    sc = scenario_from_text("name: m\ntask: marine\nlearning: {rounds: 3}\n").learning
    assert sc.rounds == 3 and sc.samples_per_round == 100
    mult = scenario_from_text("name: m\ntask: multiplication\n").learning
    assert mult == LearningConfig()
    assert learning_defaults(object()) == {}


def test_the_other_shipped_marine_files_keep_the_fixed_world_settings() -> None:
    # their figures (Fig. 5 on marine-fixed, the transfer and worlds tables) were measured
    # without rotation or climbing; the task's defaults now have both
    for name in ("marine-fixed", "marine-classic", "marine-crosscurrent", "marine-harbour"):
        learning = load_scenario_arg(name).learning
        assert (learning.rotate_worlds, learning.climb_literals) == (0, 0), name
        assert learning.samples_per_round == 200, name
        assert (learning.initial_mcdags_rounds, learning.max_evaluations) == (10, None), name
