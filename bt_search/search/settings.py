"""Configuration values: the learning and evaluation settings of a scenario (frozen).

Defaults follow the authors' configuration (50 rounds of 1000 samples, 10 initial MCDAGS
rounds, backward edges 3 steps deep and at most 1000 ancestors, SA 1000 iterations with
linear cooling), except the UCT rule (``selection: normalized``, with c = 0.5; the authors'
rule is ``selection: authors``, c = 1.0; ``uct_c`` unset means the rule's own constant) and
the bounded, resettable set of retained shortcuts (``max_shortcuts``, ``shortcut_reset``),
both chosen by measurement on the multiplication task (see ``bt_search.search.learner`` and
``bt_search.search.mcdags``). The rollout settings ``length_bias``, ``guarded_weight`` and
``incumbent_weight`` default to the paper's uniform random rollouts, and ``climb_literals``
to 0 (no hill climbing between rounds); ``scenarios/multiplication.yaml`` sets all four.
Every field can be set in the scenario's ``learning`` block and most on the command line.
Method, backprop and selection names are checked against their one table
(:data:`~bt_search.search.methods.METHODS`, :data:`~bt_search.search.dag.BACKPROP_RULES`,
:data:`~bt_search.search.mcdags.UCT_FORMS`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

from bt_search.checks import (
    check_bool,
    check_int,
    check_keys,
    check_mapping,
    check_number,
    check_str,
)
from bt_search.search.dag import BACKPROP_RULES
from bt_search.search.mcdags import UCT_FORMS
from bt_search.search.methods import METHODS


@dataclass(frozen=True)
class LearningConfig:
    """How a learn run searches. See the README's design notes for the reasons."""

    method: str = "mcdags-sa"
    rounds: int = 50
    samples_per_round: int = 1000
    episodes_per_evaluation: int = 4
    selection: str = "normalized"
    uct_c: float | None = None  # None: the selection rule's own constant (UCT_FORMS)
    initial_mcdags_rounds: int = 10
    backward_depth: int = 3
    backward_max: int = 1000
    backprop: str = "selection-path"
    sa_iterations: int = 1000
    sa_initial_temperature: float = 0.1
    sa_patience: int = 100
    max_length: int = 160
    shortcut_weight: float = 0.5
    length_bias: float = 0.0
    guarded_weight: float = 0.0
    incumbent_weight: float = 0.0
    climb_literals: int = 0
    climb_evaluations: int = 1000
    max_shortcuts: int = 8
    shortcut_reset: int = 3
    max_evaluations: int | None = None
    max_seconds: float | None = None
    batch_size: int = 1
    evaluation_timeout_s: float | None = None
    fail_fast: bool = False
    validation_episodes: int = 0
    validation_candidates: int = 10

    @property
    def uct_constant(self) -> float:
        """The UCT constant c the search uses: ``uct_c``, or the selection rule's default."""
        return UCT_FORMS[self.selection] if self.uct_c is None else self.uct_c

    def replace(self, **changes: Any) -> LearningConfig:
        """A copy with some fields changed (``None`` values are ignored), validated."""
        data = asdict(self)
        data.update({k: v for k, v in changes.items() if v is not None})
        return learning_from_mapping(data, "learning")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class EvaluationConfig:
    """Held-out evaluation: ``episodes`` worlds with seeds ``seed, seed+1, ...``."""

    episodes: int = 100
    seed: int = 100000

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def learning_from_mapping(value: object, where: str = "learning") -> LearningConfig:
    data = check_mapping(value, where)
    check_keys(data, [f.name for f in fields(LearningConfig)], where)
    d = LearningConfig()
    get = data.get

    def pos_int(key: str, default: int, maximum: int = 10_000_000) -> int:
        return check_int(get(key, default), f"{where}.{key}", minimum=1, maximum=maximum)

    def opt(key: str) -> Any:
        return get(key)

    max_eval = opt("max_evaluations")
    max_sec = opt("max_seconds")
    uct_c = opt("uct_c")
    timeout = opt("evaluation_timeout_s")
    return LearningConfig(
        method=check_str(get("method", d.method), f"{where}.method", METHODS),
        rounds=pos_int("rounds", d.rounds, 100_000),
        samples_per_round=pos_int("samples_per_round", d.samples_per_round),
        episodes_per_evaluation=pos_int("episodes_per_evaluation", d.episodes_per_evaluation,
                                        10_000),
        selection=check_str(get("selection", d.selection), f"{where}.selection", UCT_FORMS),
        uct_c=None if uct_c is None else check_number(uct_c, f"{where}.uct_c", minimum=0.0),
        initial_mcdags_rounds=check_int(get("initial_mcdags_rounds", d.initial_mcdags_rounds),
                                        f"{where}.initial_mcdags_rounds", minimum=0),
        backward_depth=check_int(get("backward_depth", d.backward_depth),
                                 f"{where}.backward_depth", minimum=0, maximum=10),
        backward_max=check_int(get("backward_max", d.backward_max), f"{where}.backward_max",
                               minimum=0),
        backprop=check_str(get("backprop", d.backprop), f"{where}.backprop", BACKPROP_RULES),
        sa_iterations=pos_int("sa_iterations", d.sa_iterations),
        sa_initial_temperature=check_number(get("sa_initial_temperature",
                                                d.sa_initial_temperature),
                                            f"{where}.sa_initial_temperature", minimum=0.0),
        sa_patience=pos_int("sa_patience", d.sa_patience),
        max_length=check_int(get("max_length", d.max_length), f"{where}.max_length",
                             minimum=8, maximum=10_000),
        shortcut_weight=check_number(get("shortcut_weight", d.shortcut_weight),
                                     f"{where}.shortcut_weight", minimum=0.0, maximum=1.0),
        length_bias=check_number(get("length_bias", d.length_bias), f"{where}.length_bias",
                                 minimum=0.0, maximum=10.0),
        guarded_weight=check_number(get("guarded_weight", d.guarded_weight),
                                    f"{where}.guarded_weight", minimum=0.0, maximum=1.0),
        incumbent_weight=check_number(get("incumbent_weight", d.incumbent_weight),
                                      f"{where}.incumbent_weight", minimum=0.0, maximum=1.0),
        climb_literals=check_int(get("climb_literals", d.climb_literals),
                                 f"{where}.climb_literals", minimum=0, maximum=4),
        climb_evaluations=pos_int("climb_evaluations", d.climb_evaluations),
        max_shortcuts=check_int(get("max_shortcuts", d.max_shortcuts), f"{where}.max_shortcuts",
                                minimum=0, maximum=100_000),
        shortcut_reset=check_int(get("shortcut_reset", d.shortcut_reset),
                                 f"{where}.shortcut_reset", minimum=0, maximum=100_000),
        max_evaluations=None if max_eval is None else check_int(
            max_eval, f"{where}.max_evaluations", minimum=1, maximum=10**9),
        max_seconds=None if max_sec is None else check_number(
            max_sec, f"{where}.max_seconds", minimum=0.0, exclusive_minimum=True),
        batch_size=check_int(get("batch_size", d.batch_size), f"{where}.batch_size",
                             minimum=1, maximum=4096),
        evaluation_timeout_s=None if timeout is None else check_number(
            timeout, f"{where}.evaluation_timeout_s", minimum=0.0, exclusive_minimum=True),
        fail_fast=check_bool(get("fail_fast", d.fail_fast), f"{where}.fail_fast"),
        validation_episodes=check_int(get("validation_episodes", d.validation_episodes),
                                      f"{where}.validation_episodes", minimum=0,
                                      maximum=100_000),
        validation_candidates=pos_int("validation_candidates", d.validation_candidates, 1000),
    )


def evaluation_from_mapping(value: object, where: str = "evaluation") -> EvaluationConfig:
    data: Mapping[str, Any] = check_mapping(value, where)
    check_keys(data, [f.name for f in fields(EvaluationConfig)], where)
    d = EvaluationConfig()
    return EvaluationConfig(
        episodes=check_int(data.get("episodes", d.episodes), f"{where}.episodes", minimum=1,
                           maximum=1_000_000),
        seed=check_int(data.get("seed", d.seed), f"{where}.seed", minimum=0),
    )
