"""The pick-and-place task: scenarios 1-3 of the peer, their groups and manual designs.

Scenario 1: one cube at pick table 0. Scenario 2: one cube at one of the three pick tables;
an episode runs the tree once per table and its reward is the mean (as the peer does); it
is ``completed`` only if the tree completed it in all three (the peer's rule).
Scenario 3: three cubes, one at each pick table. An episode ticks the tree until the root
has returned SUCCESS ``successes`` times in a row, or FAILURE ``max_fails`` times in all, or
``max_ticks`` ticks have passed; its reward is -cost (:mod:`~bt_search.tasks.pickplace.cost`)
with the tree length counted as its number of nodes (every fallback, sequence,
not-decorator, action and condition) and its depth as its levels above the leaves.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields
from typing import Any

import numpy as np

from bt_search.grammar.groups import Group
from bt_search.runtime.leaf import Leaf, Status
from bt_search.runtime.runner import build_runner
from bt_search.sections import Section, describe
from bt_search.tasks.base import EpisodeResult
from bt_search.tasks.pickplace.cost import Weights, cost_terms
from bt_search.tasks.pickplace.leaves import make_leaf
from bt_search.tasks.pickplace.world import CUBE_SPAWNS, Probabilities, World
from bt_search.tree.model import Kind, Path, Tree, parse

PARAMS = ("scenario", "deterministic", "noise", "max_ticks", "max_fails", "successes",
          "weights", "probabilities")

DELIVER = Group("deliver", ("up", "move_place", "down", "place"), ("have_block", "task_done"))


def _fetch(table: int, conditions: tuple[str, ...]) -> Group:
    return Group(f"fetch{table}", ("localise", "up", "tuck", f"move_pick{table}", "down", "pick"),
                 ("have_block", *conditions))


def scenario_groups(scenario: int) -> tuple[Group, ...]:
    """The groups: one per pick table (fetch a cube from there), one to deliver it."""
    if scenario == 2:
        return (*(_fetch(t, (f"table{t}_visited", "task_done")) for t in range(3)),
                Group("deliver", DELIVER.actions, (*DELIVER.conditions, "cube0_placed")))
    tables = (0,) if scenario == 1 else (0, 1, 2)
    return (*(_fetch(t, (f"cube{t}_placed", "task_done")) for t in tables), DELIVER)


def from_peer(tokens: str) -> Tree:
    """A tree written in the peer's token notation (``f(``, ``s(``, ``)``, leaf names, the
    conditions ending in ``?``), in ours."""
    out = []
    for tok in tokens.split():
        if tok in ("f(", "s("):
            out.append("? (" if tok == "f(" else "-> (")
        elif tok == ")":
            out.append(")")
        elif tok.endswith("?"):
            out.append(f"({tok[:-1]})")
        else:
            out.append(f"[{tok}]")
    return parse(" ".join(out))


def _cube_text(i: int) -> str:
    """The peer's hand-coded routine for cube ``i``: unless placed, localise, head up, unless
    holding a cube tuck and drive to its table, head down, pick, drive to the place table,
    place."""
    return (f"f( cube{i}_placed? s( localise up f( have_block? s( tuck move_pick{i} ) ) "
            "down pick move_place place ) )")


def _table_text(t: int) -> str:
    return f"f( table{t}_visited? s( f( have_block? s( tuck move_pick{t} ) ) down pick ) )"


def manual_tree(scenario: int) -> Tree:
    """The peer's hand-coded designs: scenario 3 from its README, scenario 2 from its
    tests; scenario 1 is scenario 3's restricted to cube 0 (its one-child sequence merged
    into the root: the simplified grammar derives no composite with one child)."""
    if scenario == 2:
        tables = " ".join(_table_text(t) for t in range(3))
        return from_peer(f"f( task_done? s( up localise f( have_block? s( {tables} ) ) "
                         "move_place down place ) )")
    if scenario == 1:
        return from_peer(f"f( task_done? {_cube_text(0)[3:-2]} )")
    cubes = " ".join(_cube_text(i) for i in (0, 1, 2))
    return from_peer(f"f( task_done? s( {cubes} ) )")


class PickPlaceTask:
    """The pick-and-place benchmark; see the module docstring."""

    def __init__(self, scenario: int = 1, *, deterministic: bool = True, noise: bool = True,
                 max_ticks: int = 60, max_fails: int = 5, successes: int = 2,
                 weights: Weights | None = None, probabilities: Probabilities | None = None):
        self.scenario, self.deterministic, self.noise = scenario, deterministic, noise
        self.max_ticks, self.max_fails, self.successes = max_ticks, max_fails, successes
        self.weights = weights or Weights()
        self.probabilities = probabilities or Probabilities()
        self._groups = scenario_groups(scenario)
        self._manual = manual_tree(scenario)

    @property
    def groups(self) -> tuple[Group, ...]:
        return self._groups

    @property
    def default_action(self) -> str | None:
        return None

    @property
    def manual_tree(self) -> Tree | None:
        return self._manual

    @property
    def idle_tree(self) -> Tree:
        """The do-nothing tree (:func:`bt_search.tasks.base.idle_tree`): a check that moves
        nothing, ``(task_done)``; its cost is the plateau of trees that fetch no cube."""
        return parse("(task_done)")

    def setups(self) -> tuple[tuple[tuple[float, ...], ...], ...]:
        """Where the cubes start, for each run an episode averages over."""
        if self.scenario == 1:
            return ((CUBE_SPAWNS[0],),)
        if self.scenario == 2:
            return tuple((spawn,) for spawn in CUBE_SPAWNS)
        return (CUBE_SPAWNS,)

    def run(self, tree: Tree, world: World, runtime: str = "fast") -> tuple[int, frozenset[Path]]:
        """Tick ``tree`` over ``world`` until the episode ends; the ticks and activated nodes."""

        def factory(kind: Kind, name: str) -> Leaf:
            return make_leaf(world, kind, name)

        runner = build_runner(tree, factory, runtime)
        ticks = fails = successes = 0
        status: Status | None = None
        while ((status is not Status.FAILURE or fails < self.max_fails)
               and (status is not Status.SUCCESS or successes < self.successes)
               and ticks < self.max_ticks):
            status = runner.tick()
            ticks += 1
            successes = successes + 1 if status is Status.SUCCESS else 0
            fails += status is Status.FAILURE
        runner.halt()
        return ticks, runner.activated()

    def episode(self, tree: Tree, seed: int = 0, runtime: str = "fast") -> EpisodeResult:
        setups = self.setups()
        streams = np.random.SeedSequence(seed).spawn(len(setups))
        totals: dict[str, float] = {}
        activated: frozenset[Path] = frozenset()
        every = True  # completed in every setup: the peer's rule for scenario 2
        for spawns, stream in zip(setups, streams, strict=True):
            world = World(spawns, np.random.default_rng(stream),
                          deterministic=self.deterministic, noise=self.noise,
                          probabilities=self.probabilities)
            ticks, ticked = self.run(tree, world, runtime)
            activated |= ticked
            terms = cost_terms(world, tree.size(), tree.depth() - 1, self.weights)
            figures = {**terms, "cost": sum(terms.values()), "ticks": float(ticks),
                       "completed": float(world.done()), "elapsed_s": world.elapsed}
            for key, value in figures.items():
                totals[key] = totals.get(key, 0.0) + value / len(setups)
            every = every and world.done()
        totals["completed"] = float(every)
        return EpisodeResult(-totals["cost"], activated, totals)


def _numbers(s: Section, cls: Any, probability: bool) -> Any:
    """A dataclass of numbers >= 0 (probabilities: in [0, 1]) read from section ``s``."""
    read = s.prob if probability else (lambda k, d, doc: s.num(k, d, doc=doc))
    defaults = cls()
    return cls(**{f.name: read(f.name, getattr(defaults, f.name),
                               doc=f"default {getattr(defaults, f.name):g}")
                  for f in fields(cls)})


def read_params(s: Section) -> PickPlaceTask:
    """The task from the ``task_params`` section ``s`` (the peer's defaults)."""
    return PickPlaceTask(
        s.count("scenario", 1, 1, 3, doc="1: one cube, fixed; 2: one cube at one of three "
                "places; 3: three cubes"),
        deterministic=s.flag("deterministic", True,
                             doc="no failures drawn; false uses 'probabilities'"),
        noise=s.flag("noise", True, doc="draw the sensor noise; false puts each draw at the "
                     "middle of its interval"),
        max_ticks=s.count("max_ticks", 60, 1, None, doc="ticks before an episode ends"),
        max_fails=s.count("max_fails", 5, 1, None, doc="root failures that end an episode"),
        successes=s.count("successes", 2, 1, None,
                          doc="root successes in a row that end an episode"),
        weights=_numbers(s.section("weights", [f.name for f in fields(Weights)],
                                   doc="cost weights (numbers >= 0)"), Weights, False),
        probabilities=_numbers(s.section("probabilities",
                                         [f.name for f in fields(Probabilities)],
                                         doc="failure probabilities of the stochastic mode"),
                               Probabilities, True),
    )


def params_schema() -> dict[str, Any]:
    """The JSON Schema of ``task_params`` (:func:`read_params` in describe mode)."""
    return describe(read_params, "task_params", PARAMS)


def make_task(params: Mapping[str, object]) -> PickPlaceTask:
    """Factory for the registry; the keys, defaults and bounds are :func:`read_params`'s
    (``bt-search schema --task pickplace`` lists them)."""
    return read_params(Section(params, "task_params", PARAMS))
