"""The ``bt-search`` command line (also ``python -m bt_search``).

Exit status: 0 ok, 2 bad input (one line on stderr naming the file, key path or position
and what is allowed; no traceback, nothing written), 1 internal error, 130/143 when stopped
by SIGINT/SIGTERM (after writing the best tree and a checkpoint).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import os
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from bt_search import __version__, api
from bt_search.errors import BtSearchError, UserInputError
from bt_search.evaluation.executors import EXECUTORS, default_workers
from bt_search.io.files import atomic_write_bytes
from bt_search.io.tree_files import TREE_FORMATS, format_tree, load_tree
from bt_search.runtime.runner import RUNTIMES
from bt_search.scenario.loader import load_scenario
from bt_search.search.methods import METHODS, PAPER_METHODS
from bt_search.search.stopping import StopSwitch

DEFAULT_SCENARIO = "scenarios/marine.yaml"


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


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> Any:  # one line, exit status 2
        raise UserInputError(f"{self.prog}: {message}")


# --- commands -----------------------------------------------------------------------------
def cmd_validate(args: argparse.Namespace) -> int:
    for path in args.scenarios:
        sc = load_scenario(path)
        groups = ", ".join(f"{g.name}({len(g.actions)}a/{len(g.conditions)}c)" for g in sc.groups)
        print(f"ok: {path}: {sc.name!r}, task {sc.task_id}, groups {groups}, default "
              f"{sc.default_action}, method {sc.learning.method}")
    return 0


def cmd_show(args: argparse.Namespace) -> int:
    tree, _ = load_tree(args.tree)
    if args.scenario:
        load_scenario(args.scenario).check_tree(tree, args.tree)
    fmt = args.format
    if args.out and args.out.lower().endswith(".png") and fmt == "text":
        fmt = "png"
    if fmt == "png" and not args.out:
        raise UserInputError("show --format png: give --out FILE.png")
    data = format_tree(tree, fmt)
    if args.out:
        _write_output(args.out, data)
    else:
        sys.stdout.write(data.decode("utf-8"))
    return 0


def _write_output(path: str, data: bytes) -> None:
    """Write ``--out`` atomically; its folder must exist."""
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UserInputError(f"--out {path}: folder {folder} does not exist")
    atomic_write_bytes(path, data)


def cmd_evaluate(args: argparse.Namespace) -> int:
    result = api.evaluate(args.scenario, args.tree, episodes=args.episodes, seed=args.seed,
                          runtime=args.runtime, executor=args.executor, workers=args.workers)
    out = result.to_dict(rewards=args.rewards)
    if args.calibration:
        out["calibration"] = _calibration(args)
    print(json.dumps(out, indent=2, sort_keys=True))
    return 0


def _calibration(args: argparse.Namespace) -> dict[str, Any]:
    """``evaluate --calibration``: per belief condition, things fired on, real, precision."""
    rows = api.calibration(args.scenario, args.tree, episodes=args.episodes, seed=args.seed,
                           runtime=args.runtime, executor=args.executor,
                           workers=args.workers)
    return {r.condition: r.to_dict() for r in rows}


def cmd_transfer(args: argparse.Namespace) -> int:
    from bt_search.experiments.transfer import format_table

    rows = api.transfer(args.tree, args.scenarios, episodes=args.episodes, seed=args.seed,
                        runtime=args.runtime, executor=args.executor, workers=args.workers)
    if args.json:
        print(json.dumps([r.to_dict() for r in rows], indent=2, sort_keys=True))
    else:
        print(format_table(rows))
    return 0


def _learning_flags(args: argparse.Namespace) -> dict[str, Any]:
    """The ``learning`` keys given on the command line."""
    flags = {"method": args.method, "rounds": args.rounds,
             "samples_per_round": args.samples_per_round,
             "max_evaluations": args.max_evaluations, "max_seconds": args.max_seconds,
             "episodes_per_evaluation": args.episodes_per_evaluation,
             "batch_size": args.batch_size, "evaluation_timeout_s": args.timeout,
             "fail_fast": True if args.fail_fast else None}
    return {k: v for k, v in flags.items() if v is not None}


def cmd_learn(args: argparse.Namespace) -> int:
    if args.resume and args.scenario:
        raise UserInputError("learn: give either SCENARIO or --resume DIR, not both")
    stop = StopSwitch()
    bar = _ProgressBar(enabled=not args.quiet and sys.stderr.isatty())
    common = {"executor": args.executor, "workers": args.workers, "address": args.address,
             "progress": bar, "stop": stop, "catch_signals": True}
    started = time.monotonic()
    try:
        if args.resume:
            out = args.resume
            result = api.resume(out, **common)
        else:
            sc = api.configure(args.scenario or DEFAULT_SCENARIO, seed=args.seed,
                               **_learning_flags(args))
            out = args.out or os.path.join(
                "runs", f"{sc.name}-{sc.learning.method}-seed{sc.seed}")
            result = api.learn(sc, out=out, runtime=args.runtime, **common)
    finally:
        bar.close()
    best = result.to_dict()
    if not args.quiet:
        summary = {k: best[k] for k in ("tree", "reward", "normalized_reward", "evaluations",
                                        "stopped")}
        summary.update(out=out, seconds=round(time.monotonic() - started, 3))
        print(json.dumps(summary, indent=2))
    if stop.failures:
        first = stop.failures[0]
        sys.stderr.write(f"warning: {len(stop.failures)} evaluations failed (scored "
                         f"{first['reward']}); first: {first.get('error')}\n")
        if stop.fail_fast:
            sys.stderr.write("error: stopped at the first failed evaluation (fail_fast)\n")
            return 1
    if stop.signal:
        return 128 + stop.signal
    return 0


class _ProgressBar:
    """A tqdm bar over a run's evaluations (an ``api.ProgressHook``), made at the first one."""

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self.bar: Any = None

    def __call__(self, record: Mapping[str, Any], total: int) -> None:
        if not self.enabled:
            return
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit="eval", dynamic_ncols=True, smoothing=0.05)
        self.bar.update(1)
        self.bar.set_postfix_str(f"round {record['round']} {record['phase']} best "
                                 f"{record['best_reward']:.4g}", refresh=False)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def cmd_bench(args: argparse.Namespace) -> int:
    if args.search:
        return _search_bench(args)
    from bt_search.experiments.bench import run_bench

    figures = run_bench(args)
    if args.json:
        print(json.dumps(figures, indent=2, sort_keys=True))
    else:
        for key, value in figures.items():
            print(f"{key}: {value}")
    return 0


