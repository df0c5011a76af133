"""The Python API: learn a tree, resume a run, evaluate a tree on held-out worlds.

The ``bt-search`` command line is a thin layer over these functions. Every bad input raises
a :class:`~bt_search.errors.UserInputError` whose message names the file or key and what
is allowed (the command line prints it and exits with status 2); nothing is written then.

Every function that runs episodes takes ``runtime`` (``"fast"``, ``"py_trees"`` or
``"btcpp"``, :data:`~bt_search.runtime.runner.RUNTIMES`) and defaults to ``"fast"``: the
compiled runtime is held to the py_trees reference tick for tick (the same root status
every tick, the same leaf ticks and halts, the same activated nodes) by the differential
tests, on random grammar trees with scripted leaves and on whole marine episodes (the same
rewards to the bit), so it gives the reference's numbers at a fraction of the cost (the
benchmark's ``runtime_speedup``). ``"py_trees"`` remains for cross-checking and for
py_trees visitors.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from bt_search.checks import check_str
from bt_search.errors import RunFolderError, UserInputError
from bt_search.evaluation.calibration import ConditionCalibration, calibrate
from bt_search.evaluation.evaluator import held_out, held_out_floor
from bt_search.evaluation.executors import make_executor
from bt_search.evaluation.stats import ratio, standard_error
from bt_search.experiments.ablation import Ablation, ablate
from bt_search.experiments.transfer import TransferRow, reference, transfer_row
from bt_search.io.files import read_jsonl
from bt_search.io.progress import RunProgress
from bt_search.io.run_folder import (
    FORMAT_VERSION,
    PROGRESS,
    RunFolder,
    check_new_folder,
    read_run,
)
from bt_search.io.run_outputs import write_run_outputs
from bt_search.io.scenario_files import load_scenario_arg
from bt_search.io.tree_files import load_tree
from bt_search.runtime.runner import RUNTIMES
from bt_search.scenario.loader import Scenario, scenario_from_mapping
from bt_search.search.learner import Learner
from bt_search.search.settings import evaluation_from_mapping, learning_from_mapping
from bt_search.search.stopping import StopSwitch
from bt_search.search.summary import RunResult, summarise_run
from bt_search.tasks.base import CalibratedTask, engineer_sheet
from bt_search.tree.model import Tree

ScenarioLike = Scenario | str | os.PathLike[str]
"""A scenario, the path of a scenario file, or a shipped scenario's name (``"marine"``)."""

ProgressHook = Callable[[Mapping[str, Any], int], None]
"""Called after every distinct evaluation with its progress-log record and the most
evaluations the run may make (its budget, or rounds × samples per round: a bound, since
repeated samples are not evaluated again). The record also holds ``done``, the estimated
share of the run done (:class:`~bt_search.io.progress.RunProgress`), and ``rounds``."""


def as_scenario(scenario: ScenarioLike) -> Scenario:
    """``scenario`` itself, or the scenario file it names (a path, or a shipped scenario's
    name: :mod:`bt_search.io.scenario_files`), loaded and validated."""
    return scenario if isinstance(scenario, Scenario) else load_scenario_arg(scenario)


def configure(scenario: ScenarioLike, *, seed: int | None = None,
              **settings: Any) -> Scenario:
    """The scenario with its run seed replaced by ``seed`` (unless None) and its ``learning``
    keys overridden by ``settings``, both validated as in a scenario file."""
    sc = as_scenario(scenario)
    if seed is not None and seed != sc.seed:
        sc = scenario_from_mapping({**sc.raw, "seed": seed}, sc.source)
    learning = learning_from_mapping({**sc.learning.to_dict(), **settings}, "learning")
    return sc.with_learning(learning)


