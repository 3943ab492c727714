"""The map editor's JSON API, apart from HTTP: load, validate, save and plan one map file, or edit its text.

The page exchanges worlds as the ``ark check --json`` document (``ark.world.jsonio``). Saving runs the
same validation as ``ark check`` (the model's semantic rules, then the canonical text parsed back and
compared with the world it came from) and writes nothing unless every check passes. The text written is
the file's own text with only the edited parts reprinted (``ark.world.source``), so comments, order, blank
lines, units and number spelling survive; a save that changes nothing writes nothing. A real change
replaces the file atomically (temporary file in the target's directory, fsync, ``os.replace``, permission
bits kept) after the previous version has been kept as ``MAP.bak``; a symlinked MAP is written through to
the file it points to (the backup sits beside that file). A lock serialises saves, and a save may name the
version it was based on (``base``, the SHA-256 of the file's bytes) so that one page cannot silently
overwrite another's save. A map whose text does not parse is edited as text (``source``, ``parse``,
``save_source``): the page shows the text with the error marked until it parses. No request names a path:
the one file this object was made for is the only one it writes.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import math
import os
import re
import tempfile
import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from ark.errors import ArkError, InvalidArgument, MapError
from ark.types import Pose
from ark.world.jsonio import world_from_json, world_to_json
from ark.world.model import World
from ark.world.parser import parse_world
from ark.world.printer import print_world
from ark.world.source import SourceMap
from ark.world.validate import problems

__all__ = [
    "Checked",
    "MapDocument",
    "Reply",
    "blank_world",
    "check_world",
    "digest",
    "find_planner",
    "item_at_line",
    "planner_metrics",
]

JSON = dict[str, Any]

# The printed lines that open an item, and the group holding its identifier (place: its label).
_ITEM_OPENERS = (
    re.compile(r"^\s*(?:obstacle|landmark|region)\s+([A-Za-z_][A-Za-z0-9_]*)\s*:", re.IGNORECASE),
    re.compile(r"^\s*door\s+([A-Za-z_][A-Za-z0-9_]*)\s*;", re.IGNORECASE),
    re.compile(r'^\s*name\s*\([^)]*\)\s*"([^"]*)"', re.IGNORECASE),
)


@dataclass(frozen=True, slots=True)
class Reply:
    """An API answer: an HTTP status and a JSON body."""

    status: int
    body: JSON


@dataclass(frozen=True, slots=True)
class Checked:
    """The outcome of checking a world document: the world and its canonical text, or the problems."""

    world: World | None
    text: str | None
    problems: tuple[JSON, ...] = field(default=())

    @property
    def ok(self) -> bool:
        """True when the document is a valid world that survives printing and parsing back."""
        return not self.problems and self.world is not None and self.text is not None


def digest(data: bytes | None) -> str:
    """The version tag of a file's bytes (SHA-256 hex); the empty string for a file that does not exist."""
    return "" if data is None else hashlib.sha256(data).hexdigest()


def item_at_line(text: str, line: int) -> str | None:
    """The identifier (or place label) of the item whose printed text contains 1-based ``line``, if any."""
    lines = text.splitlines()
    for index in range(min(line, len(lines)) - 1, -1, -1):
        for pattern in _ITEM_OPENERS:
            match = pattern.match(lines[index])
            if match:
                return match.group(1)
        if lines[index].strip().lower() == "begin":
            break
    return None


_JSON_ITEM = re.compile(r"^(places|obstacles|landmarks|regions|doors)\[(\d+)\]")


def _item_of_json_path(data: object, message: str) -> str | None:
    """The name of the item a shape error points at (its message starts with a path like ``doors[2].end``)."""
    match = _JSON_ITEM.match(message)
    if not match or not isinstance(data, Mapping):
        return None
    items = data.get(match.group(1))
    index = int(match.group(2))
    if not isinstance(items, list) or index >= len(items) or not isinstance(items[index], Mapping):
        return None
    name = items[index].get("name")
    return name if isinstance(name, str) else None


