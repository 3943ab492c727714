"""The canonical text of a world: what ``parse_world`` reads back to an equal ``World``.

Lengths are printed in metres (``unit meter;`` always) with ``repr``, which round-trips every finite
float exactly. Items come grouped by kind (places, obstacles, landmarks, regions, doors), each group
in model order; door state is always written. ``item_lines`` and ``header_line`` print one part in
any unit, for edits that keep the rest of a file's text (``ark.world.source``).
"""

from __future__ import annotations

import math
from collections.abc import Callable

from ark.errors import InvalidArgument
from ark.world.model import Cylinder, Door, Item, Landmark, Place, Point, Region, Wall, World
from ark.world.validate import IDENT

__all__ = ["header_line", "item_lines", "length_spelling", "print_world"]

Spell = Callable[[float], str]


def _num(v: float) -> str:
    if not math.isfinite(v):
        raise InvalidArgument(f"cannot print the non-finite number {v!r}")
    return repr(float(v))


def length_spelling(scale: float) -> Spell:
    """How a length in metres is written in a file whose unit is ``scale`` metres.

    The shortest ``repr`` of a nearby value in the unit that the parser (``float(text) * scale``) reads back
    to exactly the same metres; when no float in the unit does (some lengths fall between two multiples of a
    foot or an inch), the nearest one, a relative difference of about 1e-16.
    """
    if scale == 1.0:
        return _num

    def spell(v: float) -> str:
        q = v / scale
        _num(q)  # refuses a non-finite length
        candidates = [q]
        up = down = q
        for _ in range(4):
            up, down = math.nextafter(up, math.inf), math.nextafter(down, -math.inf)
            candidates += [up, down]
        exact = [c for c in candidates if c * scale == v]
        return _num(min(exact, key=lambda c: len(repr(c))) if exact else q)

    return spell


def _ident(name: str) -> str:
    if not IDENT.fullmatch(name):
        raise InvalidArgument(f"cannot print {name!r}: not an identifier")
    return name


def _pt(p: Point, spell: Spell) -> str:
    return f"({spell(p[0])}, {spell(p[1])})"


def _range(r: tuple[float, float], spell: Spell) -> str:
    return f"{spell(r[0])} to {spell(r[1])}"


def header_line(name: str, span: tuple[float, float], spell: Spell = _num) -> str:
    """One ``width``, ``height`` or ``elevation`` header line, e.g. ``width 0.0 to 10.0;``."""
    return f"{name} {_range(span, spell)};"


def item_lines(item: Item, spell: Spell = _num) -> list[str]:
    """The lines of one item without indentation: its opening line, its fields and (but places) ``end;``.

    Raises ``InvalidArgument`` when the item holds something the language cannot spell.
    """
    if isinstance(item, Place):
        if any(c in item.name for c in '"\r\n'):
            raise InvalidArgument(f"cannot print place name {item.name!r}: it holds a double quote or line break")
        return [f'name {_pt((item.x, item.y), spell)} "{item.name}";']
    lines: list[str]
    elevation: tuple[float, float] | None = None
    if isinstance(item, Wall):
        lines = [f"obstacle {_ident(item.name)}: wall;", f"extent {_pt(item.start, spell)} to {_pt(item.end, spell)};"]
        elevation = item.elevation
    elif isinstance(item, Cylinder):
        lines = [
            f"obstacle {_ident(item.name)}: cylinder;",
            f"center {_pt(item.center, spell)};",
            f"radius {spell(item.radius)};",
        ]
        elevation = item.elevation
    elif isinstance(item, Landmark):
        lines = [f"landmark {_ident(item.name)}: {_ident(item.kind)};", f"position {_pt(item.position, spell)};"]
        elevation = item.elevation
    elif isinstance(item, Region):
        if not item.polygon:
            raise InvalidArgument(f"cannot print region {item.name!r}: its polygon has no points")
        lines = [
            f"region {_ident(item.name)}: {_ident(item.kind)};",
            f"polygon {', '.join(_pt(p, spell) for p in item.polygon)};",
            f"cost {_num(item.cost)};",
        ]
    elif isinstance(item, Door):
        lines = [
            f"door {_ident(item.name)};",
            f"extent {_pt(item.start, spell)} to {_pt(item.end, spell)};",
            f"state {item.state};",
        ]
    else:
        raise InvalidArgument(f"cannot print {item!r}: not a world item")
    if elevation is not None:
        lines.append(header_line("elevation", elevation, spell))
    return [*lines, "end;"]


def print_world(world: World) -> str:
    """The canonical world-language text of ``world`` (ends with a newline).

    Raises ``InvalidArgument`` when the world holds something the language cannot spell: a name that
    is not an identifier, a place label with a double quote or line break, a non-finite number.
    """
    out = [
        f"landscape {_ident(world.landscape)};",
        "unit meter;",
        header_line("width", world.x_range),
        header_line("height", world.y_range),
    ]
    if world.elevation is not None:
        out.append(header_line("elevation", world.elevation))
    out.append("begin")
    items: list[Item] = [*world.places, *world.obstacles, *world.landmarks, *world.regions, *world.doors]
    for item in items:
        first, *rest = item_lines(item)
        out += ["  " + first, *(("  " if line == "end;" else "    ") + line for line in rest)]
    out.append("end.")
    return "\n".join(out) + "\n"
