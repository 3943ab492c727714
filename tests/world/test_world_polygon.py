"""WORLD-7, WORLD-19: the sweep-line simplicity check agrees with the pairwise check it replaced."""

from __future__ import annotations

import math
from fractions import Fraction

from hypothesis import given, settings
from hypothesis import strategies as st

from ark.world.model import Point
from ark.world.validate import orientation, polygon_defect, polygon_defect_pairwise


def _agree(polygon: tuple[Point, ...]) -> None:
    sweep, pairwise = polygon_defect(polygon), polygon_defect_pairwise(polygon)
    assert (sweep is None) == (pairwise is None), (polygon, sweep, pairwise)
    if pairwise is not None and "coincide" in pairwise:
        assert sweep == pairwise


# Small integer grids make collinear edges, vertices on edges, vertical edges and touching corners common.
_grid_points = st.integers(0, 4).flatmap(
    lambda g: st.tuples(st.integers(0, max(g, 1)), st.integers(0, max(g, 1))).map(lambda t: (float(t[0]), float(t[1])))
)


@settings(max_examples=1500, deadline=None)
@given(st.lists(_grid_points, min_size=3, max_size=10))
def test_world_19_agrees_on_degenerate_grid_polygons(points: list[Point]) -> None:
    """WORLD-19: on polygons over tiny grids (every degeneracy) the sweep finds a defect iff the pairwise check does."""
    _agree(tuple(points))


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.floats(-10, 10), st.floats(-10, 10)), min_size=3, max_size=30))
def test_world_19_agrees_on_random_float_polygons(points: list[Point]) -> None:
    """WORLD-19: on random float polygons the two checks agree."""
    _agree(tuple(points))


@st.composite
def _star_polygons(draw: st.DrawFn) -> tuple[Point, ...]:
    n = draw(st.integers(3, 60))
    radii = draw(st.lists(st.floats(0.5, 2.0), min_size=n, max_size=n))
    poly = tuple((r * math.cos(2 * math.pi * i / n), r * math.sin(2 * math.pi * i / n)) for i, r in enumerate(radii))
    if draw(st.booleans()):  # one vertex moved anywhere: often a crossing, sometimes still simple
        k = draw(st.integers(0, n - 1))
        moved = (draw(st.floats(-2, 2)), draw(st.floats(-2, 2)))
        poly = (*poly[:k], moved, *poly[k + 1:])
    return poly


@settings(max_examples=300, deadline=None)
@given(_star_polygons())
def test_world_19_agrees_on_stars(polygon: tuple[Point, ...]) -> None:
    """WORLD-19: on star polygons (simple) and stars with one vertex moved, the two checks agree."""
    _agree(polygon)


def test_world_19_large_polygons() -> None:
    """WORLD-19: a 4,000-vertex simple star is simple; moving one vertex across the middle is found."""
    n = 4000
    star = tuple(
        (math.cos(2 * math.pi * i / n) * (1 + 0.3 * (i % 2)), math.sin(2 * math.pi * i / n) * (1 + 0.3 * (i % 2)))
        for i in range(n)
    )
    assert polygon_defect(star) is None
    broken = (*star[:100], (-1.2, 0.01), *star[101:])
    assert polygon_defect(broken) is not None and "cross" in str(polygon_defect(broken))


def test_world_7_orientation_is_exact() -> None:
    """WORLD-7: the float filter falls back on rationals where the float sign is not certain."""
    assert orientation((0.0, 0.0), (1.0, 1.0), (0.5, 0.5)) == 0
    assert orientation((0.0, 0.0), (1.0, 1.0), (0.5, math.nextafter(0.5, 1.0))) == 1
    for k in range(-3, 4):  # points around a line of non-representable slope: compare with the rational sign
        p = (0.7, math.nextafter(0.7, 2.0) if k > 0 else math.nextafter(0.7, 0.0) if k < 0 else 0.7)
        exact = (Fraction(0.3) - Fraction(0.1)) * (Fraction(p[1]) - Fraction(0.1)) - (Fraction(0.3) - Fraction(0.1)) * (
            Fraction(p[0]) - Fraction(0.1)
        )
        assert orientation((0.1, 0.1), (0.3, 0.3), p) == (exact > 0) - (exact < 0)
    tiny = 5e-324
    assert orientation((0.0, 0.0), (tiny, 0.0), (0.0, tiny)) == 1
