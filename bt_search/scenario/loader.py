"""Scenario files: the YAML a user hands in, loaded with ``yaml.safe_load`` semantics and
validated.

A minimal file is ``name`` and ``task``; everything else has defaults::

    name: marine-default
    task: marine                 # a registered task id
    seed: 0                      # run seed: worlds, search, everything derives from it
    task_params: {...}           # validated by the task
    groups:                      # optional: defaults to the task's own groups
      - {name: comms, actions: [go_to_comms, report], conditions: [in_comms, target_found]}
    default_action: coverage     # optional: defaults to the task's; null for none
    learning: {method: mcdags-sa, rounds: 50, samples_per_round: 1000, ...}
    evaluation: {episodes: 100, seed: 100000}

Errors name the file, the key path and what is allowed, e.g.
``scenarios/x.yaml: learning.rounds: expected a positive integer, got -3``. The reader
(:class:`ScenarioYamlLoader`, a ``yaml.SafeLoader``) also refuses what ``safe_load`` lets
through silently or crashes on: a key given twice in one mapping (PyYAML keeps the last),
nesting deeper than :data:`MAX_YAML_NESTING`, an alias inside what it refers to, and aliases
that expand past :data:`MAX_YAML_NODES` values.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import yaml

from bt_search.checks import check_str, did_you_mean, show, type_name
from bt_search.errors import (
    GrammarError,
    ScenarioError,
    UnknownTaskError,
    UserInputError,
)
from bt_search.grammar.declared import GrammarSpec
from bt_search.grammar.groups import Group
from bt_search.scenario.grammar import check_declared
from bt_search.scenario.top_level import (
    GROUP_KEYS,
    SCENARIO_KEYS,
    UNSET,
    read_group,
    read_top_level,
)
from bt_search.search.settings import EvaluationConfig, LearningConfig, learning_from_mapping
from bt_search.sections import Section
from bt_search.tasks import registry
from bt_search.tasks.base import Task, learning_defaults, runnable_leaves
from bt_search.tree.model import Kind, Tree

_EMPTY_IF_FALSE = ("task_params", "learning", "evaluation")
MAX_SCENARIO_BYTES = 1_000_000
MAX_YAML_NESTING = 64
MAX_YAML_NODES = 1_000_000
"""The most values a scenario may hold with every alias expanded."""


@dataclass(frozen=True)
class Scenario:
    """A validated scenario. ``raw`` is the mapping it came from (it travels to workers as
    JSON text, never pickled); ``source`` names the file for messages."""

    name: str
    task_id: str
    seed: int
    task_params: Mapping[str, Any]
    groups: tuple[Group, ...]
    default_action: str | None
    learning: LearningConfig
    evaluation: EvaluationConfig
    raw: Mapping[str, Any] = field(repr=False)
    source: str = "<scenario>"
    task: Task = field(repr=False, compare=False, kw_only=True)
    """The task, built once from ``task_params`` when the scenario is loaded."""
    grammar: GrammarSpec | None = field(default=None, kw_only=True)
    """The grammar the scenario declares (``grammar``), None for the paper's Table I."""

    def to_json(self) -> str:
        """Canonical JSON of the scenario as given (what workers rebuild it from)."""
        return json.dumps(self.raw, sort_keys=True, separators=(",", ":"))

    def with_learning(self, learning: LearningConfig) -> Scenario:
        raw = dict(self.raw)
        raw["learning"] = learning.to_dict()
        return Scenario(self.name, self.task_id, self.seed, self.task_params, self.groups,
                        self.default_action, learning, self.evaluation, raw, self.source,
                        task=self.task, grammar=self.grammar)

    def with_seed(self, seed: int) -> Scenario:
        raw = dict(self.raw)
        raw["seed"] = seed
        return Scenario(self.name, self.task_id, seed, self.task_params, self.groups,
                        self.default_action, self.learning, self.evaluation, raw, self.source,
                        task=self.task, grammar=self.grammar)

    def check_tree(self, tree: Tree, source: str = "tree", run: bool = False) -> None:
        """Every action and condition of ``tree`` is one the scenario's groups offer (with
        ``run``, to run the tree rather than learn with it: or one the task can run,
        :func:`~bt_search.tasks.base.runnable_leaves`)."""
        actions = {a for g in self.groups for a in g.actions}
        conditions = {c for g in self.groups for c in g.conditions}
        if self.default_action:
            actions.add(self.default_action)
        if run:
            more_actions, more_conditions = runnable_leaves(self.task)
            actions |= more_actions
            conditions |= more_conditions
        for path, node in tree.nodes():
            for kind, known, word in ((Kind.ACTION, actions, "action"),
                                      (Kind.CONDITION, conditions, "condition")):
                if node.kind is kind and node.name not in known:
                    raise GrammarError(
                        f"{source}: unknown {word} {node.name!r} at node {list(path)}"
                        f"{did_you_mean(node.name, known)}; the scenario offers: "
                        f"{', '.join(sorted(known)) or 'none'}")


