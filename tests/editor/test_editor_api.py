"""The editor's server and JSON API, exercised with real HTTP requests on 127.0.0.1."""

from __future__ import annotations

import contextlib
import copy
import hashlib
import http.client
import json
import os
import stat
import subprocess
import sys
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from ark.editor import api as editor_api
from ark.editor.api import MapDocument, blank_world, item_at_line
from ark.editor.server import EditorServer, start_server, static_files
from ark.types import Pose
from ark.world.jsonio import world_to_json
from ark.world.model import Cylinder, Door, Landmark, Place, Region, Wall, World
from ark.world.parser import load_world, parse_world
from ark.world.printer import print_world

REPO = Path(__file__).resolve().parents[2]
YORK = REPO / "maps" / "york-lab.ark"

SMALL = World(
    landscape="small",
    x_range=(0.0, 10.0),
    y_range=(0.0, 8.0),
    places=(Place("Start", 1.0, 1.0), Place("Goal", 9.0, 7.0)),
    obstacles=(Wall("w1", (0.0, 4.0), (6.0, 4.0)), Cylinder("p1", (8.0, 2.0), 0.3)),
    landmarks=(Landmark("dial1", "dial", (5.0, 5.0)),),
    regions=(Region("tray", "rough", ((2.0, 5.0), (4.0, 5.0), (4.0, 7.0)), 2.0),),
    doors=(Door("d1", (6.0, 4.0), (7.0, 4.0), "closed"),),
)


@dataclass
class Answer:
    status: int
    headers: dict[str, str]
    body: bytes

    def json(self) -> Any:
        return json.loads(self.body)


class Client:
    """Raw HTTP to the editor (http.client sends the path exactly as given)."""

    def __init__(self, server: EditorServer) -> None:
        self.port = server.port
        self.host = f"127.0.0.1:{server.port}"

    def request(
        self, method: str, path: str, body: bytes | None = None, headers: dict[str, str] | None = None
    ) -> Answer:
        conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=30)
        try:
            conn.putrequest(method, path, skip_host=True, skip_accept_encoding=True)
            all_headers = {"Host": self.host, **(headers or {})}
            if body is not None:
                all_headers.setdefault("Content-Length", str(len(body)))
            for key, value in all_headers.items():
                conn.putheader(key, value)
            conn.endheaders(body)
            response = conn.getresponse()
            return Answer(response.status, {k.lower(): v for k, v in response.getheaders()}, response.read())
        finally:
            conn.close()

    def get(self, path: str, **headers: str) -> Answer:
        return self.request("GET", path, headers=headers)

    def post(self, path: str, payload: object, headers: dict[str, str] | None = None) -> Answer:
        return self.request(
            "POST", path, json.dumps(payload).encode(), {"Content-Type": "application/json", **(headers or {})}
        )


def _serve(document: MapDocument) -> Iterator[tuple[Client, MapDocument]]:
    server, thread = start_server(document)
    try:
        yield Client(server), document
    finally:
        server.shutdown()
        server.server_close()
        thread.join(5)


@pytest.fixture
def small_map(tmp_path: Path) -> Path:
    path = tmp_path / "small.ark"
    path.write_text(print_world(SMALL), encoding="utf-8")
    return path


@pytest.fixture
def served(small_map: Path) -> Iterator[tuple[Client, MapDocument]]:
    yield from _serve(MapDocument(small_map, planner=None))


def _dir_listing(path: Path) -> list[str]:
    return sorted(p.name for p in path.parent.iterdir())


# ---------------------------------------------------------------------------------------------- loading


def test_edit_load_returns_the_world_json_and_version(served: tuple[Client, MapDocument]) -> None:
    """EDIT-2: GET /api/world answers the file's world as the check --json document, with its version tag."""
    client, document = served
    answer = client.get("/api/world")
    assert answer.status == 200
    data = answer.json()
    assert data["world"] == world_to_json(SMALL)
    assert data["base"] == hashlib.sha256(document.path.read_bytes()).hexdigest()
    assert data["file"] == "small.ark" and data["exists"] is True and data["planner"] is False


