"""The world language's syntax: keywords, comments, units, headers, defaults, messages (WORLD-1..3, 10, 14, 16)."""

from __future__ import annotations

from pathlib import Path

import pytest

from ark.errors import MapError
from ark.world.model import UNITS, Cylinder, Wall
from ark.world.parser import load_world, parse_world

ROOT = Path(__file__).resolve().parents[2]
# CI and developers keep the shared/ folder beside the checkout
PAPER = ROOT.parent / "shared" / "reference" / "ark-reactive-low-level-control.txt"

HEAD = "landscape l;\nwidth 0 to 100;\nheight 0 to 100;\nbegin\n"
ITEMS = "expected 'name', 'obstacle', 'landmark', 'region', 'door' or 'end' after 'begin', "


def error_of(text: str) -> MapError:
    with pytest.raises(MapError) as info:
        parse_world(text, path="t.ark")
    assert info.value.path == "t.ark"
    return info.value


def test_world_1_keywords_are_case_insensitive() -> None:
    """WORLD-1: keywords in any case; identifiers keep their spelling."""
    w = parse_world(
        "LANDSCAPE Lab; UNIT Meter; Width 0 TO 10; HEIGHT 0 to 10; Begin\n"
        'NAME (1, 1) "P"; OBSTACLE W1: WALL; EXTENT (1, 1) To (2, 2); ELEVATION 0 to 1; END;\n'
        "Door D; Extent (3, 3) to (4, 4); STATE Closed; End; END."
    )
    assert w.landscape == "Lab"
    assert w.obstacles == (Wall("W1", (1.0, 1.0), (2.0, 2.0), (0.0, 1.0)),)
    assert w.doors[0].state == "closed"


def test_world_1_both_comment_styles() -> None:
    """WORLD-1: ``{ ... }`` and ``(* ... *)`` comments, across lines, anywhere between tokens."""
    w = parse_world(
        "{ a map } landscape l; (* multi\nline *) width 0 to 10; height 0 {x} to 10; begin\n"
        'name ((* c *)1, 2) "P"; { name (1, 1) "Q"; } end. (* trailing *)'
    )
    assert [p.name for p in w.places] == ["P"]
    assert (w.places[0].x, w.places[0].y) == (1.0, 2.0)


def test_world_1_numbers_signed_with_exponent() -> None:
    """WORLD-1: numbers are signed decimals with an optional exponent."""
    w = parse_world('landscape l; width -1.5e1 to +2E+1; height .5 to 7.; begin name (-1e-3, 3) "p"; end.')
    assert w.x_range == (-15.0, 20.0)
    assert w.y_range == (0.5, 7.0)
    assert (w.places[0].x, w.places[0].y) == (-0.001, 3.0)


def test_world_1_identifiers_may_be_spelt_like_keywords() -> None:
    """WORLD-1: where the grammar expects an identifier, a keyword's spelling is an identifier."""
    w = parse_world(
        HEAD + "obstacle end: wall; extent (1, 1) to (2, 2); end;\nlandmark wall: door; position (1, 1); end;\nend."
    )
    assert w.obstacles[0].name == "end"
    assert (w.landmarks[0].name, w.landmarks[0].kind) == ("wall", "door")


def test_world_1_keyword_needs_word_boundary() -> None:
    """WORLD-1: ``endx`` is not the keyword ``end``."""
    err = error_of(HEAD + "endx.")
    assert (err.line, err.column) == (5, 1)


@pytest.mark.parametrize("unit", sorted(UNITS))
def test_world_2_every_unit_converted(unit: str) -> None:
    """WORLD-2: every length is converted to metres; cost is not a length."""
    f = UNITS[unit]
    w = parse_world(
        f"landscape l; unit {unit}; width 0 to 1000; height 0 to 1000; elevation 0 to 2; begin\n"
        'name (10, 20) "P";\n'
        "obstacle w: wall; extent (1, 2) to (3, 4); elevation 1 to 2; end;\n"
        "obstacle c: cylinder; center (5, 6); radius 7; end;\n"
        "landmark m: dial; position (8, 9); elevation 0 to 1; end;\n"
        "region r: ramp; polygon (0, 0), (10, 0), (10, 10); cost 3; end;\n"
        "door d; extent (1, 1) to (2, 1); end;\nend."
    )
    assert w.x_range == (0.0, 1000 * f) and w.y_range == (0.0, 1000 * f)
    assert w.elevation == (0.0, 2 * f)
    assert (w.places[0].x, w.places[0].y) == (10 * f, 20 * f)
    assert w.obstacles[0] == Wall("w", (1 * f, 2 * f), (3 * f, 4 * f), (1 * f, 2 * f))
    assert w.obstacles[1] == Cylinder("c", (5 * f, 6 * f), 7 * f)
    assert w.landmarks[0].position == (8 * f, 9 * f) and w.landmarks[0].elevation == (0.0, 1 * f)
    assert w.regions[0].polygon == ((0.0, 0.0), (10 * f, 0.0), (10 * f, 10 * f))
    assert w.regions[0].cost == 3.0
    assert (w.doors[0].start, w.doors[0].end) == ((1 * f, 1 * f), (2 * f, 1 * f))
    assert w.source_unit == unit


