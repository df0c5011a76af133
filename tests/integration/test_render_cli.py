"""`bt-search render` writes decodable PNG and GIF files headlessly, and rejects bad input."""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys

from PIL import Image

ROOT = pathlib.Path(__file__).resolve().parents[2]
MARINE = str(ROOT / "scenarios" / "marine.yaml")


def run(*args: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    env.pop("DISPLAY", None)
    return subprocess.run([sys.executable, "-m", "bt_search", *args], capture_output=True,
                          text=True, env=env, timeout=300, check=False)


def test_render_png_and_gif(tmp_path: pathlib.Path) -> None:
    tree = "? ( -> ( (object_found) [pick_up] ) -> ( [coverage] ) )"
    png, gif = tmp_path / "e.png", tmp_path / "e.gif"
    assert run("render", MARINE, tree, "--out", str(png), "--seed", "100003").returncode == 0
    res = run("render", MARINE, tree, "--out", str(gif), "--seed", "100003", "--fps", "5")
    assert res.returncode == 0, res.stderr
    with Image.open(png) as im:
        assert im.size == (1920, 1080)
    with Image.open(gif) as im:
        assert im.n_frames > 10
    bad = run("render", MARINE, tree, "--out", str(tmp_path / "e.jpg"))
    assert bad.returncode == 2 and "expected a .png or .gif" in bad.stderr
    bad = run("render", MARINE, "? ( -> ( [fly] ) )", "--out", str(png))
    assert bad.returncode == 2 and "unknown action 'fly'" in bad.stderr
