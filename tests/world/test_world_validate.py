"""Semantic rules, through the parser (positioned) and through ``problems()`` on models (WORLD-4..8, 13)."""

from __future__ import annotations

import pytest

from ark.errors import MapError
from ark.world.model import Cylinder, Door, Landmark, Place, Region, Wall, World
from ark.world.parser import parse_world
from ark.world.validate import Problem, problems, segments_meet

HEAD = "landscape l;\nwidth 0 to 10;\nheight 0 to 10;\nbegin\n"
TRI = "polygon (1, 1), (2, 1), (2, 2); cost 1;"


def error_of(text: str) -> MapError:
    with pytest.raises(MapError) as info:
        parse_world(text)
    return info.value


# (rule ID, text, (line, column) of the offending item, fragment of the message)
CASES = [
    (
        "WORLD-4",
        "landscape l;\nwidth 5 to 5;\nheight 0 to 1; begin end.",
        (2, 1),
        "width: the low bound 5.0 must be below",
    ),
    ("WORLD-4", "landscape l;\nwidth 0 to 1;\n height 3 to 2; begin end.", (3, 2), "height: the low bound 3.0"),
    (
        "WORLD-4",
        "landscape l; width 0 to 1; height 0 to 1;\nelevation 2 to 1; begin end.",
        (2, 1),
        "elevation: the low bound 2.0 must not exceed",
    ),
    (
        "WORLD-4",
        HEAD + "  obstacle w: wall; extent (1, 1) to (2, 2); elevation 1 to 0.5; end;\nend.",
        (5, 3),
        "w: elevation: the low bound 1.0",
    ),
    ("WORLD-4", HEAD + "landmark m: dial; position (1, 1); elevation 3 to 2; end;\nend.", (5, 1), "m: elevation"),
    (
        "WORLD-5",
        HEAD + "obstacle a: wall; extent (1, 1) to (2, 2); end;\n door a; extent (1, 1) to (2, 2); end;\nend.",
        (6, 2),
        "a: duplicate identifier 'a'",
    ),
    (
        "WORLD-5",
        HEAD + "landmark a: dial; position (1, 1); end;\nregion a: ramp; " + TRI + " end;\nend.",
        (6, 1),
        "duplicate identifier 'a'",
    ),
    (
        "WORLD-5",
        HEAD + 'name (1, 1) "P";\nname (2, 2) "Q";\n  name (3, 3) "P";\nend.',
        (7, 3),
        "P: duplicate place name 'P'",
    ),
    ("WORLD-6", HEAD + "obstacle w: wall; extent (1, 1) to (1, 1); end;\nend.", (5, 1), "w: zero-length wall"),
    ("WORLD-6", HEAD + "door d; extent (4, 4) to (4, 4); end;\nend.", (5, 1), "d: zero-length door"),
    (
        "WORLD-6",
        HEAD + "obstacle c: cylinder; center (1, 1); radius 0; end;\nend.",
        (5, 1),
        "c: radius must be positive, found 0.0",
    ),
    ("WORLD-6", HEAD + "obstacle c: cylinder; center (1, 1); radius -2; end;\nend.", (5, 1), "radius must be positive"),
    (
        "WORLD-7",
        HEAD + "region r: ramp; polygon (1, 1), (2, 2); cost 2; end;\nend.",
        (5, 1),
        "r: a polygon needs at least 3 points, found 2",
    ),
    (
        "WORLD-7",
        HEAD + "region r: ramp; polygon (0, 0), (2, 2), (2, 0), (0, 2); cost 2; end;\nend.",
        (5, 1),
        "r: polygon is self-intersecting: edges 1 and 3 cross",
    ),
    (
        "WORLD-7",
        HEAD + "region r: ramp; polygon (0, 0), (2, 0), (1, 0); cost 2; end;\nend.",
        (5, 1),
        "polygon is self-intersecting",
    ),
    (
        "WORLD-7",
        HEAD + "region r: ramp; polygon (0, 0), (2, 0), (2, 2), (0, 0); cost 2; end;\nend.",
        (5, 1),
        "points 1 and 4 coincide",
    ),
    (
        "WORLD-7",
        HEAD + "region r: ramp; polygon (0, 0), (4, 0), (4, 4), (2, 0); cost 2; end;\nend.",
        (5, 1),
        "polygon is self-intersecting",
    ),
    (
        "WORLD-7",
        HEAD + "region r: rough; " + TRI.replace("cost 1", "cost 0.99") + " end;\nend.",
        (5, 1),
        "r: cost must be at least 1, found 0.99",
    ),
    ("WORLD-8", HEAD + 'name (11, 1) "P";\nend.', (5, 1), "P: point (11.0, 1.0) is outside the world"),
    ("WORLD-8", HEAD + "obstacle w: wall; extent (1, 1) to (1, -0.5); end;\nend.", (5, 1), "outside the world"),
    ("WORLD-8", HEAD + "obstacle c: cylinder; center (10.5, 1); radius 1; end;\nend.", (5, 1), "outside"),
    ("WORLD-8", HEAD + "landmark m: dial; position (1, 20); end;\nend.", (5, 1), "outside"),
    ("WORLD-8", HEAD + "region r: ramp; polygon (1, 1), (2, 1), (2, 12); cost 1; end;\nend.", (5, 1), "outside"),
    ("WORLD-8", HEAD + "door d; extent (9, 9) to (10, 10.001); end;\nend.", (5, 1), "outside"),
]


