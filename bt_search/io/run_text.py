"""The human summary ``bt-search learn`` prints on a terminal: the tree, each reward with
what it is measured on, the files written, the next commands. (``--json`` and
non-terminals get :meth:`~bt_search.search.summary.RunResult.to_dict`'s keys instead.)"""

from __future__ import annotations

import os
import shlex

from bt_search.io.scenario_files import shipped_scenarios
from bt_search.io.tree_files import format_tree
from bt_search.search.summary import RunResult
from bt_search.tasks.renderers import renderer_ids

FILES = (("best.json", "the tree and the figures above"),
         ("best.xml", "BehaviorTree.CPP v4 XML"),
         ("best-tree.png", "the tree, drawn"),
         ("convergence.png", "best training reward against distinct evaluations"),
         ("progress.jsonl", "every distinct evaluation (what --resume replays)"))


def scenario_argument(source: str) -> str:
    """What to type for the scenario in a next command: a shipped scenario's name, else
    its file."""
    for name, path in shipped_scenarios().items():
        if source and os.path.abspath(source) == os.path.abspath(path):
            return name
    return shlex.quote(source)


def _figure(value: float | None, manual: float | None) -> str:
    text = "-" if value is None else f"{value:.4g}"
    return f"{text:>8} {'' if manual is None else f'[{manual:.4g}]':<9}"


def summary_lines(result: RunResult, seconds: float) -> list[str]:
    """The summary of ``result`` (a run written to ``result.folder``), ``seconds`` long."""
    lines = [f"learned tree ({result.scenario}, {result.method}, seed {result.seed}): "
             f"{result.evaluations} distinct evaluations in {result.rounds} "
             f"round{'s' * (result.rounds != 1)}, "
             f"{seconds:.0f} s"]
    tree = result.tree
    if tree is None:
        return [*lines, "nothing was evaluated: no tree"]
    lines += format_tree(tree, "text").decode("utf-8").rstrip("\n").splitlines()
    worlds = len(result.training_seeds)
    lines.append("rewards (mean episode return" + ("; [the manual design's] on the same worlds):"
                                                  if result.manual_reward is not None else "):"))
    lines.append(f"  training   {_figure(result.reward, result.manual_reward)} on the "
                 f"{worlds} training world{'s' * (worlds != 1)} the search scored every "
                 "tree on")
    if result.validated:
        manual = result.manual_validation_reward or None
        lines.append(f"  validation {_figure(result.validation_reward, manual)} on "
                     f"{result.validation_episodes} validation worlds, where the top "
                     f"{len(result.validation_candidates)} were compared (the final choice)")
    if result.normalized_reward is not None:
        basis = "validation" if result.validated and result.manual_validation_reward \
            else "training"
        lines.append(f"  normalized {_figure(result.normalized_reward, None)} the {basis} "
                     "reward over the manual design's")
    if (result.validated and result.manual_validation_reward and result.validation_reward
            is not None and result.validation_reward < result.manual_validation_reward):
        lines.append("below the manual design on the validation worlds: prefer the manual "
                     "design, or learn longer or on more worlds (--episodes-per-evaluation)")
    if result.final_choice_skipped:
        lines.append("the final choice on validation worlds was skipped (Ctrl-C): this is the "
                     "search's best on the training worlds")
    if result.stopped == "interrupted":
        lines.append("stopped early: this is the best tree so far")
    if result.stopped == "target":
        lines.append("stopped at the target: the best training reward reached "
                     "learning.stop_reward")
    folder = result.folder
    if folder is None:
        return lines
    where = shlex.quote(folder)
    lines.append(f"files in {folder}{os.sep}:")
    lines += [f"  {name:<16} {what}" for name, what in FILES
              if os.path.exists(os.path.join(folder, name))]
    best = shlex.quote(os.path.join(folder, "best.json"))
    scenario = scenario_argument(result.source)
    lines.append("next:")
    if result.stopped == "interrupted" or result.final_choice_skipped:
        lines.append(f"  bt-search learn --resume {where}    # finish the run")
    lines.append(f"  bt-search evaluate {scenario} {best}    # on held-out worlds")
    if result.task_id in renderer_ids():
        lines.append(f"  bt-search render {scenario} {best} --out "
                     f"{shlex.quote(os.path.join(folder, 'episode.png'))}")
    lines.append(f"  bt-search show {best} --format btcpp")
    return lines
