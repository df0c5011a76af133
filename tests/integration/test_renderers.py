"""Renderers are found by task id through the ``bt_search.renderers`` entry points."""

from __future__ import annotations

import io
import os
import pathlib
import subprocess
import sys

import pytest
from PIL import Image

import marine_sim.render
from bt_search.errors import UserInputError
from bt_search.tasks.renderers import ENTRY_POINT_GROUP, renderer, renderer_ids
from marine_sim.task import make_task

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_marine_registers_its_renderer_as_an_entry_point() -> None:
    assert ENTRY_POINT_GROUP == "bt_search.renderers"
    assert renderer_ids().get("marine") == "marine_sim.render:make_renderer"
    assert renderer("marine") is marine_sim.render.render_episode


def test_the_found_renderer_draws_the_tasks_episode() -> None:
    task = make_task({"duration_s": 20})
    data = renderer("marine")(task, task.manual_tree, 100000, "png", 10, "fast")
    with Image.open(io.BytesIO(data)) as im:
        assert im.format == "PNG"
        assert '"runtime": "fast"' in im.info["Description"]


@pytest.mark.parametrize("task_id", ["multiplication", "no-such-task"])
def test_a_task_without_a_renderer_is_a_user_error(task_id: str) -> None:
    with pytest.raises(UserInputError, match=f"task '{task_id}' cannot render episodes"):
        renderer(task_id)


def test_render_command_names_a_task_that_cannot_render(tmp_path: pathlib.Path) -> None:
    scenario = ROOT / "scenarios" / "multiplication.yaml"
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    res = subprocess.run([sys.executable, "-m", "bt_search", "render", str(scenario),
                          "? ( -> ( (0) [0] ) [1] )", "--out", str(tmp_path / "e.png")],
                         capture_output=True, text=True, env=env, timeout=120, check=False)
    assert res.returncode == 2, res.stderr
    assert res.stderr.strip().endswith("task 'multiplication' cannot render episodes")
    assert "multiplication.yaml" in res.stderr
    assert not (tmp_path / "e.png").exists()
