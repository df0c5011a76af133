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
import signal
import sys
import time
from collections.abc import Callable, Sequence
from types import FrameType
from typing import Any

from bt_search import __version__
from bt_search.errors import BtSearchError, UserInputError
from bt_search.evaluation.executors import EXECUTORS, default_workers, make_executor
from bt_search.runtime.runner import RUNTIMES
from bt_search.scenario.loader import Scenario, load_scenario, scenario_from_mapping
from bt_search.search.settings import METHODS, PAPER_METHODS
from bt_search.tree.model import Tree, parse

log = logging.getLogger("bt_search")

DEFAULT_SCENARIO = "scenarios/marine.yaml"


# --- argument types -----------------------------------------------------------------------
def _positive_int(flag: str) -> Callable[[str], int]:
    def convert(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
        if value < 1:
            raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
        return value

    convert.__name__ = flag
    return convert


def _non_negative_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {value}")
    return value


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text}")
    return value


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> Any:  # one line, exit status 2
        raise UserInputError(f"{self.prog}: {message}")


# --- trees --------------------------------------------------------------------------------
def load_tree(arg: str) -> tuple[Tree, str]:
    """A tree from a file (text, BehaviorTree.CPP XML, or a run's best.json) or a literal."""
    looks_like_file = os.path.exists(arg) or (
        not arg.lstrip().startswith(("?", "->", "!", "<!>", "[", "(", "<"))
        and (arg.endswith((".txt", ".xml", ".json", ".tree", ".bt")) or os.sep in arg))
    if not looks_like_file:
        return parse(arg, "tree"), "tree"
    if not os.path.isfile(arg):
        raise UserInputError(f"{arg}: no such file")
    try:
        with open(arg, encoding="utf-8") as f:
            text = f.read(2_000_001)
    except (OSError, UnicodeDecodeError) as e:
        raise UserInputError(f"{arg}: cannot read: {e}") from None
    if len(text) > 2_000_000:
        raise UserInputError(f"{arg}: file too large for a tree (over 2 MB)")
    stripped = text.lstrip()
    if arg.endswith(".xml") or stripped.startswith("<?xml") or stripped.startswith("<root"):
        from bt_search.tree.btcpp_xml import from_btcpp_xml

        return from_btcpp_xml(text, arg), arg
    if arg.endswith(".json") or stripped.startswith("{"):
        try:
            data = json.loads(text)
        except ValueError as e:
            raise UserInputError(f"{arg}: not valid JSON: {e}") from None
        if not isinstance(data, dict) or not isinstance(data.get("tree"), str):
            raise UserInputError(f"{arg}: expected a JSON object with a 'tree' string "
                                 "(a run's best.json)")
        return parse(data["tree"], f"{arg}: tree"), arg
    return parse(text.strip(), arg), arg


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
    if fmt == "png":
        if not args.out:
            raise UserInputError("show --format png: give --out FILE.png")
        from bt_search.tree.picture import tree_png

        _write_output(args.out, tree_png(tree))
        return 0
    if fmt == "canonical":
        text = str(tree) + "\n"
    elif fmt == "text":
        from bt_search.tree.drawing import text_drawing

        text = text_drawing(tree)
    elif fmt == "py_trees":
        from bt_search.runtime.pytrees import py_trees_drawing

        text = py_trees_drawing(tree)
    elif fmt == "dot":
        from bt_search.tree.drawing import to_dot

        text = to_dot(tree)
    else:
        from bt_search.tree.btcpp_xml import to_btcpp_xml

        text = to_btcpp_xml(tree)
    if not text.endswith("\n"):
        text += "\n"
    if args.out:
        _write_output(args.out, text.encode("utf-8"))
    else:
        sys.stdout.write(text)
    return 0


def _write_output(path: str, data: bytes) -> None:
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UserInputError(f"--out {path}: folder {folder} does not exist")
    from bt_search.io.files import atomic_write_bytes

    atomic_write_bytes(path, data)


