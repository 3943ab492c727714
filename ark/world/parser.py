"""Parse the ARK world language into a ``World``, with positioned errors.

Every bad input (bytes that are not UTF-8, huge files, any syntax error, numbers that overflow, every
semantic rule of ``ark.world.validate``) raises ``MapError`` with a 1-based line and column inside the
text; nothing else escapes. Lengths are converted to metres here, once.
"""

from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

from lark import Lark, Token, Tree
from lark.exceptions import LarkError, UnexpectedInput, UnexpectedToken

from ark.errors import MapError
from ark.world.model import UNITS, Cylinder, Door, DoorState, Landmark, Place, Point, Region, Wall, World
from ark.world.validate import located_problems

__all__ = ["MAX_CHARS", "Spans", "decode", "load_world", "parse_spans", "parse_world"]

# Larger inputs are refused up front: 8 Mi characters hold some 100 000 walls, far more than any
# building needs, while the parse tree of a bigger file would take minutes and gigabytes.
MAX_CHARS = 8 * 1024 * 1024

_GRAMMAR = Path(__file__).with_name("grammar.lark")
_STRING = re.compile(r'"[^"\r\n]*"')

# How an expected terminal reads in a message, in the order messages list them.
_DISPLAY: dict[str, str] = {
    "_SEMI": "';'",
    "_COLON": "':'",
    "_COMMA": "','",
    "_LPAR": "'('",
    "_RPAR": "')'",
    "_DOT": "'.'",
    "_TO": "'to'",
    "NUM": "a number",
    "IDENT": "an identifier",
    "STRING": "a double-quoted string",
    "UNIT": "a unit (" + ", ".join(UNITS) + ")",
    "STATE": "a door state (open, closed, unknown)",
    "_WALL": "'wall'",
    "_CYLINDER": "'cylinder'",
    "_LANDSCAPE": "'landscape'",
    "_UNIT": "'unit'",
    "_WIDTH": "'width'",
    "_HEIGHT": "'height'",
    "_ELEVATION": "'elevation'",
    "BEGIN": "'begin'",
    "_NAME": "'name'",
    "_OBSTACLE": "'obstacle'",
    "_LANDMARK": "'landmark'",
    "_REGION": "'region'",
    "_DOOR": "'door'",
    "_EXTENT": "'extent'",
    "_CENTER": "'center'",
    "_RADIUS": "'radius'",
    "_POSITION": "'position'",
    "_POLYGON": "'polygon'",
    "_COST": "'cost'",
    "_STATE": "'state'",
    "_END": "'end'",
    "$END": "end of input",
}

# The keyword an error follows gives its context: "expected ';' after the radius".
_CONTEXT: dict[str, str] = {
    "_LANDSCAPE": "the landscape name",
    "_UNIT": "the unit",
    "_WIDTH": "the width",
    "_HEIGHT": "the height",
    "_ELEVATION": "the elevation",
    "BEGIN": "'begin'",
    "_END": "'end'",
    "_NAME": "the place",
    "_OBSTACLE": "the obstacle",
    "_WALL": "'wall'",
    "_CYLINDER": "'cylinder'",
    "_EXTENT": "the extent",
    "_CENTER": "the center",
    "_RADIUS": "the radius",
    "_LANDMARK": "the landmark",
    "_POSITION": "the position",
    "_REGION": "the region",
    "_POLYGON": "the polygon",
    "_COST": "the cost",
    "_DOOR": "the door",
    "_STATE": "the door state",
}


_ITEM_RULES = ("place", "obstacle", "landmark", "region", "door")


@functools.cache
def _parser() -> Lark:
    return Lark(
        _GRAMMAR.read_text(encoding="utf-8"),
        parser="lalr",
        lexer="contextual",
        propagate_positions=True,
        maybe_placeholders=True,
    )


def _show(s: str) -> str:
    """A token or character quoted for a message, shortened and with control characters escaped."""
    short = s if len(s) <= 24 else s[:24] + "..."
    return f"'{short}'" if short.isprintable() else repr(short)


