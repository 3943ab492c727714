"""ROS map_server maps: a small YAML file naming a greyscale image, read into an ``OccupancyRaster``.

The YAML reader understands exactly the map_server keys, one ``key: value`` per line::

    image: map.pgm                 # required; relative to the YAML file's folder, or absolute
    resolution: 0.05               # required; metres per pixel, > 0
    origin: [-10.0, -10.0, 0.0]    # required; (x, y, yaw) of the lower-left pixel
    negate: 0                      # required; 0/1 (or false/true)
    occupied_thresh: 0.65          # required; in [0, 1]
    free_thresh: 0.196             # required; in [0, free .. occupied_thresh]
    mode: trinary                  # optional; trinary (default), scale or raw

Anything else (an unknown, duplicate, missing or malformed key) is a ``MapError`` at its line and column.

Pixels are classified as map_server does. With ``v`` the pixel's grey value scaled to 0..255 (the mean of
the colour channels for an RGB(A) PNG) and ``negate`` applied as ``v -> 255 - v``:

- ``trinary``: ``p = (255 - v) / 255``; occupied if ``p > occupied_thresh``, free if ``p < free_thresh``,
  otherwise unknown.
- ``scale``: as trinary; map_server would give the cells between the thresholds a graded cost, which a
  three-valued raster cannot hold, so they are unknown (the conservative reading); a pixel whose alpha is
  below 1 is unknown, as in map_server.
- ``raw``: the value *is* the occupancy percentage (0..100, as in an OccupancyGrid); ``p = v / 100`` is
  classified with the same thresholds, and values above 100 (255 is the grid's -1) are unknown.

Costmap-filter masks (Nav2's keepout and speed filters) are map_server images too: :func:`load_mask` reads one
into the OccupancyGrid values map_server would publish (:func:`grid_values`): 0..100, or -1 for unknown.

Images are binary (P5, maxval up to 65535) or ASCII (P2) PGM, parsed here, and PNG, read with matplotlib.
The image's first row is the top of the map; the raster's row 0 is the bottom, so rows are flipped.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import numpy.typing as npt

from ark.errors import MapError
from ark.world.raster import OccupancyRaster

__all__ = ["MODES", "FilterMask", "MapYaml", "classify", "grid_values", "load", "load_mask", "parse_yaml", "read_image"]

Mode = Literal["trinary", "scale", "raw"]
MODES: tuple[Mode, ...] = ("trinary", "scale", "raw")

_REQUIRED = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
_KEYS = (*_REQUIRED, "mode")
_KEY_LINE = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)[ \t]*:(?:[ \t]+|$)")
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@dataclass(frozen=True, slots=True)
class MapYaml:
    """The validated contents of a map_server YAML file (``image`` is resolved to a path)."""

    image: Path
    resolution: float
    origin: tuple[float, float, float]
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: Mode = "trinary"


@dataclass(frozen=True, slots=True)
class _Value:
    text: str
    line: int
    column: int


def _strip_comment(line: str) -> str:
    """Drop a ``#`` comment (at the start or after whitespace) that lies outside quotes."""
    quote = ""
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = ""
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (i == 0 or line[i - 1] in " \t"):
            return line[:i]
    return line


def _split(text: str, path: str) -> dict[str, _Value]:
    """Split the file into ``key -> value`` with positions; rejects anything but flat ``key: value`` lines."""
    values: dict[str, _Value] = {}
    # Split on "\n" only, so line numbers agree with the source line an error report quotes.
    for number, raw in enumerate(text.split("\n"), start=1):
        line = _strip_comment(raw.rstrip("\r")).rstrip()
        if not line.strip() or (number == 1 and line.strip() == "---"):
            continue
        if line[0] in " \t":
            col = len(line) - len(line.lstrip()) + 1
            raise MapError("unexpected indentation: map_server YAML is flat 'key: value' lines", path=path,
                           line=number, column=col)
        match = _KEY_LINE.match(line)
        if match is None:
            raise MapError("expected 'key: value'", path=path, line=number, column=1)
        key = match.group(1)
        if key not in _KEYS:
            raise MapError(f"unknown key {key!r} (expected one of {', '.join(_KEYS)})", path=path,
                           line=number, column=1)
        if key in values:
            raise MapError(f"duplicate key {key!r} (first on line {values[key].line})", path=path,
                           line=number, column=1)
        value = line[match.end():].strip()
        column = match.end() + 1
        if not value:
            raise MapError(f"key {key!r} has no value", path=path, line=number, column=len(line) + 1)
        values[key] = _Value(value, number, column)
    return values


