"""EDIT-10: edits that keep the user's text (``ark.world.source``)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from world_strategies import worlds

from ark.world.model import Cylinder, Door, Item, Landmark, Place, Region, Wall, World
from ark.world.parser import parse_spans, parse_world
from ark.world.printer import print_world
from ark.world.source import ITEM_KINDS, SourceMap

MAPS = sorted((Path(__file__).resolve().parents[2] / "maps").glob("*.ark"))


@pytest.mark.parametrize("path", MAPS, ids=lambda p: p.name)
def test_edit_10_unchanged_world_is_the_same_text(path: Path) -> None:
    """EDIT-10: rewriting the world a bundled map holds gives its text back, byte for byte."""
    text = path.read_text(encoding="utf-8")
    source = SourceMap.parse(text)
    assert source.rewrite(source.world) == text


FILE = """{ head comment }
landscape demo; (* trailing *)
unit centimeter;
width 0 to 1000;   { cm }
height 0 to 800;
begin
  { the walls }
  obstacle w1: wall; extent (0, 400) to (600, 400); end; { w1 note }
  obstacle w2: wall;
    extent (100, 100)
       to (100, 300);   (* bent *)
  end;

  name (50, 50) "Start";
  door d1; extent (600, 400) to (700, 400); state closed; end;
  { before end }
end.
{ after }
"""


def test_edit_10_edits_in_place_in_the_files_unit() -> None:
    """EDIT-10: an edited item is printed where it was, in the file's unit, one-line items on one line."""
    source = SourceMap.parse(FILE)
    w = source.world
    moved = dataclasses.replace(w, obstacles=(Wall("w1", (0.0, 4.0), (6.5, 4.0)), w.obstacles[1]))
    text = source.rewrite(moved)
    assert "  obstacle w1: wall; extent (0.0, 400.0) to (650.0, 400.0); end; { w1 note }\n" in text
    assert text.replace("obstacle w1: wall; extent (0.0, 400.0) to (650.0, 400.0); end;", "") == FILE.replace(
        "obstacle w1: wall; extent (0, 400) to (600, 400); end;", ""
    )
    assert parse_world(text) == moved


def test_edit_10_delete_keeps_neighbouring_comments_and_adds_at_the_end() -> None:
    """EDIT-10: a deleted item goes with its own lines only; a new item goes before the closing end."""
    source = SourceMap.parse(FILE)
    w = source.world
    edited = dataclasses.replace(
        w, obstacles=(w.obstacles[0], Cylinder("c9", (5.0, 5.0), 0.25)), places=(), elevation=(0.0, 2.5)
    )
    text = source.rewrite(edited)
    assert parse_world(text) == edited
    assert '"Start"' not in text and "\n\n  door d1" in text  # the place's line went, the blank line stayed
    assert "(* bent *)" not in text  # inside the deleted w2
    for comment in ("{ head comment }", "(* trailing *)", "{ cm }", "{ the walls }", "{ w1 note }", "{ before end }"):
        assert comment in text
    added = "  obstacle c9: cylinder;\n    center (500.0, 500.0);\n    radius 25.0;\n  end;\n"
    assert text.endswith("  { before end }\n" + added + "end.\n{ after }\n")
    assert "height 0 to 800;\nelevation 0.0 to 250.0;\nbegin" in text


def test_edit_10_rename_is_in_place_and_reorder_is_safe() -> None:
    """EDIT-10: a renamed item stays where it was; a reordered kind still reads back in the new order."""
    source = SourceMap.parse(FILE)
    w = source.world
    renamed = dataclasses.replace(w, doors=(Door("front", (6.0, 4.0), (7.0, 4.0), "closed"),))
    text = source.rewrite(renamed)
    assert "door front; extent (600.0, 400.0) to (700.0, 400.0); state closed; end;\n  { before end }" in text
    reordered = dataclasses.replace(w, obstacles=(w.obstacles[1], w.obstacles[0]))
    assert parse_world(source.rewrite(reordered)) == reordered


def test_edit_10_inexact_unit_spelling_is_the_nearest() -> None:
    """EDIT-10: in feet, a length is written by a decimal that reads back exactly where one exists."""
    text = "landscape f;\nunit foot;\nwidth 0 to 100;\nheight 0 to 100;\nbegin\nend.\n"
    source = SourceMap.parse(text)
    edited = dataclasses.replace(source.world, places=(Place("P", 1.25, 3.0),))
    again = parse_world(source.rewrite(edited))
    assert abs(again.places[0].x - 1.25) <= 1e-15 and abs(again.places[0].y - 3.0) <= 1e-15


