"""``bench --baseline-python PATH``: the same episodes timed in an older installation, side by
side with ours, in one run.

PATH is the Python interpreter of another venv where an older bt-search (and its
simulators) is installed; docs/speed.md shows how to make one from a pinned commit. Two
worker processes run the same worker code (:data:`WORKER`): one with this interpreter
(ours), one with PATH (the baseline, started isolated, ``python -I``, so that
neither ``PYTHONPATH`` nor the current folder brings this checkout into it). Each loads the
same scenario file and runs the task's manual tree on the same seeds with the fast runtime,
through API that every version has (``load_scenario(path).task``, ``task.manual_tree``,
``task.episode(tree, seed, "fast")``), warming its layout caches on them first. When the
file has keys the older version does not know, ``--baseline-scenario FILE`` gives the
baseline another file (its own copy of the scenario, say), the seeds staying the same. A worker
gets its scenario and seeds as JSON in argv, a line ``run`` on stdin per batch, and answers
in JSON lines on stdout (nothing it is sent is evaluated or unpickled, nothing it answers
either). The bench alternates a batch of ours and a batch of the baseline's
(:func:`~bt_search.experiments.measure.alternate`), so that a background load hits both:

- ``episode_throughput_vs_baseline``: the baseline's time per episode over ours, per round,
  median (above 1: ours is faster), with ``_min``/``_max``;
- ``episode_ms_ours``, ``episode_ms_baseline``: milliseconds per episode, median and range;
- ``baseline``: the baseline's interpreter, scenario file and versions; ``baseline_same_tree`` and
  ``baseline_same_rewards``: whether both ran the same manual tree and earned the same
  rewards on every seed (False when the simulator's results changed between the versions).
"""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys
import tempfile
from typing import IO, Any

from bt_search.errors import BtSearchError, UserInputError
from bt_search.experiments.measure import alternate, ratios, spread

__all__ = ["WORKER", "baseline_figures", "probe"]

log = logging.getLogger(__name__)

WORKER = r"""
import json, platform, sys, time
from importlib import metadata
out, sys.stdout = sys.stdout, sys.stderr  # only the answers go to stdout
import bt_search
from bt_search.scenario.loader import load_scenario


def version(name):
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def say(answer):
    out.write(json.dumps(answer) + "\n")
    out.flush()


request = json.loads(sys.argv[1])
hello = {"python_version": platform.python_version(), "bt_search": version("bt-search"),
         "pymunk": version("pymunk"), "numpy": version("numpy"), "module": bt_search.__file__}
if request.get("probe"):
    say(hello)
    sys.exit(0)
task = load_scenario(request["scenario"]).task
tree = task.manual_tree
seeds = [int(s) for s in request["seeds"]]
for s in seeds:
    task.episode(tree, s, "fast")
say(dict(hello, tree=str(tree)))
for line in sys.stdin:
    if line.strip() != "run":
        break
    t0 = time.perf_counter()
    rewards = [float(task.episode(tree, s, "fast").reward) for s in seeds]
    say({"seconds": time.perf_counter() - t0, "rewards": rewards})
"""
"""The worker's code (``python -c WORKER REQUEST``); it imports only what every version has."""

_EXPECTED = "expected the python of a venv where an older bt-search is installed"


def _command(python: str, isolated: bool, request: dict[str, Any]) -> list[str]:
    return [python, *(["-I"] if isolated else []), "-c", WORKER, json.dumps(request)]


