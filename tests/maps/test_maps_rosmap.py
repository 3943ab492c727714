"""ROS map_server import: the YAML reader, the PGM/PNG readers, thresholds, modes, flipping and errors."""

from __future__ import annotations

import re
import zlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ark.errors import MapError
from ark.world import rosmap

ROS_DIR = Path(__file__).resolve().parents[2] / "maps" / "ros"

YAML = """image: {image}
resolution: 0.1
origin: [1.5, -2.0, 0.25]
negate: {negate}
occupied_thresh: 0.65
free_thresh: 0.196
"""


def _pgm_p5(pixels: np.ndarray, maxval: int = 255, comment: bool = True) -> bytes:
    h, w = pixels.shape
    header = b"P5\n" + (b"# made by the test\n" if comment else b"") + f"{w} {h}\n{maxval}\n".encode()
    dtype = ">u2" if maxval > 255 else "u1"
    return header + pixels.astype(dtype).tobytes()


def _png(pixels: np.ndarray, channels: int = 1) -> bytes:
    """A minimal 8-bit PNG (greyscale, RGB or RGBA), hand-encoded so the test does not trust a writer."""
    h, w = pixels.shape[:2]
    colour_type = {1: 0, 3: 2, 4: 6}[channels]
    raw = b"".join(b"\x00" + pixels[r].astype("u1").tobytes() for r in range(h))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return len(data).to_bytes(4, "big") + kind + data + zlib.crc32(kind + data).to_bytes(4, "big")

    ihdr = w.to_bytes(4, "big") + h.to_bytes(4, "big") + bytes([8, colour_type, 0, 0, 0])
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


def _write(tmp_path: Path, image_bytes: bytes, name: str = "m.pgm", negate: int = 0, extra: str = "") -> Path:
    (tmp_path / name).write_bytes(image_bytes)
    y = tmp_path / "m.yaml"
    y.write_text(YAML.format(image=name, negate=negate) + extra)
    return y


# A 2 x 3 image: top row dark (occupied), middle grey, white; bottom row the map_server palette.
PIXELS = np.array([[0, 128, 255], [254, 205, 0]])


def test_ros1_thresholds_trinary(tmp_path: Path) -> None:
    """ROS-3: p = (255 - v)/255; occupied if p > occupied_thresh, free if p < free_thresh, else unknown."""
    r = rosmap.load(_write(tmp_path, _pgm_p5(PIXELS)))
    # raster row 0 is the image's bottom row
    assert r.occupied.tolist() == [[False, False, True], [True, False, False]]
    assert r.unknown.tolist() == [[False, True, False], [False, True, False]]
    assert r.free.tolist() == [[True, False, False], [False, False, True]]


def test_ros3_threshold_edges_are_strict(tmp_path: Path) -> None:
    """ROS-3: a pixel exactly at a threshold is unknown (both comparisons are strict)."""
    meta = rosmap.parse_yaml("image: x.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\n"
                             "occupied_thresh: 0.6\nfree_thresh: 0.2\n", "t.yaml")
    grey = np.array([[255 - 0.6 * 255, 255 - 0.2 * 255, 255 - 0.61 * 255, 255 - 0.19 * 255]])
    occ, unk = rosmap.classify(grey, np.zeros(grey.shape, dtype=bool), meta)
    assert occ.tolist() == [[False, False, True, False]]
    assert unk.tolist() == [[True, True, False, False]]


def test_ros4_negate_inverts(tmp_path: Path) -> None:
    """ROS-4: with negate 1, p = v/255: white is occupied and black free."""
    r = rosmap.load(_write(tmp_path, _pgm_p5(PIXELS), negate=1))
    # bottom row 254, 205, 0 -> p = 0.996, 0.804, 0; top row 0, 128, 255 -> p = 0, 0.502, 1
    assert r.occupied.tolist() == [[True, True, False], [False, False, True]]
    assert r.free.tolist() == [[False, False, True], [True, False, False]]


def test_ros2_flip_resolution_origin(tmp_path: Path) -> None:
    """ROS-2: the image's top row becomes the raster's top (last) row; resolution, origin and yaw are kept."""
    img = np.full((4, 5), 254)
    img[0, 0] = 0  # top-left pixel of the image
    r = rosmap.load(_write(tmp_path, _pgm_p5(img)))
    assert r.shape == (4, 5)
    assert r.occupied[3, 0] and r.occupied.sum() == 1
    assert r.resolution == 0.1 and r.origin == (1.5, -2.0) and r.yaw == 0.25
    assert r.x_range == pytest.approx((1.5, 2.0)) and r.y_range == pytest.approx((-2.0, -1.6))