def _expected(names: object) -> str:
    order = list(_DISPLAY)
    wanted = sorted((n for n in cast("set[str]", names) if n in _DISPLAY), key=order.index)
    words = [_DISPLAY[n] for n in wanted]
    if not words:
        return "nothing more"
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " or " + words[-1]


def _end_of(text: str) -> tuple[int, int]:
    line = text.count("\n") + 1
    return line, len(text) - (text.rfind("\n") + 1) + 1


@dataclass(frozen=True, slots=True)
class _Pos:
    line: int
    column: int


@dataclass(frozen=True, slots=True)
class Spans:
    """Where a parsed world's parts lie in its text, as ``(start, end)`` character offsets.

    ``header`` maps ``landscape`` (the name token), ``unit``, ``width``, ``height`` and ``elevation`` (whole
    header lines, ``;`` included) to their spans; ``items`` maps each item tuple of ``World`` (``places``,
    ``obstacles``, ...) to one span per item in model order, from its keyword to its final ``;``;
    ``begin`` and ``end`` are the spans of the ``begin`` keyword and of the ``end`` closing the item list;
    ``scale`` is metres per unit of the file's ``unit``.
    """

    header: dict[str, tuple[int, int]]
    items: dict[str, tuple[tuple[int, int], ...]]
    begin: tuple[int, int]
    end: tuple[int, int]
    scale: float


def _pos(node: Tree[Token] | Token) -> _Pos:
    if isinstance(node, Token):
        return _Pos(node.line or 1, node.column or 1)
    return _Pos(node.meta.line, node.meta.column)


def _syntax_error(
    text: str, path: str, exc: UnexpectedInput, accepts: set[str], current: Token | None, last_kw: Token | None
) -> MapError:
    """Turn a lark error into a ``MapError`` that says what was expected where."""
    failed = exc.token if isinstance(exc, UnexpectedToken) else None
    expected = _expected(accepts)
    # The token that failed is not context; a token already accepted before a lexing failure is.
    if current is not None and current is not failed and current.type in _CONTEXT:
        last_kw = current
    after = f" after {_CONTEXT[last_kw.type]}" if last_kw is not None else ""
    if isinstance(exc, UnexpectedToken) and failed is not None and failed.type != "$END":
        start = failed.start_pos if isinstance(failed.start_pos, int) else -1
        found = _unlexable(text[start:]) if start >= 0 else None
        return MapError(
            f"expected {expected}{after}, found {found or _show(str(failed))}",
            path=path,
            line=failed.line or 1,
            column=failed.column or 1,
        )
    if isinstance(exc, UnexpectedToken):  # end of input: point just past the last token
        if current is not None and current.end_line is not None and current.end_column is not None:
            line, column = current.end_line, current.end_column
        else:
            line, column = _end_of(text) if text.strip() else (1, 1)
        return MapError(f"expected {expected}{after}, found end of input", path=path, line=line, column=column)
    line, column = getattr(exc, "line", 1) or 1, getattr(exc, "column", 1) or 1
    pos = getattr(exc, "pos_in_stream", None)
    rest = text[pos:] if isinstance(pos, int) else ""
    found = _unlexable(rest) or f"the unexpected character {_show(rest[:1] or str(getattr(exc, 'char', '?')))}"
    return MapError(f"expected {expected}{after}, found {found}", path=path, line=line, column=column)


def _unlexable(rest: str) -> str | None:
    """Name an unterminated comment or string starting ``rest``, which lexers report as a bare character."""
    if rest.startswith("(*") and "*)" not in rest:
        return "an unterminated comment '(*'"
    if rest.startswith("{") and "}" not in rest:
        return "an unterminated comment '{'"
    if rest.startswith('"') and not _STRING.match(rest):
        return "an unterminated string (strings end on the line they start)"
    return None


def _tree(text: str, path: str) -> Tree[Token]:
    interactive = _parser().parse_interactive(text)
    current: Token | None = None
    last_kw: Token | None = None
    try:
        for token in interactive.iter_parse():
            if current is not None and current.type in _CONTEXT:
                last_kw = current
            current = token
        return cast("Tree[Token]", interactive.feed_eof(current))  # type: ignore[no-untyped-call]
    except UnexpectedInput as exc:
        try:
            accepts = set(interactive.accepts())  # type: ignore[no-untyped-call]
        except LarkError:  # fall back on the terminals lark listed itself
            accepts = set(getattr(exc, "expected", None) or getattr(exc, "allowed", None) or ())
        raise _syntax_error(text, path, exc, accepts, current, last_kw) from None
    except LarkError as exc:  # any other lark failure still gets a position
        raise MapError(f"cannot parse: {exc}", path=path, line=1, column=1) from None