def _problem(item: str | None, message: str, line: int = 0, column: int = 0) -> JSON:
    return {"item": item, "message": message, "line": line, "column": column}


def check_world(data: object, *, path: str = "<editor>") -> Checked:
    """Validate a world document exactly as ``ark check`` validates a file.

    The document is read into the model (shape errors), the model's semantic rules are applied (each
    problem names the item at fault), then the canonical text is parsed back and must give the same world.
    """
    try:
        world = world_from_json(data, path=path, check=False)
    except MapError as err:
        return Checked(None, None, (_problem(_item_of_json_path(data, err.message), err.message),))
    found = tuple(_problem(p.item, p.message) for p in problems(world))
    if found:
        return Checked(world, None, found)
    try:
        text = print_world(world)
    except InvalidArgument as err:
        return Checked(world, None, (_problem(None, str(err)),))
    try:
        again = parse_world(text, path=path)
    except MapError as err:
        return Checked(world, None, (_problem(item_at_line(text, err.line), err.message, err.line, err.column),))
    if again != world:
        message = "the map does not read back as drawn after printing (a value cannot be written exactly)"
        return Checked(world, None, (_problem(None, message),))
    return Checked(world, text, ())


def blank_world(path: Path, width: float, height: float) -> World:
    """An empty world of ``width`` x ``height`` metres named after the file, for a map not yet written."""
    if not (math.isfinite(width) and math.isfinite(height) and width > 0 and height > 0):
        raise MapError(f"a new map needs a positive size, got {width} x {height}", path=str(path))
    name = re.sub(r"[^A-Za-z0-9_]", "_", path.stem) or "untitled"
    if name[0].isdigit():
        name = "map_" + name
    return World(landscape=name, x_range=(0.0, float(width)), y_range=(0.0, float(height)))


def _fsync_directory(directory: Path) -> None:
    # Makes the rename itself durable; some filesystems refuse to open a directory, which is harmless.
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        with contextlib.suppress(OSError):
            os.fsync(fd)
    finally:
        os.close(fd)


def _atomic_write(target: Path, data: bytes, mode: int) -> None:
    """Replace ``target`` by ``data``: a temporary file beside it, fsync, then ``os.replace``."""
    fd, temp_name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(temp_name, mode)
        os.replace(temp_name, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temp_name)
        raise
    _fsync_directory(target.parent)


def _default_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


Planner = Callable[..., Any]


def find_planner() -> Planner | None:
    """The library's planner (``ark.plan``, else ``ark.planner.plan``) when one is installed, else None."""
    for module_name in ("ark", "ark.planner"):
        try:
            candidate: object = getattr(importlib.import_module(module_name), "plan", None)
        except ImportError:
            continue
        if callable(candidate):
            return candidate
    return None


def _number(value: object) -> float | None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    number = float(value)
    return number if math.isfinite(number) else None


def planner_metrics() -> tuple[str, ...]:
    """The metric names the library's planner offers (``ark.planner.METRICS``), best guess when absent."""
    try:
        metrics = getattr(importlib.import_module("ark.planner"), "METRICS", None)
    except ImportError:
        metrics = None
    if isinstance(metrics, tuple | list) and all(isinstance(m, str) for m in metrics):
        return tuple(metrics)
    return ("shortest",)


def _endpoint(value: object) -> Pose | tuple[float, float] | None:
    """``[x, y]`` (any heading) as a pair, ``[x, y, theta]`` (radians) as a ``Pose``; None when malformed."""
    if not isinstance(value, list | tuple) or len(value) not in (2, 3):
        return None
    numbers = [_number(v) for v in value]
    if any(n is None for n in numbers):
        return None
    x, y, *rest = (n for n in numbers if n is not None)
    return Pose(x, y, rest[0]) if rest else (x, y)