def test_ros5_ascii_pgm_with_comments(tmp_path: Path) -> None:
    """ROS-5: an ASCII P2 PGM with comments between header fields and in the pixels reads like its P5 twin."""
    text = b"P2\n# w h\n3 # width\n2\n# maxval next\n255\n0 128 255 # row 0\n254 205\n0\n"
    r = rosmap.load(_write(tmp_path, text))
    twin = rosmap.load(_write(tmp_path, _pgm_p5(PIXELS), name="twin.pgm"))
    assert (r.occupied == twin.occupied).all() and (r.unknown == twin.unknown).all()


def test_ros5_sixteen_bit_pgm(tmp_path: Path) -> None:
    """ROS-5: a 16-bit P5 PGM (maxval 65535, big-endian) is scaled to 0..255 before thresholds."""
    img = (PIXELS * 257).astype(np.int64)  # 255 -> 65535
    r = rosmap.load(_write(tmp_path, _pgm_p5(img, maxval=65535)))
    twin = rosmap.load(_write(tmp_path, _pgm_p5(PIXELS), name="twin.pgm"))
    assert (r.occupied == twin.occupied).all() and (r.unknown == twin.unknown).all()


def test_ros5_png_grey_rgb_rgba(tmp_path: Path) -> None:
    """ROS-5: PNG images (grey, RGB averaged over channels, RGBA) classify like the PGM."""
    twin = rosmap.load(_write(tmp_path, _pgm_p5(PIXELS), name="twin.pgm"))
    grey = rosmap.load(_write(tmp_path, _png(PIXELS), name="g.png"))
    rgb = rosmap.load(_write(tmp_path, _png(np.repeat(PIXELS[:, :, None], 3, axis=2), 3), name="c.png"))
    rgba_px = np.concatenate([np.repeat(PIXELS[:, :, None], 3, axis=2), np.full((2, 3, 1), 255)], axis=2)
    rgba = rosmap.load(_write(tmp_path, _png(rgba_px, 4), name="a.png"))
    for r in (grey, rgb, rgba):
        assert (r.occupied == twin.occupied).all() and (r.unknown == twin.unknown).all()


def test_ros6_scale_mode_translucent_unknown(tmp_path: Path) -> None:
    """ROS-6: in scale mode a translucent pixel is unknown even when black; opaque ones follow the thresholds."""
    px = np.zeros((1, 2, 4))
    px[0, 1, 3] = 255  # opaque black -> occupied
    px[0, 0, 3] = 100  # translucent black -> unknown
    r = rosmap.load(_write(tmp_path, _png(px, 4), name="a.png", extra="mode: scale\n"))
    assert r.occupied.tolist() == [[False, True]] and r.unknown.tolist() == [[True, False]]
    tri = rosmap.load(_write(tmp_path, _png(px, 4), name="b.png", extra="mode: trinary\n"))
    assert tri.occupied.tolist() == [[True, True]]


def test_ros6_raw_mode_is_percentage(tmp_path: Path) -> None:
    """ROS-6: in raw mode the value is an occupancy percentage; values above 100 are unknown."""
    img = np.array([[0, 19, 50, 66, 100, 255]])
    r = rosmap.load(_write(tmp_path, _pgm_p5(img), extra="mode: raw\n"))
    assert r.free.tolist() == [[True, True, False, False, False, False]]
    assert r.occupied.tolist() == [[False, False, False, True, True, False]]
    assert r.unknown.tolist() == [[False, False, True, False, False, True]]


@pytest.mark.parametrize(
    ("folder", "yaml_name", "size", "resolution", "origin"),
    [
        ("turtlebot3_world", "map.yaml", (384, 384), 0.05, (-10.0, -10.0)),
        ("aws_small_warehouse_002", "map.yaml", (1536, 1504), 0.02, (-10.0, -20.24)),
        ("depot", "depot.yaml", (604, 307), 0.05, (0.0, 0.0)),
    ],
)
def test_ros1_real_maps(folder: str, yaml_name: str, size: tuple[int, int], resolution: float,
                        origin: tuple[float, float]) -> None:
    """ROS-1: each bundled real map loads with the size (width x height px), resolution and origin of SOURCES.md."""
    r = rosmap.load(ROS_DIR / folder / yaml_name)
    assert (r.shape[1], r.shape[0]) == size
    assert r.resolution == resolution and r.origin == origin and r.yaw == 0.0
    assert r.occupied.any() and r.free.any()