def cmd_evaluate(args: argparse.Namespace) -> int:
    from bt_search.evaluation.evaluator import held_out

    sc = load_scenario(args.scenario)
    tree, source = load_tree(args.tree)
    sc.check_tree(tree, source)
    episodes = args.episodes or sc.evaluation.episodes
    seed = sc.evaluation.seed if args.seed is None else args.seed
    with make_executor(args.executor, args.workers) as ex:
        out: dict[str, Any] = {"scenario": sc.name, "tree": str(tree)}
        res = held_out(sc.task_id, sc.task_params, str(tree), episodes, seed, args.runtime, ex)
        out.update({k: res[k] for k in ("mean", "sem", "episodes", "seed")})
        out["info"] = res["info"]
        manual = sc.task.manual_tree
        if manual is not None:
            ref = held_out(sc.task_id, sc.task_params, str(manual), episodes, seed,
                           args.runtime, ex)
            out["manual_mean"] = ref["mean"]
            out["manual_sem"] = ref["sem"]
            out["normalized"] = res["mean"] / ref["mean"] if ref["mean"] else None
        if args.rewards:
            out["rewards"] = res["rewards"]
    print(json.dumps(out, indent=2, sort_keys=True))
    return 0


def _scenario_for_learn(args: argparse.Namespace) -> tuple[Scenario, dict[str, Any]]:
    from bt_search.io.run_folder import read_run

    if args.resume:
        run = read_run(args.resume)
        sc = scenario_from_mapping(run["scenario"], run.get("source", "run.json"))
        return sc, run
    sc = load_scenario(args.scenario or DEFAULT_SCENARIO)
    if args.seed is not None:
        sc = sc.with_seed(args.seed)
    sc = sc.with_learning(sc.learning.replace(
        method=args.method, rounds=args.rounds, samples_per_round=args.samples_per_round,
        max_evaluations=args.max_evaluations, max_seconds=args.max_seconds,
        episodes_per_evaluation=args.episodes_per_evaluation, batch_size=args.batch_size,
        evaluation_timeout_s=args.timeout, fail_fast=True if args.fail_fast else None))
    run = {"version": 1, "scenario": dict(sc.raw), "source": sc.source, "runtime": args.runtime}
    return sc, run


def cmd_learn(args: argparse.Namespace) -> int:
    from bt_search.io.run_folder import RunFolder, check_new_folder
    from bt_search.search.learner import Learner

    if args.resume and args.scenario:
        raise UserInputError("learn: give either SCENARIO or --resume DIR, not both")
    sc, run = _scenario_for_learn(args)
    cfg = sc.learning
    out = args.resume or args.out or os.path.join(
        "runs", f"{sc.name}-{cfg.method}-seed{sc.seed}")
    if not args.resume:
        check_new_folder(out)
    folder = RunFolder(out, run)
    preload = []
    if args.resume:
        preload = folder.resume()
    else:
        folder.start()
    bar = _progress_bar(args, cfg.max_evaluations or cfg.rounds * cfg.samples_per_round)

    failures: list[dict[str, Any]] = []
    holder: list[Any] = []

    def on_evaluation(rec: dict[str, Any]) -> None:
        folder.on_evaluation(rec)
        if rec.get("failed"):
            failures.append(rec)
            if cfg.fail_fast and holder:
                holder[0].stop_requested = True
        if bar is not None:
            bar.update(1)
            bar.set_postfix_str(f"round {rec['round']} {rec['phase']} best "
                                f"{rec['best_reward']:.4g}", refresh=False)

    started = time.monotonic()
    with make_executor(args.executor, args.workers, args.address, cfg.evaluation_timeout_s) as ex:
        learner = Learner(sc, executor=ex, runtime=run.get("runtime", "fast"), preload=preload,
                          on_evaluation=on_evaluation, on_round=folder.on_round)
        holder.append(learner)
        stop_signal = _install_stop(learner)
        try:
            result = learner.run()
        finally:
            if bar is not None:
                bar.close()
            folder.close()
        best = _summarise(sc, learner, result, ex, run.get("runtime", "fast"))
        _write_run_outputs(folder, sc, best)
    folder.checkpoint({"round": result.rounds, "best_reward": result.best_reward},
                      done=result.stopped != "interrupted")
    if not args.quiet:
        summary = {k: best[k] for k in ("tree", "reward", "normalized_reward", "evaluations",
                                        "stopped")}
        summary.update(out=out, seconds=round(time.monotonic() - started, 3))
        print(json.dumps(summary, indent=2))
    if failures:
        sys.stderr.write(f"warning: {len(failures)} evaluations failed (scored "
                         f"{failures[0]['reward']}); first: {failures[0].get('error')}\n")
        if cfg.fail_fast:
            sys.stderr.write("error: stopped at the first failed evaluation (fail_fast)\n")
            return 1
    if stop_signal[0]:
        return 128 + stop_signal[0]
    return 0