def _unquote(v: _Value, path: str) -> str:
    text = v.text
    if text[0] in "'\"":
        if len(text) < 2 or text[-1] != text[0]:
            raise MapError("unterminated quoted string", path=path, line=v.line, column=v.column)
        return text[1:-1]
    return text


def _number(text: str, v: _Value, key: str, path: str, column: int | None = None) -> float:
    if _NUMBER.fullmatch(text) is None:
        raise MapError(f"{key}: expected a number, got {text!r}", path=path, line=v.line,
                       column=v.column if column is None else column)
    return float(text)


def _fraction(v: _Value, key: str, path: str) -> float:
    value = _number(v.text, v, key, path)
    if not 0.0 <= value <= 1.0:
        raise MapError(f"{key} must lie in [0, 1], got {v.text}", path=path, line=v.line, column=v.column)
    return value


def _origin(v: _Value, path: str) -> tuple[float, float, float]:
    text = v.text
    if not (text.startswith("[") and text.endswith("]")):
        raise MapError("origin: expected [x, y, yaw]", path=path, line=v.line, column=v.column)
    parts = text[1:-1].split(",")
    if len(parts) != 3:
        raise MapError(f"origin: expected 3 numbers [x, y, yaw], got {len(parts)}", path=path, line=v.line,
                       column=v.column)
    numbers: list[float] = []
    offset = 1
    for part in parts:
        lead = len(part) - len(part.lstrip())
        numbers.append(_number(part.strip(), v, "origin", path, column=v.column + offset + lead))
        offset += len(part) + 1
    if not all(math.isfinite(n) for n in numbers):
        raise MapError("origin: numbers must be finite", path=path, line=v.line, column=v.column)
    x, y, yaw = numbers
    return x, y, yaw


def parse_yaml(text: str, path: str = "<yaml>") -> MapYaml:
    """Validate map_server YAML ``text``; ``image`` is resolved relative to ``path``'s folder."""
    values = _split(text, path)
    missing = [k for k in _REQUIRED if k not in values]
    if missing:
        last = text.count("\n") + 1
        raise MapError(f"missing required key(s): {', '.join(missing)}", path=path, line=last, column=1)

    image_text = _unquote(values["image"], path)
    if not image_text:
        v = values["image"]
        raise MapError("image: empty path", path=path, line=v.line, column=v.column)

    res_v = values["resolution"]
    resolution = _number(res_v.text, res_v, "resolution", path)
    if not (resolution > 0.0 and math.isfinite(resolution)):
        raise MapError(f"resolution must be a positive number of metres per pixel, got {res_v.text}", path=path,
                       line=res_v.line, column=res_v.column)

    neg_v = values["negate"]
    negate_map = {"0": False, "1": True, "false": False, "true": True}
    if neg_v.text.lower() not in negate_map:
        raise MapError(f"negate must be 0 or 1, got {neg_v.text!r}", path=path, line=neg_v.line, column=neg_v.column)

    occupied = _fraction(values["occupied_thresh"], "occupied_thresh", path)
    free = _fraction(values["free_thresh"], "free_thresh", path)
    if free > occupied:
        fv = values["free_thresh"]
        raise MapError(f"free_thresh {free} is above occupied_thresh {occupied}", path=path, line=fv.line,
                       column=fv.column)

    mode: Mode = "trinary"
    if "mode" in values:
        mv = values["mode"]
        name = _unquote(mv, path)
        if name not in MODES:
            raise MapError(f"mode must be one of {', '.join(MODES)}, got {name!r}", path=path, line=mv.line,
                           column=mv.column)
        mode = name

    image = Path(image_text)
    if not image.is_absolute():
        image = Path(path).parent / image
    return MapYaml(image, resolution, _origin(values["origin"], path), negate_map[neg_v.text.lower()],
                   occupied, free, mode)