def learn(scenario: ScenarioLike, *, out: str | os.PathLike[str] | None = None,
          executor: str = "serial", workers: int | None = None, address: str | None = None,
          runtime: str = "fast", progress: ProgressHook | None = None,
          stop: StopSwitch | None = None, catch_signals: bool = False,
          seed: int | None = None, **settings: Any) -> RunResult:
    """Learn a tree for ``scenario`` and return the run's answer.

    ``settings`` override the scenario's ``learning`` keys (e.g. ``max_evaluations=2000``,
    ``method="mcdags"``) and ``seed`` its run seed. With ``out``, a new run folder is written
    there (``run.json``, ``progress.jsonl``, ``checkpoint.json``, ``best.json`` and its
    pictures; :func:`resume` continues it); an existing non-empty folder is refused.
    ``executor``/``workers``/``address`` choose where evaluations run (``serial``,
    ``process``, ``dask``, ``ray``), ``runtime`` the tree runtime of the episodes.
    ``stop`` stops the run early when requested (the answer is the best so far); with
    ``catch_signals`` (main thread only), SIGINT/SIGTERM request that stop. The same
    scenario, seed and settings give the same answer on any executor.
    """
    sc = configure(scenario, seed=seed, **settings)
    check_str(runtime, "runtime", RUNTIMES)
    folder = None if out is None else os.fspath(out)
    if folder is not None:
        check_new_folder(folder)
    run = {"version": FORMAT_VERSION, "scenario": dict(sc.raw), "source": sc.source,
           "runtime": runtime}
    return _drive(sc, run, folder, False, executor, workers, address, progress,
                  stop or StopSwitch(), catch_signals)


RESUME_SETTINGS = ("rounds", "max_evaluations", "max_seconds", "evaluation_timeout_s",
                   "fail_fast")
"""The ``learning`` keys :func:`resume` may change: the budget and failure handling. The
others would change the search that the run's log replays."""


def resume(folder: str | os.PathLike[str], *, executor: str = "serial",
           workers: int | None = None, address: str | None = None,
           progress: ProgressHook | None = None, stop: StopSwitch | None = None,
           catch_signals: bool = False, **settings: Any) -> RunResult:
    """Continue the interrupted (or stopped, or finished) run in ``folder``, as
    :func:`learn` wrote it, with the scenario and runtime it was started with; the result
    is the one an uninterrupted run gives. Other arguments as in :func:`learn`.

    ``settings`` (:data:`RESUME_SETTINGS` only; None values are ignored) change the budget
    from now on, recorded in ``run.json``: e.g. ``max_evaluations=5000`` extends a run that
    stopped at its budget. A run extended so (``rounds``, ``max_evaluations``) ends exactly
    as one started with the larger budget; with ``max_seconds`` it cannot (a wall-clock
    budget), nor where ``evaluation_timeout_s`` makes other evaluations time out. The time
    already spent searching (``checkpoint.json``'s ``seconds``) counts towards
    ``max_seconds``; replaying the log does not.
    """
    path = os.fspath(folder)
    run = read_run(path)
    sc = scenario_from_mapping(run["scenario"], run.get("source", "run.json"))
    changes = {k: v for k, v in settings.items() if v is not None}
    if changes:
        sc = _extended(sc, path, changes)
        run = {**run, "scenario": dict(sc.raw)}
    return _drive(sc, run, path, True, executor, workers, address, progress,
                  stop or StopSwitch(), catch_signals, rewrite_run=bool(changes))


def _extended(sc: Scenario, path: str, changes: Mapping[str, Any]) -> Scenario:
    """``sc`` with the budget ``changes`` of a resume, checked against the run's log."""
    for key in changes:
        if key not in RESUME_SETTINGS:
            raise RunFolderError(
                path, f"learning.{key} cannot change when resuming (the run's log replays "
                f"its search); a resume can change: {', '.join(RESUME_SETTINGS)}; for other "
                "settings start a new run")
    learning = learning_from_mapping({**sc.learning.to_dict(), **changes}, "learning")
    made = len(read_jsonl(os.path.join(path, PROGRESS))[0])
    if learning.max_evaluations is not None and learning.max_evaluations < made:
        raise RunFolderError(path, f"learning.max_evaluations: {made} evaluations are made "
                                   f"already; expected at least {made}, got "
                                   f"{learning.max_evaluations}")
    return sc.with_learning(learning)


