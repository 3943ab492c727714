"""Semantic rules of the world language, checked on the model alone (no source text needed).

The parser calls ``located_problems`` and reports the first problem at the offending item's source
position; the map editor calls ``problems`` on worlds it builds from JSON. Every length and coordinate
must be finite and at most ``MAX_COORDINATE`` metres in magnitude. Geometry tests (polygon
self-intersection) are exact: an orientation's float value decides only where its error bound allows,
otherwise it is computed over ``Fraction``.
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from fractions import Fraction

from ark.world.model import DOOR_STATES, MAX_COORDINATE, MAX_COST, Cylinder, Point, Wall, World

__all__ = [
    "IDENT",
    "Locus",
    "Problem",
    "located_problems",
    "orientation",
    "polygon_defect",
    "polygon_defect_pairwise",
    "problems",
    "segments_meet",
]

# The language's identifiers; names and kinds must match so the printed text parses back.
IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


@dataclass(frozen=True, slots=True)
class Problem:
    """A semantic problem: ``item`` is the identifier or place label at fault, ``None`` for the header."""

    item: str | None
    message: str

    def __str__(self) -> str:
        return f"{self.item}: {self.message}" if self.item is not None else self.message


@dataclass(frozen=True, slots=True)
class Locus:
    """Where a problem sits in the model: a header field (``landscape``, ``width``, ``height``,
    ``elevation``) with index 0, or the ``index``-th entry of an item tuple (``places``, ``obstacles``,
    ``landmarks``, ``regions``, ``doors``)."""

    field: str
    index: int = 0


def _fmt(p: Point) -> str:
    return f"({p[0]!r}, {p[1]!r})"


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def _bounded(*values: float) -> bool:
    """Finite and within the language's limit on lengths and coordinates (``MAX_COORDINATE`` metres)."""
    return all(math.isfinite(v) and abs(v) <= MAX_COORDINATE for v in values)


_LIMIT = f"|value| <= {MAX_COORDINATE:g} m"


def _cross(o: Point, a: Point, b: Point) -> Fraction:
    ox, oy = Fraction(o[0]), Fraction(o[1])
    return (Fraction(a[0]) - ox) * (Fraction(b[1]) - oy) - (Fraction(a[1]) - oy) * (Fraction(b[0]) - ox)


def _sign(v: Fraction) -> int:
    return (v > 0) - (v < 0)


# Shewchuk's error bound for the float orientation determinant: beyond it the float sign is the exact sign.
_ORIENT_BOUND = (3.0 + 16.0 * sys.float_info.epsilon) * sys.float_info.epsilon


def orientation(o: Point, a: Point, b: Point) -> int:
    """The exact sign of the cross product (a - o) x (b - o): 1 left turn, -1 right turn, 0 collinear.

    A float evaluation decides whenever its error bound allows (nearly always); otherwise the sign is
    computed over rationals, so the answer is exact for every pair of finite floats.
    """
    if b in (o, a) or a == o:
        return 0
    left = (a[0] - o[0]) * (b[1] - o[1])
    right = (a[1] - o[1]) * (b[0] - o[0])
    det = left - right
    # The absolute term covers products that fell into the subnormal range.
    if abs(det) > _ORIENT_BOUND * (abs(left) + abs(right)) + 1e-300 and math.isfinite(det):
        return 1 if det > 0 else -1
    return _sign(_cross(o, a, b))