@pytest.mark.parametrize(("rule", "text", "where", "fragment"), CASES, ids=[f"{c[0]}-{i}" for i, c in enumerate(CASES)])
def test_rule_reported_at_item(rule: str, text: str, where: tuple[int, int], fragment: str) -> None:
    """WORLD-4, WORLD-5, WORLD-6, WORLD-7, WORLD-8: each rule is a MapError at the offending item's position."""
    err = error_of(text)
    assert fragment in err.message, (rule, err)
    assert (err.line, err.column) == where, (rule, err)


def test_world_8_bounds_are_inclusive_and_elevation_may_be_flat() -> None:
    """WORLD-8, WORLD-4: points on the boundary are inside; an elevation with low == high is allowed."""
    w = parse_world(
        HEAD + 'name (0, 0) "corner"; name (10, 10) "other";\n'
        "obstacle w: wall; extent (0, 10) to (10, 0); elevation 0 to 0; end;\nend."
    )
    assert len(w.places) == 2 and w.obstacles[0].elevation == (0.0, 0.0)


def test_world_9_first_problem_in_source_order_is_reported() -> None:
    """WORLD-9: with several problems the parser reports the one that comes first in the text."""
    err = error_of(
        HEAD + "door d; extent (1, 1) to (1, 1); end;\nobstacle c: cylinder; center (1, 1); radius 0; end;\nend."
    )
    assert err.line == 5 and "zero-length door" in err.message


