"""Hypothesis strategies for valid worlds of every item kind (``worlds()``), and the positioned-error check."""

from __future__ import annotations

import math

from hypothesis import strategies as st

from ark.errors import MapError
from ark.world.model import DOOR_STATES, Cylinder, Door, Landmark, Place, Point, Region, Wall, World
from ark.world.validate import polygon_defect

__all__ = ["assert_inside", "identifiers", "worlds"]

# Keywords are legal identifiers wherever the grammar expects an identifier; draw them often.
_KEYWORDS = ["end", "begin", "wall", "Door", "REGION", "name", "to", "state", "open", "meter", "cost"]


def identifiers() -> st.SearchStrategy[str]:
    """Identifiers of the language, keywords included."""
    return st.one_of(st.sampled_from(_KEYWORDS), st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,8}", fullmatch=True))


_labels = st.text(st.characters(exclude_characters='"\r\n', exclude_categories=("Cs",)), max_size=12)


@st.composite
def _star_polygon(draw: st.DrawFn, point: st.SearchStrategy[Point]) -> tuple[Point, ...]:
    # Points sorted by angle around their centroid make a simple polygon unless degenerate; those are filtered.
    pts = draw(st.lists(point, min_size=3, max_size=7, unique=True))
    cx = math.fsum(p[0] for p in pts) / len(pts)
    cy = math.fsum(p[1] for p in pts) / len(pts)
    pts.sort(key=lambda p: math.atan2(p[1] - cy, p[0] - cx))
    polygon = tuple(pts)
    if polygon_defect(polygon) is not None:
        # A degenerate draw falls back on the bounding rectangle of the points when it has area.
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        rect = ((min(xs), min(ys)), (max(xs), min(ys)), (max(xs), max(ys)), (min(xs), max(ys)))
        draw(st.just(rect).filter(lambda r: polygon_defect(r) is None))
        polygon = rect
    return polygon


def _range(low: float, high: float) -> st.SearchStrategy[tuple[float, float]]:
    return st.tuples(st.floats(low, high), st.floats(low, high)).map(lambda t: (min(t), max(t)))


def worlds(*, max_items: int = 4) -> st.SearchStrategy[World]:
    """Valid ``World`` values (``problems(w) == []``) with up to ``max_items`` items of each kind."""
    if not isinstance(max_items, int) or max_items < 0:
        raise ValueError(f"max_items must be an int >= 0, got {max_items!r}")
    return _worlds(max_items)


@st.composite
def _worlds(draw: st.DrawFn, max_items: int) -> World:
    x0 = draw(st.floats(-1e4, 1e4))
    y0 = draw(st.floats(-1e4, 1e4))
    x1 = x0 + draw(st.floats(0.5, 1e4))
    y1 = y0 + draw(st.floats(0.5, 1e4))
    point = st.tuples(st.floats(x0, x1), st.floats(y0, y1))
    elevation = st.none() | _range(-10.0, 10.0)
    segment = st.tuples(point, point).filter(lambda s: s[0] != s[1])

    n = [draw(st.integers(0, max_items)) for _ in range(4)]
    names = draw(st.lists(identifiers(), min_size=sum(n), max_size=sum(n), unique=True))
    it = iter(names)
    obstacles: list[Wall | Cylinder] = []
    for _ in range(n[0]):
        if draw(st.booleans()):
            a, b = draw(segment)
            obstacles.append(Wall(next(it), a, b, draw(elevation)))
        else:
            radius = draw(st.floats(min_value=0.0, max_value=100.0, exclude_min=True))
            obstacles.append(Cylinder(next(it), draw(point), radius, draw(elevation)))
    landmarks = [Landmark(next(it), draw(identifiers()), draw(point), draw(elevation)) for _ in range(n[1])]
    regions = [
        Region(
            next(it),
            draw(st.sampled_from(["ramp", "rough"]) | identifiers()),
            draw(_star_polygon(point)),
            draw(st.floats(1.0, 1e3)),
        )
        for _ in range(n[2])
    ]
    doors = []
    for _ in range(n[3]):
        a, b = draw(segment)
        doors.append(Door(next(it), a, b, draw(st.sampled_from(DOOR_STATES))))
    labels = draw(st.lists(_labels, max_size=max_items, unique=True))
    places = [Place(label, *draw(point)) for label in labels]
    return World(
        landscape=draw(identifiers()),
        x_range=(x0, x1),
        y_range=(y0, y1),
        elevation=draw(elevation),
        places=tuple(places),
        obstacles=tuple(obstacles),
        landmarks=tuple(landmarks),
        regions=tuple(regions),
        doors=tuple(doors),
    )


def assert_inside(err: MapError, text: str) -> None:
    """``err`` has a 1-based line and column inside ``text`` (a column may sit just past a line's end)."""
    lines = text.split("\n")
    assert 1 <= err.line <= len(lines), (err, len(lines))
    assert 1 <= err.column <= len(lines[err.line - 1]) + 1, (err, len(lines[err.line - 1]))
    assert err.message and "Traceback" not in err.message
