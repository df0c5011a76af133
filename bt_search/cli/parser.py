"""The ``bt-search`` argument parser: subcommands, flags and their one-line errors."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import Any

from bt_search import __version__
from bt_search.cli.commands import (
    DEFAULT_SCENARIO,
    cmd_ablate,
    cmd_bench,
    cmd_evaluate,
    cmd_experiment,
    cmd_learn,
    cmd_render,
    cmd_schema,
    cmd_sheet,
    cmd_show,
    cmd_transfer,
    cmd_validate,
)
from bt_search.cli.dashboard_command import cmd_dashboard
from bt_search.errors import UserInputError
from bt_search.evaluation.executors import EXECUTORS
from bt_search.io.tree_files import TREE_FORMATS
from bt_search.runtime.runner import RUNTIMES
from bt_search.search.methods import METHODS


# --- argument types -----------------------------------------------------------------------
def _checked(convert: Callable[[str], Any], ok: Callable[[Any], bool],
             expected: str) -> Callable[[str], Any]:
    """An argparse type: ``convert(text)``, refused with "expected ..., got ..." unless ok."""

    def parse(text: str) -> Any:
        try:
            value = convert(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None
        if not ok(value):
            shown = value if convert is int else text
            raise argparse.ArgumentTypeError(f"expected {expected}, got {shown}")
        return value

    return parse


_positive_int = _checked(int, lambda v: v >= 1, "a positive integer")
_non_negative_int = _checked(int, lambda v: v >= 0, "an integer >= 0")
_positive_float = _checked(float, lambda v: 0 < v < float("inf"), "a positive number")
_finite_float = _checked(float, math.isfinite, "a finite number")
_port = _checked(int, lambda v: 0 <= v <= 65535, "a port from 0 to 65535")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> Any:  # one line, exit status 2
        raise UserInputError(f"{self.prog}: {message}")


# --- parser -------------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="bt-search", description="Learn behavior trees by Monte Carlo DAG search "
                "over a formal grammar (Scheide et al., ICRA 2021).")
    p.add_argument("--version", action="version", version=f"bt-search {__version__}")
    p.add_argument("-v", "--verbose", action="count", default=0, help="more log output")
    sub = p.add_subparsers(dest="command", parser_class=_Parser, required=True)

    v = sub.add_parser("validate", help="check scenario files")
    v.add_argument("scenarios", nargs="*", metavar="SCENARIO",
                   help="scenario files or names (default: every shipped scenario)")
    v.set_defaults(func=cmd_validate)

    sch = sub.add_parser("schema", help="print the JSON Schema of scenario files (for editors)")
    sch.add_argument("--task", metavar="ID", help="only this task's scenarios (task_params "
                     "included); default: every registered task, chosen by 'task'")
    sch.set_defaults(func=cmd_schema)

    s = sub.add_parser("show", help="print or draw a tree")
    s.add_argument("tree", metavar="TREE", help="tree text, or a file (.txt, .xml, best.json)")
    s.add_argument("--format", choices=TREE_FORMATS, default="text")
    s.add_argument("--out", help="write to this file instead of printing")
    s.add_argument("--scenario", help="check the tree's names against this scenario")
    s.set_defaults(func=cmd_show)

    e = sub.add_parser("evaluate", help="mean return of a tree on held-out worlds")
    e.add_argument("scenario", metavar="SCENARIO")
    e.add_argument("tree", metavar="TREE")
    e.add_argument("--episodes", type=_positive_int)
    e.add_argument("--seed", type=_non_negative_int, help="first held-out world seed")
    e.add_argument("--runtime", choices=RUNTIMES, default="fast")
    e.add_argument("--executor", choices=EXECUTORS, default="process")
    e.add_argument("--workers", type=_positive_int)
    e.add_argument("--rewards", action="store_true", help="also list every episode's return")
    e.add_argument("--against", metavar="SCENARIO", help="compare with this scenario's "
                   "manual design on its worlds of the same seeds, world by world (a variant "
                   "of the scenario, say)")
    e.add_argument("--calibration", action="store_true",
                   help="also report, per belief condition, the share of the things it fired "
                   "on that were real (on the same worlds)")
    e.set_defaults(func=cmd_evaluate)

    tr = sub.add_parser("transfer", help="a tree against each scenario's manual design on the "
                        "same held-out worlds; with several trees, the table of every "
                        "scenario they were learned on against every scenario")
    tr.add_argument("trees", nargs="+", metavar="TREE")
    tr.add_argument("--scenarios", nargs="+", required=True, metavar="SCENARIO")
    tr.add_argument("--episodes", type=_positive_int, help="worlds per scenario (default: "
                    "each scenario's evaluation.episodes)")
    tr.add_argument("--seed", type=_non_negative_int, help="first held-out world seed")
    tr.add_argument("--runtime", choices=RUNTIMES, default="fast")
    tr.add_argument("--executor", choices=EXECUTORS, default="process")
    tr.add_argument("--workers", type=_positive_int)
    tr.add_argument("--json", action="store_true", help="print the rows as JSON")
    tr.set_defaults(func=cmd_transfer)

    ab = sub.add_parser("ablate", help="what a tree learned: its level-1 subtrees against the "
                        "manual design's, and the reward change without each (paired)")
    ab.add_argument("scenario", metavar="SCENARIO")
    ab.add_argument("tree", metavar="TREE")
    ab.add_argument("--episodes", type=_positive_int, help="held-out worlds (default: the "
                    "scenario's evaluation.episodes)")
    ab.add_argument("--seed", type=_non_negative_int, help="first held-out world seed")
    ab.add_argument("--runtime", choices=RUNTIMES, default="fast")
    ab.add_argument("--executor", choices=EXECUTORS, default="process")
    ab.add_argument("--workers", type=_positive_int)
    ab.add_argument("--json", action="store_true", help="print the ablation as JSON")
    ab.add_argument("--plot", metavar="FILE.png", help="also draw it (the paper's Fig. 3)")
    ab.set_defaults(func=cmd_ablate)

    ln = sub.add_parser("learn", help="learn a tree for a scenario")
    ln.add_argument("scenario", nargs="?", metavar="SCENARIO",
                    help=f"scenario file or shipped name (default {DEFAULT_SCENARIO})")
    ln.add_argument("--method", choices=METHODS)
    ln.add_argument("--seed", type=_non_negative_int)
    ln.add_argument("--rounds", type=_positive_int)
    ln.add_argument("--samples-per-round", type=_positive_int)
    ln.add_argument("--max-evaluations", type=_positive_int)
    ln.add_argument("--max-seconds", type=_positive_float)
    ln.add_argument("--episodes-per-evaluation", type=_positive_int)
    ln.add_argument("--rotate-worlds", type=_non_negative_int, metavar="N",
                    help="fresh training worlds every N rounds (0: the same worlds "
                    "throughout)")
    ln.add_argument("--batch-size", type=_positive_int,
                    help="evaluations in flight at once (the result does not depend on "
                    "--workers, only on this)")
    ln.add_argument("--timeout", type=_positive_float, help="seconds before an evaluation is "
                    "killed and scored as failed")
    ln.add_argument("--fail-fast", action="store_true",
                    help="stop at the first evaluation that fails (default: score it as failed "
                    "and go on)")
    ln.add_argument("--out", help="output folder (default runs/NAME-METHOD-seedS)")
    ln.add_argument("--resume", metavar="DIR", help="continue the run in DIR (interrupted, "
                    "or finished: with a larger --max-evaluations, --rounds or "
                    "--max-seconds it goes on to the new budget)")
    ln.add_argument("--executor", choices=EXECUTORS, default="process")
    ln.add_argument("--workers", type=_positive_int)
    ln.add_argument("--address", help="Dask scheduler or Ray cluster address")
    ln.add_argument("--runtime", choices=RUNTIMES, default="fast")
    ln.add_argument("--validation-episodes", type=_non_negative_int,
                    help="worlds the final choice among the top trees is made on (0: none)")
    ln.add_argument("--set", action="append", default=[], dest="settings", metavar="KEY=VALUE",
                    help="any learning setting of the scenario file (repeatable), e.g. "
                    "initial_mcdags_rounds=3; the flags above win over it")
    ln.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    ln.add_argument("--json", action="store_true", help="print the summary as JSON (also "
                    "when stdout is not a terminal)")
    ln.set_defaults(func=cmd_learn)

    r = sub.add_parser("render", help="render an episode to PNG or GIF (headless)")
    r.add_argument("scenario", metavar="SCENARIO")
    r.add_argument("tree", metavar="TREE")
    r.add_argument("--out", required=True, help="FILE.png or FILE.gif")
    r.add_argument("--seed", type=_non_negative_int, help="world seed (default: the "
                   "scenario's first held-out seed)")
    r.add_argument("--fps", type=_positive_int, default=10, help="GIF frame rate")
    r.set_defaults(func=cmd_render)

    sh = sub.add_parser("sheet", help="the figures an engineer checks the task's simulator "
                        "against, each with the parameter that sets it and its source's band")
    sh.add_argument("scenario", metavar="SCENARIO")
    sh.add_argument("--out", metavar="FILE.png", help="also draw the sheet")
    sh.add_argument("--json", action="store_true", help="print the sheet as JSON")
    sh.add_argument("--seed", type=_non_negative_int, help="first world seed (default: the "
                    "scenario's held-out worlds)")
    sh.set_defaults(func=cmd_sheet)

    x = sub.add_parser("experiment", help="compare methods over trials (the paper's Fig. 4/5)")
    x.add_argument("scenario", metavar="SCENARIO")
    x.add_argument("--methods", help="comma-separated methods (default: the paper's; with "
                   "--plot-only, the folder's)")
    x.add_argument("--trials", type=_positive_int,
                   help="trials per method (default: 3; with --plot-only, the folder's)")
    x.add_argument("--variants",
                   help="comma-separated settings variants each method runs in: ours (the "
                   "scenario as given), paper (its settings beyond the paper off: "
                   "climbing, rollouts in context, length bias, epochs); e.g. ours,paper")
    x.add_argument("--max-evaluations", type=_positive_int)
    x.add_argument("--heldout-episodes", type=_positive_int)
    x.add_argument("--out", required=True, help="experiment folder (resumable)")
    x.add_argument("--workers", type=_positive_int)
    x.add_argument("--plot-only", action="store_true",
                   help="re-plot and re-tabulate from the folder without running anything")
    x.add_argument("--set", action="append", default=[], dest="settings", metavar="KEY=VALUE",
                   help="a learning setting for every trial (repeatable), e.g. "
                   "initial_mcdags_rounds=2 for SA rounds inside a small budget")
    x.add_argument("--claims", metavar="FILE.yaml",
                   help="claims to judge on the trials (a YAML list of claim with better/than "
                   "or method/at_least), kept in the folder for later reports")
    x.set_defaults(func=cmd_experiment)

    b = sub.add_parser("bench", help="measure speed figures (ratios measured in one run)")
    b.add_argument("scenario", nargs="?", metavar="SCENARIO", default=DEFAULT_SCENARIO)
    b.add_argument("--json", action="store_true", help="print the figures as JSON")
    b.add_argument("--quick", action="store_true", help="fewer repetitions")
    b.add_argument("--workers", type=_positive_int)
    b.add_argument("--compare-scenario", metavar="OTHER",
                   help="also time the manual tree's episodes on OTHER (a scenario file or "
                   "name), alternately with SCENARIO's: episode_cost_ratio")
    b.add_argument("--baseline-python", metavar="PATH",
                   help="also time the same episodes with the python of another venv where an "
                   "older bt-search is installed (docs/speed.md): "
                   "episode_throughput_vs_baseline")
    b.add_argument("--baseline-scenario", metavar="FILE",
                   help="with --baseline-python: the scenario file the baseline loads (default: "
                   "SCENARIO's file; an older version's own copy when the file has keys it "
                   "does not know)")
    b.add_argument("--search", action="store_true",
                   help="search quality instead of speed: how often and how fast each method "
                   "reaches --target")
    b.add_argument("--methods", help="with --search: comma-separated methods (default: the "
                   "paper's)")
    b.add_argument("--seeds", type=_positive_int,
                   help="with --search: trials per method (seeds 0..N-1; default 10)")
    b.add_argument("--max-evaluations", type=_positive_int,
                   help="with --search: budget of distinct evaluations (default 50,000)")
    b.add_argument("--target",
                   help="with --search: the reward that counts as reached (default 1.0), or "
                   "'manual-heldout': the manual design's reward on the held-out worlds, "
                   "measured for each new incumbent outside the budget")
    b.add_argument("--also-target", type=_finite_float, action="append", default=[],
                   metavar="REWARD", help="with --search: also report how many trials reached "
                   "this reward and after how many evaluations, read from their curves "
                   "(repeatable; not a stopping rule)")
    b.add_argument("--heldout-episodes", type=_non_negative_int,
                   help="with --search: evaluate each trial's answer on this many of the "
                   "scenario's evaluation worlds (default: its evaluation.episodes; 0: none)")
    b.add_argument("--full-budget", action="store_true",
                   help="with --search: every trial spends the whole budget (final rewards "
                   "at equal budget) instead of stopping at the target")
    b.add_argument("--set", action="append", default=[], dest="settings", metavar="KEY=VALUE",
                   help="with --search: a learning setting for every trial (repeatable)")
    b.add_argument("--out", metavar="DIR", help="with --search: keep each finished trial in "
                   "DIR; the same command resumes there, running only the trials it lacks")
    b.set_defaults(func=cmd_bench)

    d = sub.add_parser("dashboard", help="a read-only local web page over run and experiment "
                       "folders, updated while they are written")
    d.add_argument("folders", nargs="*", metavar="DIR",
                   help="folders holding learn runs and experiments (default: runs/)")
    d.add_argument("--host", default="127.0.0.1", help="address to listen on (default "
                   "127.0.0.1; anything else makes the unauthenticated page reachable from "
                   "elsewhere)")
    d.add_argument("--port", type=_port, default=8765, help="port (default 8765; 0: any free "
                   "port)")
    d.add_argument("--bench", action="store_true",
                   help="measure the page's load time instead of serving: a 30,000-evaluation "
                   "run and a 100-trial experiment made in a temporary folder, loaded in "
                   "headless Chromium")
    d.add_argument("--chromium", metavar="PATH", help="with --bench: the Chromium to use "
                   "(default: chromium on PATH)")
    d.add_argument("--json", action="store_true", help="with --bench: print the figures as "
                   "JSON")
    d.set_defaults(func=cmd_dashboard)
    return p
