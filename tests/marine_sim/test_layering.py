"""The simulator core stands apart from the renderer, and no private name crosses modules."""

from __future__ import annotations

import ast
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "marine_sim"
RENDER = PACKAGE / "render"
CORE = sorted(p for p in PACKAGE.rglob("*.py") if RENDER not in p.parents)
ALL = sorted(PACKAGE.rglob("*.py"))


def _imports(path: pathlib.Path) -> list[ast.ImportFrom | ast.Import]:
    """Every import statement of ``path``, at any depth (inside functions too)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return [n for n in ast.walk(tree) if isinstance(n, ast.Import | ast.ImportFrom)]


def _modules(node: ast.ImportFrom | ast.Import) -> list[str]:
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    base = node.module or ""
    return [base] + [f"{base}.{a.name}" for a in node.names]


def _is_render(name: str) -> bool:
    return name == "marine_sim.render" or name.startswith("marine_sim.render.")


def test_the_core_is_everything_but_the_render_package() -> None:
    names = {p.relative_to(PACKAGE).as_posix() for p in CORE}
    assert {"task.py", "episode.py", "world.py", "params/marine.py",
            "behaviours/factory.py"} <= names
    assert not any(n.startswith("render") for n in names)


@pytest.mark.parametrize("path", CORE, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_no_core_module_imports_the_renderer(path: pathlib.Path) -> None:
    bad = [m for node in _imports(path) for m in _modules(node) if _is_render(m)]
    assert not bad, f"{path.relative_to(ROOT)} imports {bad}"


@pytest.mark.parametrize("path", ALL, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_no_private_name_is_imported_across_modules(path: pathlib.Path) -> None:
    bad = [f"{node.module}.{a.name}" for node in _imports(path)
           if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("marine_sim")
           for a in node.names if a.name.startswith("_")]
    assert not bad, f"{path.relative_to(ROOT)} imports private names {bad}"


def test_running_episodes_loads_no_renderer() -> None:
    """Import every core module and run recorded episodes: marine_sim.render stays unloaded."""
    modules = sorted(".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
                     for p in CORE)
    code = (f"import importlib, sys\nfor m in {modules!r}: importlib.import_module(m)\n"
            "from marine_sim.task import make_task\nfrom marine_sim.trace import TraceRecorder\n"
            "t = make_task({'duration_s': 60})\n"
            "for rt in ('fast', 'py_trees'): t.episode(t.manual_tree, 3, rt, TraceRecorder())\n"
            "t.profile_episode(t.manual_tree, 3)\n"
            "bad = sorted(m for m in sys.modules if m == 'marine_sim.render' "
            "or m.startswith(('marine_sim.render.', 'matplotlib.pyplot')))\n"
            "sys.exit(repr(bad) if bad else 0)\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=False)
    assert res.returncode == 0, res.stdout + res.stderr
