"""Drawing maps with matplotlib, in the style of the paper's Figure 2 (a plan with a 1 m grid).

No pyplot state is touched: figures are ``matplotlib.figure.Figure`` objects on the Agg canvas, so this is
safe in tests, servers and threads. The drawing functions take an ``Axes`` so other layers (planned paths,
simulated runs) can draw on top of a map::

    fig, ax = make_figure(world, title="plan")
    ax.plot(xs, ys)            # e.g. a path
    save_figure(fig, "plan.svg")
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Polygon
from matplotlib.ticker import MultipleLocator

from ark.errors import InvalidArgument
from ark.world.model import DoorState, World
from ark.world.raster import OccupancyRaster

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["DOOR_STYLES", "FORMATS", "WALL_STYLE", "LineStyle", "draw_grid", "draw_raster", "draw_world",
           "make_figure", "render_map", "save_figure"]

FORMATS = (".png", ".svg")

@dataclass(frozen=True, slots=True)
class LineStyle:
    """How a kind of line (a wall, a door in some state) is drawn."""

    color: str
    linestyle: Literal["-", "--", ":"] | tuple[float, tuple[float, ...]]
    linewidth: float

    def line(self, xs: Sequence[float], ys: Sequence[float], *, label: str | None = None, zorder: float = 3) -> Line2D:
        """A ``Line2D`` in this style (not yet on any axes)."""
        return Line2D(xs, ys, color=self.color, linestyle=self.linestyle, linewidth=self.linewidth, label=label,
                      solid_capstyle="round", zorder=zorder)


# One line style per door state, so open, closed and unknown doors read apart even in greyscale.
DOOR_STYLES: dict[DoorState, LineStyle] = {
    "open": LineStyle("#2e8b3d", (0, (2, 2)), 2.0),
    "closed": LineStyle("#c0392b", "-", 4.0),
    "unknown": LineStyle("#e08e0b", (0, (1, 1.5)), 3.0),
}
WALL_STYLE = LineStyle("black", "-", 1.6)
_REGION_FACE = {"ramp": "#f4d03f", "rough": "#a0a0a0"}
_REGION_HATCH = {"ramp": "//", "rough": "xx"}


# Beyond this span a 1 m grid would be more lines than pixels (and millions of artists on a 1000 km map).
_MAX_GRID_SPAN = 200.0


def _grid_steps(span: float) -> tuple[float, float]:
    """(labelled tick step, grid step): a 1 m grid up to ``_MAX_GRID_SPAN``, else the labelled step.

    Labels thin out on big maps so there are at most about 16 of them; both steps bound the artists drawn.
    """
    major = 1.0 if span <= 12 else 5.0 if span <= 80 else 10.0 * math.ceil(span / 160)
    return major, 1.0 if span <= _MAX_GRID_SPAN else major


def draw_grid(ax: Axes, x_range: tuple[float, float], y_range: tuple[float, float]) -> None:
    """Fix the axes to the given bounds (equal aspect, metres) and overlay a 1 m square grid."""
    ax.set_xlim(*x_range)
    ax.set_ylim(*y_range)
    ax.set_aspect("equal")
    major, minor = _grid_steps(max(x_range[1] - x_range[0], y_range[1] - y_range[0]))
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(MultipleLocator(major))
        axis.set_minor_locator(MultipleLocator(minor))
    ax.grid(which="both", color="#c8d3e0", linewidth=0.4, zorder=0)
    ax.set_axisbelow(True)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.tick_params(labelsize=7)


def draw_world(ax: Axes, world: World, *, labels: bool = True) -> None:
    """Draw ``world`` on ``ax``: grid, shaded regions, walls, cylinders, doors by state, landmarks, places.

    ``labels=False`` leaves out the text (place names, region kinds) for busy overlays.
    """
    draw_grid(ax, world.x_range, world.y_range)
    span = max(world.width, world.height)
    font = 7 if span <= 30 else 6 if span <= 60 else 5

    for region in world.regions:
        ax.add_patch(Polygon(region.polygon, closed=True, facecolor=_REGION_FACE.get(region.kind, "#d7bde2"),
                             edgecolor="#7f6a00", alpha=0.55, hatch=_REGION_HATCH.get(region.kind, ".."),
                             linewidth=0.6, zorder=1))
        if labels:
            cx = sum(p[0] for p in region.polygon) / len(region.polygon)
            cy = sum(p[1] for p in region.polygon) / len(region.polygon)
            ax.text(cx, cy, f"{region.kind}\n×{region.cost:g}", ha="center", va="center", fontsize=font - 1,
                    color="#5b4a00", zorder=5)

    for wall in world.walls:
        ax.add_line(WALL_STYLE.line([wall.start[0], wall.end[0]], [wall.start[1], wall.end[1]]))
    for cyl in world.cylinders:
        ax.add_patch(Circle(cyl.center, cyl.radius, facecolor="#555555", edgecolor="black", linewidth=0.8, zorder=3))

    for door in world.doors:
        ax.add_line(DOOR_STYLES[door.state].line([door.start[0], door.end[0]], [door.start[1], door.end[1]], zorder=4))

    for mark in world.landmarks:
        ax.plot(*mark.position, marker="*", markersize=8, color="#8e44ad", markeredgecolor="black",
                markeredgewidth=0.4, zorder=6)
        if labels:
            ax.annotate(f"{mark.name} ({mark.kind})", mark.position, xytext=(4, -8), textcoords="offset points",
                        fontsize=font - 1, color="#6c3483", zorder=6)

    for place in world.places:
        ax.plot(place.x, place.y, marker="o", markersize=4, color="#1f4e9e", zorder=7)
        if labels:
            ax.annotate(place.name, (place.x, place.y), xytext=(4, 3), textcoords="offset points", fontsize=font,
                        color="#1f4e9e", weight="bold", zorder=7)

    handles: list[Line2D | Patch] = [WALL_STYLE.line([], [], label="wall")]
    handles += [style.line([], [], label=f"door ({state})")
                for state, style in DOOR_STYLES.items() if any(d.state == state for d in world.doors)]
    handles += [Patch(facecolor=_REGION_FACE.get(k, "#d7bde2"), hatch=_REGION_HATCH.get(k, ".."), alpha=0.55,
                      label=k) for k in dict.fromkeys(r.kind for r in world.regions)]
    if world.cylinders:
        handles.append(Line2D([], [], linestyle="", marker="o", markersize=8, color="#555555",
                              markeredgecolor="black", label="cylinder"))
    if world.landmarks:
        handles.append(Line2D([], [], linestyle="", marker="*", markersize=8, color="#8e44ad",
                              markeredgecolor="black", markeredgewidth=0.4, label="landmark"))
    if world.places:
        handles.append(Line2D([], [], linestyle="", marker="o", markersize=4, color="#1f4e9e", label="place"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)


def draw_raster(ax: Axes, raster: OccupancyRaster) -> None:
    """Draw an occupancy raster on ``ax``: free white, occupied black, unknown grey, with a 1 m grid."""
    cells = np.where(raster.occupied, 2, np.where(raster.unknown, 1, 0))
    cmap = ListedColormap(["white", "#b4b4b4", "black"])
    x0, x1 = raster.x_range
    y0, y1 = raster.y_range
    ax.imshow(cells, origin="lower", extent=(x0, x1, y0, y1), cmap=cmap, vmin=0, vmax=2, interpolation="nearest",
              zorder=1)
    draw_grid(ax, (x0, x1), (y0, y1))
    ax.grid(which="both", color="#7fa7d6", linewidth=0.3, alpha=0.6)
    ax.set_axisbelow(False)  # the image would hide a grid drawn beneath it
    ax.legend(handles=[Patch(facecolor=c, edgecolor="black", label=n) for c, n in
                       (("white", "free"), ("#b4b4b4", "unknown"), ("black", "occupied"))],
              loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)


def make_figure(map_: World | OccupancyRaster, *, title: str | None = None) -> tuple[Figure, Axes]:
    """A new figure sized to the map's aspect, with ``map_`` drawn on its single axes."""
    x_range, y_range = map_.x_range, map_.y_range
    width, height = x_range[1] - x_range[0], y_range[1] - y_range[0]
    scale = 11.0 / max(width, height)
    fig = Figure(figsize=(max(4.0, width * scale) + 2.2, max(3.0, height * scale) + 0.8), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    if isinstance(map_, World):
        draw_world(ax, map_)
        default = map_.landscape
    else:
        draw_raster(ax, map_)
        source = Path(map_.source)
        default = f"{source.parent.name}/{source.name}" if source.parent.name else source.name
    ax.set_title(default if title is None else title, fontsize=10)
    fig.tight_layout()
    return fig, ax


def save_figure(fig: Figure, out_path: str | Path) -> Path:
    """Write ``fig`` to ``out_path`` (``.png`` or ``.svg``, chosen by the suffix), creating its folder."""
    out = Path(out_path)
    if out.suffix.lower() not in FORMATS:
        raise InvalidArgument(f"output must end in .png or .svg, got {out.name!r}")
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, format=out.suffix.lower()[1:])
    return out


def render_map(map_: World | OccupancyRaster, out_path: str | Path, *, title: str | None = None) -> Path:
    """Render a vector world or an occupancy raster to a ``.png`` or ``.svg`` file; returns the path written."""
    out = Path(out_path)
    if out.suffix.lower() not in FORMATS:  # checked before drawing, so a bad name costs nothing
        raise InvalidArgument(f"output must end in .png or .svg, got {out.name!r}")
    fig, _ = make_figure(map_, title=title)
    return save_figure(fig, out)