def test_edit_load_york_lab(tmp_path: Path) -> None:
    """EDIT-2: the bundled York lab map loads through the API unchanged."""
    path = tmp_path / "york.ark"
    path.write_bytes(YORK.read_bytes())
    for client, _ in _serve(MapDocument(path, planner=None)):
        assert client.get("/api/world").json()["world"] == world_to_json(load_world(YORK))


def test_edit_load_broken_file_reports_position(small_map: Path) -> None:
    """EDIT-2: a map that does not parse is answered with its positioned error, not a crash."""
    small_map.write_text("landscape x;\nwidth 0 to 1;\nbegin end.\n", encoding="utf-8")
    for client, _ in _serve(MapDocument(small_map, planner=None)):
        answer = client.get("/api/world")
        assert answer.status == 409
        problem = answer.json()["problems"][0]
        assert "small.ark" in problem["message"] and problem["line"] >= 1


def test_edit_page_and_static_files_are_served(served: tuple[Client, MapDocument]) -> None:
    """EDIT-1: / is the page; its script and style come from the package with the right types."""
    client, _ = served
    page = client.get("/")
    assert page.status == 200 and page.headers["content-type"].startswith("text/html")
    assert b'src="/static/editor.js"' in page.body and b'href="/static/editor.css"' in page.body
    files = static_files()
    for name, kind in (("editor.js", "text/javascript"), ("editor.css", "text/css")):
        answer = client.get(f"/static/{name}")
        assert answer.status == 200 and answer.headers["content-type"].startswith(kind)
        assert answer.body == files[name]
    assert "default-src 'self'" in page.headers["content-security-policy"]


def test_edit_page_needs_nothing_from_elsewhere() -> None:
    """EDIT-1: the shipped page references no outside address (it works offline, no CDN)."""
    files = static_files()
    assert {"index.html", "editor.js", "editor.css"} <= set(files)
    for name, data in files.items():
        text = data.decode("utf-8")
        # The SVG namespace is a name, never fetched.
        stripped = text.replace("http://www.w3.org/2000/svg", "")
        assert "http://" not in stripped and "https://" not in stripped, name
        assert "//cdn" not in stripped and "@import" not in stripped, name


# ---------------------------------------------------------------------------------------------- saving


def _with_wall(world_json: dict[str, Any], name: str, start: list[float], end: list[float]) -> dict[str, Any]:
    data = copy.deepcopy(world_json)
    data["obstacles"].append({"name": name, "kind": "wall", "start": start, "end": end, "elevation": None})
    return data


def test_edit_save_appends_new_items_and_keeps_backup(served: tuple[Client, MapDocument]) -> None:
    """EDIT-3, EDIT-10: a save keeps the file's text, adds the new item at the end of the item list, and
    keeps the previous file as MAP.bak."""
    client, document = served
    original = document.path.read_bytes()
    loaded = client.get("/api/world").json()
    answer = client.post(
        "/api/save", {"world": _with_wall(loaded["world"], "w2", [1, 6], [3, 6]), "base": loaded["base"]}
    )
    assert answer.status == 200, answer.body
    expected = World(**{**_fields(SMALL), "obstacles": (*SMALL.obstacles, Wall("w2", (1.0, 6.0), (3.0, 6.0)))})
    text = document.path.read_text(encoding="utf-8")
    added = "  obstacle w2: wall;\n    extent (1.0, 6.0) to (3.0, 6.0);\n  end;\nend.\n"
    assert text == original.decode("utf-8").removesuffix("end.\n") + added
    assert parse_world(text) == expected
    assert document.backup.read_bytes() == original
    assert answer.json()["base"] == hashlib.sha256(text.encode()).hexdigest()
    assert _dir_listing(document.path) == ["small.ark", "small.ark.bak"]