def _on_segment(a: Point, b: Point, p: Point) -> bool:
    """``p`` (already collinear with a-b) lies within the segment's bounding box."""
    return min(a[0], b[0]) <= p[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= p[1] <= max(a[1], b[1])


def _boxes_meet(a: Point, b: Point, c: Point, d: Point) -> bool:
    return max(min(a[0], b[0]), min(c[0], d[0])) <= min(max(a[0], b[0]), max(c[0], d[0])) and max(
        min(a[1], b[1]), min(c[1], d[1])
    ) <= min(max(a[1], b[1]), max(c[1], d[1]))


def segments_meet(a: Point, b: Point, c: Point, d: Point) -> bool:
    """Whether closed segments a-b and c-d share at least one point (exact)."""
    if not _boxes_meet(a, b, c, d):
        return False
    d1, d2 = orientation(c, d, a), orientation(c, d, b)
    d3, d4 = orientation(a, b, c), orientation(a, b, d)
    if d1 * d2 < 0 and d3 * d4 < 0:
        return True
    return (
        (d1 == 0 and _on_segment(c, d, a))
        or (d2 == 0 and _on_segment(c, d, b))
        or (d3 == 0 and _on_segment(a, b, c))
        or (d4 == 0 and _on_segment(a, b, d))
    )


def _folds_back(shared: Point, p: Point, q: Point) -> bool:
    """Adjacent edges shared-p and shared-q overlap beyond ``shared`` (collinear, pointing the same way)."""
    return orientation(shared, p, q) == 0 and (
        (Fraction(p[0]) - Fraction(shared[0])) * (Fraction(q[0]) - Fraction(shared[0]))
        + (Fraction(p[1]) - Fraction(shared[1])) * (Fraction(q[1]) - Fraction(shared[1]))
        > 0
    )


def _repeated_vertex(polygon: Sequence[Point]) -> str | None:
    seen: dict[Point, int] = {}
    for i, v in enumerate(polygon):
        if v in seen:
            return f"is self-intersecting: points {seen[v] + 1} and {i + 1} coincide at {_fmt(v)}"
        seen[v] = i
    return None


def polygon_defect_pairwise(polygon: tuple[Point, ...]) -> str | None:
    """``polygon_defect`` by testing every pair of edges: O(n^2), the reference the sweep is checked against."""
    n = len(polygon)
    repeated = _repeated_vertex(polygon)
    if repeated:
        return repeated
    edges = [(polygon[i], polygon[(i + 1) % n]) for i in range(n)]
    for i in range(n):
        a, b = edges[i]
        for j in range(i + 1, n):
            c, d = edges[j]
            if j == i + 1 or (i == 0 and j == n - 1):
                # Adjacent edges share one vertex; they may only meet there, so folding back is a defect.
                shared, p, q = (b, a, d) if j == i + 1 else (a, b, c)
                if _folds_back(shared, p, q):
                    return f"is self-intersecting: edges {i + 1} and {j + 1} overlap"
            elif segments_meet(a, b, c, d):
                return f"is self-intersecting: edges {i + 1} and {j + 1} cross"
    return None


class _Edge:
    """A polygon edge in the sweep: ``left`` is its lexicographically smaller end, ``index`` its 0-based number."""

    __slots__ = ("dx", "dy", "index", "left", "lx", "ly", "right")

    def __init__(self, index: int, p: Point, q: Point) -> None:
        self.index = index
        self.left, self.right = (p, q) if p < q else (q, p)
        self.lx, self.ly = self.left
        self.dx = self.right[0] - self.lx
        self.dy = self.right[1] - self.ly

    def side(self, p: Point) -> int:
        """``orientation(left, right, p)``, with the float filter inlined (the sweep's hot path)."""
        t1 = self.dx * (p[1] - self.ly)
        t2 = self.dy * (p[0] - self.lx)
        det = t1 - t2
        if abs(det) > _ORIENT_BOUND * (abs(t1) + abs(t2)) + 1e-300:
            return 1 if det > 0 else -1
        return orientation(self.left, self.right, p)

    def below(self, other: _Edge) -> bool:
        """Whether this edge lies below ``other`` where both span the sweep line (they do not cross)."""
        if self.left == other.left:
            return other.side(self.right) < 0
        if other.left < self.left:
            return (other.side(self.left) or other.side(self.right)) < 0
        return (self.side(other.left) or self.side(other.right)) > 0


def _position(status: list[_Edge], edge: _Edge, point: Point) -> int:
    """The index of the first edge in ``status`` not below ``edge``, which passes through the sweep ``point``.

    Every edge on the sweep line spans ``point``, so the side of ``point`` decides unless it lies on the
    edge; only then is the full comparison needed. The float filter is inlined: this is the hot loop.
    """
    px, py = point
    bound = _ORIENT_BOUND
    lo, hi = 0, len(status)
    while lo < hi:
        mid = (lo + hi) // 2
        t = status[mid]
        t1 = t.dx * (py - t.ly)
        t2 = t.dy * (px - t.lx)
        det = t1 - t2
        margin = bound * (abs(t1) + abs(t2)) + 1e-300
        if det > margin:
            below = True
        elif det < -margin:
            below = False
        else:
            below = t is not edge and t.below(edge)
        if below:
            lo = mid + 1
        else:
            hi = mid
    return lo


def polygon_defect(polygon: tuple[Point, ...]) -> str | None:
    """Why ``polygon`` (>= 3 points) is not a simple polygon, or ``None`` when it is.

    Repeated vertices and adjacent edges folding back are found in one pass; any other contact between
    two edges by a Shamos-Hoey sweep in lexicographic (x, then y) order: O(n log n) exact orientation
    tests, since an intersection exists only if two edges that are neighbours on the sweep line at some
    event meet. The status is a Python list kept sorted by binary search (its insertions are memory moves).
    """
    n = len(polygon)
    repeated = _repeated_vertex(polygon)
    if repeated:
        return repeated
    for i in range(n):
        if _folds_back(polygon[i], polygon[i - 1], polygon[(i + 1) % n]):
            first, second = sorted(((i - 1) % n, i))
            return f"is self-intersecting: edges {first + 1} and {second + 1} overlap"
    edges = [_Edge(i, polygon[i], polygon[(i + 1) % n]) for i in range(n)]

    def crossing(e: _Edge, f: _Edge) -> str | None:
        gap = abs(e.index - f.index)
        if gap == 1 or gap == n - 1:  # neighbours share a vertex and do not fold back (checked above)
            return None
        if segments_meet(e.left, e.right, f.left, f.right):
            first, second = sorted((e.index, f.index))
            return f"is self-intersecting: edges {first + 1} and {second + 1} cross"
        return None

    # Each vertex is one event: the edges ending there leave the status, then those starting there enter.
    events = sorted(range(n), key=polygon.__getitem__)
    status: list[_Edge] = []
    for v in events:
        point = polygon[v]
        incident = (edges[v - 1], edges[v])
        for e in incident:
            if e.right == point:
                at = _position(status, e, point)
                if at >= len(status) or status[at] is not e:  # order ties between touching edges
                    at = status.index(e)
                status.pop(at)
                if 0 < at < len(status):
                    found = crossing(status[at - 1], status[at])
                    if found:
                        return found
        for e in incident:
            if e.left == point:
                lo = _position(status, e, point)
                status.insert(lo, e)
                for k in (lo - 1, lo + 1):
                    if 0 <= k < len(status):
                        found = crossing(e, status[k])
                        if found:
                            return found
    return None


def _range_problem(name: str, r: tuple[float, float], strict: bool) -> str | None:
    low, high = r
    if not _finite(low, high):
        return f"{name}: bounds must be finite numbers"
    if not _bounded(low, high):
        return f"{name}: bound {max(low, high, key=abs)!r} m is beyond the limit ({_LIMIT})"
    if strict and low >= high:
        return f"{name}: the low bound {low!r} must be below the high bound {high!r}"
    if not strict and low > high:
        return f"{name}: the low bound {low!r} must not exceed the high bound {high!r}"
    return None


def located_problems(world: World) -> list[tuple[Problem, Locus]]:
    """Every semantic problem of ``world`` with its place in the model, header first, then items by kind."""
    found: list[tuple[Problem, Locus]] = []
    if not IDENT.fullmatch(world.landscape):
        found.append((Problem(None, f"landscape name {world.landscape!r} is not an identifier"), Locus("landscape")))
    for field, r, strict in (("width", world.x_range, True), ("height", world.y_range, True)):
        msg = _range_problem(field, r, strict)
        if msg:
            found.append((Problem(None, msg), Locus(field)))
    if world.elevation is not None:
        msg = _range_problem("elevation", world.elevation, False)
        if msg:
            found.append((Problem(None, msg), Locus("elevation")))
    found += [(p, Locus(f, i)) for f, i, p in _item_problems(world)]
    return found


def problems(world: World) -> list[Problem]:
    """Every semantic problem of ``world`` (empty when it is valid)."""
    return [p for p, _ in located_problems(world)]


def _item_problems(world: World) -> Iterator[tuple[str, int, Problem]]:
    (x0, x1), (y0, y1) = world.x_range, world.y_range
    bounds_ok = _finite(x0, x1, y0, y1)

    def point(p: Point) -> str | None:
        if not _finite(*p):
            return f"point {_fmt(p)} is not finite"
        if not _bounded(*p):
            return f"point {_fmt(p)} is beyond the coordinate limit ({_LIMIT})"
        if bounds_ok and not (x0 <= p[0] <= x1 and y0 <= p[1] <= y1):
            return f"point {_fmt(p)} is outside the world (x {x0!r} to {x1!r}, y {y0!r} to {y1!r})"
        return None

    def points(*ps: Point) -> str | None:
        for p in ps:
            msg = point(p)
            if msg:
                return msg
        return None

    def elevation(r: tuple[float, float] | None) -> str | None:
        return None if r is None else _range_problem("elevation", r, False)

    labels: set[str] = set()
    for i, place in enumerate(world.places):
        msg = None
        if '"' in place.name or "\n" in place.name or "\r" in place.name:
            msg = "a place name may not contain a double quote or a line break"
        elif place.name in labels:
            msg = f"duplicate place name {place.name!r}"
        else:
            msg = point((place.x, place.y))
        labels.add(place.name)
        if msg:
            yield "places", i, Problem(place.name, msg)

    idents: set[str] = set()

    def ident(name: str, kind: str | None = None) -> str | None:
        if not IDENT.fullmatch(name):
            return f"{name!r} is not an identifier"
        if kind is not None and not IDENT.fullmatch(kind):
            return f"kind {kind!r} is not an identifier"
        if name in idents:
            return f"duplicate identifier {name!r}"
        return None

    for i, o in enumerate(world.obstacles):
        msg = ident(o.name)
        if msg is None:
            if isinstance(o, Wall):
                msg = points(o.start, o.end)
                if msg is None and o.start == o.end:
                    msg = f"zero-length wall: both ends are {_fmt(o.start)}"
            elif isinstance(o, Cylinder):
                if not _finite(o.radius) or o.radius <= 0:
                    msg = f"radius must be positive, found {o.radius!r}"
                elif not _bounded(o.radius):
                    msg = f"radius {o.radius!r} m is beyond the limit ({_LIMIT})"
                else:
                    msg = point(o.center)
        msg = msg or elevation(o.elevation)
        idents.add(o.name)
        if msg:
            yield "obstacles", i, Problem(o.name, msg)

    for i, m in enumerate(world.landmarks):
        msg = ident(m.name, m.kind) or point(m.position) or elevation(m.elevation)
        idents.add(m.name)
        if msg:
            yield "landmarks", i, Problem(m.name, msg)

    for i, r in enumerate(world.regions):
        msg = ident(r.name, r.kind)
        if msg is None:
            if len(r.polygon) < 3:
                msg = f"a polygon needs at least 3 points, found {len(r.polygon)}"
            else:
                msg = points(*r.polygon)
                if msg is None:
                    defect = polygon_defect(r.polygon)
                    msg = None if defect is None else f"polygon {defect}"
        if msg is None and (not _finite(r.cost) or r.cost < 1):
            msg = f"cost must be at least 1, found {r.cost!r}"
        if msg is None and r.cost > MAX_COST:
            msg = f"cost {r.cost!r} is beyond the limit of {MAX_COST:g}"
        idents.add(r.name)
        if msg:
            yield "regions", i, Problem(r.name, msg)

    for i, d in enumerate(world.doors):
        msg = ident(d.name) or points(d.start, d.end)
        if msg is None and d.start == d.end:
            msg = f"zero-length door: both ends are {_fmt(d.start)}"
        if msg is None and d.state not in DOOR_STATES:
            msg = f"door state must be open, closed or unknown, found {d.state!r}"
        idents.add(d.name)
        if msg:
            yield "doors", i, Problem(d.name, msg)
