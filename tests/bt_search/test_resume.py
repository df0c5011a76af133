"""Reliability: a learn run killed with SIGKILL at random moments and resumed each time ends
with the identical best.json and progress.jsonl; SIGINT/SIGTERM stop cleanly."""

from __future__ import annotations

import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
MULT = str(ROOT / "scenarios" / "multiplication.yaml")
ARGS = ["--max-evaluations", "2500", "--executor", "serial", "--quiet", "--seed", "3"]


def cmd(*args: str) -> list[str]:
    return [sys.executable, "-m", "bt_search", *args]


def env() -> dict[str, str]:
    return dict(os.environ, PYTHONPATH=str(ROOT))


def finished(out: pathlib.Path) -> bool:
    return (out / "best.json").exists()


def log_lines(out: pathlib.Path) -> int:
    try:
        return (out / "progress.jsonl").read_bytes().count(b"\n")
    except FileNotFoundError:
        return 0


def test_sigkill_at_random_moments_then_resume_gives_identical_results(tmp_path: pathlib.Path) -> None:
    ref = tmp_path / "ref"
    subprocess.run(cmd("learn", MULT, "--out", str(ref), *ARGS), check=True, env=env(),
                   timeout=300)
    out = tmp_path / "killed"
    rng = np.random.default_rng(7)
    # kill once the log has reached each of these lengths (a moment in the run, not a time,
    # so that a fast or a loaded machine kills as often), plus a random delay after it
    targets = sorted(int(t) for t in rng.choice(np.arange(50, 2400), size=6, replace=False))
    kills = 0
    first = True
    while not finished(out):
        if first or not (out / "run.json").exists():
            argv = cmd("learn", MULT, "--out", str(out), *ARGS)
            first = False
        else:
            argv = cmd("learn", "--resume", str(out), "--executor", "serial", "--quiet")
        proc = subprocess.Popen(argv, env=env(), stderr=subprocess.PIPE, text=True)
        if kills < len(targets):
            deadline = time.monotonic() + 300
            while (proc.poll() is None and log_lines(out) < targets[kills]
                   and time.monotonic() < deadline):
                time.sleep(0.005)
            time.sleep(float(rng.uniform(0.0, 0.05)))
            if proc.poll() is None:
                proc.send_signal(signal.SIGKILL)
                kills += 1
        _, err = proc.communicate(timeout=300)
        assert proc.returncode in (0, -signal.SIGKILL), err
    assert kills == len(targets)
    assert (out / "progress.jsonl").read_bytes() == (ref / "progress.jsonl").read_bytes()
    assert json.loads((out / "best.json").read_text()) == json.loads((ref / "best.json").read_text())


def test_torn_last_line_is_tolerated_on_resume(tmp_path: pathlib.Path) -> None:
    out = tmp_path / "run"
    args = ["--max-evaluations", "400", "--executor", "serial", "--quiet"]
    subprocess.run(cmd("learn", MULT, "--out", str(out), *args), check=True, env=env(), timeout=300)
    log = out / "progress.jsonl"
    full = log.read_bytes()
    lines = full.splitlines(keepends=True)
    log.write_bytes(b"".join(lines[:150]) + lines[150][:17])  # torn mid-line
    (out / "best.json").unlink()
    subprocess.run(cmd("learn", "--resume", str(out), "--executor", "serial", "--quiet"),
                   check=True, env=env(), timeout=300)
    assert log.read_bytes() == full


