"""Every figure ark draws reads on its own: one palette (ark.style) shared by every picture and the editor,
a legend entry for every mark, and text above the marks on a halo."""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from matplotlib.colors import to_hex
from matplotlib.figure import Figure
from matplotlib.image import AxesImage

from ark import style
from ark.cli import main
from ark.world import render

REPO = Path(__file__).resolve().parents[2]
SMALL = """landscape two_doors;
width 0 to 8; height 0 to 5;
begin
  name (1.5, 1.5) "Start"; name (6.5, 1.5) "Goal";
  obstacle south: wall; extent (0, 0) to (8, 0); end;  obstacle east: wall; extent (8, 0) to (8, 5); end;
  obstacle north: wall; extent (8, 5) to (0, 5); end;  obstacle west: wall; extent (0, 5) to (0, 0); end;
  obstacle mid_s: wall; extent (4, 0) to (4, 1); end;  obstacle mid_m: wall; extent (4, 2) to (4, 3.8); end;
  obstacle mid_n: wall; extent (4, 4.8) to (4, 5); end;
  region tray: rough; polygon (5, 3), (6, 3), (6, 4), (5, 4); cost 2; end;
  door door_a; extent (4, 1) to (4, 2); state unknown; end;
  door door_b; extent (4, 3.8) to (4, 4.8); state open; end;
end.
"""


@pytest.fixture
def saved(monkeypatch: pytest.MonkeyPatch) -> Iterator[list[Figure]]:
    """Every figure handed to ``save_figure`` while the test runs (still written to disk)."""
    figures: list[Figure] = []
    original = render.save_figure

    def keep(fig: Figure, out: str | Path) -> Path:
        figures.append(fig)
        return original(fig, out)

    monkeypatch.setattr(render, "save_figure", keep)
    monkeypatch.setattr("ark.sim.plot.save_figure", keep)
    yield figures


def _unlabelled(fig: Figure) -> list[str]:
    """Artists on the map's axes whose label has no legend entry (grid lines and text excepted)."""
    (ax,) = fig.axes
    legend = ax.get_legend()
    assert legend is not None, "no legend"
    entries = {t.get_text() for t in legend.get_texts()}
    missing: list[str] = []
    for artist in [*ax.lines, *ax.patches, *ax.collections]:
        text = artist.get_label()
        if text.startswith("_") or text not in entries:
            missing.append(f"{type(artist).__name__} {text!r}")
    for image in ax.images:
        assert isinstance(image, AxesImage)
        missing += [f"image class {c!r}" for c in ("free", "unknown", "occupied") if c not in entries]
    return missing


def _labels_above_marks(fig: Figure) -> None:
    (ax,) = fig.axes
    top = max((a.get_zorder() for a in [*ax.lines, *ax.patches, *ax.collections, *ax.images]), default=0.0)
    for text in ax.texts:
        assert text.get_zorder() > top, text.get_text()
        assert text.get_path_effects(), f"{text.get_text()!r} has no halo"


def _small_map(tmp_path: Path) -> Path:
    path = tmp_path / "two-doors.ark"
    path.write_text(SMALL, encoding="utf-8")
    return path


FIGURES: dict[str, Callable[[Path], list[str]]] = {
    "show (world)": lambda d: ["show", str(REPO / "maps" / "york-lab.ark"), "-o", str(d / "f.png")],
    "show (ROS raster)": lambda d: ["show", str(REPO / "maps" / "ros" / "turtlebot3_world" / "map.yaml"), "-o",
                                    str(d / "f.png")],
    "plan --plot": lambda d: ["plan", str(_small_map(d)), "--from", "Start", "--to", "Goal", "--plot",
                              str(d / "f.png")],
    "sim --plot (railing)": lambda d: ["sim", str(REPO / "scenarios" / "york-lab-railing.json"), "--duration", "20",
                                       "--plot", str(d / "f.png")],
    "sim --plot (hinged door)": lambda d: ["sim", str(REPO / "scenarios" / "hall-door-swing.json"), "--plot",
                                           str(d / "f.png")],
    "run --plot (a replan)": lambda d: ["run", str(_small_map(d)), "--from", "Start", "--to", "Goal", "--plot",
                                        str(d / "f.png")],
}


