"""Architecture rules that hold everywhere."""

from __future__ import annotations

import ast
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _imports(path: pathlib.Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


@pytest.mark.parametrize("path", sorted((ROOT / "bt_search").rglob("*.py")), ids=str)
def test_bt_search_never_imports_marine_sim(path: pathlib.Path) -> None:
    assert not any(n == "marine_sim" or n.startswith("marine_sim.") for n in _imports(path))


@pytest.mark.parametrize("path", sorted((ROOT / "bt_search").rglob("*.py"))
                         + sorted((ROOT / "marine_sim").rglob("*.py")), ids=str)
def test_no_unsafe_loading_or_global_randomness(path: pathlib.Path) -> None:
    text = path.read_text(encoding="utf-8")
    tree = ast.parse(text)
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
            owner = node.func.value
            name = node.func.attr
            if isinstance(owner, ast.Name):
                assert not (owner.id == "yaml" and name in ("load", "unsafe_load")), path
                assert not (owner.id == "pickle" and name in ("load", "loads")), path
                assert owner.id != "random", f"{path}: global random state"
            if (isinstance(owner, ast.Attribute) and owner.attr == "random"
                    and isinstance(owner.value, ast.Name) and owner.value.id in ("np", "numpy")):
                assert name in ("default_rng", "SeedSequence", "Generator", "PCG64"), \
                    f"{path}: np.random.{name} uses global state"
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
            assert node.func.id not in ("eval", "exec"), path
        if isinstance(node, ast.Import):
            assert all(a.name not in ("random", "pickle") for a in node.names), path