def _progress_bar(args: argparse.Namespace, total: int) -> Any:
    if args.quiet or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="eval", dynamic_ncols=True, smoothing=0.05)


def _install_stop(learner: Any) -> list[int]:
    """SIGINT/SIGTERM stop the learner at the next evaluation boundary."""
    received = [0]

    def handler(signum: int, frame: FrameType | None) -> None:
        received[0] = signum
        learner.stop_requested = True

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, handler)
    return received


def _summarise(sc: Scenario, learner: Any, result: Any, executor: Any,
               runtime: str) -> dict[str, Any]:
    cfg = sc.learning
    best: dict[str, Any] = {
        "tree": result.best_tree, "reward": result.best_reward,
        "method": cfg.method, "seed": sc.seed, "scenario": sc.name,
        "evaluations": result.evaluations, "rounds": result.rounds,
        "stopped": result.stopped, "training_seeds": list(learner.seeds),
    }
    manual = sc.task.manual_tree
    pool = dict(learner.evaluator.cache)  # what the search evaluated
    manual_ref = learner.evaluator.evaluate(str(manual)) if manual is not None else None
    if cfg.validation_episodes and result.best_tree is not None:
        from bt_search.search.selection import select

        sel = select(pool, sc.task_id, sc.task_params, sc.seed, learner.seeds,
                     cfg.validation_episodes, cfg.validation_candidates, executor, runtime,
                     reference=None if manual is None else str(manual))
        if sel is not None:
            best.update(search_best_tree=result.best_tree,
                        search_best_reward=result.best_reward, tree=sel.tree,
                        reward=sel.training_reward, validation_reward=sel.validation_reward,
                        validation_episodes=cfg.validation_episodes,
                        validation_candidates=[list(c) for c in sel.candidates])
            if sel.reference_reward is not None:
                best["manual_validation_reward"] = sel.reference_reward
    ev = learner.evaluator.cache.get(best["tree"]) if best["tree"] else None
    best["reconstructed"] = ev.reconstructed if ev else None
    best["manual_reward"] = best["normalized_reward"] = None
    if manual_ref is not None:
        best["manual_reward"] = manual_ref.reward
        if best.get("manual_validation_reward"):
            best["normalized_reward"] = best["validation_reward"] / best[
                "manual_validation_reward"]
        elif manual_ref.reward:
            best["normalized_reward"] = best["reward"] / manual_ref.reward
    return best


