"""Ctrl-C on a terminal (issue 21 item 5, issue 15 item 11), typed as a user types it: the
terminal sends SIGINT to the command and its worker processes.

learn: the first Ctrl-C stops the search and says so, the final choice on validation
worlds is announced with its time and runs; a second Ctrl-C skips it, keeping the search's
best, marked as such. experiment: Ctrl-C stops it within seconds with the finished trials
kept, the same command then finishes the rest; a second Ctrl-C ends it at once.
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
import time

from pty_terminal import Terminal

ROOT = pathlib.Path(__file__).resolve().parents[2]
SMALL_MARINE = """\
name: marine-small
task: marine
seed: 3
task_params: {{duration_s: 240}}
learning: {{rounds: 50, samples_per_round: 40, episodes_per_evaluation: 2,
           validation_episodes: {validation}, validation_candidates: 10}}
"""


def env() -> dict[str, str]:
    return dict(os.environ, PYTHONPATH=str(ROOT))


def bt_search(*args: str) -> list[str]:
    return [sys.executable, "-m", "bt_search", *args]


def start_learn(tmp: pathlib.Path, validation: int) -> tuple[Terminal, pathlib.Path]:
    scenario = tmp / "small.yaml"
    scenario.write_text(SMALL_MARINE.format(validation=validation))
    out = tmp / "run"
    term = Terminal(bt_search("learn", str(scenario), "--out", str(out), "--executor",
                              "process", "--workers", "2"), tmp, env())
    term.wait_for(r"\d+ evaluations, round \d+/50")  # the progress bar
    return term, out


def test_one_ctrl_c_stops_the_search_and_the_final_choice_runs(tmp_path: pathlib.Path) -> None:
    term, out = start_learn(tmp_path, validation=30)
    term.type(b"\x03")
    term.wait_for("stopping: the evaluations in flight finish", timeout=30)
    term.wait_for(r"final choice: the top \d+ trees and the manual design on 30 validation "
                  r"worlds, about \d+ s \(Ctrl-C skips it\)", timeout=60)
    assert term.finish() == 130
    best = json.loads((out / "best.json").read_text())
    assert best["stopped"] == "interrupted" and best["validation_episodes"] == 30
    assert "final_choice" not in best
    text = term.text()
    assert "stopped early: this is the best tree so far" in text
    assert f"continue with: bt-search learn --resume {out}" in text


def test_a_second_ctrl_c_skips_the_final_choice(tmp_path: pathlib.Path) -> None:
    term, out = start_learn(tmp_path, validation=2000)  # a final choice of minutes
    term.type(b"\x03")
    term.wait_for("final choice: the top", timeout=60)
    started = time.monotonic()
    term.type(b"\x03")
    term.wait_for("skipping the final choice: the answer is the search's best", timeout=30)
    assert term.finish(timeout=60) == 130
    assert time.monotonic() - started < 30
    best = json.loads((out / "best.json").read_text())
    assert best["final_choice"] == "skipped" and "validation_reward" not in best
    records = [json.loads(line) for line in (out / "progress.jsonl").read_text().splitlines()]
    assert best["reward"] == max(r["reward"] for r in records)  # the search's best
    assert "the final choice on validation worlds was skipped" in term.text()


def _experiment(out: pathlib.Path) -> list[str]:
    return bt_search("experiment", "multiplication", "--methods", "mcdags,random", "--trials",
                     "3", "--max-evaluations", "2500", "--workers", "2", "--out", str(out))


def test_ctrl_c_stops_an_experiment_within_seconds_and_the_same_command_goes_on(
        tmp_path: pathlib.Path) -> None:
    out = tmp_path / "exp"
    term = Terminal(_experiment(out), tmp_path, env())
    term.wait_for(r"trials [1-5]/6, ETA [\d:]+; best: mcdags [\d.]+ random [\d.]+",
                  timeout=180)
    term.type(b"\x03")
    typed = time.monotonic()
    code = term.finish(timeout=60)
    assert code == 130 and time.monotonic() - typed < 10, term.text()[-2000:]
    assert "run the same command again to go on" in term.text()
    finished = sorted(p.parent.name + "/" + p.name for p in out.glob("*/trial-*")
                      if (p / "best.json").exists())
    assert 1 <= len(finished) < 6
    res = subprocess.run(_experiment(out), capture_output=True, text=True, env=env(),
                         timeout=600)
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    assert summary["skipped"] == len(finished) and summary["ran"] == 6 - len(finished)
    assert summary["missing"] == [] and summary["interrupted"] == 0
    assert res.stderr.count("trial done (") == 6 - len(finished)  # progress off a terminal


def test_a_second_ctrl_c_ends_an_experiment_at_once(tmp_path: pathlib.Path) -> None:
    out = tmp_path / "exp"
    term = Terminal(_experiment(out), tmp_path, env())
    term.wait_for(r"trials [0-5]/6", timeout=180)  # any redraw before the last trial ends
    term.type(b"\x03\x03")
    assert term.finish(timeout=30) in (130, -2)
    res = subprocess.run(_experiment(out), capture_output=True, text=True, env=env(),
                         timeout=600)
    assert res.returncode == 0 and json.loads(res.stdout)["missing"] == [], res.stderr
