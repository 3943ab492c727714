"""End to end: the editor page in a real headless Chromium, driven with the mouse and keyboard.

The test installs what it needs (Debian's ``chromium`` with apt-get when running as root, the
``playwright`` Python package with pip) and skips, saying why, only when no browser can be had.
Playwright drives the system Chromium (``executable_path``); it never downloads a browser of its own.
The whole module shares one browser and takes a few seconds; deselect it with ``-k "not browser"``.
"""

from __future__ import annotations

import importlib
import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from ark.editor.api import MapDocument, find_planner
from ark.editor.server import start_server
from ark.world.model import Cylinder, Door, Landmark, Place, Region, Wall, World
from ark.world.parser import load_world
from ark.world.printer import print_world

CHROMIUM = "/usr/bin/chromium"
YORK = Path(__file__).resolve().parents[2] / "maps" / "york-lab.ark"
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]

SMALL = World(
    landscape="small",
    x_range=(0.0, 10.0),
    y_range=(0.0, 8.0),
    places=(Place("Start", 1.0, 1.0),),
    obstacles=(Wall("w1", (0.0, 4.0), (6.0, 4.0)), Cylinder("p1", (8.0, 2.0), 0.5)),
    landmarks=(Landmark("dial1", "dial", (5.0, 6.0)),),
    regions=(Region("tray", "rough", ((2.0, 5.0), (4.0, 5.0), (4.0, 7.0)), 2.0),),
    doors=(Door("d1", (6.0, 4.0), (7.0, 4.0), "closed"),),
)


def _ensure_chromium() -> str | None:
    """The Chromium binary, installing Debian's package first when missing and allowed; None if impossible."""
    if os.path.exists(CHROMIUM):
        return CHROMIUM
    if hasattr(os, "geteuid") and os.geteuid() == 0 and shutil.which("apt-get"):
        env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
        subprocess.run(["apt-get", "update", "-q"], env=env, capture_output=True, timeout=900, check=False)
        subprocess.run(
            ["apt-get", "install", "-y", "-q", "chromium"], env=env, capture_output=True, timeout=1800, check=False
        )
    return CHROMIUM if os.path.exists(CHROMIUM) else None


def _ensure_playwright() -> Any:
    """The ``playwright.sync_api`` module, pip-installing the package into this interpreter when missing."""
    try:
        return importlib.import_module("playwright.sync_api")
    except ImportError:
        subprocess.run(
            [sys.executable, "-m", "pip", "install", "--quiet", "playwright"],
            capture_output=True,
            timeout=900,
            check=False,
        )
        importlib.invalidate_caches()
        try:
            return importlib.import_module("playwright.sync_api")
        except ImportError:
            return None


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    chromium = _ensure_chromium()
    if chromium is None:
        pytest.skip("no Chromium: /usr/bin/chromium is missing and apt-get could not install it (not root?)")
    sync_api = _ensure_playwright()
    if sync_api is None:
        pytest.skip("the playwright package is missing and pip could not install it")
    with tempfile.TemporaryDirectory(prefix="ark-edit-chromium-") as profile, sync_api.sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            profile, executable_path=chromium, args=FLAGS, headless=True, viewport={"width": 1300, "height": 800}
        )
        try:
            yield context
        finally:
            context.close()


@pytest.fixture
def editor(browser: Any, tmp_path: Path) -> Iterator[tuple[Any, Path, list[str]]]:
    """A page showing the small map, its file, and the JavaScript errors seen (must stay empty)."""
    path = tmp_path / "small.ark"
    path.write_text(print_world(SMALL), encoding="utf-8")
    yield from _open(browser, MapDocument(path, planner=None))


def _open(browser: Any, document: MapDocument) -> Iterator[tuple[Any, Path, list[str]]]:
    path = document.path
    server, thread = start_server(document)
    page = browser.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda err: errors.append(str(err)))
    # Console errors include refused loads and Content-Security-Policy violations; a refused save (422,
    # the API's answer for an invalid map) is logged by the browser too and is expected.
    expected = "the server responded with a status of 422"
    page.on(
        "console", lambda msg: errors.append(msg.text) if msg.type == "error" and expected not in msg.text else None
    )
    try:
        page.goto(server.url)
        page.wait_for_function("() => window.arkEditor && window.arkEditor.isReady()", timeout=15000)
        yield page, path, errors
    finally:
        page.close()
        server.shutdown()
        server.server_close()
        thread.join(5)