def _drive(sc: Scenario, run: Mapping[str, Any], out: str | None, resuming: bool,
           executor: str, workers: int | None, address: str | None,
           progress: ProgressHook | None, stop: StopSwitch,
           catch_signals: bool, rewrite_run: bool = False) -> RunResult:
    """Run the learner (into the folder ``out`` when given), summarise, write the outputs."""
    cfg = sc.learning
    total = cfg.max_evaluations or cfg.rounds * cfg.samples_per_round
    stop.fail_fast = stop.fail_fast or cfg.fail_fast
    with make_executor(executor, workers, address, cfg.evaluation_timeout_s) as ex:
        folder = None if out is None else RunFolder(out, run)
        preload = []
        spent = 0.0
        if folder is not None:
            if resuming:
                preload = folder.resume()
                spent = folder.spent_seconds()
                if rewrite_run:
                    folder.write_run(run)
            else:
                folder.start()

        estimate = RunProgress(cfg.rounds, cfg.samples_per_round, cfg.max_evaluations,
                               cfg.max_seconds, spent)

        def on_evaluation(record: dict[str, Any]) -> None:
            if folder is not None:
                folder.on_evaluation(record)
            stop.on_evaluation(record)
            if progress is not None:
                progress({**record, "done": estimate.update(record), "rounds": cfg.rounds},
                         total)

        learner = Learner(sc, executor=ex, runtime=run.get("runtime", "fast"), preload=preload,
                          on_evaluation=on_evaluation,
                          on_round=None if folder is None else folder.on_round,
                          spent_seconds=spent)
        if folder is not None:
            folder.clock = learner.elapsed_seconds
        stop.attach(learner)
        with stop.catching_signals() if catch_signals else contextlib.nullcontext():
            try:
                result = learner.run()
            finally:
                if folder is not None:
                    folder.close()
            searched = learner.elapsed_seconds()
            answer = summarise_run(learner, result, stop)
            if answer.final_choice_skipped and ex is not None:  # drop the episodes in flight
                ex.shutdown(wait=False, cancel_futures=True)
            if folder is not None:
                answer = dataclasses.replace(answer, folder=out)
                write_run_outputs(folder, sc, answer)
                folder.checkpoint({"round": result.rounds, "best_reward": result.best_reward},
                                  done=result.stopped != "interrupted", seconds=searched)
    return answer


@dataclass(frozen=True)
class HeldOutResult:
    """A tree's return on held-out worlds ``seed, seed+1, ...`` (never training worlds):
    ``mean`` ± ``sem`` over ``episodes``, each episode's return, the tasks' mean ``info``;
    with a manual design, its ``manual_mean`` ± ``manual_sem`` on the same worlds and
    ``normalized``, the share of the way from the floor to the manual design,
    (mean - floor) / (manual_mean - floor): the floor is 0 (mean / manual_mean) unless the
    task declares a do-nothing tree, whose mean on the same worlds it then is
    (:func:`~bt_search.evaluation.stats.ratio`); None when the manual design scores the
    floor."""

    scenario: str
    tree: str
    mean: float
    sem: float
    episodes: int
    seed: int
    rewards: tuple[float, ...]
    info: Mapping[str, float]
    manual_mean: float | None = None
    manual_sem: float | None = None
    normalized: float | None = None
    against: str | None = None
    """With a reference scenario: its file; the manual keys are then its manual design's
    on its own worlds of the same seeds."""
    difference: float | None = None
    difference_sem: float | None = None
    """With a reference scenario: the mean world-by-world difference (tree here minus the
    reference's manual design there) and its standard error."""

    def to_dict(self, rewards: bool = False) -> dict[str, Any]:
        """What ``bt-search evaluate`` prints: the manual design's keys only when the task
        has one, each episode's return only with ``rewards``."""
        out: dict[str, Any] = {"scenario": self.scenario, "tree": self.tree,
                               "mean": self.mean, "sem": self.sem, "episodes": self.episodes,
                               "seed": self.seed, "info": dict(self.info)}
        if self.manual_mean is not None:
            out.update(manual_mean=self.manual_mean, manual_sem=self.manual_sem,
                       normalized=self.normalized)
        if self.against is not None:
            out.update(against=self.against, difference=self.difference,
                       difference_sem=self.difference_sem)
        if rewards:
            out["rewards"] = list(self.rewards)
        return out


