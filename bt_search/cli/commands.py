"""The ``bt-search`` subcommands: each turns parsed arguments into calls of the Python API
and printed output, and returns the exit status."""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import os
import sys
import time
from typing import Any

from bt_search import api
from bt_search.errors import RunFolderError, UserInputError
from bt_search.evaluation.executors import default_workers
from bt_search.grammar.core import make_grammar
from bt_search.io.files import atomic_write_bytes
from bt_search.io.progress import ProgressBar
from bt_search.io.run_folder import RUN
from bt_search.io.run_text import summary_lines
from bt_search.io.scenario_files import scenario_path, shipped_scenarios
from bt_search.io.tree_files import format_tree, learned_on, load_tree
from bt_search.io.trial_watch import TrialsView
from bt_search.scenario.loader import with_learning_settings
from bt_search.search.methods import PAPER_METHODS
from bt_search.search.stopping import StopSwitch

DEFAULT_SCENARIO = "marine"
"""The scenario ``learn`` and ``bench`` use when none is given (a shipped one, by name)."""


# --- commands -----------------------------------------------------------------------------
def cmd_validate(args: argparse.Namespace) -> int:
    for path in args.scenarios or sorted(shipped_scenarios().values()):
        sc = api.as_scenario(path)
        groups = ", ".join(f"{g.name}({len(g.actions)}a/{len(g.conditions)}c)" for g in sc.groups)
        print(f"ok: {sc.source}: {sc.name!r}, task {sc.task_id}, groups {groups}, default "
              f"{sc.default_action}, method {sc.learning.method}")
        if sc.grammar is not None:
            built = make_grammar("structured", sc.groups, sc.default_action,
                                 declared=sc.grammar)
            print(sc.grammar.summary(len(built.productions)))
    return 0


def cmd_schema(args: argparse.Namespace) -> int:
    """Print the JSON Schema of scenario files (all tasks, or ``--task``'s)."""
    from bt_search.errors import UnknownTaskError
    from bt_search.scenario.schema import scenario_schema

    try:
        schema = scenario_schema(args.task)
    except UnknownTaskError as e:
        raise UserInputError(f"schema --task: {e}") from None
    print(json.dumps(schema, indent=2))
    return 0


def cmd_show(args: argparse.Namespace) -> int:
    tree, _ = load_tree(args.tree)
    if args.scenario:
        api.as_scenario(args.scenario).check_tree(tree, args.tree)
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


def _check_folder(path: str, flag: str) -> None:
    """The folder of an output file must exist (checked before any work)."""
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UserInputError(f"{flag} {path}: folder {folder} does not exist")


def _write_output(path: str, data: bytes, flag: str = "--out") -> None:
    """Write an output file atomically; its folder must exist."""
    _check_folder(path, flag)
    atomic_write_bytes(path, data)


def cmd_evaluate(args: argparse.Namespace) -> int:
    result = api.evaluate(args.scenario, args.tree, episodes=args.episodes, seed=args.seed,
                          runtime=args.runtime, executor=args.executor, workers=args.workers,
                          against=args.against)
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
    from bt_search.experiments.transfer import format_matrix, format_table, matrix_record

    loaded = [api.as_scenario(s) for s in args.scenarios]
    trees = [load_tree(t) for t in args.trees]
    for tree, source in trees:  # every tree checked against every scenario before any runs
        for sc in loaded:
            sc.check_tree(tree, source, run=True)
    every = api.transfer_many([tree for tree, _ in trees], list(loaded),
                              episodes=args.episodes, seed=args.seed, runtime=args.runtime,
                              executor=args.executor, workers=args.workers)
    if len(every) == 1:
        print(json.dumps([r.to_dict() for r in every[0]], indent=2, sort_keys=True)
              if args.json else format_table(every[0]))
        return 0
    labels = [learned_on(t) or f"TREE {k + 1}" for k, t in enumerate(args.trees)]
    record = matrix_record(args.trees, labels, every)
    print(json.dumps(record, indent=2, sort_keys=True) if args.json
          else format_matrix(record["matrix"]))
    return 0


