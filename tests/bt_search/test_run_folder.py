"""The run folder: one run at a time (a lock), and what reaches the disk when (fsync)."""

from __future__ import annotations

import json
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from typing import Any

import pytest

from bt_search.cli import main
from bt_search.io import files
from bt_search.io.run_folder import LOCK, RunFolder

ROOT = pathlib.Path(__file__).resolve().parents[2]
MULT = str(ROOT / "scenarios" / "multiplication.yaml")
QUICK = ["--executor", "serial", "--quiet"]


def python(code: str) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, "-c", code], env=dict(os.environ, PYTHONPATH=str(ROOT)),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@pytest.fixture
def holder(tmp_path: pathlib.Path) -> Iterator[tuple[pathlib.Path, int]]:
    """An empty run folder whose lock another process holds."""
    out = tmp_path / "run"
    out.mkdir()
    proc = python("import sys, time\nfrom bt_search.io.run_folder import RunFolder\n"
                  f"f = RunFolder({str(out)!r}, {{}})\nf.lock()\nprint('locked', flush=True)\n"
                  "time.sleep(120)\n")
    assert proc.stdout is not None and proc.stdout.readline() == "locked\n"
    yield out, proc.pid
    proc.kill()
    proc.communicate(timeout=30)


def test_a_second_run_into_a_locked_folder_is_refused(holder: tuple[pathlib.Path, int],
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    out, pid = holder
    # both runs passed the "is the folder empty?" check; the one that locks second stops
    assert main(["learn", MULT, "--out", str(out), "--max-evaluations", "20", *QUICK]) == 2
    err = capsys.readouterr().err
    assert err == (f"error: {out}: another bt-search run (pid {pid}) is using this folder; "
                   "wait for it to end, or choose another folder\n")
    assert os.listdir(out) == [LOCK]  # nothing written


def test_resume_while_the_run_goes_on_is_refused(tmp_path: pathlib.Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "bt_search", "learn", MULT, "--out", str(out),
                             "--max-evaluations", "100000", *QUICK],
                            env=dict(os.environ, PYTHONPATH=str(ROOT)), stderr=subprocess.PIPE,
                            text=True)
    try:
        deadline = time.monotonic() + 60
        log = out / "progress.jsonl"
        while not log.exists() or log.stat().st_size < 1000:
            assert time.monotonic() < deadline and proc.poll() is None
            time.sleep(0.05)
        assert main(["learn", "--resume", str(out), *QUICK]) == 2
        err = capsys.readouterr().err
        assert f"another bt-search run (pid {proc.pid}) is using this folder" in err
        assert err.count("\n") == 1
    finally:
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    RunFolder(str(out), {}).lock()  # free again once the run has ended


def test_runs_one_after_another_in_one_process(tmp_path: pathlib.Path) -> None:
    out = str(tmp_path / "run")
    assert main(["learn", MULT, "--out", out, "--max-evaluations", "20", *QUICK]) == 0
    assert main(["learn", "--resume", out, *QUICK]) == 0


def test_the_log_is_on_disk_before_each_checkpoint(tmp_path: pathlib.Path,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "run"
    log = out / "progress.jsonl"
    events: list[tuple[str, str]] = []
    durable = [0]
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd: int) -> None:
        real_fsync(fd)
        path = os.readlink(f"/proc/self/fd/{fd}")
        events.append(("fsync", path))
        if path == str(log):
            durable[0] = os.fstat(fd).st_size

    def replace(src: str, dst: str) -> None:
        if os.path.basename(dst) == "checkpoint.json":
            assert durable[0] == log.stat().st_size, "checkpoint written before the log is synced"
        real_replace(src, dst)
        events.append(("replace", str(dst)))

    monkeypatch.setattr(files.os, "fsync", fsync)
    monkeypatch.setattr(files.os, "replace", replace)
    folder = RunFolder(str(out), {"version": 1}, every=7)
    folder.start()
    # run.json replaced then its folder synced; the new log's name synced too
    assert [e for e in events if e[0] == "replace" or e[1] == str(out)] == [
        ("replace", str(out / "run.json")), ("fsync", str(out)), ("fsync", str(out))]
    for k in range(1, 30):
        folder.on_evaluation({"tree": f"t{k}", "reward": 0.0})
        if k % 10 == 0:
            folder.on_round({"round": k // 10, "best_reward": 0.0})
    folder.close()
    folder.checkpoint({"round": 3}, done=True)
    replaced = [k for k, (what, _) in enumerate(events) if what == "replace"]
    assert len([k for k in replaced if events[k][1].endswith("checkpoint.json")]) == 4 + 2 + 1
    for k in replaced:  # each replace is followed by an fsync of its folder
        assert events[k + 1] == ("fsync", str(out)), events[k:k + 2]


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> pathlib.Path:
    out = tmp_path_factory.mktemp("ref") / "run"
    assert main(["learn", MULT, "--out", str(out), "--max-evaluations", "30", "--seed", "1",
                 *QUICK]) == 0
    return out


def test_a_log_torn_anywhere_in_its_last_line_resumes_to_the_same_run(
        reference: pathlib.Path, tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # the pictures take most of a resume's time and are not compared: skip drawing them
    monkeypatch.setattr("bt_search.io.plots.convergence_png", lambda *a, **k: b"png")
    monkeypatch.setattr("bt_search.tree.picture.tree_png", lambda *a, **k: b"png")
    full = (reference / "progress.jsonl").read_bytes()
    best: dict[str, Any] = json.loads((reference / "best.json").read_text())
    start = full.rindex(b"\n", 0, len(full) - 1) + 1  # where the last line begins
    assert len(full) - start > 100
    for cut in range(start, len(full) + 1):
        run = tmp_path / f"cut-{cut}"
        shutil.copytree(reference, run)
        (run / "progress.jsonl").write_bytes(full[:cut])
        (run / "best.json").unlink()
        assert main(["learn", "--resume", str(run), *QUICK]) == 0, cut
        assert (run / "progress.jsonl").read_bytes() == full, cut
        assert json.loads((run / "best.json").read_text()) == best, cut
        shutil.rmtree(run)


def test_outputs_get_the_mode_of_any_new_file(reference: pathlib.Path, tmp_path: pathlib.Path) -> None:
    (tmp_path / "plain").write_text("x")
    usual = (tmp_path / "plain").stat().st_mode & 0o777
    for name in ("run.json", "best.json", "checkpoint.json", "best.xml"):
        assert (reference / name).stat().st_mode & 0o777 == usual, name  # mkstemp gives 0600
