"""Bounded numbers (WORLD-17, WORLD-18): extreme values get a positioned error or a sized answer, never a traceback."""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ark.cli import main
from ark.errors import MapError
from ark.world.model import MAX_COORDINATE, Cylinder, Region, Wall, World
from ark.world.parser import parse_world
from ark.world.validate import problems

HEAD = "landscape t;\nwidth 0 to 10;\nheight 0 to 10;\nbegin\n"


@pytest.mark.parametrize(
    ("text", "where", "words"),
    [
        ("landscape t;\nwidth 0 to 1e308;\nheight 0 to 10;\nbegin\nend.", (2, 1), "width: bound 1e+308 m is beyond"),
        ("landscape t;\nwidth 0 to 10;\nheight -2e6 to 10;\nbegin\nend.", (3, 1), "height: bound -2000000.0 m"),
        ("landscape t;\nunit millimeter;\nwidth 0 to 2e9;\nheight 0 to 10;\nbegin\nend.", (3, 1), "beyond the limit"),
        (HEAD + "obstacle c: cylinder; center (5, 5); radius 1e308; end;\nend.", (5, 1), "c: radius 1e+308 m"),
        (HEAD + "obstacle w: wall; extent (1, 1) to (2, 2); elevation 0 to 1e7; end;\nend.", (5, 1), "elevation"),
        (HEAD + "region r: ramp; polygon (1, 1), (2, 1), (2, 2); cost 1e300; end;\nend.", (5, 1), "r: cost 1e+300"),
        ("landscape t;\nwidth 0 to 1e999;\nheight 0 to 10;\nbegin\nend.", (2, 12), "out of range"),
    ],
)
def test_world_17_limits_are_positioned(text: str, where: tuple[int, int], words: str) -> None:
    """WORLD-17: a length or coordinate beyond 1e6 m (after unit conversion) is a positioned MapError."""
    with pytest.raises(MapError) as info:
        parse_world(text, "m.ark")
    assert (info.value.line, info.value.column) == where
    assert words in info.value.message
    if "out of range" not in words:
        assert "|value| <= 1e+06 m" in info.value.message or "limit of" in info.value.message


def test_world_17_limits_on_the_model() -> None:
    """WORLD-17: the model's rules (used by the editor's JSON) apply the same limit, item by item."""
    big = World("t", (0.0, MAX_COORDINATE), (-MAX_COORDINATE, 0.0))
    assert problems(big) == []
    bad = World(
        "t",
        (0.0, 10.0),
        (0.0, 10.0),
        obstacles=(Wall("w", (1.0, 1.0), (2.0, 2.0), (0.0, 2e6)), Cylinder("c", (1.0, 1.0), 1.5e6)),
        regions=(Region("r", "ramp", ((1.0, 1.0), (2.0, 1.0), (2.0, 2.0)), 2e6),),
    )
    assert [p.item for p in problems(bad)] == ["w", "c", "r"]
    assert problems(World("t", (0.0, 1e7), (0.0, 1.0)))[0].message.startswith("width: bound 10000000.0 m")


_NUMBERS = st.sampled_from(
    ["0", "1", "5", "-3", "1e6", "-1e6", "1000001", "1e308", "-1e308", "1e-300", "5e-324", "1e999", "2.5", "9.99e5"]
)
_RESOLUTIONS = st.sampled_from(["1e-300", "5e-324", "1e-320", "1e-9", "1e-3", "0.05", "0.5", "1e6", "1e308", "0", "-1"])


_SLOW = [HealthCheck.too_slow, HealthCheck.function_scoped_fixture]


@st.composite
def _extreme_maps(draw: st.DrawFn) -> str:
    n = draw
    lines = [
        "landscape x;",
        f"unit {draw(st.sampled_from(['meter', 'millimeter', 'foot']))};",
        f"width {n(_NUMBERS)} to {n(_NUMBERS)};",
        f"height {n(_NUMBERS)} to {n(_NUMBERS)};",
        "begin",
    ]
    for i in range(draw(st.integers(0, 3))):
        kind = draw(st.sampled_from(["wall", "cylinder", "place", "region"]))
        if kind == "wall":
            ends = f"({n(_NUMBERS)}, {n(_NUMBERS)}) to ({n(_NUMBERS)}, {n(_NUMBERS)})"
            lines.append(f"obstacle w{i}: wall; extent {ends}; end;")
        elif kind == "cylinder":
            lines.append(f"obstacle c{i}: cylinder; center ({n(_NUMBERS)}, {n(_NUMBERS)}); radius {n(_NUMBERS)}; end;")
        elif kind == "place":
            lines.append(f'name ({n(_NUMBERS)}, {n(_NUMBERS)}) "p{i}";')
        else:
            pts = ", ".join(f"({n(_NUMBERS)}, {n(_NUMBERS)})" for _ in range(3))
            lines.append(f"region r{i}: rough; polygon {pts}; cost {n(_NUMBERS)}; end;")
    lines.append("end.")
    return "\n".join(lines) + "\n"


@settings(max_examples=60, deadline=None, suppress_health_check=_SLOW)
@given(text=_extreme_maps(), resolution=_RESOLUTIONS, ends=st.tuples(_NUMBERS, _NUMBERS, _NUMBERS, _NUMBERS))
def test_world_18_extreme_numbers_check_and_plan(
    text: str, resolution: str, ends: tuple[str, str, str, str], capsys: pytest.CaptureFixture[str]
) -> None:
    """WORLD-18: `ark check` and `ark plan` on maps with extreme numbers exit 0, 1 or 2, never a traceback."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "x.ark"
        path.write_text(text, encoding="utf-8")
        checked = main(["check", str(path)])
        assert checked in (0, 2)
        planned = main(
            ["plan", str(path), "--from", f"{ends[0]},{ends[1]}", "--to", f"{ends[2]},{ends[3]}", "--resolution",
             resolution]
        )
        assert planned in (0, 1, 2)
        if checked == 2:
            assert planned == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err


@settings(max_examples=8, deadline=None, suppress_health_check=_SLOW)
@given(text=_extreme_maps())
def test_world_18_extreme_numbers_show(text: str, capsys: pytest.CaptureFixture[str]) -> None:
    """WORLD-18: `ark show` on maps with extreme numbers renders a bounded picture or exits 2."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "x.ark"
        path.write_text(text, encoding="utf-8")
        shown = main(["show", str(path), "-o", str(Path(folder) / "x.png")])
        assert shown in (0, 2)
        if shown == 0:
            assert (Path(folder) / "x.png").stat().st_size < 2_000_000
    assert "Traceback" not in capsys.readouterr().err


def test_world_18_the_largest_map_shows_quickly(tmp_path: Path) -> None:
    """WORLD-18: a 1e6 x 1e6 m map renders with a bounded number of grid lines (it took minutes and 1 GB)."""
    path = tmp_path / "big.ark"
    path.write_text(
        "landscape b;\nwidth 0 to 1e6;\nheight 0 to 1e6;\nbegin\n"
        "obstacle c: cylinder; center (5e5, 5e5); radius 1e5; end;\nend.\n",
        encoding="utf-8",
    )
    assert main(["show", str(path), "-o", str(tmp_path / "big.png")]) == 0
    from ark.world.render import make_figure

    _, ax = make_figure(parse_world(path.read_text(encoding="utf-8")))
    assert len(ax.xaxis.get_minorticklocs()) <= 200 and len(ax.yaxis.get_minorticklocs()) <= 200
