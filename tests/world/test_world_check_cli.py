"""``ark check MAP [--json]`` output and exit codes (WORLD-15)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ark.cli import main
from ark.errors import MapError
from ark.world.loading import load_map
from ark.world.model import World
from ark.world.raster import OccupancyRaster

ROOT = Path(__file__).resolve().parents[2]
FIGURE1 = ROOT / "maps" / "figure1.ark"


def test_world_15_valid_map_summary(capsys: pytest.CaptureFixture[str]) -> None:
    """WORLD-15: a good map prints a one-line summary of item counts and exits 0."""
    assert main(["check", str(FIGURE1)]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert out == [
        f"{FIGURE1}: ok: landscape newworld, 23.0 m x 16.5 m, 2 places, 2 obstacles (2 walls, 0 cylinders), "
        "0 landmarks, 0 regions, 0 doors"
    ]


def test_world_15_json(capsys: pytest.CaptureFixture[str]) -> None:
    """WORLD-15: ``--json`` prints the world's JSON form."""
    assert main(["check", str(FIGURE1), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["landscape"] == "newworld" and data["unit"] == "meter"
    assert data["bounds"] == [[22.5, 45.5], [12.0, 28.5]]
    assert [p["name"] for p in data["places"]] == ["Elevator", "RoboticsLab"]
    assert data["obstacles"][0] == {
        "name": "boundary2",
        "kind": "wall",
        "start": [39.849998, 25.200001],
        "end": [39.849998, 21.4],
        "elevation": [0.0, 0.0],
    }


def test_world_15_error_with_source_line_and_caret(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """WORLD-15: a bad map prints MAP:LINE:COL: error: MESSAGE, the line, a caret under the column; exit 2."""
    bad = tmp_path / "bad.ark"
    bad.write_text(
        "landscape l;\nwidth 0 to 10;\nheight 0 to 10;\nbegin\n"
        "\tobstacle c: cylinder; center (1, 1); radius 3 end;\nend.\n"
    )
    assert main(["check", str(bad)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.splitlines() == [
        f"{bad}:5:48: error: expected ';' after the radius, found 'end'",
        "\tobstacle c: cylinder; center (1, 1); radius 3 end;",
        "\t" + " " * 46 + "^",
    ]


def test_world_15_semantic_error_and_missing_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """WORLD-15: semantic errors point at the item; an unreadable file is a positionless error; both exit 2."""
    bad = tmp_path / "dup.ark"
    bad.write_text('landscape l; width 0 to 10; height 0 to 10; begin\n name (1, 1) "A";\n   name (2, 2) "A";\nend.\n')
    assert main(["check", str(bad)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [f"{bad}:3:4: error: A: duplicate place name 'A'", '   name (2, 2) "A";', "   ^"]
    assert main(["check", str(tmp_path / "none.ark")]) == 2
    assert capsys.readouterr().err.startswith(f"{tmp_path / 'none.ark'}: error: cannot read the file")


def _pgm_map(tmp_path: Path) -> Path:
    # 3 x 2 image: top row black, white, grey(205 -> unknown); bottom row white.
    (tmp_path / "m.pgm").write_bytes(b"P5\n3 2\n255\n" + bytes([0, 254, 205, 254, 254, 254]))
    yaml = tmp_path / "m.yaml"
    yaml.write_text(
        "image: m.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return yaml


def test_world_15_ros_yaml(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """WORLD-15: a map_server YAML is summarised: size, resolution, origin, occupied/free/unknown counts."""
    yaml = _pgm_map(tmp_path)
    assert main(["check", str(yaml)]) == 0
    assert capsys.readouterr().out.strip() == (
        f"{yaml}: ok: 3 x 2 cells at 0.5 m, origin (-1.0, 2.0), 1 occupied, 4 free, 1 unknown"
    )
    assert main(["check", str(yaml), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data == {
        "kind": "raster",
        "rows": 2,
        "cols": 3,
        "resolution": 0.5,
        "origin": [-1.0, 2.0],
        "yaw": 0.0,
        "occupied": 1,
        "free": 4,
        "unknown": 1,
    }


def test_world_15_ros_yaml_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """WORLD-15: map_server errors are printed the same way, with the YAML line and a caret."""
    yaml = _pgm_map(tmp_path)
    yaml.write_text(yaml.read_text().replace("resolution: 0.5", "resolution: -0.5"))
    assert main(["check", str(yaml)]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert lines[0].startswith(f"{yaml}:2:") and ": error: " in lines[0]
    assert lines[1] == "resolution: -0.5" and lines[2].endswith("^")


def test_load_map_dispatches_on_suffix(tmp_path: Path) -> None:
    """``load_map`` gives a World for .ark files and an OccupancyRaster for .yaml/.yml."""
    assert isinstance(load_map(FIGURE1), World)
    raster = load_map(_pgm_map(tmp_path))
    assert isinstance(raster, OccupancyRaster)
    assert raster.shape == (2, 3) and bool(np.all(~raster.occupied[0]))
    with pytest.raises(MapError):
        load_map(tmp_path / "missing.yml")


def test_world_15_bad_usage() -> None:
    """WORLD-15: a missing MAP argument is a usage error (exit 2)."""
    assert main(["check"]) == 2
