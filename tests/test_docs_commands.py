"""Every ``bt-search`` command the README and ``docs/`` quote parses with the CLI's argument
parser as written (parsing only: nothing runs), and every relative link there resolves.

Commands are taken from fenced blocks (a line starting with the command) and from inline
code spans (which may wrap across lines); ``python -m bt_search`` counts as ``bt-search``.
A shell line is split at ``&&``, ``||``, ``;`` and ``|``, and each part that calls
bt-search is checked alone; a part using ``$(...)`` or backquotes is skipped, and a
redirection (``> FILE``) is dropped. Placeholders such as ``SCENARIO`` or ``DIR`` are plain
words to argparse, so they parse; a one-letter placeholder (``--seed S``, ``--episodes N``)
stands for a number and is checked as 1. An inline span naming a subcommand alone
(```bt-search render```) is a mention: only the subcommand's name is checked."""

from __future__ import annotations

import argparse
import pathlib
import re
import shlex
from dataclasses import dataclass

import pytest

from bt_search.cli import build_parser
from bt_search.errors import UserInputError

ROOT = pathlib.Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
FENCE = re.compile(r"^```[^\n]*\n(.*?)^```", flags=re.S | re.M)
INLINE = re.compile(r"`([^`\n]+(?:\n[^`\n]+)*)`")
OPERATORS = {"&&", "||", ";", "|", "&"}
REDIRECTIONS = {">", ">>", "<", "2>", "&>"}

@dataclass(frozen=True)
class Quoted:
    file: str
    line: int
    text: str

    def __str__(self) -> str:
        return f"{self.file}:{self.line}: {self.text}"


def _relative(path: pathlib.Path) -> str:
    return path.relative_to(ROOT).as_posix()


def quoted_commands(path: pathlib.Path) -> list[Quoted]:
    """Every command line the file quotes, with the line it starts on."""
    text = path.read_text(encoding="utf-8")
    found: list[Quoted] = []
    name = _relative(path)

    def line_of(offset: int) -> int:
        return text.count("\n", 0, offset) + 1

    prose = text
    for block in FENCE.finditer(text):
        start = block.start(1)
        lines = block.group(1).split("\n")
        k = 0
        while k < len(lines):
            first = k
            line = lines[k]
            while line.endswith("\\") and k + 1 < len(lines):  # continued lines
                k += 1
                line = line[:-1] + " " + lines[k]
            k += 1
            if _calls_bt_search(line):
                offset = start + sum(len(x) + 1 for x in lines[:first])
                found.append(Quoted(name, line_of(offset), line.strip()))
        prose = prose.replace(block.group(0), "\n" * block.group(0).count("\n"), 1)
    for span in INLINE.finditer(prose):
        words = " ".join(span.group(1).split())
        if _calls_bt_search(words):
            found.append(Quoted(name, line_of(span.start()), words))
    return found


def _calls_bt_search(line: str) -> bool:
    return bool(re.search(r"(^|[\s/])bt-search(\s|$)|python3? -m bt_search(\s|$)", line))


def bt_search_arguments(line: str) -> list[list[str]]:
    """The argument lists of every bt-search call in a shell line (the words after
    ``bt-search``), each cut at shell operators and redirections."""
    if "$(" in line or "`" in line:  # command substitution: not checked
        return []
    lexer = shlex.shlex(line, posix=True, punctuation_chars=True)
    lexer.whitespace_split = True
    lexer.commenters = "#"
    try:
        tokens = list(lexer)
    except ValueError:  # an unbalanced quote: not a shell line
        return []
    parts: list[list[str]] = [[]]
    for token in tokens:
        if token in OPERATORS:
            parts.append([])
        else:
            parts[-1].append(token)
    calls = []
    for part in parts:
        words = _drop_redirections(part)
        for i, word in enumerate(words):
            if word == "bt-search" or word.endswith("/bt-search"):
                calls.append(words[i + 1:])
                break
            if (re.fullmatch(r"(.*/)?python3?(\.\d+)?", word) and words[i + 1:i + 3]
                    == ["-m", "bt_search"]):
                calls.append(words[i + 3:])
                break
    return calls


def _drop_redirections(words: list[str]) -> list[str]:
    kept: list[str] = []
    skip = False
    for word in words:
        if skip:
            skip = False
        elif word in REDIRECTIONS:
            skip = True
        else:
            kept.append(word)
    return kept


def _subcommands() -> set[str]:
    for action in build_parser()._actions:
        if isinstance(action, argparse._SubParsersAction):
            return set(action.choices)
    raise AssertionError("the parser has no subcommands")


SUBCOMMANDS = _subcommands()


def parse_error(arguments: list[str]) -> str | None:
    """None when the parser accepts the arguments, else its message."""
    arguments = ["1" if re.fullmatch(r"[A-Z]", a) else a for a in arguments]
    try:
        build_parser().parse_args(arguments)
    except UserInputError as e:
        return str(e)
    except SystemExit as e:  # --help, --version, or an error argparse exits on itself
        return None if e.code == 0 else f"exit status {e.code}"
    return None


ALL = [q for path in DOCS for q in quoted_commands(path)]


def test_the_docs_quote_commands() -> None:
    # the extraction itself works: the README's tour alone quotes more than a dozen
    assert sum(q.file == "README.md" for q in ALL) >= 15
    assert {q.file for q in ALL} >= {"README.md", "docs/usage.md", "docs/results/gp/README.md"}


@pytest.mark.parametrize("quoted", ALL, ids=str)
def test_quoted_command_parses(quoted: Quoted) -> None:
    for arguments in bt_search_arguments(quoted.text):
        if not arguments:  # the program's name alone
            continue
        if len(arguments) == 1 and not arguments[0].startswith("-"):  # a subcommand's name
            assert arguments[0] in SUBCOMMANDS, (f"{quoted.file}, line {quoted.line}: "
                                                 f"no subcommand {arguments[0]!r}")
            continue
        error = parse_error(arguments)
        assert error is None, (f"{quoted.file}, line {quoted.line}: `bt-search "
                               f"{shlex.join(arguments)}` does not parse: {error}")


def test_splitting_shell_lines() -> None:
    assert bt_search_arguments("source .venv/bin/activate && bt-search learn marine  # x") \
        == [["learn", "marine"]]
    assert bt_search_arguments("bt-search schema > s.json | cat; python -m bt_search show T") \
        == [["schema"], ["show", "T"]]
    assert bt_search_arguments(".venv/bin/bt-search bench marine --target=-15.15") \
        == [["bench", "marine", "--target=-15.15"]]
    assert bt_search_arguments("X=$(bt-search show T)") == []
    assert parse_error(["learn", "marine", "--no-such-flag"]) is not None
    assert parse_error(["learn", "marine", "--max-evaluations", "40"]) is None


LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


@pytest.mark.parametrize("path", DOCS, ids=_relative)
def test_relative_links_resolve(path: pathlib.Path) -> None:
    text = FENCE.sub("", path.read_text(encoding="utf-8"))
    missing = []
    for target in LINK.findall(text):
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            continue
        file = target.split("#", 1)[0]
        if not (path.parent / file).exists():
            missing.append(target)
    assert not missing, f"{_relative(path)}: links to missing files: {missing}"
