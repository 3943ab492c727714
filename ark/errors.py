"""One error root for ark, with positioned and argument subclasses.

User input (maps, scenario files, protocol lines, parameters) is reported through these types;
the core raises other exceptions only on programming errors.
"""

from __future__ import annotations

__all__ = ["ArkError", "InvalidArgument", "MapError", "ParamError", "ProtocolError", "ScenarioError"]


class ArkError(Exception):
    """Root of every error ark raises on purpose."""


class InvalidArgument(ArkError, ValueError):
    """A caller passed a value outside a documented range."""


class MapError(ArkError, ValueError):
    """A map file (world language or ROS map_server) is wrong at a known position.

    ``line`` and ``column`` are 1-based; they are 0 when the problem is the whole file
    (for example a missing image).
    """

    def __init__(self, message: str, *, path: str = "<string>", line: int = 0, column: int = 0) -> None:
        self.message = message
        self.path = path
        self.line = line
        self.column = column
        super().__init__(f"{path}:{line}:{column}: {message}")


class ParamError(ArkError, ValueError):
    """A robot parameter is missing, malformed or inconsistent; ``key`` names it (e.g. ``motion.max_speed``)."""

    def __init__(self, key: str, message: str) -> None:
        self.key = key
        self.message = message
        super().__init__(f"{key}: {message}")


class ScenarioError(ArkError, ValueError):
    """A scenario file is malformed; ``path`` and ``field`` locate the problem."""

    def __init__(self, message: str, *, path: str = "<scenario>", field: str = "") -> None:
        self.message = message
        self.path = path
        self.field = field
        where = f"{path}: {field}: " if field else f"{path}: "
        super().__init__(where + message)


class ProtocolError(ArkError, ValueError):
    """A wire-protocol line could not be understood; the server answers ``ERR <reason>``."""