def _at(page: Any, x: float, y: float) -> tuple[float, float]:
    point = page.evaluate("([x, y]) => window.arkEditor.worldToClient(x, y)", [x, y])
    return point["x"], point["y"]


def _drag(page: Any, a: tuple[float, float], b: tuple[float, float]) -> None:
    page.mouse.move(*_at(page, *a))
    page.mouse.down()
    page.mouse.move(*_at(page, *b), steps=8)
    page.mouse.up()


def _save(page: Any, expect: str) -> None:
    page.click("#save")
    page.wait_for_function(
        "(w) => document.getElementById('message').textContent.includes(w)", arg=expect, timeout=15000
    )


def test_editor_browser_draw_wall_and_save(editor: tuple[Any, Path, list[str]]) -> None:
    """EDIT-9: drawing a wall with the mouse and saving writes a file that parses to the expected world."""
    page, path, errors = editor
    original = path.read_bytes()
    page.click("#tool-wall")
    _drag(page, (1.0, 6.5), (3.5, 6.5))
    _save(page, "saved small.ark")
    expected = World(**{**_fields(SMALL), "obstacles": (*SMALL.obstacles, Wall("Wall1", (1.0, 6.5), (3.5, 6.5)))})
    assert load_world(path) == expected
    assert path.with_name("small.ark.bak").read_bytes() == original
    assert errors == []


def _fields(world: World) -> dict[str, Any]:
    return {name: getattr(world, name) for name in world.__dataclass_fields__}


def test_editor_browser_invalid_edit_shown_and_not_written(editor: tuple[Any, Path, list[str]]) -> None:
    """EDIT-9: an invalid edit in the side panel is shown next to the item on the map and nothing is written."""
    page, path, errors = editor
    before = path.read_bytes()
    page.mouse.click(*_at(page, 8.0, 2.0))  # select the cylinder p1
    page.wait_for_selector("#item-form [data-field=radius]")
    page.fill("#item-form [data-field=radius]", "-1")
    page.press("#item-form [data-field=radius]", "Enter")
    _save(page, "not saved")
    label = page.text_content(".problem-label")
    assert label is not None and "radius" in label
    assert "radius" in (page.text_content("#item-form .item-error") or "")
    assert path.read_bytes() == before and not path.with_name("small.ark.bak").exists()
    # undo brings the radius back, redo reapplies it
    page.mouse.click(*_at(page, 9.5, 7.5))  # focus the canvas (empty spot)
    page.keyboard.press("Control+z")
    assert _cylinder_radius(page) == 0.5
    page.keyboard.press("Control+Shift+z")
    assert _cylinder_radius(page) == -1
    assert errors == []


def _cylinder_radius(page: Any) -> float:
    radius: float = page.evaluate("window.arkEditor.world().obstacles.find((o) => o.name === 'p1').radius")
    return radius