def test_ros1_sources_table_matches() -> None:
    """ROS-1: the sizes in SOURCES.md are the ones in the PGM headers (the table and the files agree)."""
    table = (ROS_DIR / "SOURCES.md").read_text()
    for folder, w, h in re.findall(r"\| `(\w+)/` \(`\w+\.yaml`.*?\| (\d+) × (\d+) \|", table):
        yaml_file = next((ROS_DIR / folder).glob("*.yaml"))
        r = rosmap.load(yaml_file)
        assert (r.shape[1], r.shape[0]) == (int(w), int(h))


def test_ros3_real_map_pixel_shares() -> None:
    """ROS-3: turtlebot3_world's 205-grey pixels (94.1 %) are unknown; depot's free_thresh 0.25 makes them free."""
    tb = rosmap.load(ROS_DIR / "turtlebot3_world" / "map.yaml")
    assert tb.unknown.mean() == pytest.approx(0.941, abs=0.001)
    assert tb.occupied.mean() == pytest.approx(0.005, abs=0.001)
    depot = rosmap.load(ROS_DIR / "depot" / "depot.yaml")
    # (255 - 205)/255 = 0.196 < 0.25: map_server classifies these pixels as free
    assert depot.unknown.mean() == 0.0
    assert depot.occupied.mean() == pytest.approx(0.032, abs=0.001)


def _err(text: str, tmp_path: Path, image: bytes | None = None) -> MapError:
    if image is not None:
        (tmp_path / "m.pgm").write_bytes(image)
    y = tmp_path / "bad.yaml"
    y.write_text(text)
    with pytest.raises(MapError) as info:
        rosmap.load(y)
    assert info.value.path.endswith(".yaml") or info.value.path.endswith(".pgm")
    return info.value


GOOD = "image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n"


@pytest.mark.parametrize(
    ("text", "line", "column", "words"),
    [
        (GOOD + "colour: red\n", 7, 1, "unknown key 'colour'"),
        (GOOD.replace("negate: 0\n", ""), 6, 1, "missing required key(s): negate"),
        (GOOD + "resolution: 0.2\n", 7, 1, "duplicate key 'resolution'"),
        (GOOD.replace("0.1", "fast"), 2, 13, "expected a number"),
        (GOOD.replace("0.1", "-0.1"), 2, 13, "positive"),
        (GOOD.replace("[0, 0, 0]", "[0, 0]"), 3, 9, "3 numbers"),
        (GOOD.replace("[0, 0, 0]", "[0, x, 0]"), 3, 13, "expected a number"),
        (GOOD.replace("[0, 0, 0]", "0 0 0"), 3, 9, "[x, y, yaw]"),
        (GOOD.replace("[0, 0, 0]", "[1e400, 0, 0]"), 3, 9, "finite"),
        (GOOD.replace("negate: 0", "negate: 2"), 4, 9, "negate must be 0 or 1"),
        (GOOD.replace("0.65", "1.5"), 5, 18, "[0, 1]"),
        (GOOD.replace("0.2\n", "0.7\n"), 6, 14, "above occupied_thresh"),
        (GOOD + "mode: fancy\n", 7, 7, "mode must be one of"),
        (GOOD + "  mode: raw\n", 7, 3, "indentation"),
        (GOOD + "mode:\n", 7, 6, "no value"),
        ("image m.pgm\n" + GOOD[12:], 1, 1, "expected 'key: value'"),
        (GOOD.replace("m.pgm", "missing.pgm"), 1, 8, "image file not found"),
    ],
)
def test_ros7_yaml_errors_positioned(tmp_path: Path, text: str, line: int, column: int, words: str) -> None:
    """ROS-7: unknown, missing, duplicate and malformed keys are MapErrors at their line and column."""
    e = _err(text, tmp_path, _pgm_p5(PIXELS))
    assert words in e.message
    assert (e.line, e.column) == (line, column)
    assert e.path.endswith("bad.yaml")