def evaluate(scenario: ScenarioLike, tree: Tree | str, *, episodes: int | None = None,
             seed: int | None = None, runtime: str = "fast", executor: str = "serial",
             workers: int | None = None, against: ScenarioLike | None = None) -> HeldOutResult:
    """Evaluate ``tree`` (a Tree, tree text, or a file: text, a run's ``best.json``,
    BehaviorTree.CPP XML) on the scenario's held-out worlds, and its manual design on the
    same worlds. ``episodes`` and ``seed`` default to the scenario's ``evaluation`` block.
    ``runtime`` defaults to ``"fast"``, as everywhere in the API (see the module docstring).

    ``against``: a reference scenario (of the same task: a variant of the scenario, say)
    whose manual design runs on *its* worlds of the same seeds instead, and the paired
    difference world by world (``difference`` ± ``difference_sem``): what the scenario's
    changes, and the tree's, are worth against the reference."""
    sc = as_scenario(scenario)
    parsed = _tree_for(sc, tree)
    n, first = _worlds(sc, episodes, seed)
    check_str(runtime, "runtime", RUNTIMES)
    base = sc if against is None else as_scenario(against)
    if base.task_id != sc.task_id:
        raise UserInputError(f"--against {base.source}: task {base.task_id!r}, not the "
                             f"scenario's {sc.task_id!r}")
    manual = base.task.manual_tree
    with make_executor(executor, workers) as ex:
        res = held_out(sc.task_id, sc.task_params, str(parsed), n, first, runtime, ex)
        ref = None if manual is None else held_out(
            base.task_id, base.task_params, str(manual), n, first, runtime, ex)
        floor = 0.0 if ref is None else held_out_floor(base.task_id, base.task_params, n,
                                                       first, runtime, ex)
    diff: np.ndarray | None = None
    if against is not None and ref is not None:
        diff = np.asarray(res["rewards"]) - np.asarray(ref["rewards"])
    return HeldOutResult(
        sc.name, str(parsed), res["mean"], res["sem"], res["episodes"], res["seed"],
        tuple(res["rewards"]), res["info"],
        manual_mean=None if ref is None else ref["mean"],
        manual_sem=None if ref is None else ref["sem"],
        normalized=None if ref is None else ratio(res["mean"], ref["mean"], floor),
        against=None if against is None else str(base.source),
        difference=None if diff is None else float(diff.mean()),
        difference_sem=None if diff is None else standard_error(diff))


def _tree_for(scenario: Scenario, tree: Tree | str) -> Tree:
    """``tree`` (a Tree, tree text or a tree file), checked against ``scenario``'s names."""
    if isinstance(tree, Tree):
        parsed, source = tree, "tree"
    else:
        parsed, source = load_tree(tree)
    scenario.check_tree(parsed, source, run=True)
    return parsed


def _worlds(sc: Scenario, episodes: int | None, seed: int | None) -> tuple[int, int]:
    where = evaluation_from_mapping({
        "episodes": sc.evaluation.episodes if episodes is None else episodes,
        "seed": sc.evaluation.seed if seed is None else seed}, "evaluation")
    return where.episodes, where.seed


def calibration(scenario: ScenarioLike, tree: Tree | str, *, episodes: int | None = None,
                seed: int | None = None, runtime: str = "fast", executor: str = "serial",
                workers: int | None = None) -> list[ConditionCalibration]:
    """How often each of the task's belief conditions fires on real things when ``tree``
    runs on the scenario's held-out worlds (``episodes``/``seed`` as in :func:`evaluate`):
    per condition, the things it fired on, the real ones and their ratio. The task must
    have the :class:`~bt_search.tasks.base.CalibratedTask` hook."""
    sc = as_scenario(scenario)
    parsed = _tree_for(sc, tree)
    n, first = _worlds(sc, episodes, seed)
    check_str(runtime, "runtime", RUNTIMES)
    if not isinstance(sc.task, CalibratedTask):
        raise UserInputError(f"{sc.source}: task {sc.task_id!r} does not report calibration "
                             f"(it has no calibration(tree, seed, runtime) method)")
    with make_executor(executor, workers) as ex:
        return calibrate(sc.task_id, sc.task_params, str(parsed), n, first, runtime, ex)