def _fields(world: World) -> dict[str, Any]:
    return {name: getattr(world, name) for name in world.__dataclass_fields__}


def test_edit_save_keeps_file_mode(served: tuple[Client, MapDocument]) -> None:
    """EDIT-3: replacing the file keeps its permission bits."""
    client, document = served
    os.chmod(document.path, 0o640)
    world = _with_wall(client.get("/api/world").json()["world"], "w2", [1, 6], [3, 6])
    assert client.post("/api/save", {"world": world}).status == 200
    assert stat.S_IMODE(document.path.stat().st_mode) == 0o640


INVALID_EDITS = [
    ("obstacles", 1, "radius", 0.0, "p1", "radius"),
    ("obstacles", 0, "end", [0.0, 4.0], "w1", "zero-length"),
    ("obstacles", 0, "end", [12.0, 4.0], "w1", "outside"),
    ("doors", 0, "name", "w1", "w1", "duplicate"),
    ("regions", 0, "cost", 0.5, "tray", "cost"),
    ("regions", 0, "polygon", [[2.0, 5.0], [4.0, 5.0]], "tray", "3"),
    ("landmarks", 0, "name", "9lives", "9lives", "identifier"),
    ("obstacles", 0, "start", [1.0, 2.0, 3.0], "w1", "two numbers"),
]


@pytest.mark.parametrize(("col", "idx", "field", "value", "item", "words"), INVALID_EDITS)
def test_edit_invalid_save_names_item_and_writes_nothing(
    served: tuple[Client, MapDocument], col: str, idx: int, field: str, value: Any, item: str, words: str
) -> None:
    """EDIT-4: an invalid world is refused with the item at fault and its message; no file is touched."""
    client, document = served
    before = document.path.read_bytes()
    world = copy.deepcopy(client.get("/api/world").json()["world"])
    world[col][idx][field] = value
    answer = client.post("/api/save", {"world": world})
    assert answer.status == 422
    problems = answer.json()["problems"]
    assert any(p["item"] == item and words in p["message"] for p in problems), problems
    assert document.path.read_bytes() == before
    assert _dir_listing(document.path) == ["small.ark"]
    # validate says the same, and writes nothing either
    checked = client.post("/api/validate", {"world": world}).json()
    assert checked["ok"] is False and checked["problems"] == problems
    assert _dir_listing(document.path) == ["small.ark"]


def test_edit_validate_accepts_valid_world(served: tuple[Client, MapDocument]) -> None:
    """EDIT-4: /api/validate answers ok with no problems for a valid world."""
    client, _ = served
    answer = client.post("/api/validate", {"world": client.get("/api/world").json()["world"]})
    assert answer.status == 200 and answer.json() == {"ok": True, "problems": []}


def test_edit_header_problem_has_no_item(served: tuple[Client, MapDocument]) -> None:
    """EDIT-4: a header problem (bounds low >= high) is reported with item null."""
    client, document = served
    world = client.get("/api/world").json()["world"]
    world["bounds"][0] = [5.0, 5.0]
    problems = client.post("/api/save", {"world": world}).json()["problems"]
    assert problems and any(p["item"] is None for p in problems)
    assert document.path.read_text(encoding="utf-8") == print_world(SMALL)


def test_edit_save_with_stale_base_is_refused(served: tuple[Client, MapDocument]) -> None:
    """EDIT-5: a save based on an older version than the file's is refused (409) and writes nothing."""
    client, document = served
    loaded = client.get("/api/world").json()
    first = client.post(
        "/api/save", {"world": _with_wall(loaded["world"], "a", [1, 6], [2, 6]), "base": loaded["base"]}
    )
    assert first.status == 200
    after_first = document.path.read_bytes()
    second = client.post(
        "/api/save", {"world": _with_wall(loaded["world"], "b", [1, 7], [2, 7]), "base": loaded["base"]}
    )
    assert second.status == 409
    assert document.path.read_bytes() == after_first


