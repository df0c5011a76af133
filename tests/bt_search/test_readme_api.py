"""The README's Python API example runs as written."""

from __future__ import annotations

import contextlib
import io
import json
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def api_example() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("\n## Python API\n", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert len(blocks) == 1, "the Python API section holds one python example"
    return blocks[0]


def test_readme_python_api_example_runs(tmp_path: pathlib.Path,
                                        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(api_example(), "README.md", "exec"), {"__name__": "__readme__"})
    lines = out.getvalue().splitlines()
    assert lines[0].endswith(" 1.0")  # the multiplication optimum within 2,000 evaluations
    assert lines[2].startswith("normalized reward ") and lines[3].startswith("held out: ")
    best = json.loads((tmp_path / "runs" / "api-demo" / "best.json").read_text())
    assert best["tree"] == lines[1] and best["evaluations"] == 24
    assert f"{best['normalized_reward']:.2f}" in lines[2]