def test_editor_browser_move_resize_delete_undo_zoom(editor: tuple[Any, Path, list[str]]) -> None:
    """EDIT-9: move a place, resize a wall by its end handle, delete and undo, zoom with the wheel, then save."""
    page, path, errors = editor
    _drag(page, (1.0, 1.0), (2.0, 3.0))  # select tool: drag the place Start
    page.mouse.click(*_at(page, 3.0, 4.0))  # select the wall w1
    _drag(page, (6.0, 4.0), (6.0, 2.0))  # drag its end handle
    page.mouse.click(*_at(page, 6.5, 4.0))  # select the door
    page.keyboard.press("Delete")
    assert [d["name"] for d in page.evaluate("window.arkEditor.world().doors")] == []
    page.keyboard.press("Control+z")
    assert [d["name"] for d in page.evaluate("window.arkEditor.world().doors")] == ["d1"]
    page.mouse.click(*_at(page, 5.0, 6.0))  # the landmark
    page.keyboard.press("Delete")
    # wheel zoom keeps the point under the cursor in place
    scale = page.evaluate("window.arkEditor.view().s")
    cx, cy = _at(page, 5.0, 2.0)
    page.mouse.move(cx, cy)
    page.mouse.wheel(0, -300)
    page.wait_for_function("(s) => window.arkEditor.view().s > s * 1.2", arg=scale)
    nx, ny = _at(page, 5.0, 2.0)
    assert abs(nx - cx) < 1.5 and abs(ny - cy) < 1.5
    _save(page, "saved small.ark")
    expected = World(
        **{
            **_fields(SMALL),
            "places": (Place("Start", 2.0, 3.0),),
            "obstacles": (Wall("w1", (0.0, 4.0), (6.0, 2.0)), SMALL.obstacles[1]),
            "landmarks": (),
        }
    )
    assert load_world(path) == expected
    assert errors == []


def test_editor_browser_add_every_kind(editor: tuple[Any, Path, list[str]]) -> None:
    """EDIT-9: a region drawn corner by corner, a cylinder dragged out, a door, a landmark and a place are saved."""
    page, path, errors = editor
    page.click("#tool-region")
    for corner in ((6.0, 5.0), (9.0, 5.0), (9.0, 7.0)):
        page.mouse.click(*_at(page, *corner))
    page.keyboard.press("Enter")
    page.click("#tool-cylinder")
    _drag(page, (2.0, 2.0), (2.0, 2.5))
    page.keyboard.press("d")
    _drag(page, (0.0, 6.0), (1.0, 6.0))
    page.select_option("#item-form [data-field=state]", "open")  # the new door is selected
    page.click("#tool-landmark")
    page.mouse.click(*_at(page, 3.0, 1.0))
    page.fill("#item-form [data-field=kind]", "sign")
    page.press("#item-form [data-field=kind]", "Enter")
    page.fill("#item-form [data-field=position\\.0]", "3.5")
    page.click("#tool-place")  # leaving the field commits it
    page.mouse.click(*_at(page, 9.0, 3.5))
    page.fill("#item-form [data-field=name]", "Dock")
    page.press("#item-form [data-field=name]", "Enter")
    page.click("#tool-select")
    page.mouse.click(*_at(page, 2.0, 2.0))  # the new cylinder
    page.fill("#item-form [data-field=radius]", "0.75")  # typed, then left by a click on empty map
    page.mouse.click(*_at(page, 9.9, 0.1))
    _save(page, "saved small.ark")
    world = load_world(path)
    assert world.regions[-1] == Region("Region1", "rough", ((6.0, 5.0), (9.0, 5.0), (9.0, 7.0)), 2.0)
    assert world.obstacles[-1] == Cylinder("Pillar1", (2.0, 2.0), 0.75)
    assert world.doors[-1] == Door("Door1", (0.0, 6.0), (1.0, 6.0), "open")
    assert world.landmarks[-1] == Landmark("Landmark1", "sign", (3.5, 1.0))
    assert world.places[-1] == Place("Dock", 9.0, 3.5)
    assert errors == []


def test_editor_browser_pan_with_space_and_fit(editor: tuple[Any, Path, list[str]]) -> None:
    """EDIT-9: Space + drag pans the view (whatever the tool) without editing; F fits the map again."""
    page, _, errors = editor
    page.keyboard.press("w")
    before = page.evaluate("window.arkEditor.view()")
    page.keyboard.down(" ")
    _drag(page, (2.0, 2.0), (4.0, 3.0))
    page.keyboard.up(" ")
    after = page.evaluate("window.arkEditor.view()")
    assert after["tx"] > before["tx"] and after["ty"] < before["ty"] and after["s"] == before["s"]
    assert page.evaluate("window.arkEditor.world()")["obstacles"] == _json_obstacles()
    page.mouse.click(*_at(page, 9.9, 7.9))  # a click, not a drag: draws nothing
    page.keyboard.press("f")
    page.wait_for_function("(tx) => window.arkEditor.view().tx !== tx", arg=after["tx"])
    assert page.evaluate("window.arkEditor.world()")["obstacles"] == _json_obstacles()
    assert errors == []