def cmd_render(args: argparse.Namespace) -> int:
    from bt_search.tasks.renderers import FORMATS, renderer

    sc = load_scenario(args.scenario)
    tree, source = load_tree(args.tree)
    sc.check_tree(tree, source)
    fmt = os.path.splitext(args.out)[1].lower().lstrip(".")
    if fmt not in FORMATS:
        raise UserInputError(f"--out {args.out}: expected a .png or .gif file name")
    try:
        render = renderer(sc.task_id)
    except UserInputError as e:
        raise UserInputError(f"{sc.source}: {e}") from None
    folder = os.path.dirname(os.path.abspath(args.out))
    if not os.path.isdir(folder):
        raise UserInputError(f"--out {args.out}: folder {folder} does not exist")
    seed = sc.evaluation.seed if args.seed is None else args.seed
    data = render(sc.task, tree, seed, fmt, args.fps, "py_trees")
    _write_output(args.out, data)
    return 0


def cmd_experiment(args: argparse.Namespace) -> int:
    from bt_search.experiments.experiment import run_experiment

    summary = run_experiment(args.scenario, args.methods.split(","), args.trials, args.out,
                             max_evaluations=args.max_evaluations, workers=args.workers,
                             plot_only=args.plot_only, heldout_episodes=args.heldout_episodes)
    print(json.dumps(summary, indent=2, sort_keys=True, default=str))
    return 0


def _search_bench(args: argparse.Namespace) -> int:
    """``bench --search``: each method on seeds 0..N-1 of the scenario, to a target reward."""
    from bt_search.experiments.experiment import check_methods
    from bt_search.experiments.search_bench import format_table, run_to_target_trials, summarise

    sc = load_scenario(args.scenario)
    methods = check_methods(args.methods)
    trials = run_to_target_trials(sc, methods, range(args.seeds), args.max_evaluations,
                                  args.workers or default_workers(), args.target)
    rows = summarise(trials, methods)
    if args.json:
        print(json.dumps({"scenario": sc.name, "target": args.target,
                          "max_evaluations": args.max_evaluations, "rows": rows,
                          "trials": [dataclasses.asdict(t) for t in trials]},
                         indent=2, sort_keys=True))
    else:
        print(f"{sc.name}: fraction of {args.seeds} seeds reaching {args.target:g} within "
              f"{args.max_evaluations} distinct evaluations")
        print(format_table(rows))
    return 0