def test_ros7_comments_and_quotes_accepted(tmp_path: Path) -> None:
    """ROS-7: '#' comments, blank lines, a leading '---', CRLF line ends and a quoted image name are fine."""
    (tmp_path / "a b.pgm").write_bytes(_pgm_p5(PIXELS))
    text = "---\n# a map\nimage: 'a b.pgm'   # quoted\n\n" + GOOD.split("\n", 1)[1]
    y = tmp_path / "ok.yaml"
    y.write_text(text)
    assert rosmap.load(y).shape == (2, 3)
    y.write_bytes(text.replace("\n", "\r\n").encode())
    assert rosmap.load(y).shape == (2, 3)


@pytest.mark.parametrize(
    ("image", "words"),
    [
        (_pgm_p5(PIXELS)[:-2], "truncated PGM"),
        (b"P6\n3 2\n255\n" + bytes(18), "magic"),
        (b"GIF89a", "magic"),
        (b"", "magic"),
        (b"P5\n3\n", "expected the height"),
        (b"P53 2\n255\n" + bytes(6), "whitespace after the magic"),
        (b"P5\n0 2\n255\n", "bad size"),
        (b"P5\n3 2\n70000\n" + bytes(12), "maxval"),
        (b"P2\n3 2\n255\n1 2 3 4 5\n", "truncated PGM"),
        (b"P2\n3 2\n100\n1 2 3 4 5 200\n", "exceeds maxval"),
        (b"P2\n3 2\n255\n1 2 x 4 5 6\n", "non-negative integers"),
        (b"\x89PNG\r\n\x1a\n" + bytes(20), "unreadable PNG"),
    ],
)
def test_ros8_bad_images_name_the_file(tmp_path: Path, image: bytes, words: str) -> None:
    """ROS-8: truncated images, wrong magic and corrupt headers are MapErrors naming the image file."""
    e = _err(GOOD, tmp_path, image)
    assert words in e.message
    assert e.path.endswith("m.pgm")


def test_ros8_unreadable_yaml(tmp_path: Path) -> None:
    """ROS-8: a missing YAML file or one that is not UTF-8 is a MapError, not an OSError or UnicodeError."""
    with pytest.raises(MapError, match="cannot read"):
        rosmap.load(tmp_path / "nope.yaml")
    y = tmp_path / "bin.yaml"
    y.write_bytes(b"\xff\xfe\x00image")
    with pytest.raises(MapError, match="not UTF-8"):
        rosmap.load(y)


# --- fuzzing: whatever the bytes, only MapError ---------------------------------------------------------------


_LINES = st.sampled_from([
    "image: m.pgm", "resolution: 0.05", "origin: [0, 0, 0]", "negate: 0", "occupied_thresh: 0.65",
    "free_thresh: 0.2", "mode: raw", "mode: scale", "origin: [1e400, 0, 0]", "resolution: 1e400", "  x: 1",
    "image:", "# c", "", "---", "image: 'm.pgm", "origin: [,,]", "negate: true", "free_thresh: -0",
])


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(lines=st.lists(st.one_of(_LINES, st.text(max_size=30)), max_size=10))
def test_ros7_fuzz_yaml_only_map_errors(tmp_path: Path, lines: list[str]) -> None:
    """ROS-7: any YAML text either loads or raises MapError with a line inside the file."""
    (tmp_path / "m.pgm").write_bytes(_pgm_p5(PIXELS))
    y = tmp_path / "f.yaml"
    text = "\n".join(lines)
    y.write_bytes(text.encode("utf-8", errors="replace"))
    try:
        rosmap.load(y)
    except MapError as e:
        assert 0 <= e.line <= text.count("\n") + 1


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(head=st.sampled_from([b"P5", b"P2", b"\x89PNG\r\n\x1a\n", b""]), body=st.binary(max_size=64),
       header=st.sampled_from([b"", b"\n3 2\n255\n", b" 2 2 65535 ", b"\n# c\n1 1\n1\n", b"\n99999 99999 255\n"]))
def test_ros8_fuzz_images_only_map_errors(tmp_path: Path, head: bytes, header: bytes, body: bytes) -> None:
    """ROS-8: any image bytes either load or raise MapError naming the image."""
    (tmp_path / "m.pgm").write_bytes(head + header + body)
    y = tmp_path / "f.yaml"
    y.write_text(GOOD)
    try:
        r = rosmap.load(y)
    except MapError as e:
        assert e.path.endswith("m.pgm")
    else:
        assert r.occupied.shape == r.unknown.shape