# -- the round-trip property ----------------------------------------------------------------------


@st.composite
def _commented(draw: st.DrawFn) -> tuple[str, World, list[str]]:
    """A valid world's text with numbered comments between lines, at line ends and blank lines added."""
    world = draw(worlds(max_items=3))
    lines = print_world(world).removesuffix("\n").split("\n")
    out: list[str] = []
    comments: list[str] = []
    for line in lines:
        if draw(st.integers(0, 3)) == 0:
            comments.append(f"{{c{len(comments)}}}")
            out.append("  " + comments[-1])
        if draw(st.integers(0, 5)) == 0:
            out.append("")
        tail = ""
        if draw(st.integers(0, 3)) == 0:
            comments.append(f"(*c{len(comments)}*)")
            tail = " " + comments[-1]
        out.append(line + tail)
    return "\n".join(out) + "\n", world, comments


_EDITS = st.lists(
    st.tuples(st.sampled_from(["delete", "change", "rename", "add", "width"]), st.integers(0, 50)), max_size=6
)


def _changed(item: Item, salt: int) -> Item:
    if isinstance(item, Place):
        return dataclasses.replace(item, name=f"{item.name}~{salt}")
    if isinstance(item, Wall | Door):
        flipped = dataclasses.replace(item, start=item.end, end=item.start)
        return dataclasses.replace(flipped, state="open" if item.state != "open" else "closed") if isinstance(
            item, Door
        ) else flipped
    if isinstance(item, Cylinder):  # halved, unless that underflows to 0 (a subnormal radius): then doubled
        return dataclasses.replace(item, radius=item.radius / 2 if item.radius / 2 > 0 else item.radius * 2)
    if isinstance(item, Landmark):
        return dataclasses.replace(item, kind=f"k{salt}")
    assert isinstance(item, Region)
    return dataclasses.replace(item, cost=item.cost + 1)


def _apply(world: World, script: list[tuple[str, int]]) -> tuple[World, set[tuple[str, str]]]:
    """The edited world and the (kind, name) of every original item edited or deleted."""
    touched: set[tuple[str, str]] = set()
    for step, (op, n) in enumerate(script):
        if op == "width":
            world = dataclasses.replace(world, x_range=(world.x_range[0], world.x_range[1] + 1.0))
            continue
        if op == "add":
            cx, cy = (world.x_range[0] + world.x_range[1]) / 2, (world.y_range[0] + world.y_range[1]) / 2
            new = Cylinder(f"added_{step}", (cx, cy), 0.1)
            world = dataclasses.replace(world, obstacles=(*world.obstacles, new))
            continue
        kinds = [k for k in ITEM_KINDS if getattr(world, k)]
        if not kinds:
            continue
        kind = kinds[n % len(kinds)]
        items = list(getattr(world, kind))
        i = n % len(items)
        touched.add((kind, items[i].name))
        if op == "delete":
            del items[i]
        elif op == "change":
            items[i] = _changed(items[i], step)
        else:
            items[i] = dataclasses.replace(items[i], name=f"{items[i].name}_r{step}")
        world = dataclasses.replace(world, **{kind: tuple(items)})
    return world, touched


@settings(max_examples=150, deadline=None)
@given(_commented(), _EDITS)
def test_edit_10_round_trip_keeps_every_comment_outside_edited_items(
    case: tuple[str, World, list[str]], script: list[tuple[str, int]]
) -> None:
    """EDIT-10: for a random edit script on a random commented map, every comment outside the edited
    items survives and the result parses to the edited world."""
    text, world, comments = case
    original, spans = parse_spans(text)
    assert original == world
    edited, touched = _apply(world, script)
    result = SourceMap.parse(text).rewrite(edited)
    assert parse_world(result) == edited
    inside = [
        (start, end)
        for kind in ITEM_KINDS
        for item, (start, end) in zip(getattr(world, kind), spans.items[kind], strict=True)
        if (kind, item.name) in touched
    ]
    for comment in comments:
        at = text.index(comment)
        if not any(start <= at < end for start, end in inside):
            assert comment in result, (comment, text, result)
    if not script:
        assert result == text