def _pgm(data: bytes, path: str) -> npt.NDArray[np.float64]:
    """Grey values of a P5 or P2 PGM, scaled to 0..255, first row = top of the image."""
    magic = data[:2]
    if not (data[2:3].isspace() or data[2:3] == b"#"):
        raise MapError("PGM header: expected whitespace after the magic number", path=path)
    pos = 2
    tokens: list[int] = []
    # Header: three integers separated by whitespace, with '#' comments running to the end of a line.
    while len(tokens) < 3:
        while pos < len(data) and (data[pos : pos + 1].isspace() or data[pos : pos + 1] == b"#"):
            if data[pos : pos + 1] == b"#":
                end = data.find(b"\n", pos)
                pos = len(data) if end < 0 else end
            pos += 1
        start = pos
        while pos < len(data) and data[pos : pos + 1].isdigit():
            pos += 1
        if start == pos:
            what = ("width", "height", "maxval")[len(tokens)]
            raise MapError(f"PGM header: expected the {what} at byte {start}", path=path)
        tokens.append(int(data[start:pos]))
    width, height, maxval = tokens
    if width <= 0 or height <= 0:
        raise MapError(f"PGM header: bad size {width} x {height}", path=path)
    if not 0 < maxval < 65536:
        raise MapError(f"PGM header: maxval {maxval} is outside 1..65535", path=path)
    if pos >= len(data) or not data[pos : pos + 1].isspace():
        raise MapError("PGM header: expected whitespace after maxval", path=path)
    pos += 1  # exactly one whitespace byte separates the header from the raster
    count = width * height
    if magic == b"P5":
        dtype = np.dtype(">u2") if maxval > 255 else np.dtype("u1")
        need = count * dtype.itemsize
        if len(data) - pos < need:
            raise MapError(f"truncated PGM: {width} x {height} needs {need} bytes of pixels, found {len(data) - pos}",
                           path=path)
        pixels = np.frombuffer(data, dtype=dtype, count=count, offset=pos).astype(np.int64)
    else:
        body = re.sub(rb"#[^\n]*", b" ", data[pos:]).split()
        if len(body) < count:
            raise MapError(f"truncated PGM: {width} x {height} needs {count} values, found {len(body)}", path=path)
        if not all(t.isdigit() for t in body[:count]):
            raise MapError("ASCII PGM: pixel values must be non-negative integers", path=path)
        pixels = np.array([int(t) for t in body[:count]], dtype=np.int64)
    if int(pixels.max()) > maxval:
        raise MapError(f"PGM pixel value {int(pixels.max())} exceeds maxval {maxval}", path=path)
    grey: npt.NDArray[np.float64] = pixels.reshape(height, width).astype(np.float64) * (255.0 / maxval)
    return grey


def _png(file: Path) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """Grey values (0..255, mean of the colour channels) and a translucent-pixel mask of a PNG."""
    import matplotlib.image  # imported here: only PNG maps pay for matplotlib

    try:
        img = np.asarray(matplotlib.image.imread(file, format="png"), dtype=np.float64)
    except Exception as exc:  # the PNG decoder raises several unrelated types on corrupt input
        raise MapError(f"unreadable PNG: {exc}", path=str(file)) from None
    if img.ndim == 2:
        return img * 255.0, np.zeros(img.shape, dtype=np.bool_)
    if img.ndim != 3 or img.shape[2] not in (2, 3, 4):
        raise MapError(f"unsupported PNG layout {img.shape}", path=str(file))
    channels = img.shape[2]
    colour = img[:, :, :1] if channels == 2 else img[:, :, :3]
    translucent: npt.NDArray[np.bool_] = (img[:, :, -1] < 1.0) if channels in (2, 4) else np.zeros(
        img.shape[:2], dtype=np.bool_)
    grey: npt.NDArray[np.float64] = colour.mean(axis=2) * 255.0
    return grey, translucent


def read_image(file: Path) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """Read a PGM or PNG map image: grey values in 0..255 (top row first) and a translucent-pixel mask.

    The format is recognised by its magic bytes, not its name; anything else is a ``MapError``.
    """
    try:
        data = file.read_bytes()
    except OSError as exc:
        raise MapError(f"cannot read image: {exc.strerror or exc}", path=str(file)) from None
    if data[:2] in (b"P5", b"P2"):
        grey = _pgm(data, str(file))
        return grey, np.zeros(grey.shape, dtype=np.bool_)
    if data.startswith(_PNG_MAGIC):
        return _png(file)
    raise MapError("not a PGM (P5/P2) or PNG image (unrecognised magic bytes)", path=str(file))


