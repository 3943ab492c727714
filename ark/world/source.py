"""Edits that keep the user's text: rewrite a world file so that only what changed is reprinted.

``SourceMap.parse(text)`` reads a file and where each part of it lies; ``SourceMap.rewrite(world)`` gives the
text of the edited ``world`` in which every unchanged item and header keeps its own characters (comments,
blank lines, order, units, number spelling). An edited item is printed in place, in the file's unit, with the
indentation of its first line (on one line if it was on one line); a deleted item is cut out with its own
line(s) only, so a comment sharing a line with it survives; new items go at the end of the item list, just
before the closing ``end.``. Items are matched by kind and name, then the unmatched ones of a kind in order
when of one type (a renamed item is edited in place). Rewriting the world the text already holds returns
the text unchanged.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Sequence
from dataclasses import dataclass

from ark.world.model import Item, World
from ark.world.parser import Spans, parse_spans
from ark.world.printer import header_line, item_lines, length_spelling

__all__ = ["ITEM_KINDS", "SourceMap"]

ITEM_KINDS = ("places", "obstacles", "landmarks", "regions", "doors")

# What may follow an item on its own line for the line still to count as the item's: blanks and comments.
_TAIL = re.compile(r"(?:[ \t\f\r]+|\{[^}\n]*\}|\(\*(?:(?!\*\))[^\n])*\*\))*")

Edit = tuple[int, int, str]


@dataclass(frozen=True, slots=True)
class SourceMap:
    """A world file's text, the world it holds and where each of its parts lies."""

    text: str
    world: World
    spans: Spans

    @classmethod
    def parse(cls, text: str, path: str = "<string>") -> SourceMap:
        """Parse ``text``; raises ``MapError`` (positioned) like ``parse_world``."""
        world, spans = parse_spans(text, path)
        return cls(text, world, spans)

    # -- the rewrite -------------------------------------------------------------------------------

    def rewrite(self, world: World) -> str:
        """The text of ``world`` keeping every part of this file that ``world`` does not change.

        Raises ``InvalidArgument`` when an edited part holds something the language cannot spell.
        """
        edits = self._header_edits(world)
        appended: list[Item] = []
        for kind in ITEM_KINDS:
            kind_edits, added = self._item_edits(kind, getattr(self.world, kind), getattr(world, kind))
            edits += kind_edits
            appended += added
        if appended:
            edits.append(self._append(appended))
        text = self.text
        for start, end, replacement in sorted(edits, key=lambda e: (e[0], e[1]), reverse=True):
            text = text[:start] + replacement + text[end:]
        return text

    def _header_edits(self, world: World) -> list[Edit]:
        spell = length_spelling(self.spans.scale)
        head = self.spans.header
        edits: list[Edit] = []
        if world.landscape != self.world.landscape:
            edits.append((*head["landscape"], world.landscape))
        for name, old, new in (
            ("width", self.world.x_range, world.x_range),
            ("height", self.world.y_range, world.y_range),
        ):
            if old != new:
                edits.append((*head[name], header_line(name, new, spell)))
        old_e, new_e = self.world.elevation, world.elevation
        if old_e != new_e:
            if old_e is not None and new_e is not None:
                edits.append((*head["elevation"], header_line("elevation", new_e, spell)))
            elif old_e is not None:
                edits.append(self._cut(*head["elevation"]))
            elif new_e is not None:
                after = max(end for key, (_, end) in head.items() if key != "landscape")
                at = self._line_end(after)
                edits.append((at, at, "\n" + self._indent(after) + header_line("elevation", new_e, spell)))
        return edits

    def _item_edits(self, kind: str, old: Sequence[Item], new: Sequence[Item]) -> tuple[list[Edit], list[Item]]:
        spans = self.spans.items[kind]
        pairs = _match(old, new)
        order = [pairs[i] for i in sorted(pairs)]
        added = [j for j in range(len(new)) if j not in pairs.values()]
        if order != sorted(order) or (added and order and min(added) < max(order)):
            # Reordered, or a new item before an old one: the kind's items cannot keep their places in the
            # file and still read back in the world's order, so all of them are written anew at the end.
            return [self._cut(*span) for span in spans], list(new)
        edits = [self._cut(*spans[i]) for i in range(len(old)) if i not in pairs]
        for i, j in pairs.items():
            if old[i] != new[j]:
                edits.append(self._replace(spans[i], new[j]))
        return edits, [new[j] for j in added]

    # -- text surgery ------------------------------------------------------------------------------

    def _line_start(self, at: int) -> int:
        return self.text.rfind("\n", 0, at) + 1

    def _line_end(self, at: int) -> int:
        """The end of ``at``'s line (before its newline) when only blanks and comments follow, else ``at``."""
        tail = _TAIL.match(self.text, at)
        end = tail.end() if tail else at
        return end if end == len(self.text) or self.text[end] == "\n" else at

    def _indent(self, at: int) -> str:
        start = self._line_start(at)
        line = self.text[start:at]
        return line if not line.strip() else re.match(r"[ \t]*", line).group(0)  # type: ignore[union-attr]

    def _replace(self, span: tuple[int, int], item: Item) -> Edit:
        start, end = span
        first, *rest = item_lines(item, length_spelling(self.spans.scale))
        if "\n" not in self.text[start:end]:
            return start, end, " ".join([first, *rest])
        indent = self._indent(start)
        lines = [first, *((indent if line == "end;" else indent + "  ") + line for line in rest)]
        return start, end, "\n".join(lines)

    def _cut(self, start: int, end: int) -> Edit:
        """Remove ``[start, end)`` and, when nothing else is on them, the lines it stood on."""
        text = self.text
        line_start = self._line_start(start)
        newline = text.find("\n", end)
        line_end = len(text) if newline < 0 else newline
        alone_before = not text[line_start:start].strip()
        alone_after = not text[end:line_end].strip()
        if alone_before and alone_after:
            return line_start, min(len(text), line_end + 1), ""
        if alone_before:  # something (a comment) follows on the line: keep it where it was
            while end < line_end and text[end] in " \t":
                end += 1
            return start, end, ""
        while start > line_start and text[start - 1] in " \t":
            start -= 1
        return start, end, ""

    def _append(self, items: Sequence[Item]) -> Edit:
        """Insert ``items`` at the end of the item list, before the closing ``end``."""
        spell = length_spelling(self.spans.scale)
        close = self.spans.end[0]
        all_spans = [span for spans in self.spans.items.values() for span in spans]
        indent = self._indent(max(all_spans)[0]) if all_spans else "  "
        block: list[str] = []
        for item in items:
            first, *rest = item_lines(item, spell)
            block += [indent + first, *((indent if line == "end;" else indent + "  ") + line for line in rest)]
        line_start = self._line_start(close)
        if not self.text[line_start:close].strip():
            return line_start, line_start, "\n".join(block) + "\n"
        return close, close, "\n" + "\n".join(block) + "\n"


def _match(old: Sequence[Item], new: Sequence[Item]) -> dict[int, int]:
    """Old index -> new index of the items that stay: same name first, then, between two such pairs, the
    unmatched items of either side in order when they are of one type (a renamed item, edited in place)."""
    index = {item.name: i for i, item in enumerate(old)}
    named = {}
    for j, item in enumerate(new):
        i = index.get(item.name)
        if i is not None:
            named[i] = j
    pairs = dict(named)
    bounds = [(-1, -1), *sorted(named.items()), (len(old), len(new))]
    for (i0, j0), (i1, j1) in itertools.pairwise(bounds):
        if i1 <= i0 or j1 <= j0:
            continue  # the named pairs cross: leave the gap unpaired, the caller rewrites the kind
        gap_old = [i for i in range(i0 + 1, i1) if i not in named]
        gap_new = [j for j in range(j0 + 1, j1) if j not in named.values()]
        for i, j in zip(gap_old, gap_new, strict=False):
            if type(old[i]) is type(new[j]):
                pairs[i] = j
    return pairs
