"""The canonical text of a world: what ``parse_world`` reads back to an equal ``World``.

Lengths are printed in metres (``unit meter;`` always) with ``repr``, which round-trips every finite
float exactly. Items come grouped by kind (places, obstacles, landmarks, regions, doors), each group
in model order; door state is always written.
"""

from __future__ import annotations

import math

from ark.errors import InvalidArgument
from ark.world.model import Cylinder, Point, Wall, World
from ark.world.validate import IDENT

__all__ = ["print_world"]


def _num(v: float) -> str:
    if not math.isfinite(v):
        raise InvalidArgument(f"cannot print the non-finite number {v!r}")
    return repr(float(v))


def _pt(p: Point) -> str:
    return f"({_num(p[0])}, {_num(p[1])})"


def _ident(name: str) -> str:
    if not IDENT.fullmatch(name):
        raise InvalidArgument(f"cannot print {name!r}: not an identifier")
    return name


def _range(low: float, high: float) -> str:
    return f"{_num(low)} to {_num(high)}"


def print_world(world: World) -> str:
    """The canonical world-language text of ``world`` (ends with a newline).

    Raises ``InvalidArgument`` when the world holds something the language cannot spell: a name that
    is not an identifier, a place label with a double quote or line break, a non-finite number.
    """
    out = [
        f"landscape {_ident(world.landscape)};",
        "unit meter;",
        f"width {_range(*world.x_range)};",
        f"height {_range(*world.y_range)};",
    ]
    if world.elevation is not None:
        out.append(f"elevation {_range(*world.elevation)};")
    out.append("begin")
    for p in world.places:
        if any(c in p.name for c in '"\r\n'):
            raise InvalidArgument(f"cannot print place name {p.name!r}: it holds a double quote or line break")
        out.append(f'  name {_pt((p.x, p.y))} "{p.name}";')
    for o in world.obstacles:
        if isinstance(o, Wall):
            out += [f"  obstacle {_ident(o.name)}: wall;", f"    extent {_pt(o.start)} to {_pt(o.end)};"]
        elif isinstance(o, Cylinder):
            out += [
                f"  obstacle {_ident(o.name)}: cylinder;",
                f"    center {_pt(o.center)};",
                f"    radius {_num(o.radius)};",
            ]
        if o.elevation is not None:
            out.append(f"    elevation {_range(*o.elevation)};")
        out.append("  end;")
    for m in world.landmarks:
        out += [f"  landmark {_ident(m.name)}: {_ident(m.kind)};", f"    position {_pt(m.position)};"]
        if m.elevation is not None:
            out.append(f"    elevation {_range(*m.elevation)};")
        out.append("  end;")
    for r in world.regions:
        if not r.polygon:
            raise InvalidArgument(f"cannot print region {r.name!r}: its polygon has no points")
        out += [
            f"  region {_ident(r.name)}: {_ident(r.kind)};",
            f"    polygon {', '.join(_pt(p) for p in r.polygon)};",
            f"    cost {_num(r.cost)};",
            "  end;",
        ]
    for d in world.doors:
        out += [
            f"  door {_ident(d.name)};",
            f"    extent {_pt(d.start)} to {_pt(d.end)};",
            f"    state {d.state};",
            "  end;",
        ]
    out.append("end.")
    return "\n".join(out) + "\n"