def cmd_ablate(args: argparse.Namespace) -> int:
    from bt_search.experiments.ablation import format_table
    from bt_search.io.plots import ablation_png

    if args.plot and not args.plot.lower().endswith(".png"):
        raise UserInputError(f"ablate --plot {args.plot}: expected a .png file name")
    if args.plot:
        _check_folder(args.plot, "--plot")
    a = api.ablation(args.scenario, args.tree, episodes=args.episodes, seed=args.seed,
                     runtime=args.runtime, executor=args.executor, workers=args.workers)
    if args.plot:
        title = f"{a.scenario}: tree {a.mean:.2f} ± {a.sem:.2f}"
        if a.manual_mean is not None:
            title += f", manual design {a.manual_mean:.2f} ± {a.manual_sem:.2f}"
        title += f" ({a.episodes} worlds from {a.seed})"
        _write_output(args.plot, ablation_png(a.to_dict()["rows"], title), "--plot")
    if args.json:
        print(json.dumps(a.to_dict(), indent=2, sort_keys=True))
    else:
        print(format_table(a))
    return 0


def _learning_flags(args: argparse.Namespace) -> dict[str, Any]:
    """The ``learning`` keys given on the command line."""
    flags = {"method": args.method, "rounds": args.rounds,
             "samples_per_round": args.samples_per_round,
             "max_evaluations": args.max_evaluations, "max_seconds": args.max_seconds,
             "episodes_per_evaluation": args.episodes_per_evaluation,
             "rotate_worlds": args.rotate_worlds,
             "batch_size": args.batch_size, "evaluation_timeout_s": args.timeout,
             "validation_episodes": args.validation_episodes,
             "fail_fast": True if args.fail_fast else None}
    return {k: v for k, v in flags.items() if v is not None}


def _in_flags(e: RunFolderError, flag: str) -> str:
    """The API's run-folder error in the command line's words: its flag, and how to go on."""
    where = f"{flag} {e.path}: {e.problem}"
    if flag == "--out" and os.path.exists(os.path.join(e.path, RUN)):
        where += f" (continue it: bt-search learn --resume {e.path})"
    return where


def cmd_learn(args: argparse.Namespace) -> int:
    if args.resume and args.scenario:
        raise UserInputError("learn: give either SCENARIO or --resume DIR, not both")
    if args.resume and (args.seed is not None or args.out or args.settings):
        flag = ("--seed" if args.seed is not None else "--out" if args.out else "--set")
        raise UserInputError(f"learn --resume: {flag} cannot change when resuming (the run "
                             f"in {args.resume} keeps its own); start a new run instead")
    bar = ProgressBar(enabled=not args.quiet and sys.stderr.isatty())
    stop = StopSwitch(notify=None if args.quiet else bar.notify)
    common = {"executor": args.executor, "workers": args.workers, "address": args.address,
              "progress": bar, "stop": stop, "catch_signals": True}
    started = time.monotonic()
    try:
        if args.resume:
            out = args.resume
            result = api.resume(out, **common, **_learning_flags(args))
        else:
            sc = with_learning_settings(api.as_scenario(args.scenario or DEFAULT_SCENARIO),
                                        args.settings)
            sc = api.configure(sc, seed=args.seed, **_learning_flags(args))
            out = args.out or os.path.join(
                "runs", f"{sc.name}-{sc.learning.method}-seed{sc.seed}")
            result = api.learn(sc, out=out, runtime=args.runtime, **common)
    except RunFolderError as e:
        raise UserInputError(_in_flags(e, "--resume" if args.resume else "--out")) from None
    finally:
        bar.close()
    seconds = time.monotonic() - started
    if not args.quiet:
        if args.json or not sys.stdout.isatty():
            best = result.to_dict()
            summary = {k: best[k] for k in ("tree", "reward", "normalized_reward",
                                            "evaluations", "stopped")}
            summary.update(out=out, seconds=round(seconds, 3))
            print(json.dumps(summary, indent=2))
        else:
            print("\n".join(summary_lines(result, seconds)))
    if stop.failures:
        first = stop.failures[0]
        sys.stderr.write(f"warning: {len(stop.failures)} evaluations failed (scored "
                         f"{first['reward']}); first: {first.get('error')}\n")
        if stop.fail_fast:
            sys.stderr.write("error: stopped at the first failed evaluation (fail_fast)\n")
            return 1
    if stop.signal:
        if not args.quiet:
            sys.stderr.write(f"stopped by signal {stop.signal}: the best tree so far is in "
                             f"{out}; continue with: bt-search learn --resume {out}\n")
        return 128 + stop.signal
    return 0


