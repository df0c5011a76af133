"""Configuration values: the learning and evaluation settings of a scenario (frozen).

Defaults follow the authors' configuration (50 rounds of 1000 samples, 10 initial MCDAGS
rounds, backward edges 3 steps deep and at most 1000 ancestors, SA 1000 iterations with
linear cooling), except the UCT rule (``selection: normalized``, with c = 0.5; the authors'
rule is ``selection: authors``, c = 1.0; ``uct_c`` unset means the rule's own constant) and
the bounded, resettable set of retained shortcuts (``max_shortcuts``, ``shortcut_reset``);
why: docs/design.md. The rollout settings ``length_bias``, ``guarded_weight`` and
``incumbent_weight`` default to the paper's uniform random rollouts, and ``climb_literals``
to 0 (no hill climbing between rounds); ``scenarios/multiplication.yaml`` sets all four.
Every field can be set in the scenario's ``learning`` block and most on the command line.
Method, backprop and selection names are checked against their one table
(:data:`~bt_search.search.methods.METHODS`, :data:`~bt_search.search.dag.BACKPROP_RULES`,
:data:`~bt_search.search.mcdags.UCT_FORMS`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any

from bt_search.errors import ScenarioError
from bt_search.search.annealing import SCALES
from bt_search.search.dag import BACKPROP_RULES
from bt_search.search.inner_moves import DEFAULT_INNER_MOVES, INNER_MOVES
from bt_search.search.mcdags import UCT_FORMS
from bt_search.search.methods import METHODS
from bt_search.sections import Section

RECONSTRUCTIONS = ("grammar", "cut")
"""``reconstruction``: b' kept inside a declared grammar
(:mod:`bt_search.grammar.reconstruction`), or the paper's b' (every node no training
episode ticked cut). Table I derives every b', so both are the same there."""

SA_STARTS = ("best", "since_reset")
"""``sa_start``: the tree an SA round starts from: the best so far (the paper's Alg. 1,
``SA(shortcuts, b*)``), or the best since the retained shortcuts were last cleared (the
climb's start with restarts): after a reset SA polishes the new epoch's trees instead of
the incumbent it already failed to improve (the global best is kept either way)."""