def transfer(tree: Tree | str, scenarios: list[ScenarioLike], *, episodes: int | None = None,
             seed: int | None = None, runtime: str = "fast", executor: str = "serial",
             workers: int | None = None) -> list[TransferRow]:
    """``tree`` against each scenario's manual design on that scenario's held-out worlds
    (the same worlds for both; ``episodes``/``seed`` default to each scenario's
    ``evaluation`` block): one :class:`~bt_search.experiments.transfer.TransferRow` each,
    with the paired difference and the normalized ratio. Every scenario is loaded and the
    tree checked against it before anything runs."""
    return transfer_many([tree], scenarios, episodes=episodes, seed=seed, runtime=runtime,
                         executor=executor, workers=workers)[0]


def transfer_many(trees: list[Tree | str], scenarios: list[ScenarioLike], *,
                  episodes: int | None = None, seed: int | None = None,
                  runtime: str = "fast", executor: str = "serial",
                  workers: int | None = None) -> list[list[TransferRow]]:
    """:func:`transfer` of each of ``trees`` (their rows in that order), each scenario's
    manual design and floor run once for all of them; all checked before anything runs."""
    if not scenarios:
        raise UserInputError("transfer: give at least one scenario")
    loaded = [as_scenario(s) for s in scenarios]
    parsed = [[_tree_for(sc, tree) for sc in loaded] for tree in trees]
    plans = [_worlds(sc, episodes, seed) for sc in loaded]
    check_str(runtime, "runtime", RUNTIMES)
    with make_executor(executor, workers) as ex:
        refs = [reference(sc, n, first, runtime, ex)
                for sc, (n, first) in zip(loaded, plans, strict=True)]
        return [[transfer_row(sc, t, n, first, ref, runtime, ex)
                 for sc, t, (n, first), ref in zip(loaded, ts, plans, refs, strict=True)]
                for ts in parsed]


def ablation(scenario: ScenarioLike, tree: Tree | str, *, episodes: int | None = None,
             seed: int | None = None, runtime: str = "fast", executor: str = "serial",
             workers: int | None = None) -> Ablation:
    """What ``tree`` learned (the paper's Fig. 3): each of its level-1 subtrees set against
    the manual design's, whether any episode ticked it, and the paired reward change when it
    is removed, on the scenario's held-out worlds (``episodes``/``seed`` as in
    :func:`evaluate`): :class:`~bt_search.experiments.ablation.Ablation`."""
    sc = as_scenario(scenario)
    parsed = _tree_for(sc, tree)
    n, first = _worlds(sc, episodes, seed)
    check_str(runtime, "runtime", RUNTIMES)
    with make_executor(executor, workers) as ex:
        return ablate(sc, parsed, n, first, runtime, ex)


def sheet(scenario: ScenarioLike, *, seed: int | None = None) -> dict[str, Any]:
    """The engineer's sheet of ``scenario``'s task (:func:`bt_search.tasks.base.engineer_sheet`)
    from worlds ``seed, seed + 1, ...`` (default: the scenario's held-out worlds), with the
    scenario's name, file and the seed; :class:`~bt_search.errors.UserInputError` when its
    task offers none."""
    sc = as_scenario(scenario)
    first = sc.evaluation.seed if seed is None else seed
    found = engineer_sheet(sc.task, first)
    if found is None:
        raise UserInputError(f"{sc.source}: task {sc.task_id!r} offers no engineer's sheet "
                             f"(a task's optional sheet(seed) method)")
    return {"scenario": sc.name, "source": str(sc.source), "seed": first, **found}