def build_task(task_id: str, params: Mapping[str, Any], source: str) -> Task:
    try:
        return registry.make(task_id, params)
    except UnknownTaskError as e:
        raise UnknownTaskError(f"{source}: task: {e}") from None
    except UserInputError as e:
        raise type(e)(f"{source}: {e}") from None


def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """Read, parse (``yaml.safe_load``) and validate a scenario file."""
    source = os.fspath(path)
    return scenario_from_text(read_text_file(source, "a scenario file", MAX_SCENARIO_BYTES),
                              source)


def read_text_file(source: str, kind: str, max_bytes: int) -> str:
    """The UTF-8 text of the YAML file ``source`` (``kind``: what it should be, for the
    errors), at most ``max_bytes`` long; a :class:`ScenarioError` naming the file if not."""
    try:
        if os.path.isdir(source):
            raise ScenarioError(f"{source}: is a folder, expected {kind} (.yaml)")
        size = os.path.getsize(source)
        if size > max_bytes:
            raise ScenarioError(f"{source}: file is {size} bytes; {kind} is at most "
                                f"{max_bytes}")
        with open(source, encoding="utf-8") as f:
            return f.read()
    except FileNotFoundError:
        raise ScenarioError(f"{source}: no such file") from None
    except UnicodeDecodeError:
        raise ScenarioError(f"{source}: not UTF-8 text") from None
    except OSError as e:
        raise ScenarioError(f"{source}: cannot read: {e.strerror}") from None


class ScenarioYamlLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` (the same tags and values) that refuses, with a
    :class:`~bt_search.errors.ScenarioError` naming the key path and the lines, duplicate
    keys at any depth, deep nesting, recursive aliases and alias bombs."""

    def __init__(self, stream: str):
        super().__init__(stream)
        self.nesting = 0

    def compose_node(self, parent: yaml.Node | None, index: int) -> yaml.Node | None:
        self.nesting += 1
        try:
            if self.nesting > MAX_YAML_NESTING:
                line = self.peek_event().start_mark.line + 1
                raise ScenarioError(f"line {line}: nesting deeper than {MAX_YAML_NESTING} "
                                    "levels of lists and mappings")
            return super().compose_node(parent, index)
        finally:
            self.nesting -= 1

    def get_single_node(self) -> yaml.Node | None:
        node = super().get_single_node()
        if node is not None:
            self.check(node)
        return node

    def check(self, root: yaml.Node) -> None:
        """Walk the composed document once (each aliased node once), without recursion."""
        expanded: dict[int, int] = {}  # node id -> values below it, aliases expanded
        open_ids: set[int] = set()  # the nodes on the way down to the current one
        stack: list[tuple[yaml.Node, str, bool]] = [(root, "", False)]
        while stack:
            node, path, leaving = stack.pop()
            children = _yaml_children(node)
            if leaving:
                open_ids.discard(id(node))
                size = 1 + sum(expanded[id(c)] for c, _ in children)
                if size > MAX_YAML_NODES:
                    raise ScenarioError(f"{path or 'the document'}: aliases expand to more "
                                        f"than {MAX_YAML_NODES} values")
                expanded[id(node)] = size
                continue
            if id(node) in expanded:
                continue
            if id(node) in open_ids:
                raise ScenarioError(f"{path}: line {node.start_mark.line + 1}: an alias "
                                    "refers to a list or mapping that contains it")
            if isinstance(node, yaml.MappingNode):
                self.check_unique_keys(node, path)
            open_ids.add(id(node))
            stack.append((node, path, True))
            for child, step in reversed(children):
                stack.append((child, _join(path, step), False))

    def check_unique_keys(self, node: yaml.MappingNode, path: str) -> None:
        first: dict[object, yaml.Node] = {}
        for key_node, _ in node.value:
            if not isinstance(key_node, yaml.ScalarNode) or key_node.tag.endswith(":merge"):
                continue  # the constructor refuses unhashable keys; merges are not keys
            key = self.construct_object(key_node)
            try:
                earlier = first.setdefault(key, key_node)
            except TypeError:
                continue
            if earlier is not key_node:
                raise ScenarioError(f"{_join(path, key_node.value)}: key given twice, "
                                    f"{_where(earlier, key_node)}: keep one")


def _where(a: yaml.Node, b: yaml.Node) -> str:
    la, lb = a.start_mark.line + 1, b.start_mark.line + 1
    if la != lb:
        return f"on line {la} and on line {lb}"
    return f"on line {la}, columns {a.start_mark.column + 1} and {b.start_mark.column + 1}"


def _yaml_children(node: yaml.Node) -> list[tuple[yaml.Node, str]]:
    if isinstance(node, yaml.MappingNode):
        out: list[tuple[yaml.Node, str]] = []
        for k, v in node.value:
            out += [(k, "(key)"), (v, str(k.value) if isinstance(k, yaml.ScalarNode) else "?")]
        return out
    if isinstance(node, yaml.SequenceNode):
        return [(v, f"[{i}]") for i, v in enumerate(node.value)]
    return []


def _join(path: str, step: str) -> str:
    if step.startswith("[") or not path:
        return path + step
    return f"{path}.{step}"


def scenario_from_text(text: str, source: str = "<scenario>") -> Scenario:
    return scenario_from_mapping(yaml_data(text, source), source)


def yaml_data(text: str, source: str) -> object:
    """The YAML ``text`` (from ``source``) read by :class:`ScenarioYamlLoader`; errors name
    ``source`` and the line."""
    loader = ScenarioYamlLoader(text)
    try:
        data = loader.get_single_data()
    except ScenarioError as e:
        raise ScenarioError(f"{source}: {e}") from None
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ScenarioError(f"{source}: YAML syntax error{where}: {e.problem}") from None
    except yaml.YAMLError as e:
        raise ScenarioError(f"{source}: YAML error: {e}") from None
    finally:
        loader.dispose()
    return data


def scenario_from_mapping(data: object, source: str = "<scenario>") -> Scenario:
    try:
        return _validate(data, source)
    except ScenarioError as e:
        msg = str(e)
        raise ScenarioError(msg if msg.startswith(f"{source}: ") else f"{source}: {msg}") from None


def _validate(data: object, source: str) -> Scenario:
    if data is None:
        raise ScenarioError("the file is empty: expected a mapping with at least 'name' and "
                            "'task'")
    if not isinstance(data, dict):
        raise ScenarioError(f"expected a mapping with at least 'name' and 'task' at the top, "
                            f"got {type_name(data)}")
    data = dict(json.loads(json.dumps(data, default=_no_json)))  # plain JSON types only
    # A false-like task_params, learning or evaluation (0, "", []) has always meant empty.
    view = {k: None if k in _EMPTY_IF_FALSE and not v else v for k, v in data.items()}
    top = read_top_level(Section(view, "", SCENARIO_KEYS))
    task = build_task(top.task_id, top.task_params, source)
    learning = top.learning
    defaults = learning_defaults(task)
    if defaults:  # the task's own defaults for the keys the scenario leaves out
        learning = learning_from_mapping({**defaults, **(view.get("learning") or {})},
                                         "learning")
    groups = _groups(top.groups, task)
    default = top.default_action
    if default is UNSET:
        default = task.default_action
    elif default is not None:
        if isinstance(default, int) and not isinstance(default, bool):
            default = str(default)
        default = check_str(default, "default_action")
        in_groups = [a for g in groups for a in g.actions]
        if default not in in_groups:
            raise ScenarioError(f"default_action: {default!r} is in no group"
                                f"{did_you_mean(default, in_groups)}; the groups' actions: "
                                f"{', '.join(in_groups)}")
    if top.grammar is not None:
        check_declared(top.grammar, groups, default)
    return Scenario(top.name, top.task_id, top.seed, top.task_params, groups, default,
                    learning, top.evaluation, data, source, task=task, grammar=top.grammar)


def _no_json(value: object) -> str:
    raise ScenarioError(f"unsupported YAML value {show(value)} ({type(value).__name__}): use "
                        "strings, numbers, booleans, lists and mappings")


def _groups(value: object, task: Task) -> tuple[Group, ...]:
    if value is UNSET or value is None:
        return task.groups
    offered_actions = {a for g in task.groups for a in g.actions}
    offered_conditions = {c for g in task.groups for c in g.conditions}
    if not isinstance(value, list) or not value:
        raise ScenarioError(f"groups: expected a non-empty list of groups, got {type_name(value)}")
    out: list[Group] = []
    seen_names: set[str] = set()
    for i, item in enumerate(value):
        where = f"groups[{i}]"
        name, actions, conditions = read_group(Section(item, where, GROUP_KEYS), i, seen_names)
        out.append(Group(name, _names(actions, f"{where}.actions", offered_actions, "action",
                                      required=True),
                         _names(conditions or [], f"{where}.conditions", offered_conditions,
                                "condition", required=False)))
    return tuple(out)


def _names(value: object, where: str, offered: set[str], word: str,
           required: bool) -> tuple[str, ...]:
    if value is None or (isinstance(value, list) and not value):
        if required:
            raise ScenarioError(f"{where}: a group needs at least one {word}")
        return ()
    if not isinstance(value, list):
        raise ScenarioError(f"{where}: expected a list of {word} names, got {type_name(value)}")
    out: list[str] = []
    for j, item in enumerate(value):
        if isinstance(item, int) and not isinstance(item, bool):
            item = str(item)
        nm = check_str(item, f"{where}[{j}]")
        if nm not in offered:
            raise ScenarioError(f"{where}[{j}]: unknown {word} {nm!r}{did_you_mean(nm, offered)}"
                                f"; the task offers: {', '.join(sorted(offered))}")
        if nm in out:
            raise ScenarioError(f"{where}[{j}]: duplicate {word} {nm!r}")
        out.append(nm)
    return tuple(out)


def with_learning_settings(scenario: Scenario, assignments: Sequence[str],
                           reserved: Sequence[str] = (), why: str = "") -> Scenario:
    """``scenario`` with ``KEY=VALUE`` assignments (``--set``) applied to its ``learning``
    block, each value read as a YAML scalar and the block checked as in a scenario file; a
    bad one, or a key in ``reserved`` (the command sets it itself: ``why``), is a one-line
    :class:`~bt_search.errors.UserInputError`."""
    if not assignments:
        return scenario
    data = dict(scenario.raw.get("learning") or {})
    learning = scenario.learning
    for item in assignments:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise UserInputError(f"--set {item}: expected KEY=VALUE, a learning setting")
        if key in reserved:
            raise UserInputError(f"--set {key}: {why}; not a setting to change")
        try:
            data[key] = yaml.safe_load(text)
        except yaml.YAMLError:
            raise UserInputError(f"--set {item}: the value is not a YAML scalar") from None
        try:
            learning = learning_from_mapping(data, "learning")
        except UserInputError as e:
            raise UserInputError(f"--set {item}: {e}") from None
    return scenario.with_learning(learning)
