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
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.artist import Artist
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Polygon
from matplotlib.patheffects import withStroke
from matplotlib.ticker import MultipleLocator

from ark.errors import InvalidArgument
from ark.style import HALO, MARKS, Z_LABEL, Mark
from ark.world.model import DoorState, World
from ark.world.raster import OccupancyRaster

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["DOOR_STYLES", "FORMATS", "WALL_STYLE", "area", "draw_grid", "draw_raster", "draw_world", "finish_legend",
           "label", "line", "make_figure", "points", "render_map", "save_figure"]

FORMATS = (".png", ".svg")

# One mark per door state (ark.style), so open, closed and unknown doors read apart even in greyscale.
DOOR_STYLES: dict[DoorState, Mark] = {state: MARKS[f"door-{state}"] for state in ("open", "closed", "unknown")}
WALL_STYLE = MARKS["wall"]
_HALO = [withStroke(linewidth=HALO[1], foreground=HALO[0])]


def line(ax: Axes, mark: str | Mark, xs: Sequence[float], ys: Sequence[float], *, label: str | None = None) -> Line2D:
    """Draw a polyline as ``mark`` (a name in :data:`ark.style.MARKS`), labelled for the legend."""
    m = MARKS[mark] if isinstance(mark, str) else mark
    artist = Line2D(xs, ys, color=m.color, linestyle=m.linestyle, linewidth=m.width, alpha=m.alpha, zorder=m.z,
                    label=m.label if label is None else label, solid_capstyle="round")
    ax.add_line(artist)
    return artist


def points(ax: Axes, mark: str | Mark, xs: Sequence[float], ys: Sequence[float]) -> Line2D:
    """Draw point marks (no joining line) as ``mark``, labelled for the legend."""
    m = MARKS[mark] if isinstance(mark, str) else mark
    artist = Line2D(xs, ys, linestyle="", marker=m.marker, markersize=m.size, color=m.color,
                    markerfacecolor=m.fill, markeredgecolor=m.edge or m.color, markeredgewidth=m.width,
                    zorder=m.z, label=m.label)
    ax.add_line(artist)
    return artist


def area(ax: Axes, mark: str | Mark, polygon: Sequence[tuple[float, float]], *, label: str | None = None) -> Polygon:
    """Draw a filled polygon as ``mark`` (regions, boxes, blockages), labelled for the legend."""
    m = MARKS[mark] if isinstance(mark, str) else mark
    patch = Polygon(polygon, closed=True, facecolor=m.fill, edgecolor=m.color, hatch=m.hatch or None, alpha=m.alpha,
                    linewidth=m.width, zorder=m.z, label=m.label if label is None else label)
    ax.add_patch(patch)
    return patch


def label(ax: Axes, text: str, xy: tuple[float, float], *, color: str, fontsize: float,
          offset: tuple[float, float] = (4, 3), center: bool = False, bold: bool = False) -> None:
    """Write ``text`` at ``xy`` above every mark, on a white halo (readable over sonar hits and paths)."""
    ax.annotate(text, xy, xytext=(0, 0) if center else offset, textcoords="offset points", fontsize=fontsize,
                color=color, weight="bold" if bold else "normal", zorder=Z_LABEL, path_effects=_HALO,
                ha="center" if center else "left", va="center" if center else "baseline")


def finish_legend(ax: Axes, *, extra: Sequence[Artist] = ()) -> None:
    """One legend entry per label drawn on ``ax`` (plus ``extra`` proxies), beside the map."""
    handles, labels = ax.get_legend_handles_labels()
    unique: dict[str, Artist] = {}
    for handle, text in [*zip(handles, labels, strict=True), *((h, h.get_label()) for h in extra)]:
        unique.setdefault(text, handle)
    ax.legend(list(unique.values()), list(unique.keys()), loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7,
              frameon=False)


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
        kind = region.kind if region.kind in ("ramp", "rough") else "other"
        area(ax, f"region-{kind}", region.polygon, label=None if kind != "other" else f"{region.kind} (region)")
        if labels:
            cx = sum(p[0] for p in region.polygon) / len(region.polygon)
            cy = sum(p[1] for p in region.polygon) / len(region.polygon)
            label(ax, f"{region.kind} ×{region.cost:g}", (cx, cy), color=MARKS[f"region-{kind}"].color,
                  fontsize=font - 1, center=True)

    for wall in world.walls:
        line(ax, WALL_STYLE, [wall.start[0], wall.end[0]], [wall.start[1], wall.end[1]])
    pillar = MARKS["cylinder"]
    for cyl in world.cylinders:
        ax.add_patch(Circle(cyl.center, cyl.radius, facecolor=pillar.fill, edgecolor=pillar.color,
                            linewidth=pillar.width, zorder=pillar.z, label=pillar.label))

    for door in world.doors:
        line(ax, DOOR_STYLES[door.state], [door.start[0], door.end[0]], [door.start[1], door.end[1]])

    for m in world.landmarks:
        points(ax, "landmark", [m.position[0]], [m.position[1]])
        if labels:
            label(ax, f"{m.name} ({m.kind})", m.position, color=MARKS["landmark"].color, fontsize=font - 1,
                  offset=(4, -8))

    for place in world.places:
        points(ax, "place", [place.x], [place.y])
        if labels:
            label(ax, place.name, (place.x, place.y), color=MARKS["place"].color, fontsize=font, bold=True)
    finish_legend(ax)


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
    finish_legend(ax, extra=[Patch(facecolor=c, edgecolor="black", label=n) for c, n in
                             (("white", "free"), ("#b4b4b4", "unknown"), ("black", "occupied"))])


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
    fig.savefig(out, format=out.suffix.lower()[1:], bbox_inches="tight")  # keeps the legend beside the map
    return out


def render_map(map_: World | OccupancyRaster, out_path: str | Path, *, title: str | None = None) -> Path:
    """Render a vector world or an occupancy raster to a ``.png`` or ``.svg`` file; returns the path written."""
    out = Path(out_path)
    if out.suffix.lower() not in FORMATS:  # checked before drawing, so a bad name costs nothing
        raise InvalidArgument(f"output must end in .png or .svg, got {out.name!r}")
    fig, _ = make_figure(map_, title=title)
    return save_figure(fig, out)
