"""Rendering: every bundled map draws to PNG and SVG; what draw_world puts on the axes; no pyplot state."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_hex
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon

from ark.errors import InvalidArgument
from ark.world import render, rosmap
from ark.world.loading import load_map
from ark.world.model import Door
from ark.world.parser import load_world

MAPS = Path(__file__).resolve().parents[2] / "maps"
ARK_MAPS = sorted(MAPS.glob("*.ark"))
ROS_MAPS = sorted(MAPS.glob("ros/*/*.yaml"))


def _axes() -> tuple[Figure, object]:
    fig = Figure()
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot(1, 1, 1)


def test_maps1_bundled_maps_present() -> None:
    """MAPS-1: the bundled maps the project promises are all there."""
    names = {p.name for p in ARK_MAPS}
    assert {"york-lab.ark", "uoft-ai-lab.ark", "industrial-bay.ark", "maze.ark"} <= names
    assert len(ROS_MAPS) == 3


@pytest.mark.parametrize("path", ARK_MAPS + ROS_MAPS, ids=lambda p: p.name if p.suffix == ".ark" else p.parent.name)
def test_maps1_every_bundled_map_renders_png_and_svg(path: Path, tmp_path: Path) -> None:
    """MAPS-1 / REND-1: each bundled map loads and renders to a real PNG and a real SVG."""
    loaded = load_map(path)
    png = render.render_map(loaded, tmp_path / "m.png")
    svg = render.render_map(loaded, tmp_path / "m.svg", title="t")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    head = svg.read_text()[:2000]
    assert "<svg" in head


def test_rend1_suffix_checked() -> None:
    """REND-1: an output that is neither .png nor .svg is an InvalidArgument, before any drawing."""
    w = load_world(MAPS / "york-lab.ark")
    with pytest.raises(InvalidArgument, match=r"\.png or \.svg"):
        render.render_map(w, "/nonexistent/dir/m.jpg")


def test_rend2_world_contents_drawn() -> None:
    """REND-2: one line per wall, a circle per cylinder, a shaded polygon per region, labels per place, 1 m grid."""
    w = load_world(MAPS / "york-lab.ark")
    _, ax = _axes()
    render.draw_world(ax, w)  # type: ignore[arg-type]
    lines = ax.lines  # type: ignore[attr-defined]
    walls = [ln for ln in lines if ln.get_color() == "black" and len(ln.get_xdata()) == 2]
    assert len(walls) == len(w.walls)
    patches = ax.patches  # type: ignore[attr-defined]
    assert sum(isinstance(p, Circle) for p in patches) == len(w.cylinders)
    polys = [p for p in patches if isinstance(p, Polygon)]
    assert len(polys) == len(w.regions) and all(p.get_hatch() for p in polys)
    texts = [t.get_text() for t in ax.texts]  # type: ignore[attr-defined]
    for place in w.places:
        assert place.name in texts
    assert any(t.startswith("ramp") for t in texts)
    for m in w.landmarks:
        assert f"{m.name} ({m.kind})" in texts
    ticks = ax.xaxis.get_minor_locator().tick_values(23.0, 30.0)  # type: ignore[attr-defined]
    assert np.allclose(np.diff(ticks), 1.0)
    assert ax.get_xlim() == w.x_range and ax.get_ylim() == w.y_range  # type: ignore[attr-defined]


def test_rend2_door_states_distinct() -> None:
    """REND-2: open, closed and unknown doors are drawn in three distinct styles, one line per door."""
    styles = {s: (to_hex(v.color), str(v.linestyle), v.linewidth) for s, v in render.DOOR_STYLES.items()}
    assert len(set(styles.values())) == 3
    w = load_world(MAPS / "york-lab.ark")
    _, ax = _axes()
    render.draw_world(ax, w)  # type: ignore[arg-type]
    for state in ("open", "closed", "unknown"):
        colour = styles[state][0]
        drawn = [ln for ln in ax.lines if to_hex(ln.get_color()) == colour]  # type: ignore[attr-defined]
        doors = [d for d in w.doors if d.state == state]
        assert doors and len(drawn) == len(doors)
        assert sorted((tuple(ln.get_xdata()), tuple(ln.get_ydata())) for ln in drawn) == sorted(
            ((d.start[0], d.end[0]), (d.start[1], d.end[1])) for d in doors)


def test_rend2_draw_world_reusable_overlay(tmp_path: Path) -> None:
    """REND-2: make_figure returns axes another layer can draw on before saving."""
    from dataclasses import replace

    w = load_world(MAPS / "york-lab.ark")
    w = replace(w, doors=(*w.doors, Door("extra", (23.5, 20.0), (24.5, 20.0), "closed")))
    fig, ax = render.make_figure(w, title="overlay")
    before = len(ax.lines)
    ax.plot([33.4, 37.5, 38.4], [17.0, 15.5, 20.5], color="magenta")
    assert len(ax.lines) == before + 1
    out = render.save_figure(fig, tmp_path / "sub" / "o.svg")
    assert "<svg" in out.read_text()[:2000]


def test_rend2_raster_drawn_with_classes() -> None:
    """REND-2: draw_raster shows free, unknown and occupied cells as three values, row 0 at the bottom."""
    r = rosmap.load(MAPS / "ros" / "turtlebot3_world" / "map.yaml")
    _, ax = _axes()
    render.draw_raster(ax, r)  # type: ignore[arg-type]
    (image,) = ax.images  # type: ignore[attr-defined]
    data = np.asarray(image.get_array())
    assert (data == 2).sum() == r.occupied.sum() and (data == 1).sum() == r.unknown.sum()
    assert image.origin == "lower"
    assert image.get_extent() == [r.x_range[0], r.x_range[1], r.y_range[0], r.y_range[1]]


def test_rend1_no_pyplot(tmp_path: Path) -> None:
    """REND-1: rendering never imports pyplot (no global figure state)."""
    code = (
        "import sys; from ark.world.loading import load_map; from ark.world.render import render_map; "
        f"render_map(load_map({str(MAPS / 'york-lab.ark')!r}), {str(tmp_path / 'x.png')!r}); "
        "print('matplotlib.pyplot' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