def test_sigint_and_sigterm_stop_cleanly_with_best_written(tmp_path: pathlib.Path) -> None:
    for sig, code in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
        out = tmp_path / f"run-{int(sig)}"
        proc = subprocess.Popen(cmd("learn", MULT, "--out", str(out), "--executor", "serial",
                                    "--quiet", "--max-evaluations", "5000"), env=env(),
                                stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 60
        while not (out / "progress.jsonl").exists() or (out / "progress.jsonl").stat().st_size < 2000:
            assert time.monotonic() < deadline
            time.sleep(0.1)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
        assert proc.returncode == code, err
        best = json.loads((out / "best.json").read_text())
        assert best["stopped"] == "interrupted" and best["tree"]
        checkpoint = json.loads((out / "checkpoint.json").read_text())
        assert checkpoint["evaluations"] == best["evaluations"]
        # the stopped run can be resumed and carried on
        res = subprocess.run(cmd("learn", "--resume", str(out), "--executor", "serial",
                                 "--quiet", ), env=env(), timeout=300, capture_output=True,
                             text=True, check=False)
        assert res.returncode == 0, res.stderr
        assert json.loads((out / "best.json").read_text())["evaluations"] == 5000


def child_pids(parent: int) -> list[int]:
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == parent:
                out.append(int(entry))
    return out


def test_interrupt_leaves_no_worker_processes(tmp_path: pathlib.Path) -> None:
    out = tmp_path / "run"
    proc = subprocess.Popen(cmd("learn", MULT, "--out", str(out), "--executor", "process",
                                "--workers", "2", "--batch-size", "4", "--quiet",
                                "--max-evaluations", "100000"), env=env(),
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    children: list[int] = []
    while len(children) < 2 or not (out / "progress.jsonl").exists():
        assert time.monotonic() < deadline
        time.sleep(0.2)
        children = child_pids(proc.pid)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    for pid in children:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            continue
        # a zombie already reaped by init is gone; anything else is a leak
        with open(f"/proc/{pid}/stat") as f:
            assert f.read().rsplit(")", 1)[1].split()[0] == "Z", f"worker {pid} still running"
    assert json.loads((out / "best.json").read_text())["stopped"] == "interrupted"


# --- resuming with a new budget (issue 15 item 7) -------------------------------------------
def _files(out: pathlib.Path) -> tuple[bytes, dict[str, object]]:
    return (out / "progress.jsonl").read_bytes(), json.loads((out / "best.json").read_text())


def test_a_run_extended_on_resume_equals_one_started_with_the_larger_budget(
        tmp_path: pathlib.Path) -> None:
    from bt_search.api import learn, resume

    small = learn(MULT, out=tmp_path / "ext", max_evaluations=300, samples_per_round=80)
    assert small.evaluations == 300 and small.stopped == "budget"
    extended = resume(tmp_path / "ext", max_evaluations=900)
    fresh = learn(MULT, out=tmp_path / "fresh", max_evaluations=900, samples_per_round=80)
    assert extended.evaluations == fresh.evaluations == 900
    assert _files(tmp_path / "ext") == _files(tmp_path / "fresh")
    run = json.loads((tmp_path / "ext" / "run.json").read_text())
    assert run["scenario"]["learning"]["max_evaluations"] == 900  # a later resume keeps it
    # more rounds: the same law
    learn(MULT, out=tmp_path / "r2", rounds=2, samples_per_round=60)
    resume(tmp_path / "r2", rounds=4)
    learn(MULT, out=tmp_path / "r4", rounds=4, samples_per_round=60)
    assert _files(tmp_path / "r2") == _files(tmp_path / "r4")


def test_resume_refuses_settings_that_change_the_search_and_a_smaller_budget(
        tmp_path: pathlib.Path) -> None:
    out = tmp_path / "run"
    subprocess.run(cmd("learn", MULT, "--out", str(out), "--max-evaluations", "200",
                       "--executor", "serial", "--quiet"), check=True, env=env(), timeout=300)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    for flags, message in (
            (["--method", "mcdags"], f"error: --resume {out}: learning.method cannot change "
             "when resuming (the run's log replays its search); a resume can change: rounds, "
             "max_evaluations, max_seconds, evaluation_timeout_s, fail_fast; for other "
             "settings start a new run"),
            (["--max-evaluations", "100"], f"error: --resume {out}: learning.max_evaluations: "
             "200 evaluations are made already; expected at least 200, got 100"),
            (["--seed", "4"], f"error: learn --resume: --seed cannot change when resuming "
             f"(the run in {out} keeps its own); start a new run instead")):
        res = subprocess.run(cmd("learn", "--resume", str(out), *flags, "--quiet"),
                             capture_output=True, text=True, env=env(), timeout=300)
        assert res.returncode == 2 and res.stderr == message + "\n", res.stderr
        assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # nothing written
    res = subprocess.run(cmd("learn", "--resume", str(out), "--max-evaluations", "260",
                             "--executor", "serial", "--json"),
                         capture_output=True, text=True, env=env(), timeout=300)
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["evaluations"] == 260


def test_max_seconds_counts_the_time_already_spent_and_never_cuts_the_replay(
        tmp_path: pathlib.Path) -> None:
    from bt_search.api import learn, resume

    out = tmp_path / "run"
    learn(MULT, out=out, max_evaluations=150, max_seconds=3600)
    checkpoint = json.loads((out / "checkpoint.json").read_text())
    assert 0 < checkpoint["seconds"] < 3600  # the search time is recorded
    checkpoint["seconds"] = 3599.5  # as if the run had searched for almost an hour
    (out / "checkpoint.json").write_text(json.dumps(checkpoint))
    again = resume(out, max_evaluations=5000)  # its log replays whole; then 0.5 s remain
    assert again.evaluations >= 150
    checkpoint["seconds"] = 4000.0
    (out / "checkpoint.json").write_text(json.dumps(checkpoint))
    made = log_lines(out)
    over = resume(out, max_evaluations=10_000)
    assert over.stopped == "time" and over.evaluations == made  # replayed, nothing new


def test_a_declared_grammar_run_is_the_same_serial_parallel_and_resumed(
        tmp_path: pathlib.Path) -> None:
    """pickplace-1 (a declared grammar, the quantile rule, the idle reference, SA with the
    moves inside subtrees): the same seed gives the same run, serial or on two processes,
    and a run resumed to a larger budget equals one that had it from the start."""
    from bt_search.api import learn, resume

    settings = {"samples_per_round": 100, "initial_mcdags_rounds": 2, "sa_iterations": 100}
    small = learn("pickplace-1", out=tmp_path / "ext", max_evaluations=400, **settings)
    assert small.stopped == "budget"
    resume(tmp_path / "ext", max_evaluations=900)
    fresh = learn("pickplace-1", out=tmp_path / "fresh", max_evaluations=900, **settings)
    learn("pickplace-1", out=tmp_path / "par", max_evaluations=900,
          executor="process", workers=2, **settings)
    assert _files(tmp_path / "ext") == _files(tmp_path / "fresh") == _files(tmp_path / "par")
    phases = {json.loads(line)["phase"] for line in
              (tmp_path / "fresh" / "progress.jsonl").read_text().splitlines()}
    assert {"reference", "mcdags", "sa"} <= phases  # every new part of the learner ran
    assert fresh.reward > -900  # better than doing nothing