SEARCH_ONLY = {"methods": "--methods", "seeds": "--seeds", "max_evaluations":
               "--max-evaluations", "target": "--target", "heldout_episodes":
               "--heldout-episodes", "full_budget": "--full-budget", "settings": "--set",
               "out": "--out", "also_target": "--also-target"}
"""``bench`` flags that only ``--search`` reads (refused without it, never ignored)."""
SEARCH_DEFAULTS = {"methods": ",".join(PAPER_METHODS), "seeds": 10,
                   "max_evaluations": 50_000, "target": "1.0"}


SPEED_ONLY = {"quick": "--quick", "compare_scenario": "--compare-scenario",
              "baseline_python": "--baseline-python", "baseline_scenario": "--baseline-scenario"}
"""``bench`` flags of the speed figures, which ``--search`` does not read."""


def cmd_bench(args: argparse.Namespace) -> int:
    if args.search:
        given = [flag for key, flag in SPEED_ONLY.items() if getattr(args, key) not in
                 (None, False)]
        if given:
            raise UserInputError(f"bench --search: {given[0]} is a flag of the speed "
                                 "figures (bench without --search); leave it out")
        for key, value in SEARCH_DEFAULTS.items():
            if getattr(args, key) is None:
                setattr(args, key, value)
        return _search_bench(args)
    given = [flag for key, flag in SEARCH_ONLY.items() if getattr(args, key) not in
             (None, False, [])]
    if given:
        raise UserInputError(f"bench: {given[0]} is a flag of bench --search (the search "
                             "benchmark); add --search, or leave it out for the speed "
                             "figures")
    from bt_search.experiments.bench import run_bench, target_lines

    args.scenario = scenario_path(args.scenario)
    if args.compare_scenario is not None:
        try:
            args.compare_scenario = scenario_path(args.compare_scenario)
        except UserInputError as e:
            raise UserInputError(f"--compare-scenario: {e}") from None
    figures = run_bench(args)
    if args.json:
        print(json.dumps(figures, indent=2, sort_keys=True))
    else:
        for key, value in figures.items():
            if isinstance(value, dict):  # machine, baseline
                value = ", ".join(f"{k} {v}" for k, v in value.items())
            print(f"{key}: {value}")
        print("targets (docs/results/speed/README.md):")
        for line in target_lines(figures):
            print(f"  {line}")
    return 0


def cmd_render(args: argparse.Namespace) -> int:
    from bt_search.tasks.renderers import FORMATS, renderer

    sc = api.as_scenario(args.scenario)
    tree, source = load_tree(args.tree)
    sc.check_tree(tree, source, run=True)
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


def cmd_sheet(args: argparse.Namespace) -> int:
    """The engineer's sheet of a scenario's task: printed (Markdown, or ``--json``), and
    drawn with ``--out FILE.png``."""
    from bt_search.io.sheet_figure import sheet_lines, sheet_png

    if args.out is not None:
        if not args.out.lower().endswith(".png"):
            raise UserInputError(f"--out {args.out}: expected a .png file name")
        _check_folder(args.out, "--out")
    found = api.sheet(args.scenario, seed=args.seed)
    if args.out is not None:
        _write_output(args.out, sheet_png(found, f"{found['scenario']}: the engineer's sheet"))
    if args.json:
        print(json.dumps(found, indent=2, sort_keys=True))
    else:
        print("\n".join(sheet_lines(found)))
    return 0