def test_world_2_unit_defaults_to_meter_and_applies_to_earlier_headers() -> None:
    """WORLD-2: without ``unit`` lengths are metres; a later ``unit`` still governs every length."""
    assert parse_world("landscape l; width 0 to 3; height 0 to 3; begin end.").x_range == (0.0, 3.0)
    w = parse_world("landscape l; width 0 to 3; unit centimeter; height 0 to 3; begin end.")
    assert w.x_range == (0.0, 0.03)


@pytest.mark.parametrize("missing", ["width", "height"])
def test_world_3_width_and_height_required(missing: str) -> None:
    """WORLD-3: a missing width or height is reported at ``begin``."""
    headers = {"width": "width 0 to 1;", "height": "height 0 to 1;"}
    del headers[missing]
    err = error_of("landscape l;\n" + " ".join(headers.values()) + "\n  begin end.")
    assert err.message == f"missing '{missing}' header before 'begin'"
    assert (err.line, err.column) == (3, 3)


def test_world_3_header_at_most_once() -> None:
    """WORLD-3: a repeated header is an error at the repetition."""
    err = error_of("landscape l;\nwidth 0 to 1;\nheight 0 to 1;\nwidth 0 to 2;\nbegin end.")
    assert (err.line, err.column) == (4, 1)
    assert "duplicate 'width'" in err.message


@pytest.mark.parametrize(
    ("text", "where", "message"),
    [
        (
            HEAD + "obstacle c: cylinder;\n  center (1, 1);\n  radius 3 end;\nend.",
            (7, 12),
            "expected ';' after the radius, found 'end'",
        ),
        (
            HEAD + "door d; extent (1, 1) to (2, 2); state ajar; end;\nend.",
            (5, 40),
            "expected a door state (open, closed, unknown) after the door state, found 'ajar'",
        ),
        (
            "landscape l; unit furlong;",
            (1, 19),
            "expected a unit (meter, metre, centimeter, millimeter, foot, inch) after the unit, found 'furlong'",
        ),
        (HEAD + "name (1, 1) ;", (5, 13), "expected a double-quoted string after the place, found ';'"),
        (
            HEAD + 'name (1, 1) "open\n";',
            (5, 13),
            "expected a double-quoted string after the place, "
            "found an unterminated string (strings end on the line they start)",
        ),
        (HEAD + "end", (5, 4), "expected '.' after 'end', found end of input"),
        (
            HEAD + "{ never closed",
            (5, 1),
            ITEMS + "found an unterminated comment '{'",
        ),
        (
            HEAD + "(* never closed",
            (5, 1),
            ITEMS + "found an unterminated comment '(*'",
        ),
        ("", (1, 1), "expected 'landscape', found end of input"),
        (
            "landscape l; width 0 to 1; height 0 to 1; begin end. more",
            (1, 54),
            "expected end of input after 'end', found 'more'",
        ),
        (
            HEAD + "obstacle w: wall; extent (1, 1) (2, 2); end; end.",
            (5, 33),
            "expected 'to' after the extent, found '('",
        ),
        (
            HEAD + "\x00",
            (5, 1),
            "expected 'name', 'obstacle', 'landmark', 'region', 'door' or 'end' after 'begin', "
            "found the unexpected character '\\x00'",
        ),
    ],
)
def test_world_10_syntax_messages(text: str, where: tuple[int, int], message: str) -> None:
    """WORLD-10: syntax errors say what was expected, after what, and what was found, at the right spot."""
    err = error_of(text)
    assert (err.line, err.column) == where
    assert err.message == message