# --- parser -------------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="bt-search", description="Learn behavior trees by Monte Carlo DAG search "
                "over a formal grammar (Scheide et al., ICRA 2021).")
    p.add_argument("--version", action="version", version=f"bt-search {__version__}")
    p.add_argument("-v", "--verbose", action="count", default=0, help="more log output")
    sub = p.add_subparsers(dest="command", parser_class=_Parser, required=True)

    v = sub.add_parser("validate", help="check scenario files")
    v.add_argument("scenarios", nargs="+", metavar="SCENARIO")
    v.set_defaults(func=cmd_validate)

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
    e.add_argument("--runtime", choices=RUNTIMES, default="py_trees")
    e.add_argument("--executor", choices=EXECUTORS, default="process")
    e.add_argument("--workers", type=_positive_int)
    e.add_argument("--rewards", action="store_true", help="also list every episode's return")
    e.add_argument("--calibration", action="store_true",
                   help="also report, per belief condition, the share of the things it fired "
                   "on that were real (on the same worlds)")
    e.set_defaults(func=cmd_evaluate)

    tr = sub.add_parser("transfer", help="a tree against each scenario's manual design on the "
                        "same held-out worlds")
    tr.add_argument("tree", metavar="TREE")
    tr.add_argument("--scenarios", nargs="+", required=True, metavar="SCENARIO")
    tr.add_argument("--episodes", type=_positive_int, help="worlds per scenario (default: "
                    "each scenario's evaluation.episodes)")
    tr.add_argument("--seed", type=_non_negative_int, help="first held-out world seed")
    tr.add_argument("--runtime", choices=RUNTIMES, default="fast")
    tr.add_argument("--executor", choices=EXECUTORS, default="process")
    tr.add_argument("--workers", type=_positive_int)
    tr.add_argument("--json", action="store_true", help="print the rows as JSON")
    tr.set_defaults(func=cmd_transfer)

    ln = sub.add_parser("learn", help="learn a tree for a scenario")
    ln.add_argument("scenario", nargs="?", metavar="SCENARIO",
                    help=f"scenario file (default {DEFAULT_SCENARIO})")
    ln.add_argument("--method", choices=METHODS)
    ln.add_argument("--seed", type=_non_negative_int)
    ln.add_argument("--rounds", type=_positive_int)
    ln.add_argument("--samples-per-round", type=_positive_int)
    ln.add_argument("--max-evaluations", type=_positive_int)
    ln.add_argument("--max-seconds", type=_positive_float)
    ln.add_argument("--episodes-per-evaluation", type=_positive_int)
    ln.add_argument("--batch-size", type=_positive_int,
                    help="evaluations in flight at once (the result does not depend on "
                    "--workers, only on this)")
    ln.add_argument("--timeout", type=_positive_float, help="seconds before an evaluation is "
                    "killed and scored as failed")
    ln.add_argument("--fail-fast", action="store_true",
                    help="stop at the first evaluation that fails (default: score it as failed "
                    "and go on)")
    ln.add_argument("--out", help="output folder (default runs/NAME-METHOD-seedS)")
    ln.add_argument("--resume", metavar="DIR", help="continue the interrupted run in DIR")
    ln.add_argument("--executor", choices=EXECUTORS, default="process")
    ln.add_argument("--workers", type=_positive_int)
    ln.add_argument("--address", help="Dask scheduler or Ray cluster address")
    ln.add_argument("--runtime", choices=RUNTIMES, default="fast")
    ln.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    ln.set_defaults(func=cmd_learn)

    r = sub.add_parser("render", help="render an episode to PNG or GIF (headless)")
    r.add_argument("scenario", metavar="SCENARIO")
    r.add_argument("tree", metavar="TREE")
    r.add_argument("--out", required=True, help="FILE.png or FILE.gif")
    r.add_argument("--seed", type=_non_negative_int, help="world seed (default: the "
                   "scenario's first held-out seed)")
    r.add_argument("--fps", type=_positive_int, default=10, help="GIF frame rate")
    r.set_defaults(func=cmd_render)

    x = sub.add_parser("experiment", help="compare methods over trials (the paper's Fig. 4/5)")
    x.add_argument("scenario", metavar="SCENARIO")
    x.add_argument("--methods", default=",".join(PAPER_METHODS), help="comma-separated methods")
    x.add_argument("--trials", type=_positive_int, default=3)
    x.add_argument("--max-evaluations", type=_positive_int)
    x.add_argument("--heldout-episodes", type=_positive_int)
    x.add_argument("--out", required=True, help="experiment folder (resumable)")
    x.add_argument("--workers", type=_positive_int)
    x.add_argument("--plot-only", action="store_true",
                   help="re-plot and re-tabulate from the folder without running anything")
    x.set_defaults(func=cmd_experiment)

    b = sub.add_parser("bench", help="measure speed figures (ratios measured in one run)")
    b.add_argument("scenario", nargs="?", metavar="SCENARIO", default=DEFAULT_SCENARIO)
    b.add_argument("--json", action="store_true", help="print the figures as JSON")
    b.add_argument("--quick", action="store_true", help="fewer repetitions")
    b.add_argument("--workers", type=_positive_int)
    b.add_argument("--search", action="store_true",
                   help="search quality instead of speed: how often and how fast each method "
                   "reaches --target")
    b.add_argument("--methods", default=",".join(PAPER_METHODS),
                   help="with --search: comma-separated methods")
    b.add_argument("--seeds", type=_positive_int, default=10,
                   help="with --search: trials per method (seeds 0..N-1)")
    b.add_argument("--max-evaluations", type=_positive_int,
                   default=50_000, help="with --search: budget of distinct evaluations")
    b.add_argument("--target", type=float, default=1.0,
                   help="with --search: the reward that counts as reached")
    b.set_defaults(func=cmd_bench)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    logging.basicConfig(level=logging.WARNING, stream=sys.stderr,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        args = build_parser().parse_args(argv)
        if args.verbose:
            logging.getLogger().setLevel(logging.INFO if args.verbose == 1 else logging.DEBUG)
        code: int = args.func(args)
        return code
    except UserInputError as e:
        sys.stderr.write(f"error: {e}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
        return 130
    except BtSearchError as e:
        sys.stderr.write(f"error: {e}\n")
        return 1
    except BrokenPipeError:
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