def _json_obstacles() -> list[dict[str, Any]]:
    from ark.world.jsonio import world_to_json

    obstacles: list[dict[str, Any]] = world_to_json(SMALL)["obstacles"]
    return obstacles


def test_editor_browser_plan_from_here_to_there(browser: Any, tmp_path: Path) -> None:
    """EDIT-8: with the planner installed, two clicks with the Plan tool draw the plan and its cost on the page."""
    if find_planner() is None:
        pytest.skip("no planner in this build")
    path = tmp_path / "york.ark"
    path.write_bytes(YORK.read_bytes())
    york = load_world(YORK)
    start, goal = york.place("RoboticsLab"), york.place("Jenkin")
    for page, _, errors in _open(browser, MapDocument(path)):
        page.uncheck("#snap")  # click exactly on the places
        page.click("#tool-plan")
        page.mouse.click(*_at(page, start.x, start.y))
        page.mouse.click(*_at(page, goal.x, goal.y))
        page.wait_for_function(
            "() => /cost|no plan/.test(document.getElementById('plan-result').textContent)", timeout=60000
        )
        assert page.text_content("#plan-result").startswith("cost ")
        points = page.get_attribute(".plan-path", "points")
        assert points is not None and len(points.split()) >= 2
        assert "cost" in (page.text_content(".plan-label") or "")
        assert errors == []
        assert path.read_bytes() == YORK.read_bytes()  # planning writes nothing


def test_editor_browser_resize_cylinder_and_region_corners(editor: tuple[Any, Path, list[str]]) -> None:
    """EDIT-9: the radius handle resizes a cylinder; region corners are dragged, added by double-click, removed."""
    page, path, errors = editor
    page.mouse.click(*_at(page, 8.0, 2.0))  # cylinder p1, radius 0.5: its handle is at (8.5, 2)
    _drag(page, (8.5, 2.0), (9.0, 2.0))
    page.mouse.click(*_at(page, 3.5, 5.5))  # inside the region tray
    _drag(page, (4.0, 7.0), (4.0, 7.5))  # its third corner
    page.mouse.dblclick(*_at(page, 3.0, 5.0))  # on its bottom edge: a new corner
    corners = page.evaluate("window.arkEditor.world().regions[0].polygon")
    assert corners == [[2, 5], [3, 5], [4, 5], [4, 7.5]]
    page.keyboard.down("Shift")
    page.mouse.click(*_at(page, 4.0, 5.0))  # Shift-click removes a corner
    page.keyboard.up("Shift")
    _save(page, "saved small.ark")
    world = load_world(path)
    assert world.obstacles[1] == Cylinder("p1", (8.0, 2.0), 1.0)
    assert world.regions[0].polygon == ((2.0, 5.0), (3.0, 5.0), (4.0, 7.5))
    assert errors == []


# A window resize redraws the whole map from the data, as any edit, frame or validation answer does.
_REDRAW = """() => new Promise((done) => {
  window.dispatchEvent(new Event('resize'));
  requestAnimationFrame(() => requestAnimationFrame(done));
})"""


def _double_click_with_redraw(page: Any, x: float, y: float) -> None:
    """A double-click at world (x, y) whose second press and release have a full redraw between them."""
    page.mouse.move(*_at(page, x, y))
    page.mouse.down()
    page.mouse.up()
    page.mouse.down(click_count=2)
    page.evaluate(_REDRAW)
    page.mouse.up(click_count=2)