class _Builder:
    """Walks the parse tree into a ``World``, converting lengths and recording item positions."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.scale = 1.0
        self.header: dict[str, _Pos] = {}
        self.items: dict[str, list[_Pos]] = {k: [] for k in ("places", "obstacles", "landmarks", "regions", "doors")}
        self.header_spans: dict[str, tuple[int, int]] = {}
        self.item_spans: dict[str, list[tuple[int, int]]] = {k: [] for k in self.items}
        self.begin_span = (0, 0)

    def num(self, token: Token, length: bool = True) -> float:
        value = float(str(token))  # the grammar admits only valid decimal literals
        if length:
            value *= self.scale
        if not math.isfinite(value):
            raise MapError(
                f"number {_show(str(token))} is out of range",
                path=self.path,
                line=token.line or 1,
                column=token.column or 1,
            )
        return value

    def point(self, tree: Tree[Token]) -> Point:
        x, y = cast("list[Token]", tree.children)
        return self.num(x), self.num(y)

    def span(self, low: Token, high: Token) -> tuple[float, float]:
        return self.num(low), self.num(high)

    def elevation(self, tree: Tree[Token] | None) -> tuple[float, float] | None:
        if tree is None:
            return None
        low, high = cast("list[Token]", tree.children)
        return self.span(low, high)

    def build(self, tree: Tree[Token]) -> World:
        children: list[Any] = list(tree.children)
        landscape = str(children[0])
        headers = [c for c in children if isinstance(c, Tree) and c.data in ("unit", "width", "height", "elevation")]
        begin = next(c for c in children if isinstance(c, Token) and c.type == "BEGIN")
        items = [c for c in children if isinstance(c, Tree) and c.data in _ITEM_RULES]
        self.header["landscape"] = _pos(children[0])
        self.header_spans["landscape"] = (children[0].start_pos or 0, children[0].end_pos or 0)
        self.begin_span = (begin.start_pos or 0, begin.end_pos or 0)
        for h in headers:
            if h.data in self.header:
                first = self.header[str(h.data)]
                raise self.error(_pos(h), f"duplicate '{h.data}' header (first given on line {first.line})")
            self.header[str(h.data)] = _pos(h)
            self.header_spans[str(h.data)] = (h.meta.start_pos, h.meta.end_pos)
        for h in headers:
            if h.data == "unit":
                self.scale = UNITS[str(h.children[0]).lower()]
        unit = next((str(h.children[0]).lower() for h in headers if h.data == "unit"), "meter")
        spans: dict[str, tuple[float, float]] = {}
        for h in headers:
            if h.data != "unit":
                low, high = cast("list[Token]", h.children)
                spans[str(h.data)] = self.span(low, high)
        for need in ("width", "height"):
            if need not in spans:
                raise self.error(_pos(begin), f"missing '{need}' header before 'begin'")
        parts: dict[str, list[Any]] = {k: [] for k in self.items}
        for item in items:
            kind, value = self.item(item)
            parts[kind].append(value)
            self.items[kind].append(_pos(item))
            self.item_spans[kind].append((item.meta.start_pos, item.meta.end_pos))
        return World(
            landscape=landscape,
            x_range=spans["width"],
            y_range=spans["height"],
            elevation=spans.get("elevation"),
            places=tuple(parts["places"]),
            obstacles=tuple(parts["obstacles"]),
            landmarks=tuple(parts["landmarks"]),
            regions=tuple(parts["regions"]),
            doors=tuple(parts["doors"]),
            source_unit=unit,
        )

    def item(self, tree: Tree[Token]) -> tuple[str, Any]:
        c: list[Any] = list(tree.children)
        if tree.data == "place":
            x, y = self.point(c[0])
            return "places", Place(str(c[1])[1:-1], x, y)
        if tree.data == "obstacle":
            body: Tree[Token] = c[1]
            b: list[Any] = list(body.children)
            if body.data == "wall":
                return "obstacles", Wall(str(c[0]), self.point(b[0]), self.point(b[1]), self.elevation(c[2]))
            return "obstacles", Cylinder(str(c[0]), self.point(b[0]), self.num(b[1]), self.elevation(c[2]))
        if tree.data == "landmark":
            return "landmarks", Landmark(str(c[0]), str(c[1]), self.point(c[2]), self.elevation(c[3]))
        if tree.data == "region":
            return "regions", Region(
                str(c[0]), str(c[1]), tuple(self.point(p) for p in c[2:-1]), self.num(c[-1], length=False)
            )
        state = cast(DoorState, "unknown" if c[3] is None else str(c[3]).lower())
        return "doors", Door(str(c[0]), self.point(c[1]), self.point(c[2]), state)

    def error(self, pos: _Pos, message: str) -> MapError:
        return MapError(message, path=self.path, line=pos.line, column=pos.column)

    def check(self, world: World) -> None:
        """Raise the semantic problem that comes first in the source, at its item's position."""
        located = []
        for problem, locus in located_problems(world):
            pos = self.header.get(locus.field) or (
                self.items[locus.field][locus.index] if locus.field in self.items else _Pos(1, 1)
            )
            located.append(((pos.line, pos.column), problem))
        if located:
            (line, column), problem = min(located, key=lambda lp: lp[0])
            raise MapError(str(problem), path=self.path, line=line, column=column)


