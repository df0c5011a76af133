"""Scenario loading and validation, and the task registry."""

from __future__ import annotations

import dataclasses
import pathlib

import pytest

from bt_search.errors import ScenarioError, UnknownTaskError
from bt_search.io.scenario_files import shipped_scenarios
from bt_search.scenario.loader import load_scenario, scenario_from_text
from bt_search.search.dag import BACKPROP_RULES
from bt_search.search.settings import EvaluationConfig, LearningConfig
from bt_search.tasks import registry

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = sorted(pathlib.Path(p) for p in shipped_scenarios().values())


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


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("name: m\ntask: multiplication\nlearning: {rounds: 3}\nlearning: {rounds: 5}\n",
         "learning: key given twice, on line 3 and on line 4"),
        ("name: m\ntask: multiplication\nlearning:\n  rounds: 3\n  method: mcdags\n"
         "  rounds: 4\n", "learning.rounds: key given twice, on line 4 and on line 6"),
        ("name: m\ntask: multiplication\nlearning: {rounds: 3, rounds: 5}\n",
         "learning.rounds: key given twice, on line 3, columns 12 and 23"),
        ("name: m\ntask: multiplication\ngroups:\n  - {name: a, actions: [1]}\n"
         "  - name: b\n    actions: [2]\n    name: c\n",
         "groups[1].name: key given twice, on line 5 and on line 7"),
        ("name: m\nname: n\ntask: multiplication\n", "name: key given twice, on line 1 and on line 2"),
        # equal once loaded: PyYAML would keep one of them
        ("name: m\ntask: multiplication\ntask_params: {1: a, 1.0: b}\n",
         "task_params.1.0: key given twice, on line 3, columns 15 and 21"),
    ],
)
def test_duplicate_keys_are_refused_at_any_depth(text: str, message: str,
                                                 tmp_path: pathlib.Path) -> None:
    path = tmp_path / "dup.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as e:
        load_scenario(path)
    assert str(e.value) == f"{path}: {message}: keep one"


def test_merge_keys_may_be_overridden() -> None:
    sc = scenario_from_text("name: m\ntask: multiplication\ntask_params:\n"
                            "  <<: {conditions: [0, 1]}\n  conditions: [0, 1, 2]\n")
    assert sc.task_params == {"conditions": [0, 1, 2]}


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("name: m\ntask: multiplication\nlearning: " + "[" * 5000 + "]" * 5000 + "\n",
         "line 3: nesting deeper than 64 levels"),
        ("name: m\ntask: multiplication\ntask_params: &p {conditions: *p}\n",
         "task_params.conditions: line 3: an alias refers to a list or mapping that "
         "contains it"),
        ("a: &a [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n"  # a list of ten lists of ten ... 10**7
         + "".join(f"{y}: &{y} [{', '.join([f'*{x}'] * 10)}]\n"
                   for x, y in zip("abcdef", "bcdefg", strict=True))
         + "name: m\ntask: multiplication\n", "aliases expand to more than 1000000 values"),
    ],
)
def test_nesting_and_aliases_are_bounded(text: str, fragment: str) -> None:
    with pytest.raises(ScenarioError) as e:
        scenario_from_text(text, "bad.yaml")
    assert str(e.value).startswith("bad.yaml: ") and fragment in str(e.value)


@pytest.mark.parametrize("empty", ["null", "{}", "0", "''", "[]", "false"])
def test_a_false_like_section_still_means_empty(empty: str) -> None:
    sc = scenario_from_text(f"name: m\ntask: multiplication\ntask_params: {empty}\n"
                            f"learning: {empty}\nevaluation: {empty}\n")
    assert sc.learning == LearningConfig() and sc.evaluation == EvaluationConfig()
    assert sc.task_params == {}


def test_learning_schema_lists_every_learning_field() -> None:
    from bt_search.scenario.schema import scenario_schema

    learning = scenario_schema("multiplication")["properties"]["learning"]
    assert list(learning["properties"]) == [f.name for f in dataclasses.fields(LearningConfig)]
    assert {k: p.get("default") for k, p in learning["properties"].items()} == \
        LearningConfig().to_dict()
    assert learning["properties"]["backprop"]["enum"] == list(BACKPROP_RULES)