def test_edit_concurrent_saves_are_serialised(served: tuple[Client, MapDocument]) -> None:
    """EDIT-5: simultaneous saves never interleave: the file and its .bak are each one whole submitted world."""
    client, document = served
    loaded = client.get("/api/world").json()
    count = 8
    worlds = [_with_wall(loaded["world"], f"c{i}", [1.0, 5.0 + 0.25 * i], [3.0, 5.0 + 0.25 * i]) for i in range(count)]
    barrier = threading.Barrier(count)
    statuses: list[int] = []

    def save(world: dict[str, Any]) -> None:
        barrier.wait()
        statuses.append(client.post("/api/save", {"world": world}).status)

    threads = [threading.Thread(target=save, args=(w,)) for w in worlds]
    for t in threads:
        t.start()
    for t in threads:
        t.join(30)
    assert statuses == [200] * count
    candidates = {_world_of(w) for w in worlds}
    final = parse_world(document.path.read_text(encoding="utf-8"))
    assert final in candidates
    assert parse_world(document.backup.read_text(encoding="utf-8")) in candidates - {final}
    assert _dir_listing(document.path) == ["small.ark", "small.ark.bak"]


def test_edit_concurrent_saves_on_one_base_let_exactly_one_win(served: tuple[Client, MapDocument]) -> None:
    """EDIT-5: of simultaneous saves all based on the same version, exactly one is written (the lock)."""
    client, document = served
    loaded = client.get("/api/world").json()
    count = 8
    worlds = [_with_wall(loaded["world"], f"c{i}", [1.0, 5.0 + 0.25 * i], [3.0, 5.0 + 0.25 * i]) for i in range(count)]
    barrier = threading.Barrier(count)
    results: list[tuple[int, int]] = []

    def save(i: int) -> None:
        barrier.wait()
        results.append((i, client.post("/api/save", {"world": worlds[i], "base": loaded["base"]}).status))

    threads = [threading.Thread(target=save, args=(i,)) for i in range(count)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(30)
    winners = [i for i, status in results if status == 200]
    assert len(winners) == 1 and sorted(s for _, s in results) == [200] + [409] * (count - 1)
    assert parse_world(document.path.read_text(encoding="utf-8")) == _world_of(worlds[winners[0]])
    assert document.backup.read_text(encoding="utf-8") == print_world(SMALL)


def _world_of(data: dict[str, Any]) -> World:
    from ark.world.jsonio import world_from_json

    return world_from_json(data)


def test_edit_failed_replace_leaves_file_and_no_temporary(
    served: tuple[Client, MapDocument], monkeypatch: pytest.MonkeyPatch
) -> None:
    """EDIT-3: if the rename fails the old file stays whole and the temporary file is removed."""
    client, document = served
    before = document.path.read_bytes()
    real_replace = os.replace

    def failing_replace(src: Any, dst: Any) -> None:
        if Path(dst) == document.path:
            raise OSError(28, "No space left on device")
        real_replace(src, dst)

    monkeypatch.setattr(editor_api.os, "replace", failing_replace)
    world = _with_wall(client.get("/api/world").json()["world"], "w2", [1, 6], [3, 6])
    answer = client.post("/api/save", {"world": world})
    assert answer.status == 500 and "No space left" in answer.json()["problems"][0]["message"]
    assert document.path.read_bytes() == before
    assert not [n for n in _dir_listing(document.path) if n.endswith(".tmp")]


def test_edit_new_map_is_created_on_first_save(tmp_path: Path) -> None:
    """EDIT-3: a map that does not exist starts blank, is created by the first save, and has no .bak."""
    path = tmp_path / "new-floor.ark"
    for client, _ in _serve(MapDocument(path, initial=blank_world(path, 12, 9), planner=None)):
        loaded = client.get("/api/world").json()
        assert loaded["exists"] is False and loaded["base"] == ""
        assert loaded["world"]["landscape"] == "new_floor" and loaded["world"]["bounds"] == [[0, 12], [0, 9]]
        assert not path.exists()
        answer = client.post("/api/save", {"world": _with_wall(loaded["world"], "w", [1, 1], [5, 1]), "base": ""})
        assert answer.status == 200
        assert load_world(path).walls == (Wall("w", (1.0, 1.0), (5.0, 1.0)),)
        assert _dir_listing(path) == ["new-floor.ark"]


# ---------------------------------------------------------------------------------------------- refusals

TRAVERSALS = [
    "/static/../api.py",
    "/static/../../../../etc/passwd",
    "/static/..%2fapi.py",
    "/static/%2e%2e/server.py",
    "/static/%2e%2e%2f%2e%2e%2fpyproject.toml",
    "/static/%252e%252e%252fapi.py",
    "/static/..%5capi.py",
    "/static/..\\api.py",
    "/static//etc/passwd",
    "/static/%2fetc%2fpasswd",
    "//etc/passwd",
    "/../../etc/passwd",
    "/static/./editor.js",
    "/static/editor.js%00.png",
    "/static/%2e%2e",
    "http://127.0.0.1/etc/passwd",
]


@pytest.mark.parametrize("path", TRAVERSALS)
def test_edit_path_traversal_refused(served: tuple[Client, MapDocument], path: str) -> None:
    """EDIT-6: paths with dot segments, encoded or not, backslashes, NULs or absolute parts are refused."""
    client, _ = served
    answer = client.get(path)
    assert answer.status in (403, 404)
    assert b"root:" not in answer.body and b"import" not in answer.body and b"[project]" not in answer.body


@pytest.mark.parametrize("path", ["/etc/passwd", "/static/etc/passwd", "/static/api.py", "/static/__init__.py"])
def test_edit_absolute_and_unknown_paths_not_found(served: tuple[Client, MapDocument], path: str) -> None:
    """EDIT-6: absolute paths and files the package does not ship as page files are 404, never read."""
    client, _ = served
    answer = client.get(path)
    assert answer.status == 404 and b"root:" not in answer.body and b"import" not in answer.body


def test_edit_only_the_map_file_is_written(served: tuple[Client, MapDocument], tmp_path: Path) -> None:
    """EDIT-6: no request can write another file: extra fields are refused, other methods and paths too."""
    client, document = served
    world = _with_wall(client.get("/api/world").json()["world"], "w2", [1, 6], [3, 6])
    other = tmp_path / "other.ark"
    refused = client.post("/api/save", {"world": world, "path": str(other)})
    assert refused.status == 400 and "path" in refused.json()["problems"][0]["message"]
    assert client.post("/api/save/../../other.ark", {"world": world}).status == 403
    assert client.post("/static/index.html", {"world": world}).status == 404
    assert client.request("PUT", "/api/save", json.dumps({"world": world}).encode()).status == 405
    assert client.request("DELETE", "/api/world").status == 405
    assert not other.exists()
    assert _dir_listing(document.path) == ["small.ark"]
    assert document.path.read_text(encoding="utf-8") == print_world(SMALL)


def test_edit_foreign_host_origin_and_type_refused(served: tuple[Client, MapDocument]) -> None:
    """EDIT-7: a foreign Host (DNS rebinding) or Origin, or a non-JSON body type, is refused and writes nothing."""
    client, document = served
    world = _with_wall(client.get("/api/world").json()["world"], "w2", [1, 6], [3, 6])
    assert client.get("/api/world", Host="evil.example").status == 403
    assert client.post("/api/save", {"world": world}, {"Origin": "http://evil.example"}).status == 403
    body = json.dumps({"world": world}).encode()
    assert client.request("POST", "/api/save", body, {"Content-Type": "text/plain"}).status == 415
    assert document.path.read_text(encoding="utf-8") == print_world(SMALL)
    own = client.post("/api/save", {"world": world}, {"Origin": f"http://localhost:{client.port}"})
    assert own.status == 200


def test_edit_malformed_bodies(served: tuple[Client, MapDocument]) -> None:
    """EDIT-7: a body that is not JSON, not an object, or too large gets a clear 4xx answer."""
    client, _ = served
    headers = {"Content-Type": "application/json"}
    assert client.request("POST", "/api/save", b"{nope", headers).status == 400
    assert client.request("POST", "/api/save", b"\xff\xfe", headers).status == 400
    assert client.request("POST", "/api/save", b"[" * 100_000 + b"]" * 100_000, headers).status == 400
    assert client.post("/api/save", [1, 2]).status == 400
    assert client.post("/api/save", {"world": 3}).status == 422
    assert client.request("POST", "/api/save", b"", {**headers, "Content-Length": "-5"}).status == 400
    assert client.request("POST", "/api/save", b"", {**headers, "Content-Length": "many"}).status == 411
    huge = {**headers, "Content-Length": str(10**12)}
    assert client.request("POST", "/api/validate", b"", huge).status == 413


# ---------------------------------------------------------------------------------------------- planning


@dataclass
class _FakeResult:
    ok: bool
    reason: str
    poses: list[Pose]
    cost: float
    length_m: float


def test_edit_plan_calls_planner_with_edited_world(small_map: Path) -> None:
    """EDIT-8: /api/plan hands the page's (edited) world, start and goal poses and metric to the planner."""
    calls: list[tuple[World, Pose, Pose, str]] = []

    def planner(world: World, start: Any, goal: Any, *, metric: str) -> _FakeResult:
        calls.append((world, start, goal, metric))
        return _FakeResult(True, "", [start, Pose(5.0, 6.0, 0.0), Pose(9.0, 7.0, 1.0)], 12.5, 11.0)

    for client, _ in _serve(MapDocument(small_map, planner=planner, metrics=("shortest", "uncertainty"))):
        loaded = client.get("/api/world").json()
        assert loaded["planner"] is True and loaded["metrics"] == ["shortest", "uncertainty"]
        world = _with_wall(loaded["world"], "w2", [1, 6], [3, 6])
        answer = client.post(
            "/api/plan", {"world": world, "start": [1, 1, 0.5], "goal": [9, 7], "metric": "uncertainty"}
        )
        assert answer.status == 200
        assert answer.json() == {
            "ok": True,
            "reason": "",
            "cost": 12.5,
            "length_m": 11.0,
            "poses": [[1, 1, 0.5], [5, 6, 0], [9, 7, 1]],
        }
        ((got_world, start, goal, metric),) = calls
        assert Wall("w2", (1.0, 6.0), (3.0, 6.0)) in got_world.walls
        # a heading is passed as a Pose (radians); no heading means any heading: a bare (x, y)
        assert (start, goal, metric) == (Pose(1.0, 1.0, 0.5), (9.0, 7.0), "uncertainty")
        assert client.post("/api/plan", {"world": world, "start": [1], "goal": [9, 7]}).status == 400
        world["obstacles"][1]["radius"] = -1
        assert client.post("/api/plan", {"world": world, "start": [1, 1], "goal": [9, 7]}).status == 422
        assert len(calls) == 1


def test_edit_plan_without_planner(served: tuple[Client, MapDocument]) -> None:
    """EDIT-8: with no planner installed, planning answers 501 and the page is told planner: false."""
    client, _ = served
    world = client.get("/api/world").json()["world"]
    assert client.post("/api/plan", {"world": world, "start": [1, 1], "goal": [9, 7]}).status == 501


def test_edit_plan_with_library_planner(tmp_path: Path) -> None:
    """EDIT-8: with the library's planner, a plan across the York lab comes back from start to goal with a cost."""
    planner = editor_api.find_planner()
    if planner is None:
        pytest.skip("ark.plan is not available in this build")
    path = tmp_path / "york.ark"
    path.write_bytes(YORK.read_bytes())
    york = load_world(YORK)
    start, goal = york.place("RoboticsLab"), york.place("Jenkin")
    for client, _ in _serve(MapDocument(path)):
        world = client.get("/api/world").json()["world"]
        answer = client.post("/api/plan", {"world": world, "start": [start.x, start.y], "goal": [goal.x, goal.y]})
        assert answer.status == 200, answer.body
        data = answer.json()
        assert data["ok"] is True and data["cost"] > 0 and len(data["poses"]) >= 2
        first, last = data["poses"][0], data["poses"][-1]
        assert abs(first[0] - start.x) < 0.2 and abs(first[1] - start.y) < 0.2
        assert abs(last[0] - goal.x) < 0.2 and abs(last[1] - goal.y) < 0.2


# ---------------------------------------------------------------------------------------------- helpers, CLI


def test_edit_item_at_line() -> None:
    """EDIT-4: an error line in printed text is traced to the item whose text holds it."""
    text = print_world(SMALL)
    lines = text.splitlines()
    assert item_at_line(text, next(i for i, s in enumerate(lines, 1) if "extent (0.0, 4.0)" in s)) == "w1"
    assert item_at_line(text, next(i for i, s in enumerate(lines, 1) if "radius" in s)) == "p1"
    assert item_at_line(text, next(i for i, s in enumerate(lines, 1) if '"Goal"' in s)) == "Goal"
    assert item_at_line(text, next(i for i, s in enumerate(lines, 1) if "state closed" in s)) == "d1"
    assert item_at_line(text, 2) is None


@contextlib.contextmanager
def _edit_process(path: Path) -> Iterator[tuple[subprocess.Popen[str], str, int]]:
    """`ark edit PATH --port 0` in a subprocess: the process, its first output line and its port."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "ark.cli", "edit", str(path), "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout is not None and proc.stderr is not None
        line = proc.stdout.readline()
        assert "http://127.0.0.1:" in line, line + proc.stderr.read()
        yield proc, line, int(line.split("http://127.0.0.1:")[1].split("/")[0])
    finally:
        proc.terminate()
        proc.wait(10)
        for stream in (proc.stdout, proc.stderr):
            if stream is not None:
                stream.close()


def _get(port: int, path: str) -> Any:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    try:
        conn.request("GET", path)
        return json.loads(conn.getresponse().read())
    finally:
        conn.close()


def test_edit_cli_serves_and_reports_bad_input(small_map: Path, tmp_path: Path) -> None:
    """EDIT-1: `ark edit MAP --port 0` serves the map on 127.0.0.1; a map that is not text or a .yaml exits 2."""
    with _edit_process(small_map) as (_, _, port):
        assert _get(port, "/api/world")["world"] == world_to_json(SMALL)

    from ark.cli import main

    unreadable = tmp_path / "binary.ark"
    unreadable.write_bytes(b"landscape \xff;\n")
    assert main(["edit", str(unreadable), "--port", "0"]) == 2
    assert main(["edit", str(tmp_path / "map.yaml"), "--port", "0"]) == 2
    assert main(["edit", str(small_map), "--port", "70000"]) == 2


def test_edit_12_cli_opens_a_map_with_errors_as_text(tmp_path: Path) -> None:
    """EDIT-12: `ark edit` on a map with a syntax error reports it and serves the text view."""
    broken = tmp_path / "broken.ark"
    text = "landscape b;\nwidth 0 to 5;\nheight 0 to 5;\nbegin\n  obstacle w: wall;\nend.\n"
    broken.write_text(text, encoding="utf-8")
    with _edit_process(broken) as (proc, line, port):
        assert "opened as text" in line
        assert proc.stderr is not None and "broken.ark:6:1: error:" in proc.stderr.readline()
        body = _get(port, "/api/source")
        assert body["problems"][0]["line"] == 6 and body["text"] == text