class MapDocument:
    """The one map file an editor session may write, and the API the page calls.

    ``initial`` is the world to show when ``path`` does not exist yet (nothing is written until a save).
    ``planner`` is ``"auto"`` (``ark.plan`` when importable), a callable with ``ark.plan``'s signature,
    or None for no planning; ``metrics`` are the metric names the page offers (default: the planner's).
    """

    def __init__(
        self,
        path: Path,
        *,
        initial: World | None = None,
        planner: Planner | Literal["auto"] | None = "auto",
        metrics: tuple[str, ...] | None = None,
    ) -> None:
        self.path = Path(path).absolute()
        self._initial = initial
        self._planner = find_planner() if planner == "auto" else planner
        self._metrics = metrics if metrics is not None else planner_metrics() if self._planner else ()
        self._lock = threading.Lock()

    @property
    def target(self) -> Path:
        """The file a save writes: ``path`` with every symlink resolved (a link is written through)."""
        return Path(os.path.realpath(self.path))

    @property
    def backup(self) -> Path:
        """``MAP.bak`` beside the target: the version before the last save that changed the file."""
        target = self.target
        return target.with_name(target.name + ".bak")

    # -- reading -----------------------------------------------------------------------------------

    def _read(self) -> bytes | None:
        try:
            return self.path.read_bytes()
        except FileNotFoundError:
            return None

    def load(self) -> World:
        """The world in the file now (or the initial world when there is no file); raises ``MapError``."""
        data = self._read()
        if data is None:
            if self._initial is None:
                raise MapError("no such file", path=str(self.path))
            return self._initial
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as err:
            raise MapError(f"the file is not UTF-8 text ({err.reason})", path=str(self.path)) from None
        return parse_world(text, path=str(self.path))

    # -- the API -----------------------------------------------------------------------------------

    def get_world(self) -> Reply:
        """``GET /api/world``: the world, its version tag, the file name and whether planning is available."""
        with self._lock:
            data = self._read()
            try:
                world = self.load()
            except MapError as err:
                return Reply(409, {"ok": False, "problems": [_problem(None, str(err), err.line, err.column)]})
        return Reply(
            200,
            {
                "ok": True,
                "world": world_to_json(world),
                "base": digest(data),
                "file": self.path.name,
                "exists": data is not None,
                "planner": self._planner is not None,
                "metrics": list(self._metrics),
            },
        )

    def validate(self, body: object) -> Reply:
        """``POST /api/validate`` with ``{"world": ...}``: the problems, item by item (empty when valid)."""
        unknown = _unknown_keys(body, {"world"})
        if unknown:
            return Reply(400, {"ok": False, "problems": [_problem(None, unknown)]})
        checked = check_world(_field(body, "world"), path=self.path.name)
        return Reply(200, {"ok": checked.ok, "problems": list(checked.problems)})

    def save(self, body: object) -> Reply:
        """``POST /api/save`` with ``{"world": ..., "base": tag?}``: validate, keep ``.bak``, replace atomically.

        Invalid worlds answer 422 with their problems and write nothing; a ``base`` that is not the
        file's current version answers 409 (someone saved in between) and writes nothing.
        """
        unknown = _unknown_keys(body, {"world", "base"})
        if unknown:
            return Reply(400, {"ok": False, "problems": [_problem(None, unknown)]})
        checked = check_world(_field(body, "world"), path=self.path.name)
        if not checked.ok or checked.text is None or checked.world is None:
            return Reply(422, {"ok": False, "problems": list(checked.problems)})
        base = body.get("base") if isinstance(body, Mapping) else None
        if base is not None and not isinstance(base, str):
            return Reply(400, {"ok": False, "problems": [_problem(None, "'base' must be a version string")]})
        with self._lock:
            current = self._read()
            if base is not None and base != digest(current):
                return self._changed_on_disk(current)
            text, saved = self._lossless(current, checked.world, checked.text)
            if saved is None:
                message = "internal error: the edited text does not read back as the world drawn; nothing written"
                return Reply(500, {"ok": False, "problems": [_problem(None, message)]})
            reply = self._write(current, text.encode("utf-8"))
        if reply.status == 200 and saved != checked.world:
            # Only in a file not in metres: a length no decimal in its unit reads back to exactly.
            reply.body.update(adjusted=True, world=world_to_json(saved))
        return reply

    def _lossless(self, current: bytes | None, world: World, canonical: str) -> tuple[str, World | None]:
        """The text to save for ``world``: the current file's text with only the edited parts reprinted
        (the canonical text when there is no file or it does not parse), and the world it reads back to
        (None when it does not read back to ``world``, up to a unit's rounding)."""
        try:
            source = SourceMap.parse(current.decode("utf-8"), str(self.path)) if current is not None else None
        except (UnicodeDecodeError, MapError):
            source = None
        if source is None:
            return canonical, world
        try:
            text = source.rewrite(world)
        except ArkError:  # an edited part the language cannot spell (check_world has ruled this out)
            return canonical, None
        try:
            again = parse_world(text, path=str(self.path))
        except MapError:
            return text, None
        if again == world or (source.spans.scale != 1.0 and _near(again, world)):
            return text, again
        return text, None

    def _changed_on_disk(self, current: bytes | None) -> Reply:
        message = "the file changed on disk since it was loaded; reload before saving"
        return Reply(409, {"ok": False, "problems": [_problem(None, message)], "base": digest(current)})

    def _write(self, current: bytes | None, new: bytes) -> Reply:
        """Write ``new`` unless it is what the file holds (call with the lock held); ``.bak`` keeps ``current``."""
        if current == new:
            return Reply(200, {"ok": True, "base": digest(new), "unchanged": True})
        target = self.target
        try:
            mode = target.stat().st_mode & 0o777 if current is not None else _default_mode()
            if current is not None:
                _atomic_write(self.backup, current, mode)
            _atomic_write(target, new, mode)
        except OSError as err:
            message = f"cannot write {self.path.name}: {err.strerror or err}"
            return Reply(500, {"ok": False, "problems": [_problem(None, message)]})
        return Reply(200, {"ok": True, "base": digest(new), "unchanged": False, "backup": current is not None})

    # -- the text view -----------------------------------------------------------------------------

    def source(self) -> Reply:
        """``GET /api/source``: the file's text, its version tag and its first error (empty when it parses).

        A map not written yet answers the canonical text of its initial world.
        """
        with self._lock:
            data = self._read()
        if data is None:
            if self._initial is None:
                return Reply(404, {"ok": False, "reason": "no such file"})
            text = print_world(self._initial)
        else:
            try:
                text = data.decode("utf-8")
            except UnicodeDecodeError as err:
                message = f"the file is not UTF-8 text ({err.reason}); fix it outside the editor"
                return Reply(409, {"ok": False, "reason": message})
        return Reply(
            200,
            {
                "ok": True,
                "text": text,
                "base": digest(data),
                "file": self.path.name,
                "problems": _text_problems(text, self.path.name),
            },
        )

    def parse(self, body: object) -> Reply:
        """``POST /api/parse`` with ``{"text": ...}``: the text's first error, positioned (empty when it parses)."""
        unknown = _unknown_keys(body, {"text"})
        text = _field(body, "text")
        if unknown or not isinstance(text, str):
            return Reply(400, {"ok": False, "problems": [_problem(None, unknown or "'text' must be a string")]})
        found = _text_problems(text, self.path.name)
        return Reply(200, {"ok": not found, "problems": found})

    def save_source(self, body: object) -> Reply:
        """``POST /api/source`` with ``{"text": ..., "base": tag?}``: save text that parses, as it is.

        Text with an error answers 422 with the error (line and column) and writes nothing; otherwise the save
        is written like a drawn one (unchanged text writes nothing, ``.bak``, atomic, through symlinks).
        """
        unknown = _unknown_keys(body, {"text", "base"})
        text, base = _field(body, "text"), _field(body, "base")
        if unknown or not isinstance(text, str) or (base is not None and not isinstance(base, str)):
            why = unknown or "'text' must be a string and 'base' a version string"
            return Reply(400, {"ok": False, "problems": [_problem(None, why)]})
        found = _text_problems(text, self.path.name)
        if found:
            return Reply(422, {"ok": False, "problems": found})
        with self._lock:
            current = self._read()
            if base is not None and base != digest(current):
                return self._changed_on_disk(current)
            return self._write(current, text.encode("utf-8"))

    def plan(self, body: object) -> Reply:
        """``POST /api/plan`` with ``{"world", "start", "goal", "metric"?}``.

        ``start`` and ``goal`` are ``[x, y]`` (any heading) or ``[x, y, theta]`` with theta in radians.
        """
        if self._planner is None:
            return Reply(501, {"ok": False, "reason": "no planner is installed"})
        unknown = _unknown_keys(body, {"world", "start", "goal", "metric"})
        if unknown:
            return Reply(400, {"ok": False, "reason": unknown})
        checked = check_world(_field(body, "world"), path=self.path.name)
        if checked.world is None or not checked.ok:
            return Reply(422, {"ok": False, "reason": "the map is not valid", "problems": list(checked.problems)})
        start, goal = _endpoint(_field(body, "start")), _endpoint(_field(body, "goal"))
        if start is None or goal is None:
            return Reply(400, {"ok": False, "reason": "'start' and 'goal' must be [x, y] or [x, y, theta]"})
        metric = _field(body, "metric") or "shortest"
        if not isinstance(metric, str):
            return Reply(400, {"ok": False, "reason": "'metric' must be a string"})
        try:
            result = self._planner(checked.world, start, goal, metric=metric)
        except (ArkError, ValueError, KeyError) as err:
            return Reply(400, {"ok": False, "reason": str(err)})
        poses = [[float(p.x), float(p.y), float(p.theta)] for p in (result.poses or ())]
        cost = _number(getattr(result, "cost", None))
        length = _number(getattr(result, "length_m", None))
        reason = str(result.reason or "")
        return Reply(200, {"ok": bool(result.ok), "reason": reason, "cost": cost, "length_m": length, "poses": poses})


