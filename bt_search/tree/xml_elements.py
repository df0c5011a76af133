"""A small XML element tree read with expat, for BehaviorTree.CPP files a user hands in.

Only elements and their attributes: text, DTDs and entity declarations are refused, and
nesting is bounded, so no input can expand or recurse without limit. Errors are
:class:`BtCppXmlError`, naming the file, the line and the element.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from xml.parsers import expat

from bt_search.errors import UserInputError

__all__ = ["BtCppXmlError", "Element", "read_elements"]


class BtCppXmlError(UserInputError):
    """XML that does not describe one of our trees; the message names the element and line."""

    def __init__(self, message: str, line: int | None = None, element: str | None = None,
                 source: str | None = None):
        where = f"{source}: " if source else ""
        if line is not None:
            where += f"line {line}: "
        if element is not None:
            where += f"<{element}>: "
        super().__init__(where + message)
        self.line = line
        self.element = element


@dataclass
class Element:
    """One element: its tag, attributes, line and child elements."""

    tag: str
    attrs: dict[str, str]
    line: int
    children: list[Element] = field(default_factory=list)


def read_elements(text: str, source: str | None, max_depth: int, too_deep: str) -> Element:
    """The document element of ``text`` and everything below it. Elements nested more than
    ``max_depth`` deep raise ``too_deep``; text, DTDs and entities are refused."""
    parser = expat.ParserCreate()
    parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    stack: list[Element] = []
    result: list[Element] = []

    def fail(message: str, element: str | None = None) -> BtCppXmlError:
        if element is None and stack:
            element = stack[-1].tag
        return BtCppXmlError(message, parser.CurrentLineNumber, element, source)

    def start(tag: str, attrs: dict[str, str]) -> None:
        if len(stack) >= max_depth:
            raise fail(too_deep, tag)
        element = Element(tag, dict(attrs), parser.CurrentLineNumber)
        if stack:
            stack[-1].children.append(element)
        else:
            result.append(element)
        stack.append(element)

    def end(tag: str) -> None:
        stack.pop()

    def chars(data: str) -> None:
        if data.strip():
            raise fail(f"unexpected text {data.strip()[:40]!r}: only elements are allowed")

    def doctype(*args: object) -> None:
        raise fail("a DOCTYPE is not allowed (no DTDs or entity declarations)", "!DOCTYPE")

    def entity(*args: object) -> None:
        raise fail("entity declarations are not allowed", "!ENTITY")

    def external(*args: object) -> int:
        raise fail("external entities are not allowed", "!ENTITY")

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = chars
    parser.StartDoctypeDeclHandler = doctype
    parser.EntityDeclHandler = entity
    parser.UnparsedEntityDeclHandler = entity
    parser.ExternalEntityRefHandler = external
    try:
        parser.Parse(text, True)
    except expat.ExpatError as e:
        inside = f" inside <{stack[-1].tag}> (opened on line {stack[-1].line})" if stack else ""
        raise BtCppXmlError(
            f"malformed XML{inside}: {expat.ErrorString(e.code)} (column {e.offset + 1})",
            e.lineno, None, source) from None
    if not result:
        raise BtCppXmlError("no root element", None, None, source)
    return result[0]
