"""Scenario loading and validation, and the task registry."""

from __future__ import annotations

import pathlib

import pytest

from bt_search.errors import ScenarioError, UnknownTaskError
from bt_search.scenario.loader import load_scenario, scenario_from_text
from bt_search.tasks import registry

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml"))


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.name)
def test_every_shipped_scenario_validates(path: pathlib.Path) -> None:
    sc = load_scenario(path)
    assert sc.groups and sc.task is not None
    assert sc.to_json()


def test_minimal_scenario_uses_defaults() -> None:
    sc = scenario_from_text("name: m\ntask: multiplication\n")
    assert sc.seed == 0 and sc.learning.method == "mcdags-sa" and sc.learning.rounds == 50
    assert sc.default_action is None and len(sc.groups) == 1


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("", "the file is empty"),
        ("- a\n- b\n", "expected a mapping"),
        ("name: m\n", "task: required key is missing"),
        ("name: m\ntask: multiplcation\n", "task: unknown task 'multiplcation' (did you mean "
         "'multiplication'?)"),
        ("name: m\ntask: multiplication\nlearning: {rounds: -3}\n",
         "learning.rounds: expected a positive integer, got -3"),
        ("name: m\ntask: multiplication\nlearning: {roundz: 3}\n",
         "learning.roundz: unknown key (did you mean 'rounds'?)"),
        ("name: m\ntask: multiplication\nlearning: {method: mcdag}\n",
         "learning.method: unknown value 'mcdag' (did you mean 'mcdags'?)"),
        ("name: m\ntask: multiplication\nseed: -1\n", "seed: expected an integer in [0, 4294967295], got -1"),
        ("name: m\ntask: multiplication\ngroups: [{name: a, actions: []}]\n",
         "groups[0].actions: a group needs at least one action"),
        ("name: m\ntask: multiplication\ngroups: [{name: a, actions: [9]}]\n",
         "groups[0].actions[0]: unknown action '9'"),
        ("name: m\ntask: multiplication\ngroups: [{name: a, actions: [1, 1]}]\n",
         "groups[0].actions[1]: duplicate action '1'"),
        ("name: m\ntask: multiplication\ndefault_action: 5\ngroups: [{name: a, actions: [1]}]\n",
         "default_action: '5' is in no group"),
        ("name: m\ntask: multiplication\nevaluation: {episodes: 0}\n",
         "evaluation.episodes: expected a positive integer"),
        ("name: m\ntask: multiplication\nlearning: {rounds: 1000000000}\n",
         "learning.rounds: expected an integer in [1, 100000]"),
        ("name: [\n", "YAML syntax error at line 2"),
        ("name: m\ntask: multiplication\ntask_params: {conditions: [0, 0]}\n",
         "task_params.conditions: duplicate entries"),
        ("name: m\ntask: multiplication\nextra: 1\n", "extra: unknown key"),
    ],
)
def test_bad_scenarios_name_the_key(text: str, fragment: str) -> None:
    with pytest.raises(ScenarioError) as e:
        scenario_from_text(text, "bad.yaml")
    assert str(e.value).startswith("bad.yaml: ")
    assert fragment in str(e.value)


def test_yaml_tags_are_not_executed() -> None:
    with pytest.raises(ScenarioError, match="YAML"):
        scenario_from_text("name: !!python/object/apply:os.system ['echo hi']\ntask: x\n")


def test_registry_did_you_mean_and_entry_points() -> None:
    assert "multiplication" in registry.task_ids()
    assert registry.task_ids().get("marine") == "marine_sim.task:make_task"
    with pytest.raises(UnknownTaskError, match="did you mean 'marine'"):
        registry.factory("marin")
    registry.register("mult2", "bt_search.tasks.multiplication:make_task")
    assert registry.make("mult2", {}).groups[0].name == "all"