def _text_problems(text: str, path: str) -> list[JSON]:
    """The text's first error as a one-element problem list (line and column set), empty when it parses."""
    try:
        parse_world(text, path=path)
    except MapError as err:
        return [_problem(None, err.message, err.line, err.column)]
    return []


def _near(a: World, b: World) -> bool:
    """``a`` and ``b`` differ at most by a length's rounding in a unit (relative 1e-12), nothing else."""

    def close(x: object, y: object) -> bool:
        if isinstance(x, float) and isinstance(y, float):
            return math.isclose(x, y, rel_tol=1e-12, abs_tol=1e-300)
        if isinstance(x, list) and isinstance(y, list):
            return len(x) == len(y) and all(close(u, v) for u, v in zip(x, y, strict=True))
        if isinstance(x, dict) and isinstance(y, dict):
            return x.keys() == y.keys() and all(close(x[k], y[k]) for k in x)
        return x == y

    return close(world_to_json(a), world_to_json(b))


def _field(body: object, name: str) -> object:
    return body.get(name) if isinstance(body, Mapping) else None


def _unknown_keys(body: object, allowed: set[str]) -> str:
    """Why ``body`` is not an object with only ``allowed`` keys ('' when it is)."""
    if not isinstance(body, Mapping):
        return "the request body must be a JSON object"
    extra = sorted(str(k) for k in body if k not in allowed)
    return f"unknown field(s): {', '.join(extra)}" if extra else ""