def test_world_9_numeric_overflow_is_positioned() -> None:
    """WORLD-9: a number that overflows to infinity is an error at that number."""
    err = error_of("landscape l;\nwidth 0 to 1e999;\nheight 0 to 1; begin end.")
    assert (err.line, err.column) == (2, 12)
    assert "out of range" in err.message


def test_world_14_door_state_defaults_and_region_kinds() -> None:
    """WORLD-14: an omitted door state is unknown; ramp, rough and any other identifier are region kinds."""
    w = parse_world(
        HEAD + "door d; extent (1, 1) to (2, 2); end;\n"
        "region a: ramp; polygon (0, 0), (1, 0), (1, 1); cost 1; end;\n"
        "region b: rough; polygon (0, 0), (1, 0), (1, 1); cost 1; end;\n"
        "region c: carpet; polygon (0, 0), (1, 0), (1, 1); cost 1.5; end;\nend."
    )
    assert w.doors[0].state == "unknown"
    assert [r.kind for r in w.regions] == ["ramp", "rough", "carpet"]


def test_world_16_figure1_is_the_paper_text() -> None:
    """WORLD-16: maps/figure1.ark is the paper's Figure 1, byte for byte, and parses.

    The file holds the lines between the ``` fences exactly, odd indentation included; the fence's
    leading and trailing blank lines are dropped and the file ends with a single newline, as text files do.
    """
    text = (ROOT / "maps" / "figure1.ark").read_bytes().decode("utf-8")
    if PAPER.exists():
        paper = PAPER.read_text(encoding="utf-8")
        start = paper.index("```\n") + 4
        fenced = paper[start : paper.index("```", start)]
        assert text == fenced.strip("\n") + "\n"
    assert "    elevation 0.000000 to 0.000000;\nend;\nobstacle boundary6: wall;" in text
    w = load_world(ROOT / "maps" / "figure1.ark")
    assert w.landscape == "newworld"
    assert (w.x_range, w.y_range, w.elevation) == ((22.5, 45.5), (12.0, 28.5), (0.0, 2.2))
    assert w.place("RoboticsLab").x == 33.43375 and w.place("Elevator").y == 23.182617
    assert w.obstacles == (
        Wall("boundary2", (39.849998, 25.200001), (39.849998, 21.4), (0.0, 0.0)),
        Wall("boundary6", (38.496956, 12.395), (38.496956, 12.065001), (0.0, 0.0)),
    )


def test_world_9_load_world_file_errors(tmp_path: Path) -> None:
    """WORLD-9: unreadable files and bad UTF-8 bytes are MapErrors (bad bytes at their line and column)."""
    with pytest.raises(MapError) as info:
        load_world(tmp_path / "absent.ark")
    assert "cannot read" in info.value.message
    bad = tmp_path / "bad.ark"
    bad.write_bytes(b"landscape l;\nwidth \xff0 to 1;")
    with pytest.raises(MapError) as info:
        load_world(bad)
    assert (info.value.line, info.value.column) == (2, 7)
    assert "UTF-8" in info.value.message
    bom = tmp_path / "bom.ark"
    bom.write_bytes(b"\xef\xbb\xbflandscape l; width 0 to 1; height 0 to 1; begin end.")
    assert load_world(bom).landscape == "l"


def test_world_public_entry_points() -> None:
    """``ark.load_world`` and ``ark.parse_world`` are the public entry points."""
    import ark

    assert ark.parse_world is parse_world
    assert ark.load_world is load_world


def test_world_readme_example_parses() -> None:
    """WORLD-2: the documented example (in feet, docs/MAPS.md) parses, converted to metres."""
    readme = (ROOT / "docs" / "MAPS.md").read_text(encoding="utf-8")
    start = readme.index("landscape lab;")
    w = parse_world(readme[start : readme.index("end.\n", start) + 4])
    assert w.x_range == (0.0, 40 * 0.3048) and w.source_unit == "foot"
    assert [type(o).__name__ for o in w.obstacles] == ["Cylinder", "Wall"]
    assert w.regions[0].cost == 2.5 and w.doors[0].state == "open"


def test_world_package_exports_lazily() -> None:
    """The world package re-exports the parser, printer, JSON and validation entry points."""
    import ark.world

    assert ark.world.parse_world is parse_world
    assert ark.world.print_world(ark.world.load_world(ROOT / "maps" / "figure1.ark")).startswith("landscape newworld;")
    assert (
        ark.world.problems(
            ark.world.world_from_json(ark.world.world_to_json(load_world(ROOT / "maps" / "figure1.ark")))
        )
        == []
    )
