"""EDIT-10..12: saves keep the user's text, write through symlinks, and broken maps are edited as text."""

from __future__ import annotations

import os
import shutil
import stat
from pathlib import Path

import pytest

from ark.editor.api import MapDocument, digest
from ark.world.jsonio import world_to_json
from ark.world.parser import parse_world

MAPS = sorted((Path(__file__).resolve().parents[2] / "maps").glob("*.ark"))
YORK = Path(__file__).resolve().parents[2] / "maps" / "york-lab.ark"


def _doc(path: Path) -> MapDocument:
    return MapDocument(path, planner=None)


@pytest.mark.parametrize("bundled", MAPS, ids=lambda p: p.name)
def test_edit_10_unchanged_save_of_every_bundled_map_writes_nothing(bundled: Path, tmp_path: Path) -> None:
    """EDIT-10: saving a bundled map unchanged leaves the file byte-identical, untouched, and makes no .bak."""
    path = tmp_path / bundled.name
    shutil.copyfile(bundled, path)
    before = path.stat()
    doc = _doc(path)
    loaded = doc.get_world().body
    reply = doc.save({"world": loaded["world"], "base": loaded["base"]})
    assert reply.status == 200 and reply.body["unchanged"] is True
    after = path.stat()
    assert path.read_bytes() == bundled.read_bytes()
    assert (after.st_ino, after.st_mtime_ns) == (before.st_ino, before.st_mtime_ns)
    assert sorted(p.name for p in tmp_path.iterdir()) == [bundled.name]


def test_edit_10_york_comments_survive_edits_and_bak_is_the_last_real_change(tmp_path: Path) -> None:
    """EDIT-10: an edit of the York map keeps all its comments; .bak holds the version before the last real change."""
    path = tmp_path / "york.ark"
    shutil.copyfile(YORK, path)
    original = path.read_text(encoding="utf-8")
    comments = original.count("{")
    doc = _doc(path)
    data = doc.get_world().body["world"]
    data["places"][0]["x"] += 0.5
    assert doc.save({"world": data}).status == 200
    first = path.read_text(encoding="utf-8")
    assert first.count("{") == comments and len(first) >= len(original) - 20
    assert doc.backup.read_text(encoding="utf-8") == original
    assert doc.save({"world": data}).body["unchanged"] is True  # no change: .bak keeps the original
    assert doc.backup.read_text(encoding="utf-8") == original
    data["places"][1]["y"] -= 0.25
    assert doc.save({"world": data}).status == 200
    assert doc.backup.read_text(encoding="utf-8") == first
    assert path.read_text(encoding="utf-8").count("{") == comments
    second = parse_world(path.read_text(encoding="utf-8"))
    assert (second.places[0].x, second.places[1].y) == (data["places"][0]["x"], data["places"][1]["y"])


def test_edit_11_save_writes_through_a_symlink_atomically_keeping_mode(tmp_path: Path) -> None:
    """EDIT-11: a symlinked map is written through to its target (the link stays a link), with its mode kept."""
    real_dir = tmp_path / "real"
    real_dir.mkdir()
    target = real_dir / "map.ark"
    shutil.copyfile(YORK, target)
    os.chmod(target, 0o640)
    link = tmp_path / "link.ark"
    link.symlink_to(target)
    doc = _doc(link)
    data = doc.get_world().body["world"]
    data["places"][0]["x"] += 1.0
    assert doc.save({"world": data}).status == 200
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert parse_world(target.read_text(encoding="utf-8")).places[0].x == data["places"][0]["x"]
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    assert (real_dir / "map.ark.bak").read_bytes() == YORK.read_bytes()
    assert sorted(p.name for p in real_dir.iterdir()) == ["map.ark", "map.ark.bak"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.ark", "real"]


BROKEN = "landscape b;\nwidth 0 to 10;\nheight 0 to 5;\nbegin\n  obstacle w: wall; extent (1, 1) to (2, 2) end;\nend.\n"


def test_edit_12_broken_map_is_edited_as_text(tmp_path: Path) -> None:
    """EDIT-12: a map with a syntax error is served as text with the error positioned; bad text is refused,
    fixed text is saved (with .bak) and then loads as a world."""
    path = tmp_path / "b.ark"
    path.write_text(BROKEN, encoding="utf-8")
    doc = _doc(path)
    assert doc.get_world().status == 409
    source = doc.source().body
    assert source["text"] == BROKEN and source["base"] == digest(BROKEN.encode())
    (problem,) = source["problems"]
    assert (problem["line"], problem["column"]) == (5, 45) and "expected ';'" in problem["message"]
    still = doc.save_source({"text": BROKEN.replace("end;\nend.", "end\nend."), "base": source["base"]})
    assert still.status == 422 and still.body["problems"][0]["line"] == 5
    assert path.read_text(encoding="utf-8") == BROKEN
    fixed = BROKEN.replace("(2, 2) end;", "(2, 2); end;")
    assert doc.parse({"text": fixed}).body == {"ok": True, "problems": []}
    stale = doc.save_source({"text": fixed, "base": digest(b"other")})
    assert stale.status == 409 and path.read_text(encoding="utf-8") == BROKEN
    saved = doc.save_source({"text": fixed, "base": source["base"]})
    assert saved.status == 200 and saved.body["unchanged"] is False
    assert path.read_text(encoding="utf-8") == fixed and doc.backup.read_text(encoding="utf-8") == BROKEN
    world = doc.get_world()
    assert world.status == 200 and world.body["world"]["obstacles"][0]["name"] == "w"
    assert doc.save_source({"text": fixed}).body["unchanged"] is True


def test_edit_12_text_requests_are_checked(tmp_path: Path) -> None:
    """EDIT-12: the text endpoints refuse unknown fields and non-string text."""
    path = tmp_path / "b.ark"
    path.write_text(BROKEN, encoding="utf-8")
    doc = _doc(path)
    assert doc.parse({"text": 3}).status == 400
    assert doc.parse({"text": "x", "path": "/etc/passwd"}).status == 400
    assert doc.save_source({"text": None}).status == 400
    assert path.read_text(encoding="utf-8") == BROKEN


def test_edit_10_world_json_round_trip_keeps_text(tmp_path: Path) -> None:
    """EDIT-10: the page's JSON of a map, sent back, is the same world (so an unchanged save is a no-op)."""
    path = tmp_path / "york.ark"
    shutil.copyfile(YORK, path)
    doc = _doc(path)
    assert doc.get_world().body["world"] == world_to_json(parse_world(YORK.read_text(encoding="utf-8")))
