"""The learner's methods: the paper's comparison methods and the extras, as one table."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class MethodSettings:
    """How one method configures the learner: the grammar variant, the search
    (``"mcdags"``, ``"mcts"`` or ``"random"``), SA rounds, restarts (a new DAG every round
    over the grammar with the retained shortcuts; without, one DAG and no shortcuts), hill
    climbing between rounds when ``climb_literals > 0``, and whether the paper compares it."""

    grammar: str
    search: str
    annealing: bool
    restarts: bool = True
    climbing: bool = True
    paper: bool = True


METHODS: dict[str, MethodSettings] = {
    "mcdags-sa": MethodSettings("structured", "mcdags", True),
    "mcdags": MethodSettings("structured", "mcdags", False),
    "mcts-sa": MethodSettings("structured", "mcts", True),
    "no-groups": MethodSettings("no_groups", "mcdags", True),
    "no-default": MethodSettings("no_default", "mcdags", True),
    "no-structure": MethodSettings("no_structure", "mcdags", True),
    "no-restarts": MethodSettings("structured", "mcdags", False, restarts=False),
    "random": MethodSettings("structured", "random", False, climbing=False),
    "random-climb": MethodSettings("structured", "random", False, paper=False),
    # genetic programming (bt_search.search.gp): one population across the rounds
    "gp": MethodSettings("structured", "gp", False, restarts=False, climbing=False, paper=False),
    "gp-structured": MethodSettings("structured", "gp-structured", False, restarts=False,
                                    climbing=False, paper=False),
}
"""Every method by name, in the order tables and plots list them."""

PAPER_METHODS = tuple(name for name, m in METHODS.items() if m.paper)
"""The paper's methods (Sec. V-A and the floor), the default of ``experiment`` and ``bench``."""