def cmd_experiment(args: argparse.Namespace) -> int:
    from bt_search.experiments.experiment import run_experiment

    view = TrialsView(terminal=sys.stderr.isatty())
    try:
        summary = run_experiment(args.scenario, args.methods, args.trials, args.out,
                                 max_evaluations=args.max_evaluations, workers=args.workers,
                                 plot_only=args.plot_only,
                                 heldout_episodes=args.heldout_episodes,
                                 progress=None if args.plot_only else view, catch_signals=True,
                                 variants=args.variants, settings=args.settings,
                                 claims=args.claims)
    finally:
        view.close()
    print(json.dumps(summary, indent=2, sort_keys=True, default=str))
    if summary.get("interrupted"):
        missing = len(summary.get("missing", []))
        sys.stderr.write(f"stopped by signal {summary['interrupted']}: {summary['ran']} trials "
                         f"finished now, {missing} not; run the same command again to go on "
                         "(finished trials are kept, unfinished ones resume from their logs)\n")
        return 128 + int(summary["interrupted"])
    return 0


def _search_bench(args: argparse.Namespace) -> int:
    """``bench --search``: each method on seeds 0..N-1 of the scenario, to a target reward."""
    from bt_search.experiments.experiment import check_methods
    from bt_search.experiments.round_stats import rounds_section
    from bt_search.experiments.search_bench import (
        check_target,
        format_table,
        manual_heldout,
        open_folder,
        parse_target,
        run_to_target_trials,
        summarise,
        with_settings,
    )

    sc = with_settings(api.as_scenario(args.scenario), args.settings)
    methods = check_methods(args.methods)
    target = parse_target(args.target)
    episodes = (sc.evaluation.episodes if args.heldout_episodes is None
                else args.heldout_episodes)
    manual = manual_heldout(sc, episodes) if episodes > 0 else None
    check_target(target, manual, episodes)
    if args.out:
        open_folder(args.out, sc, args.max_evaluations, target, not args.full_budget,
                    episodes, manual)
    # progress: one line per finished trial (logged by the workers, which inherit this)
    logging.getLogger("bt_search.experiments.search_bench").setLevel(logging.INFO)
    sys.stderr.write(f"bench --search: {len(methods)} methods x {args.seeds} seeds, up to "
                     f"{args.max_evaluations} distinct evaluations each; a line per trial\n")
    trials = run_to_target_trials(sc, methods, range(args.seeds), args.max_evaluations,
                                  args.workers or default_workers(), target,
                                  not args.full_budget, episodes, manual, args.out)
    rows = summarise(trials, methods, args.also_target)
    if args.json:
        print(json.dumps({"scenario": sc.name, "target": target,
                          "max_evaluations": args.max_evaluations, "settings": args.settings,
                          "full_budget": args.full_budget, "heldout_episodes": episodes,
                          "heldout_seed": sc.evaluation.seed, "manual_heldout": manual,
                          "rows": rows,
                          "trials": [dataclasses.asdict(t) for t in trials]},
                         indent=2, sort_keys=True))
    else:
        shown = target if isinstance(target, str) else f"{target:g}"
        print(f"{sc.name}: fraction of {args.seeds} seeds reaching {shown} within "
              f"{args.max_evaluations} distinct evaluations"
              + ("" if manual is None else
                 f"; manual design {manual:.4g} on {episodes} held-out worlds")
              + "".join(f", --set {a}" for a in args.settings))
        print(format_table(rows))
        if section := rounds_section(rows):
            print(section)
    return 0