def _write_run_outputs(folder: Any, sc: Scenario, best: dict[str, Any]) -> None:
    from bt_search.io.plots import convergence_png

    folder.write_best(best)
    records = folder.records()
    folder.write_file("convergence.png", convergence_png(
        records, f"{sc.name}: {sc.learning.method}, seed {sc.seed}", best.get("manual_reward")))
    if best["tree"]:
        tree = parse(best["tree"])
        try:
            from bt_search.tree.btcpp_xml import to_btcpp_xml

            folder.write_file("best.xml", to_btcpp_xml(tree).encode("utf-8"))
        except ImportError:  # pragma: no cover - btcpp export has no extra dependency
            pass
        from bt_search.tree.picture import tree_png

        folder.write_file("best-tree.png", tree_png(
            tree, title=f"{sc.name}: best tree ({sc.learning.method}), reward "
            f"{best['reward']:.4g} on the training worlds"))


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
    from bt_search.experiments.search_bench import format_table, run_trials, summarise

    sc = load_scenario(args.scenario)
    methods = check_methods(args.methods)
    trials = run_trials(sc, methods, range(args.seeds), args.max_evaluations,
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
    s.add_argument("--format", choices=["text", "canonical", "py_trees", "dot", "btcpp", "png"],
                   default="text")
    s.add_argument("--out", help="write to this file instead of printing")
    s.add_argument("--scenario", help="check the tree's names against this scenario")
    s.set_defaults(func=cmd_show)

    e = sub.add_parser("evaluate", help="mean return of a tree on held-out worlds")
    e.add_argument("scenario", metavar="SCENARIO")
    e.add_argument("tree", metavar="TREE")
    e.add_argument("--episodes", type=_positive_int("--episodes"))
    e.add_argument("--seed", type=_non_negative_int, help="first held-out world seed")
    e.add_argument("--runtime", choices=RUNTIMES, default="py_trees")
    e.add_argument("--executor", choices=EXECUTORS, default="process")
    e.add_argument("--workers", type=_positive_int("--workers"))
    e.add_argument("--rewards", action="store_true", help="also list every episode's return")
    e.set_defaults(func=cmd_evaluate)

    ln = sub.add_parser("learn", help="learn a tree for a scenario")
    ln.add_argument("scenario", nargs="?", metavar="SCENARIO",
                    help=f"scenario file (default {DEFAULT_SCENARIO})")
    ln.add_argument("--method", choices=METHODS)
    ln.add_argument("--seed", type=_non_negative_int)
    ln.add_argument("--rounds", type=_positive_int("--rounds"))
    ln.add_argument("--samples-per-round", type=_positive_int("--samples-per-round"))
    ln.add_argument("--max-evaluations", type=_positive_int("--max-evaluations"))
    ln.add_argument("--max-seconds", type=_positive_float)
    ln.add_argument("--episodes-per-evaluation", type=_positive_int("--episodes-per-evaluation"))
    ln.add_argument("--batch-size", type=_positive_int("--batch-size"),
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
    ln.add_argument("--workers", type=_positive_int("--workers"))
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
    r.add_argument("--fps", type=_positive_int("--fps"), default=10, help="GIF frame rate")
    r.set_defaults(func=cmd_render)

    x = sub.add_parser("experiment", help="compare methods over trials (the paper's Fig. 4/5)")
    x.add_argument("scenario", metavar="SCENARIO")
    x.add_argument("--methods", default=",".join(PAPER_METHODS), help="comma-separated methods")
    x.add_argument("--trials", type=_positive_int("--trials"), default=3)
    x.add_argument("--max-evaluations", type=_positive_int("--max-evaluations"))
    x.add_argument("--heldout-episodes", type=_positive_int("--heldout-episodes"))
    x.add_argument("--out", required=True, help="experiment folder (resumable)")
    x.add_argument("--workers", type=_positive_int("--workers"))
    x.add_argument("--plot-only", action="store_true",
                   help="re-plot and re-tabulate from the folder without running anything")
    x.set_defaults(func=cmd_experiment)

    b = sub.add_parser("bench", help="measure speed figures (ratios measured in one run)")
    b.add_argument("scenario", nargs="?", metavar="SCENARIO", default=DEFAULT_SCENARIO)
    b.add_argument("--json", action="store_true", help="print the figures as JSON")
    b.add_argument("--quick", action="store_true", help="fewer repetitions")
    b.add_argument("--workers", type=_positive_int("--workers"))
    b.add_argument("--search", action="store_true",
                   help="search quality instead of speed: how often and how fast each method "
                   "reaches --target")
    b.add_argument("--methods", default=",".join(PAPER_METHODS),
                   help="with --search: comma-separated methods")
    b.add_argument("--seeds", type=_positive_int("--seeds"), default=10,
                   help="with --search: trials per method (seeds 0..N-1)")
    b.add_argument("--max-evaluations", type=_positive_int("--max-evaluations"),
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
