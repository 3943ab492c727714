"""``ark show`` and ``ark demo``: outputs, messages and exit codes."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from ark.cli import main

MAPS = Path(__file__).resolve().parents[2] / "maps"
BAD_ARK = 'landscape bad;\nwidth 0 to 10;\nheight 0 to 10;\nbegin\n  name (50, 5) "Out";\nend.\n'


def test_rend3_show_ark_png_and_svg(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """REND-3: ark show writes the picture named by -o (PNG or SVG) and exits 0."""
    assert main(["show", str(MAPS / "york-lab.ark"), "-o", str(tmp_path / "y.png")]) == 0
    assert (tmp_path / "y.png").read_bytes()[:4] == b"\x89PNG"
    assert main(["show", str(MAPS / "maze.ark"), "-o", str(tmp_path / "m.svg"), "--title", "Maze"]) == 0
    assert "<svg" in (tmp_path / "m.svg").read_text()[:2000]
    assert f"wrote {tmp_path / 'm.svg'}" in capsys.readouterr().out


def test_ros9_show_takes_ros_yaml(tmp_path: Path) -> None:
    """ROS-9: ark show takes a map_server YAML wherever it takes an .ark file."""
    assert main(["show", str(MAPS / "ros" / "depot" / "depot.yaml"), "-o", str(tmp_path / "d.png")]) == 0
    assert (tmp_path / "d.png").stat().st_size > 10_000


def test_rend3_show_bad_map_positioned(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """REND-3: a bad .ark map is reported as MAP:LINE:COL: error: with the source line and a caret; exit 2."""
    bad = tmp_path / "bad.ark"
    bad.write_text(BAD_ARK)
    assert main(["show", str(bad), "-o", str(tmp_path / "b.png")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"{bad}:5:")
    assert ": error: " in err and "^" in err and 'name (50, 5) "Out";' in err
    assert not (tmp_path / "b.png").exists()


def test_rend3_show_bad_ros_yaml_positioned(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """REND-3 / ROS-7: a bad map_server YAML gets the same positioned report; exit 2."""
    y = tmp_path / "m.yaml"
    y.write_text("image: m.pgm\nresolution: 0.05\nwobble: 1\n")
    assert main(["show", str(y), "-o", str(tmp_path / "b.png")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"{y}:3:1: error: unknown key 'wobble'")
    assert "wobble: 1\n^" in err


@pytest.mark.parametrize("out", ["x.jpg", "x", "x.png.txt"])
def test_rend3_show_bad_output_name(tmp_path: Path, out: str, capsys: pytest.CaptureFixture[str]) -> None:
    """REND-3: an output name that is not .png or .svg exits 2 with a message."""
    assert main(["show", str(MAPS / "york-lab.ark"), "-o", str(tmp_path / out)]) == 2
    assert "must end in .png or .svg" in capsys.readouterr().err


def test_rend3_show_missing_file_and_usage(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """REND-3: a missing map exits 2 with an error naming it; a missing -o is a usage error (2)."""
    assert main(["show", str(tmp_path / "none.ark"), "-o", str(tmp_path / "n.png")]) == 2
    assert "none.ark" in capsys.readouterr().err
    assert main(["show", str(MAPS / "york-lab.ark")]) == 2


def test_rend4_demo_renders_every_bundled_map(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """REND-4: ark demo validates and renders every bundled map, one line each, and exits 0."""
    assert main(["demo", "--maps-only", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    names = [p.stem for p in MAPS.glob("*.ark")] + [p.parent.name for p in MAPS.glob("ros/*/*.yaml")]
    for name in names:
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000
        assert any(line.startswith("ok") and f" {name} " in line for line in out.splitlines()), name
    assert f"{len(names)}/{len(names)} maps valid" in out


def test_rend4_demo_fails_on_a_bad_map(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """REND-4: one bad map makes ark demo print a FAIL line with the positioned error and exit 1."""
    maps = tmp_path / "maps"
    maps.mkdir()
    shutil.copy(MAPS / "uoft-ai-lab.ark", maps)
    (maps / "broken.ark").write_text(BAD_ARK)
    (maps / "ros" / "bad").mkdir(parents=True)
    (maps / "ros" / "bad" / "m.yaml").write_text("image: gone.pgm\n")
    assert main(["demo", "--maps", str(maps), "--out", str(tmp_path / "out")]) == 1
    out = capsys.readouterr().out
    assert any(line.startswith("ok") and "uoft-ai-lab" in line for line in out.splitlines())
    assert any(line.startswith("FAIL") and "broken" in line and "broken.ark:5:" in line for line in out.splitlines())
    assert any(line.startswith("FAIL") and " bad " in line for line in out.splitlines())
    assert (tmp_path / "out" / "uoft-ai-lab.png").exists() and not (tmp_path / "out" / "broken.png").exists()
    assert "1/3 maps valid" in out


def test_rend4_demo_without_maps(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """REND-4: a missing maps folder exits 2; a folder without maps exits 1."""
    assert main(["demo", "--maps", str(tmp_path / "nowhere")]) == 2
    assert "no maps folder" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert main(["demo", "--maps", str(tmp_path / "empty"), "--out", str(tmp_path / "o")]) == 1
    assert "no maps" in capsys.readouterr().err