def classify(grey: npt.NDArray[np.float64], translucent: npt.NDArray[np.bool_],
             meta: MapYaml) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
    """(occupied, unknown) masks of image pixels under ``meta``'s negate, thresholds and mode."""
    value = 255.0 - grey if meta.negate else grey
    if meta.mode == "raw":
        level = np.rint(value)
        in_range = level <= 100.0
        p = level / 100.0
    else:
        in_range = np.ones(value.shape, dtype=np.bool_)
        p = (255.0 - value) / 255.0
    occupied = in_range & (p > meta.occupied_thresh)
    free = in_range & (p < meta.free_thresh)
    if meta.mode == "scale":
        # map_server makes translucent pixels unknown in scale mode, even when dark or light.
        occupied &= ~translucent
        free &= ~translucent
    unknown = ~(occupied | free)
    return occupied, unknown


def _read(yaml_path: str | Path, what: str) -> tuple[MapYaml, npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """A map_server YAML file (a ``what``: map or mask) and its image: (metadata, grey values, translucent)."""
    path = str(yaml_path)
    try:
        text = Path(yaml_path).read_bytes().decode("utf-8")
    except OSError as exc:
        raise MapError(f"cannot read {what}: {exc.strerror or exc}", path=path) from None
    except UnicodeDecodeError as exc:
        raise MapError(f"{what} YAML is not UTF-8 text (byte {exc.start})", path=path) from None
    meta = parse_yaml(text, path)
    if not meta.image.is_file():
        v = _split(text, path)["image"]
        raise MapError(f"image file not found: {meta.image}", path=path, line=v.line, column=v.column)
    grey, translucent = read_image(meta.image)
    return meta, grey, translucent


def load(yaml_path: str | Path) -> OccupancyRaster:
    """Load a map_server YAML file and its image into an ``OccupancyRaster`` (row 0 = bottom of the map).

    Every problem (unreadable or malformed YAML, missing or bad image) is a ``MapError`` naming the file,
    with the YAML line and column where one applies.
    """
    meta, grey, translucent = _read(yaml_path, "map")
    occupied, unknown = classify(grey, translucent, meta)
    x, y, yaw = meta.origin
    return OccupancyRaster(
        occupied=np.ascontiguousarray(occupied[::-1]),
        unknown=np.ascontiguousarray(unknown[::-1]),
        resolution=meta.resolution,
        origin=(x, y),
        yaw=yaw,
        source=str(yaml_path),
    )


def grid_values(grey: npt.NDArray[np.float64], translucent: npt.NDArray[np.bool_],
                meta: MapYaml) -> npt.NDArray[np.int16]:
    """The OccupancyGrid value map_server publishes for each pixel: 100 above ``occupied_thresh``, 0 below
    ``free_thresh``; between them -1 (``trinary``) or ``rint(100 * (p - free_thresh) / (occupied_thresh -
    free_thresh))`` (``scale``; -1 where translucent), as Nav2's map_server does; in ``raw`` mode the value
    itself (0..100, else -1)."""
    value = 255.0 - grey if meta.negate else grey
    if meta.mode == "raw":
        level = np.rint(value)
        return np.where(level <= 100.0, level, -1).astype(np.int16)
    p = (255.0 - value) / 255.0
    out = np.full(p.shape, -1, dtype=np.int16)
    if meta.mode == "scale":
        span = meta.occupied_thresh - meta.free_thresh
        between = np.rint(100.0 * (p - meta.free_thresh) / span) if span > 0 else np.full(p.shape, -1.0)
        out = np.clip(between, 0, 100).astype(np.int16)
        out[translucent] = -1
    out[p > meta.occupied_thresh] = 100
    out[p < meta.free_thresh] = 0
    return out


@dataclass(frozen=True, eq=False)
class FilterMask:
    """A costmap-filter mask: OccupancyGrid ``values`` (rows, cols; row 0 the bottom; -1 unknown, else 0..100),
    its ``resolution`` (m/cell) and ``origin`` (the lower-left corner of cell (0, 0))."""

    values: npt.NDArray[np.int16]
    resolution: float
    origin: tuple[float, float]
    source: str = "<mask>"


def load_mask(yaml_path: str | Path) -> FilterMask:
    """Load a map_server YAML file and its image as a :class:`FilterMask` (errors as :func:`load`)."""
    meta, grey, translucent = _read(yaml_path, "mask")
    values = grid_values(grey, translucent, meta)
    x, y, _ = meta.origin
    return FilterMask(np.ascontiguousarray(values[::-1]), meta.resolution, (x, y), str(yaml_path))