def _parse(text: str, path: str) -> tuple[World, _Builder]:
    if not isinstance(text, str):
        raise MapError(f"expected text, got {type(text).__name__}", path=path, line=1, column=1)
    if len(text) > MAX_CHARS:
        raise MapError(
            f"input too large: {len(text)} characters (the limit is {MAX_CHARS})", path=path, line=1, column=1
        )
    tree = _tree(text, path)
    builder = _Builder(path)
    world = builder.build(tree)
    builder.check(world)
    return world, builder


def parse_world(text: str, path: str = "<string>") -> World:
    """Parse world-language ``text`` into a ``World`` in metres; raises ``MapError`` on any bad input."""
    return _parse(text, path)[0]


# After the last item only blanks and comments may come before the closing ``end``.
_GAP = re.compile(r"(?:\s+|\{[^}]*\}|\(\*[\s\S]*?\*\))*")


def parse_spans(text: str, path: str = "<string>") -> tuple[World, Spans]:
    """``parse_world(text)`` and where each of its parts lies in ``text`` (for edits that keep the rest)."""
    world, b = _parse(text, path)
    last = max((end for spans in b.item_spans.values() for _, end in spans), default=b.begin_span[1])
    close = _GAP.match(text, last)
    at = close.end() if close else last
    return world, Spans(
        header=dict(b.header_spans),
        items={k: tuple(v) for k, v in b.item_spans.items()},
        begin=b.begin_span,
        end=(at, at + 3),
        scale=b.scale,
    )


def decode(data: bytes, path: str) -> str:
    """``data`` as UTF-8 text (a leading byte-order mark dropped); bad bytes raise a positioned ``MapError``."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        before = data[: exc.start].decode("utf-8", errors="replace")
        line, column = _end_of(before)
        raise MapError(f"invalid UTF-8 byte 0x{data[exc.start]:02x}", path=path, line=line, column=column) from None
    return text.removeprefix("\ufeff")


def load_world(path: str | Path) -> World:
    """Read and parse the world-language file at ``path``; raises ``MapError`` on any problem."""
    name = str(path)
    try:
        with open(path, "rb") as f:
            # Four bytes per character at most: this bound already exceeds MAX_CHARS.
            data = f.read(4 * MAX_CHARS + 1)
    except OSError as exc:
        raise MapError(f"cannot read the file: {exc.strerror or exc}", path=name) from None
    if len(data) > 4 * MAX_CHARS:
        raise MapError("input too large", path=name, line=1, column=1)
    return parse_world(decode(data, name), name)