@pytest.mark.parametrize("kind", FIGURES)
def test_every_mark_of_every_figure_is_in_its_legend(kind: str, saved: list[Figure], tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    """DOC-2: each figure kind labels every mark in its legend, with text above the marks."""
    main(FIGURES[kind](tmp_path))
    capsys.readouterr()
    assert len(saved) == 1 and (tmp_path / "f.png").is_file()
    assert _unlabelled(saved[0]) == []
    _labels_above_marks(saved[0])


def test_the_run_figure_shows_start_goal_plans_and_the_blockage(saved: list[Figure], tmp_path: Path,
                                                                capsys: pytest.CaptureFixture[str]) -> None:
    main(FIGURES["run --plot (a replan)"](tmp_path))
    capsys.readouterr()
    entries = {t.get_text() for t in saved[0].axes[0].get_legend().get_texts()}
    wanted = {"start", "goal", "planned path", "replanned path", "driven path", "blockage added by a replan",
              "door, open", "door, state unknown", "wall", "rough floor"}
    assert {style.MARKS[k].label for k in ("start", "goal", "plan", "replan", "driven", "blockage")} <= entries
    assert wanted <= entries


def test_line_marks_never_share_a_colour_and_dash_pattern() -> None:
    """DOC-2: doors, blockages, paths and plans read apart."""
    looks = [(to_hex(style.MARKS[k].color), style.MARKS[k].dashes) for k in style.LINE_MARKS]
    assert len(set(looks)) == len(looks)
    # doors, blockages and paths do not even share a colour
    story = ("door-open", "door-closed", "door-unknown", "blockage", "plan", "replan", "driven")
    assert len({to_hex(style.MARKS[k].color) for k in story}) == len(story)
    labels = [m.label for m in style.MARKS.values()]
    assert len(set(labels)) == len(labels)


def _css_rules(css: str) -> dict[str, dict[str, str]]:
    rules: dict[str, dict[str, str]] = {}
    for selectors, body in re.findall(r"([^{}]+)\{([^}]*)\}", re.sub(r"/\*.*?\*/", "", css, flags=re.S)):
        props = dict(tuple(p.strip() for p in decl.split(":", 1)) for decl in body.split(";") if ":" in decl)
        for sel in selectors.split(","):
            rules.setdefault(sel.strip(), {}).update(props)
    return rules


def _served(name: str) -> str:
    from ark.editor.server import static_files

    return static_files()[name].decode("utf-8")


def test_the_editor_page_draws_with_the_style_modules_colours() -> None:
    """DOC-2: the editor's colours are ark/style.py's."""
    page = _served("index.html")
    assert page.index("/static/editor.css") < page.index("/static/palette.css")  # the palette has the last word
    palette = _css_rules(_served("palette.css"))
    expected = {
        ".wall": ("stroke", "wall"), ".door.open": ("stroke", "door-open"), ".door.closed": ("stroke", "door-closed"),
        ".door.unknown": ("stroke", "door-unknown"), ".landmark": ("fill", "landmark"), ".place": ("fill", "place"),
        ".plan-path": ("stroke", "plan"), ".plan-mark.start": ("fill", "start"), ".plan-mark.goal": ("fill", "goal"),
    }
    for selector, (prop, name) in expected.items():
        assert to_hex(palette[selector][prop]) == to_hex(style.MARKS[name].color), selector
    for kind in ("ramp", "rough", "other"):
        assert to_hex(palette[f".region.{kind}"]["fill"]) == to_hex(style.MARKS[f"region-{kind}"].fill)
    # the page's own stylesheet sets no colour of its own for these marks
    own = _css_rules(_served("editor.css"))
    owned = {**{sel: prop for sel, (prop, _) in expected.items()},
             **{sel: "fill" for sel in (".region.ramp", ".region.rough", ".region.other", ".cylinder")}}
    for selector, prop in owned.items():
        assert prop not in own.get(selector, {}), selector


def test_the_editor_writes_region_kind_and_cost() -> None:
    script = _served("editor.js")
    assert 'class: "label region-label"' in script and "`${r.kind} ×${r.cost}`" in script