def _world(**items: object) -> World:
    return World("l", (0.0, 10.0), (0.0, 10.0), **items)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("world", "expected"),
    [
        (
            World("l", (1.0, 1.0), (0.0, 1.0)),
            Problem(None, "width: the low bound 1.0 must be below the high bound 1.0"),
        ),
        (
            World("l", (0.0, 1.0), (2.0, 1.0)),
            Problem(None, "height: the low bound 2.0 must be below the high bound 1.0"),
        ),
        (
            World("l", (0.0, 1.0), (0.0, 1.0), (1.0, 0.0)),
            Problem(None, "elevation: the low bound 1.0 must not exceed the high bound 0.0"),
        ),
        (
            World("not an ident", (0.0, 1.0), (0.0, 1.0)),
            Problem(None, "landscape name 'not an ident' is not an identifier"),
        ),
        (_world(places=(Place("A", 1.0, 1.0), Place("A", 2.0, 2.0))), Problem("A", "duplicate place name 'A'")),
        (
            _world(obstacles=(Wall("x", (1.0, 1.0), (2.0, 2.0)),), doors=(Door("x", (1.0, 1.0), (2.0, 1.0)),)),
            Problem("x", "duplicate identifier 'x'"),
        ),
        (
            _world(obstacles=(Wall("w", (1.0, 1.0), (1.0, 1.0)),)),
            Problem("w", "zero-length wall: both ends are (1.0, 1.0)"),
        ),
        (
            _world(doors=(Door("d", (1.0, 1.0), (1.0, 1.0)),)),
            Problem("d", "zero-length door: both ends are (1.0, 1.0)"),
        ),
        (_world(obstacles=(Cylinder("c", (1.0, 1.0), 0.0),)), Problem("c", "radius must be positive, found 0.0")),
        (
            _world(obstacles=(Cylinder("c", (1.0, 1.0), float("nan")),)),
            Problem("c", "radius must be positive, found nan"),
        ),
        (
            _world(regions=(Region("r", "ramp", ((1.0, 1.0), (2.0, 2.0)), 1.0),)),
            Problem("r", "a polygon needs at least 3 points, found 2"),
        ),
        (
            _world(regions=(Region("r", "ramp", ((1.0, 1.0), (2.0, 1.0), (2.0, 2.0)), 0.5),)),
            Problem("r", "cost must be at least 1, found 0.5"),
        ),
        (
            _world(landmarks=(Landmark("m", "dial", (-1.0, 1.0)),)),
            Problem("m", "point (-1.0, 1.0) is outside the world (x 0.0 to 10.0, y 0.0 to 10.0)"),
        ),
        (
            _world(landmarks=(Landmark("m", "two words", (1.0, 1.0)),)),
            Problem("m", "kind 'two words' is not an identifier"),
        ),
        (
            _world(places=(Place('say "hi"', 1.0, 1.0),)),
            Problem('say "hi"', "a place name may not contain a double quote or a line break"),
        ),
        (_world(places=(Place("P", float("inf"), 1.0),)), Problem("P", "point (inf, 1.0) is not finite")),
        (
            _world(doors=(Door("d", (1.0, 1.0), (2.0, 1.0), "ajar"),)),  # type: ignore[arg-type]
            Problem("d", "door state must be open, closed or unknown, found 'ajar'"),
        ),
    ],
)
def test_world_13_problems_on_models(world: World, expected: Problem) -> None:
    """WORLD-13: problems() reports each rule on a model built without source text."""
    assert problems(world) == [expected]


def test_world_13_valid_model_has_no_problems() -> None:
    """WORLD-13: a valid world has no problems; one Problem per faulty item otherwise."""
    good = _world(
        places=(Place("P", 1.0, 1.0),),
        obstacles=(Wall("w", (0.0, 0.0), (10.0, 10.0)), Cylinder("c", (5.0, 5.0), 1.0)),
        regions=(Region("r", "ramp", ((0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)), 1.0),),
    )
    assert problems(good) == []
    bad = _world(obstacles=(Wall("w", (1.0, 1.0), (1.0, 1.0)), Cylinder("c", (1.0, 1.0), -1.0)))
    assert [p.item for p in problems(bad)] == ["w", "c"]


def test_world_7_exact_geometry_near_degenerate() -> None:
    """WORLD-7: segment contact is decided exactly, not within a float tolerance."""
    a, b = (0.0, 0.0), (1.0, 1.0)
    assert segments_meet(a, b, (0.5, 0.5), (2.0, 0.0))  # touches at a point on a-b
    assert not segments_meet(a, b, (0.5, 0.5 - 1e-12), (2.0, 0.0))
    assert segments_meet(a, b, (1.0, 1.0), (3.0, 3.0))  # collinear, sharing an end
    assert not segments_meet(a, b, (1.0 + 1e-15, 1.0 + 1e-15), (3.0, 3.0))