def probe(python: str) -> dict[str, Any]:
    """Check that ``python`` runs and imports bt-search; its versions. A one-line
    :class:`UserInputError` naming ``--baseline-python`` otherwise."""
    flag = f"--baseline-python {python}"
    if not (os.path.isfile(python) and os.access(python, os.X_OK)):
        raise UserInputError(f"{flag}: no such executable file; {_EXPECTED}")
    with tempfile.TemporaryDirectory() as folder:
        try:
            res = subprocess.run(_command(python, True, {"probe": True}), capture_output=True,
                                 text=True, timeout=120, cwd=folder, check=False)
        except (OSError, subprocess.TimeoutExpired) as e:
            raise UserInputError(f"{flag}: cannot run it ({e}); {_EXPECTED}") from None
    try:
        hello: dict[str, Any] = json.loads(res.stdout.splitlines()[0])
    except (IndexError, ValueError):
        raise UserInputError(f"{flag}: it does not run bt-search ({_last_line(res.stderr)}); "
                             f"{_EXPECTED}") from None
    return hello


def _last_line(text: str) -> str:
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    return lines[-1][:200] if lines else "no output"


class _Worker:
    """One worker process, started at once; :meth:`batch` runs the seeds once more."""

    def __init__(self, command: list[str], folder: str, label: str):
        self.label = label
        self.errors: IO[str] = tempfile.TemporaryFile("w+", encoding="utf-8")
        self.proc = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=self.errors, text=True, cwd=folder)
        self.rewards: list[float] = []
        self.hello = self._answer()

    def _answer(self) -> dict[str, Any]:
        assert self.proc.stdout is not None
        line = self.proc.stdout.readline()
        if not line:
            self.proc.wait(timeout=60)
            self.errors.seek(0)
            raise BtSearchError(f"{self.label}: the worker stopped: "
                                f"{_last_line(self.errors.read())}")
        answer: dict[str, Any] = json.loads(line)
        return answer

    def batch(self) -> float:
        assert self.proc.stdin is not None
        self.proc.stdin.write("run\n")
        self.proc.stdin.flush()
        answer = self._answer()
        self.rewards = [float(r) for r in answer["rewards"]]
        return float(answer["seconds"])

    def close(self) -> None:
        if self.proc.stdin is not None:
            self.proc.stdin.close()
        try:
            self.proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self.errors.close()


def baseline_figures(scenario_path: str, python: str, seeds: list[int], rounds: int,
                     baseline_scenario: str | None = None) -> dict[str, Any]:
    """Alternate ``rounds`` batches of the scenario's manual-tree episodes on ``seeds`` in our
    interpreter and in ``python`` (the baseline); the figures above. ``baseline_scenario``:
    the file the baseline loads instead (an older version may not know a newer file's keys;
    its own copy of the scenario then stands in)."""
    ours_file = os.path.abspath(scenario_path)
    base_file = os.path.abspath(baseline_scenario or scenario_path)
    workers: list[_Worker] = []
    with tempfile.TemporaryDirectory() as folder:
        try:
            workers.append(_Worker(_command(sys.executable, False, {
                "scenario": ours_file, "seeds": seeds}), folder, "bench (ours)"))
            try:
                workers.append(_Worker(_command(python, True, {
                    "scenario": base_file, "seeds": seeds}), folder,
                    f"--baseline-python {python}"))
            except BtSearchError as e:  # the scenario does not load there
                hint = "" if baseline_scenario else (
                    "; an older version's own scenario file can be given with "
                    "--baseline-scenario")
                raise UserInputError(f"{e}{hint}") from None
            ours, base = workers
            times = alternate({"ours": ours.batch, "baseline": base.batch}, rounds)
        finally:
            for w in workers:
                w.close()
    if base.hello["module"] == ours.hello["module"]:
        log.warning("--baseline-python %s imports the same bt_search as this run (%s)",
                    python, ours.hello["module"])
    n = len(seeds)
    return {"baseline": {"python": python, "scenario": base_file,
                         **{k: v for k, v in base.hello.items() if k != "tree"}},
            "baseline_same_tree": base.hello["tree"] == ours.hello["tree"],
            "baseline_same_rewards": base.rewards == ours.rewards,
            **spread("episode_ms_ours", times["ours"], 2, 1000 / n),
            **spread("episode_ms_baseline", times["baseline"], 2, 1000 / n),
            **spread("episode_throughput_vs_baseline", ratios(times["baseline"], times["ours"]),
                     3)}