@dataclass(frozen=True)
class LearningConfig:
    """How a learn run searches. See docs/design.md for the reasons."""

    method: str = "mcdags-sa"
    rounds: int = 50
    samples_per_round: int = 1000
    episodes_per_evaluation: int = 4
    race_episodes: int = 0
    race_sigmas: float = 2.0
    rotate_worlds: int = 0
    selection: str = "normalized"
    uct_c: float | None = None  # None: the selection rule's own constant (UCT_FORMS)
    initial_mcdags_rounds: int = 10
    backward_depth: int = 3
    backward_max: int = 1000
    backprop: str = "selection-path"
    sa_iterations: int = 1000
    sa_initial_temperature: float = 0.1
    sa_patience: int = 100
    sa_scale: str = "magnitude"
    regrow_weight: float = 0.0
    sa_inner_moves: tuple[str, ...] = DEFAULT_INNER_MOVES
    reconstruction: str = "grammar"
    sa_start: str = "best"
    improvement_reference: str | float = "zero"
    max_length: int = 160
    shortcut_weight: float = 0.5
    length_bias: float = 0.0
    guarded_weight: float = 0.0
    incumbent_weight: float = 0.0
    climb_literals: int = 0
    climb_evaluations: int = 1000
    climb_regrow: int = 0
    max_shortcuts: int = 8
    shortcut_reset: int = 3
    max_evaluations: int | None = None
    max_seconds: float | None = None
    stop_reward: float | None = None
    batch_size: int = 1
    evaluation_timeout_s: float | None = None
    fail_fast: bool = False
    validation_episodes: int = 0
    validation_candidates: int = 10
    gp_population: int = 30
    gp_elite_fraction: float = 0.1
    gp_crossover: float = 0.4
    gp_mutation_add: float = 0.5
    gp_mutation_delete: float = 0.2
    gp_initial_length: int = 4
    gp_crossover_offspring: int = 2
    gp_mutation_offspring: int = 4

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
        """The settings as JSON gives them back (a tuple as a list), so that a run folder's
        recorded scenario compares equal to the one that wrote it."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}


@dataclass(frozen=True)
class EvaluationConfig:
    """Held-out evaluation: ``episodes`` worlds with seeds ``seed, seed+1, ...``."""

    episodes: int = 100
    seed: int = 100000

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


NON_PAPER_SETTINGS = ("length_bias", "guarded_weight", "incumbent_weight", "climb_literals",
                      "shortcut_reset")
"""The settings beyond the paper a scenario may turn on (docs/design.md): rollouts that
favour small subtrees, rollouts in context, hill climbing between rounds, and longer epochs of
the retained set. Their defaults are the paper's plain rollouts, no climbing, and our
3-round epochs (the bounded, resettable retained set and the UCT rule are not reset: they
are every scenario's defaults)."""

VARIANTS: dict[str, tuple[str, dict[str, Any]]] = {
    "ours": ("", {}),
    "paper": ("paper settings",
              {k: getattr(LearningConfig(), k) for k in NON_PAPER_SETTINGS}),
}
"""Setting variants an experiment can run every method in: (label, learning keys changed).
``ours``: the scenario as given; ``paper``: its :data:`NON_PAPER_SETTINGS` at their defaults."""


LEARNING_KEYS = tuple(f.name for f in fields(LearningConfig))
"""The keys of a scenario's ``learning`` mapping."""
EVALUATION_KEYS = tuple(f.name for f in fields(EvaluationConfig))
"""The keys of a scenario's ``evaluation`` mapping."""


def learning_from_mapping(value: object, where: str = "learning") -> LearningConfig:
    """The ``learning`` mapping ``value`` (at key path ``where``), validated."""
    return read_learning(Section(value, where, LEARNING_KEYS))


def gp_settings(s: Section) -> dict[str, Any]:
    """The ``gp_*`` keys (methods ``gp``, ``gp-structured``; defaults: the peer's GP), checked;
    ``gp_mutation_add + gp_mutation_delete`` is at most 1 (the rest is replacement)."""
    d = LearningConfig()
    docs = {"gp_elite_fraction": "share of the population kept as elites",
            "gp_crossover": "share of offspring made by crossover (the rest by mutation)",
            "gp_mutation_add": "probability that a mutation adds a node",
            "gp_mutation_delete": "probability that a mutation deletes a node (else: replace)",
            "gp_population": "GP population size",
            "gp_initial_length": "length of the initial individuals",
            "gp_crossover_offspring": "crossover children per parent pair",
            "gp_mutation_offspring": "mutation children per parent"}
    out: dict[str, Any] = {}
    for key in ("gp_elite_fraction", "gp_crossover", "gp_mutation_add", "gp_mutation_delete"):
        out[key] = s.prob(key, getattr(d, key), doc=docs[key])
    for key, low, high in (("gp_population", 2, 100_000), ("gp_initial_length", 1, 1000),
                           ("gp_crossover_offspring", 0, 100), ("gp_mutation_offspring", 0, 100)):
        out[key] = s.count(key, getattr(d, key), low, high, doc=docs[key])
    if out["gp_mutation_add"] + out["gp_mutation_delete"] > 1.0:
        limit, got = 1.0 - out["gp_mutation_add"], out["gp_mutation_delete"]
        raise ScenarioError(f"{s.path('gp_mutation_delete')}: expected at most "
                            f"1 - gp_mutation_add = {limit:g}, got {got:g}")
    return out


def evaluation_from_mapping(value: object, where: str = "evaluation") -> EvaluationConfig:
    """The ``evaluation`` mapping ``value`` (at key path ``where``), validated."""
    return read_evaluation(Section(value, where, EVALUATION_KEYS))


def read_learning(s: Section) -> LearningConfig:
    """:class:`LearningConfig` from the section ``s`` (its schema in describe mode)."""
    d = LearningConfig()
    pos = 10_000_000
    config = LearningConfig(
        method=s.choice("method", d.method, METHODS, doc="the learner: the paper's method "
                        "(mcdags-sa) or one of its comparison methods"),
        rounds=s.count("rounds", d.rounds, 1, 100_000, doc="rounds of Algorithm 1"),
        samples_per_round=s.count("samples_per_round", d.samples_per_round, 1, pos,
                                  doc="rollouts (evaluations) per MCDAGS round"),
        episodes_per_evaluation=s.count(
            "episodes_per_evaluation", d.episodes_per_evaluation, 1, 10_000,
            doc="training worlds whose mean return is one evaluation f(b)"),
        race_episodes=s.count("race_episodes", d.race_episodes, 0, 10_000,
                              doc="racing: an evaluation stops after this many of its "
                              "episodes when it is clearly below the best so far (0: off, "
                              "every episode is played; else fewer than "
                              "episodes_per_evaluation)"),
        race_sigmas=s.num("race_sigmas", d.race_sigmas, minimum=0.0,
                          doc="racing: how many standard errors of its first race_episodes "
                          "episodes a tree's mean must be below the best by to stop"),
        rotate_worlds=s.count("rotate_worlds", d.rotate_worlds, 0, 100_000,
                              doc="draw fresh training worlds every this many rounds (0: the "
                              "same worlds throughout)"),
        selection=s.choice("selection", d.selection, tuple(UCT_FORMS),
                           doc="the UCT rule: ours on min-max-normalised means, the "
                           "authors' on raw means with a random tie-break, or quantile: "
                           "ours on rank-transformed rewards (for heavy-tailed costs)"),
        uct_c=s.num_or_none("uct_c", minimum=0.0,
                            doc="UCT exploration constant (null: the selection rule's own)"),
        initial_mcdags_rounds=s.count("initial_mcdags_rounds", d.initial_mcdags_rounds, 0, None,
                                      doc="rounds that are all MCDAGS before alternating "
                                      "with SA"),
        backward_depth=s.count("backward_depth", d.backward_depth, 0, 10,
                               doc="steps back that backward edges are searched"),
        backward_max=s.count("backward_max", d.backward_max, 0, None,
                             doc="most ancestor words backward edges are searched for"),
        backprop=s.choice("backprop", d.backprop, BACKPROP_RULES,
                          doc="which ancestors' visit counts a rollout increases"),
        sa_iterations=s.count("sa_iterations", d.sa_iterations, 1, pos,
                              doc="simulated annealing iterations per SA round"),
        sa_initial_temperature=s.num("sa_initial_temperature", d.sa_initial_temperature,
                                     minimum=0.0, doc="SA starting temperature (linear "
                                     "cooling)"),
        sa_patience=s.count("sa_patience", d.sa_patience, 1, pos,
                            doc="SA iterations without progress before returning to the best"),
        sa_scale=s.choice("sa_scale", d.sa_scale, SCALES,
                          doc="what SA's temperature is relative to: |best reward| "
                          "(magnitude) or the rewards' interquartile range (spread)"),
        regrow_weight=s.num("regrow_weight", d.regrow_weight, minimum=0.0, maximum=1.0,
                            doc="probability an SA move regrows one non-terminal inside a "
                            "level-1 subtree (0: the paper's swap, remove, insert only)"),
        sa_inner_moves=_inner_moves(s, d.sa_inner_moves),
        reconstruction=s.choice("reconstruction", d.reconstruction, RECONSTRUCTIONS,
                                doc="the b' search goes on from under a declared grammar: "
                                "grammar (as much of what never ticked cut as the grammar "
                                "allows) or cut (all of it, the paper's b', which the moves "
                                "inside the grammar may not parse)"),
        sa_start=s.choice("sa_start", d.sa_start, SA_STARTS,
                          doc="the tree SA starts from: best (the best so far, the paper's) "
                          "or since_reset (the best since the retained shortcuts were last "
                          "cleared)"),
        improvement_reference=_reference(s, d.improvement_reference),
        max_length=s.count("max_length", d.max_length, 8, 10_000,
                           doc="longest word (symbols) a rollout may derive"),
        shortcut_weight=s.num("shortcut_weight", d.shortcut_weight, minimum=0.0, maximum=1.0,
                              doc="probability a rollout step applies a shortcut"),
        length_bias=s.num("length_bias", d.length_bias, minimum=0.0, maximum=10.0,
                          doc="rollout preference for short subtrees (0: uniform)"),
        guarded_weight=s.num("guarded_weight", d.guarded_weight, minimum=0.0, maximum=1.0,
                             doc="probability a fresh subtree starts with a condition"),
        incumbent_weight=s.num("incumbent_weight", d.incumbent_weight, minimum=0.0,
                               maximum=1.0, doc="probability a rollout ends the root's list "
                               "with the best tree's remaining subtrees"),
        climb_literals=s.count("climb_literals", d.climb_literals, 0, 4,
                               doc="hill climbing between rounds: most conditions of an "
                               "inserted rule (0: off)"),
        climb_evaluations=s.count("climb_evaluations", d.climb_evaluations, 1, pos,
                                  doc="most evaluations of one hill climb"),
        climb_regrow=s.count("climb_regrow", d.climb_regrow, 0, 10_000,
                             doc="regrown neighbours a climb step tries besides its "
                             "insertions and removals (0: none)"),
        max_shortcuts=s.count("max_shortcuts", d.max_shortcuts, 0, 100_000,
                              doc="most shortcuts retained"),
        shortcut_reset=s.count("shortcut_reset", d.shortcut_reset, 0, 100_000,
                               doc="rounds without progress before the retained shortcuts "
                               "are cleared"),
        max_evaluations=s.count_or_none("max_evaluations", minimum=1, maximum=10**9,
                                        doc="stop after this many distinct evaluations "
                                        "(null: no limit)"),
        max_seconds=s.num_or_none("max_seconds", minimum=0.0, positive=True,
                                  doc="stop after this many seconds (null: no limit)"),
        stop_reward=s.num_or_none("stop_reward", minimum=None,
                                  doc="stop once the best training reward reaches this, "
                                  "e.g. a deterministic task's optimum (null: never)"),
        batch_size=s.count("batch_size", d.batch_size, 1, 4096,
                           doc="evaluations in flight at once (the result depends on this, "
                           "not on the workers)"),
        evaluation_timeout_s=s.num_or_none("evaluation_timeout_s", minimum=0.0, positive=True,
                                           doc="seconds before an evaluation is killed and "
                                           "scored as failed (null: never)"),
        fail_fast=s.flag("fail_fast", d.fail_fast,
                         doc="stop at the first failed evaluation instead of scoring it"),
        validation_episodes=s.count("validation_episodes", d.validation_episodes, 0, 100_000,
                                    doc="validation worlds the final tree is chosen on "
                                    "(0: the search's best)"),
        validation_candidates=s.count("validation_candidates", d.validation_candidates, 1,
                                      1000, doc="best trees scored on the validation worlds"),
        **gp_settings(s),
    )
    if config.race_episodes and config.race_episodes >= config.episodes_per_evaluation:
        raise ScenarioError(f"{s.path('race_episodes')}: expected 0 (off) or fewer than "
                            f"episodes_per_evaluation ({config.episodes_per_evaluation}), "
                            f"got {config.race_episodes}")
    return config


REFERENCES = ("zero", "idle")
"""Named improvement references: 0 (Alg. 2's f > 0), or the task's do-nothing tree's reward."""


def _inner_moves(s: Section, default: tuple[str, ...]) -> tuple[str, ...]:
    """``sa_inner_moves``: a non-empty list of distinct names from :data:`INNER_MOVES`."""
    value = s.value("sa_inner_moves", list(default),
                    {"type": "array", "items": {"type": "string", "enum": list(INNER_MOVES)},
                     "minItems": 1, "uniqueItems": True, "default": list(default)},
                    doc="the moves inside the grammar SA draws from, equally often, when "
                    "regrow_weight > 0: " + ", ".join(INNER_MOVES))
    allowed = ", ".join(INNER_MOVES)
    if (not isinstance(value, (list, tuple)) or not value
            or any(not isinstance(v, str) or v not in INNER_MOVES for v in value)):
        raise ScenarioError(f"{s.path('sa_inner_moves')}: expected a non-empty list of "
                            f"{allowed}, got {value!r}")
    if len(set(value)) != len(value):
        raise ScenarioError(f"{s.path('sa_inner_moves')}: a move is listed twice in "
                            f"{value!r}")
    return tuple(value)


def _reference(s: Section, default: str | float) -> str | float:
    """``improvement_reference``: one of :data:`REFERENCES` or a number."""
    value = s.value("improvement_reference", default,
                    {"anyOf": [{"type": "string", "enum": list(REFERENCES)}, {"type": "number"}],
                     "default": default},
                    doc="the reward a rollout must beat to add backward edges (Alg. 2): "
                    "zero, idle (the task's do-nothing tree's, on the training worlds) or a "
                    "number")
    if isinstance(value, bool) or not isinstance(value, (str, int, float)) or (
            isinstance(value, str) and value not in REFERENCES):
        raise ScenarioError(f"{s.path('improvement_reference')}: expected zero, idle or a "
                            f"number, got {value!r}")
    if isinstance(value, float) and not math.isfinite(value):
        raise ScenarioError(f"{s.path('improvement_reference')}: expected a finite number, "
                            f"got {value!r}")
    return float(value) if isinstance(value, int) else value


def read_evaluation(s: Section) -> EvaluationConfig:
    """:class:`EvaluationConfig` from the section ``s`` (its schema in describe mode)."""
    d = EvaluationConfig()
    return EvaluationConfig(
        episodes=s.count("episodes", d.episodes, 1, 1_000_000,
                         doc="held-out worlds a tree is evaluated on"),
        seed=s.count("seed", d.seed, 0, None, doc="the first held-out world's seed"),
    )