def test_editor_browser_double_click_survives_redraw(editor: tuple[Any, Path, list[str]]) -> None:
    """EDIT-9: a double-click still adds a region corner, or finishes a drawn region, when the map is redrawn
    between its second press and release (the browser then sends no dblclick: the pressed element is gone)."""
    page, _, errors = editor
    page.mouse.click(*_at(page, 3.5, 5.5))  # select the region tray
    _double_click_with_redraw(page, 3.0, 5.0)  # on its bottom edge
    assert page.evaluate("window.arkEditor.world().regions[0].polygon") == [[2, 5], [3, 5], [4, 5], [4, 7]]
    page.click("#tool-region")
    for corner in ((6.0, 5.0), (9.0, 5.0)):
        page.mouse.click(*_at(page, *corner))
    _double_click_with_redraw(page, 9.0, 7.0)  # the last corner, finishing the region
    regions = page.evaluate("window.arkEditor.world().regions")
    assert [r["polygon"] for r in regions] == [[[2, 5], [3, 5], [4, 5], [4, 7]], [[6, 5], [9, 5], [9, 7]]]
    assert errors == []


def test_editor_browser_typing_survives_validation_answer(editor: tuple[Any, Path, list[str]]) -> None:
    """EDIT-9: the validation answer for an earlier edit, coming while the user is typing in a panel field,
    leaves the field and its caret alone: the text typed before and after it is committed as one value."""
    page, path, errors = editor
    held: list[Any] = []
    page.route("**/api/validate", held.append)  # hold the validation answer back until typing has begun
    with page.expect_request("**/api/validate"):
        _drag(page, (1.0, 1.0), (2.0, 3.0))  # an edit: the place Start moves, its validation is asked for
    page.mouse.click(*_at(page, 8.0, 2.0))  # select the cylinder p1
    field = "#item-form [data-field=radius]"
    page.click(field)
    page.keyboard.press("Control+a")
    page.keyboard.type("0.")
    assert len(held) == 1
    held[0].continue_()
    page.wait_for_function("() => window.arkEditor.idle()")  # the answer has come and the page has redrawn
    page.keyboard.type("75")
    assert page.input_value(field) == "0.75"
    page.mouse.click(*_at(page, 9.9, 0.1))  # leaving the field commits it
    assert _cylinder_radius(page) == 0.75
    assert page.evaluate("window.arkEditor.history()")["undo"] == 2  # the move, then the radius: one step
    _save(page, "saved small.ark")
    assert load_world(path).obstacles[1] == Cylinder("p1", (8.0, 2.0), 0.75)
    assert errors == []


def test_editor_browser_text_view_fixes_a_broken_map(browser: Any, tmp_path: Path) -> None:
    """EDIT-12: a map with a syntax error opens as text with the error marked; fixing it there and going
    back to drawing saves the text as typed and shows the map."""
    path = tmp_path / "broken.ark"
    broken = print_world(SMALL).replace("radius 0.5;", "radius 0.5")
    path.write_text(broken, encoding="utf-8")
    line = broken.splitlines().index("  end;", broken.splitlines().index("    radius 0.5")) + 1
    for page, _, errors in _open(browser, MapDocument(path, planner=None)):
        assert page.evaluate("window.arkEditor.sourceMode()")
        problem = page.evaluate("window.arkEditor.sourceProblem()")
        assert problem["line"] == line and "expected ';'" in problem["message"]
        shown = page.text_content("#source-error") or ""
        assert f"line {line}, column 3" in shown and "^" in shown
        selected = page.evaluate("() => { const a = document.getElementById('source-text'); return a.selectionStart; }")
        assert broken[selected:].startswith("end;")
        page.click("#source-save")  # still broken: refused, nothing written
        page.wait_for_function("() => document.getElementById('message').textContent.includes('not saved')")
        assert path.read_text(encoding="utf-8") == broken
        fixed = broken.replace("radius 0.5\n", "radius 0.5; { fixed by hand }\n")
        page.fill("#source-text", fixed)
        page.click("#source-back")
        page.wait_for_function("() => !window.arkEditor.sourceMode() && window.arkEditor.idle()", timeout=15000)
        assert path.read_text(encoding="utf-8") == fixed
        assert page.evaluate("window.arkEditor.world().obstacles.length") == len(SMALL.obstacles)
        assert [e for e in errors if "status of 409" not in e] == []
