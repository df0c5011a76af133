"""bt_search: learn behavior trees by Monte Carlo DAG search over a formal grammar.

The method of Scheide, Best and Hollinger (ICRA 2021): behavior trees described by a formal
grammar, searched by Monte Carlo DAG search alternating with simulated annealing over
learned subtrees. Domain-agnostic: a task (simulator) plugs in through
:func:`register` (or an entry point, :mod:`bt_search.tasks.registry`) and is checked with
:func:`check_task`. The Python API (:func:`learn`, :func:`resume`, :func:`evaluate`,
:func:`calibration`, :func:`transfer`, :func:`transfer_many`, :func:`ablation`) is defined in
:mod:`bt_search.api`; the ``bt-search`` command is a layer over it.

What is public: the names this package re-exports (its ``__all__``), and the names a
subpackage's ``__init__`` re-exports in its ``__all__`` (``bt_search.tasks`` for plug-in
authors, ``bt_search.runtime`` for leaf authors). Every other module and name is internal:
it may change without notice, even where it has no leading underscore.
"""

__version__ = "0.1.0"

# isort: off
# First, before any module it compiles is imported: the compiled build or the source.
import bt_search.native  # noqa: F401
# isort: on
from bt_search.api import (
    HeldOutResult,
    ablation,
    calibration,
    configure,
    evaluate,
    learn,
    resume,
    sheet,
    transfer,
    transfer_many,
)
from bt_search.errors import (
    BtSearchError,
    RunFolderError,
    ScenarioError,
    TaskCheckError,
    TreeSyntaxError,
    UserInputError,
)
from bt_search.evaluation.evaluator import Evaluator
from bt_search.grammar.core import Grammar, make_grammar
from bt_search.grammar.groups import Group
from bt_search.runtime.leaf import Leaf, LeafFactory, Status
from bt_search.runtime.runner import build_runner
from bt_search.scenario.loader import Scenario, load_scenario
from bt_search.scenario.schema import scenario_schema
from bt_search.search.learner import Learner
from bt_search.search.settings import LearningConfig
from bt_search.search.stopping import StopSwitch
from bt_search.search.summary import RunResult
from bt_search.tasks.base import EpisodeResult, Task
from bt_search.tasks.checker import check_task
from bt_search.tasks.registry import register
from bt_search.tree.model import Kind, Path, Tree, parse

__all__ = [
    "BtSearchError",
    "EpisodeResult",
    "Evaluator",
    "Grammar",
    "Group",
    "HeldOutResult",
    "Kind",
    "Leaf",
    "LeafFactory",
    "Learner",
    "LearningConfig",
    "Path",
    "RunFolderError",
    "RunResult",
    "Scenario",
    "ScenarioError",
    "Status",
    "StopSwitch",
    "Task",
    "TaskCheckError",
    "Tree",
    "TreeSyntaxError",
    "UserInputError",
    "__version__",
    "ablation",
    "build_runner",
    "calibration",
    "check_task",
    "configure",
    "evaluate",
    "learn",
    "load_scenario",
    "make_grammar",
    "parse",
    "register",
    "resume",
    "scenario_schema",
    "sheet",
    "transfer",
    "transfer_many",
]
