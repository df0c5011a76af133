"""Property-based fuzz of the command line: whatever a user hands in, ``bt-search`` exits 0
or 2, never raises (no traceback), and leaves no output folder behind on exit 2.

Inputs: random tree text (tokens of the notation, names, unicode, deep nesting), random
BehaviorTree.CPP XML (a valid export, mutated), and random YAML scenarios made from the
shipped scenario files with values at random key paths replaced (wrong types, out of range,
huge numbers, NaN/inf strings, unicode, deep nesting, unknown keys).

The default suite runs a bounded number of cases per property; ``pytest -m fuzz`` runs the
long version (``FUZZ_EXAMPLES`` cases per property, 2,000 unless set).
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bt_search.cli import main
from bt_search.io.scenario_files import shipped_scenarios
from bt_search.tree.btcpp_xml import to_btcpp_xml
from bt_search.tree.model import parse

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted(Path(p) for p in shipped_scenarios().values())
SHORT = 40
LONG = int(os.environ.get("FUZZ_EXAMPLES", "2000"))
MANUAL = ("? ( -> ( (target_found) ? ( (in_comms) [go_to_comms] ) [report] ) -> ( (mine_found) "
          "? ( ! ( (is_armed) ) [disarm] ) ) -> ( [coverage] ) )")


def run_cli(argv: list[str]) -> tuple[int, str]:
    """``main(argv)`` with stdout and stderr captured; fails on any escaping exception."""
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        try:
            code = main(argv)
        except SystemExit as e:  # argparse's --help / --version
            code = int(e.code or 0)
    return code, err.getvalue()


def check_exit(code: int, stderr: str, what: str) -> None:
    assert code in (0, 2), f"{what}: exit {code}, stderr {stderr[-500:]!r}"
    assert "Traceback" not in stderr, f"{what}: traceback on stderr: {stderr[-800:]}"
    if code == 2:
        lines = [ln for ln in stderr.splitlines() if ln.startswith("error:")]
        assert len(lines) == 1, f"{what}: expected one error line, got {stderr!r}"


# --- trees as text ------------------------------------------------------------------------
NAMES = st.one_of(
    st.sampled_from(["coverage", "disarm", "mine_found", "is_armed", "0", "1", "a.b", "x-y"]),
    st.text(min_size=0, max_size=6),
)
TOKENS = st.one_of(
    st.sampled_from(["?", "->", "!", "<!>", "(", ")", "[", "]", "((", "))", "? (", "-> (", "! (",
                     "", " ", "\t", "\n", "#", "<", ">", "&", ";"]),
    NAMES.map(lambda n: f"[{n}]"),
    NAMES.map(lambda n: f"({n})"),
    NAMES,
)


@st.composite
def tree_texts(draw: st.DrawFn) -> str:
    kind = draw(st.integers(0, 3))
    if kind == 0:  # deep nesting, well formed or not
        depth = draw(st.one_of(st.sampled_from([300, 1000, 5000]), st.integers(1, 6000)))
        opener = draw(st.sampled_from(["? ( ", "-> ( ", "! ( ", "( "]))
        inner = draw(st.sampled_from(["[coverage]", "(mine_found)", "", "[a] [b]"]))
        closers = draw(st.sampled_from([depth, depth - 1, depth + 1, 0]))
        return opener * depth + inner + " )" * max(closers, 0)
    if kind == 1:  # a valid tree with one token changed
        tokens = MANUAL.split()
        i = draw(st.integers(0, len(tokens) - 1))
        tokens[i] = draw(TOKENS)
        return " ".join(tokens)
    return " ".join(draw(st.lists(TOKENS, max_size=30)))


def _fuzz_tree_text(text: str, tmp: Path) -> None:
    fmt = "btcpp" if len(text) % 2 else "canonical"
    if text.lstrip().startswith("-") and not text.lstrip().startswith("->"):
        text = " " + text  # a leading '-' would be read as an option, which is argparse's job
    code, err = run_cli(["show", text, "--format", fmt])
    check_exit(code, err, f"show {text[:80]!r}")


# --- BehaviorTree.CPP XML -----------------------------------------------------------------
VALID_XML = to_btcpp_xml(parse(MANUAL))


@st.composite
def xml_texts(draw: st.DrawFn) -> str:
    kind = draw(st.integers(0, 3))
    if kind == 0:  # deep nesting
        depth = draw(st.one_of(st.sampled_from([300, 1000, 3000]), st.integers(1, 3000)))
        el = draw(st.sampled_from(["ReactiveFallback", "ReactiveSequence", "Inverter", "Fallback"]))
        inner = f"{('<' + el + '>') * depth}<coverage/>{('</' + el + '>') * depth}"
        return (f'<root BTCPP_format="4" main_tree_to_execute="MainTree">'
                f'<BehaviorTree ID="MainTree">{inner}</BehaviorTree></root>')
    if kind == 1:  # entities and DTDs
        return ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaa"><!ENTITY b "&a;&a;&a;">]>'
                + VALID_XML.replace("coverage", draw(st.sampled_from(["&b;", "&a;", "x"]))))
    text = VALID_XML
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(text)))
        j = draw(st.integers(i, min(len(text), i + 20)))
        text = text[:i] + draw(st.text(max_size=12)) + text[j:]
    return text


def _fuzz_xml(text: str, tmp: Path) -> None:
    path = tmp / "tree.xml"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    code, err = run_cli(["show", str(path)])
    check_exit(code, err, f"show xml {text[:120]!r}")


# --- scenarios ----------------------------------------------------------------------------
BASES = {p.name: yaml.safe_load(p.read_text()) for p in SCENARIOS}
BAD_VALUES = st.one_of(
    st.none(), st.booleans(), st.integers(-10**30, 10**30), st.floats(allow_nan=True),
    st.sampled_from(["nan", ".inf", "-.inf", "NaN", "inf", "1e400", "", "0x10", "∞", "🐟"]),
    st.text(max_size=8), st.lists(st.integers(-3, 3), max_size=3),
    st.dictionaries(st.text(max_size=4), st.integers(-2, 2), max_size=2),
    st.sampled_from([50, 70, 100]).map(lambda d: _nested(d)),  # the loader refuses > 64
)


def _nested(depth: int) -> Any:
    value: Any = 1
    for _ in range(depth):
        value = {"a": value} if depth % 2 else [value]
    return value


def _paths(value: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix] if prefix else []
    if isinstance(value, dict):
        for k, v in value.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            out += _paths(v, (*prefix, i))
    return out


def _replace(data: Any, path: tuple[Any, ...], value: Any) -> Any:
    if not path:
        return value
    head, rest = path[0], path[1:]
    if isinstance(data, dict):
        return {**data, head: _replace(data[head], rest, value) if head in data else value}
    copy = list(data)
    copy[head] = _replace(copy[head], rest, value)
    return copy


@st.composite
def scenarios(draw: st.DrawFn) -> tuple[str, str]:
    name = draw(st.sampled_from(sorted(BASES)))
    data: Any = BASES[name]
    for _ in range(draw(st.integers(1, 3))):
        paths = _paths(data)
        path = draw(st.sampled_from(paths))
        if draw(st.integers(0, 5)) == 0:  # an unknown key beside it
            parent = path[:-1]
            data = _replace(data, (*parent, draw(st.text(min_size=1, max_size=6)))
                            if isinstance(_get(data, parent), dict) else path, 1)
        else:
            data = _replace(data, path, draw(BAD_VALUES))
    text = yaml.safe_dump(data, allow_unicode=True, sort_keys=False)
    if draw(st.integers(0, 7)) == 0:  # a duplicated top-level key
        text += text.splitlines()[0] + "\n"
    return name, text


def _get(data: Any, path: tuple[Any, ...]) -> Any:
    for p in path:
        data = data[p]
    return data


def _fuzz_scenario(case: tuple[str, str], tmp: Path) -> None:
    name, text = case
    path = tmp / "scenario.yaml"
    path.write_text(text, encoding="utf-8")
    code, err = run_cli(["validate", str(path)])
    check_exit(code, err, f"validate (from {name}) {text[:200]!r}")
    if name == "multiplication.yaml" and code == 0:
        out = tmp / "run"
        code, err = run_cli(["learn", str(path), "--max-evaluations", "3", "--quiet",
                             "--executor", "serial", "--out", str(out)])
        check_exit(code, err, f"learn (from {name}) {text[:200]!r}")
        if code == 2:
            assert not out.exists(), f"exit 2 left {out} behind"


# --- the properties, short and long -------------------------------------------------------
CASES: dict[str, tuple[st.SearchStrategy[Any], Callable[[Any, Path], None]]] = {
    "tree_text": (tree_texts(), _fuzz_tree_text),
    "xml": (xml_texts(), _fuzz_xml),
    "scenario": (scenarios(), _fuzz_scenario),
}


TRIED: dict[str, int] = {}
"""Cases run per property, so the long run can say how many it tried."""


def _property(kind: str, examples: int) -> Callable[[Path], None]:
    strategy, check = CASES[kind]

    @settings(max_examples=examples, deadline=None, derandomize=examples == SHORT,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                     HealthCheck.data_too_large])
    @given(case=strategy)
    def prop(tmp_path: Path, case: Any) -> None:
        for child in tmp_path.iterdir():  # one folder per test, emptied per case
            if child.is_dir():
                shutil.rmtree(child)
            else:
                child.unlink()
        TRIED[kind] = TRIED.get(kind, 0) + 1
        check(case, tmp_path)

    return prop


@pytest.mark.parametrize("kind", sorted(CASES))
def test_fuzz_cli(kind: str, tmp_path: Path) -> None:
    _property(kind, SHORT)(tmp_path)


@pytest.mark.fuzz
@pytest.mark.parametrize("kind", sorted(CASES))
def test_fuzz_cli_long(kind: str, tmp_path: Path) -> None:
    """Passing means at least ``FUZZ_EXAMPLES`` cases of the property ran, none failing."""
    TRIED[kind] = 0
    _property(kind, LONG)(tmp_path)
    assert TRIED[kind] >= LONG, f"{kind}: only {TRIED[kind]} cases ran"
