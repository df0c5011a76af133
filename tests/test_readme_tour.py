"""The README's tour runs as written: every line, in order, after the README's own setup
(the checkout's .venv, activated by the tour's first line), each exiting 0, on a terminal;
and what the marine ``learn`` line prints is what the README shows (about 2 minutes)."""

from __future__ import annotations

import os
import pathlib
import re
import shutil

from pty_terminal import run_on_terminal

ROOT = pathlib.Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
TOUR = README.split("\n## A short tour\n", 1)[1].split("\n## ", 1)[0]


def tour_lines() -> list[str]:
    (block,) = re.findall(r"```bash\n(.*?)```", TOUR, flags=re.S)
    return [line for line in block.splitlines() if line.strip()]


def shown_output() -> tuple[str, list[str]]:
    """The learn line whose terminal output the README shows, and that output."""
    (block,) = re.findall(r"```text\n(.*?)```", TOUR, flags=re.S)
    lines = block.rstrip("\n").splitlines()
    learn = next(line for line in tour_lines() if " learn " in line
                 and "runs/marine " in line.split("#")[0] + " ")
    return learn, lines


def normalised(lines: list[str]) -> list[str]:
    """Times and the bar's drawing vary between runs; the rest must not."""
    out = []
    for line in lines:
        line = re.sub(r"^\s*(\d+)%\|[^|]*\| ", r"\1%|BAR| ", line)
        line = re.sub(r"\[\d\d:\d\d<[\d:?]+\]", "[TIME]", line)
        line = re.sub(r"(\d+ rounds?, )\d+ s$", r"\1N s", line)
        line = re.sub(r"about \d+ s", "about N s", line)
        out.append(line.rstrip())
    return out


def test_readme_tour_runs_as_written(tmp_path: pathlib.Path) -> None:
    lines = tour_lines()
    assert lines[0].startswith("source .venv/bin/activate")
    (tmp_path / ".venv").symlink_to(ROOT / ".venv")
    # as on a fresh shell: bt-search is on PATH only through the activation
    path = [p for p in os.environ.get("PATH", "").split(os.pathsep)
            if p and not os.path.exists(os.path.join(p, "bt-search"))]
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env.update(PATH=os.pathsep.join(path), COLUMNS="100")
    assert shutil.which("bt-search", path=env["PATH"]) is None
    learn, shown = shown_output()
    printed: dict[str, list[str]] = {}
    for line in lines:
        code, text = run_on_terminal(["bash", "-c", f"source .venv/bin/activate\n{line}"],
                                     tmp_path, env, timeout=600)
        assert code == 0, f"{line!r} exited {code}:\n{text[-3000:]}"
        printed[line] = text.rstrip("\n").splitlines()
    assert normalised(printed[learn]) == normalised(shown)
    assert (tmp_path / "runs" / "marine" / "episode.png").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == [".venv", "runs"]  # nothing strays
