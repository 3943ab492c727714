"""The wire protocol's lines: parse and format requests and replies (see ``spec/PROTOCOL.md``).

One request per line, one reply line per request. Requests::

    SETPOS x y theta
    GETPOS
    SETGOAL x y theta [; x y theta ...]
    GETSTAT
    GETTIME

Replies: ``OK`` followed by zero or more numbers, ``MOVING``, ``GOAL``, ``BLOCKED``, or ``ERR <reason>``.
Coordinates are metres; ``theta`` on the wire is in degrees (counter-clockwise from +x), converted to and
from the radians of :class:`~ark.types.Pose` here, at the edge. Numbers are plain decimals (``-1.5``,
``2``, ``.5``, ``1e-3``); ``nan``, ``inf``, hex and underscores are refused, and so is a value whose
magnitude exceeds :data:`MAX_COORDINATE`; requests are ASCII, so digits of other scripts are refused too.
Malformed input raises :class:`~ark.errors.ProtocolError` with a
one-line reason, which the server sends back as ``ERR <reason>``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

from ark.errors import ProtocolError
from ark.types import Pose, Status

__all__ = [
    "MAX_COORDINATE",
    "MAX_GOALS",
    "MAX_LINE",
    "Err",
    "GetPos",
    "GetStat",
    "GetTime",
    "Ok",
    "Reply",
    "Request",
    "SetGoal",
    "SetPos",
    "StatusReply",
    "format_number",
    "format_reply",
    "format_request",
    "parse_reply",
    "parse_request",
    "pose_from_values",
    "pose_values",
]

MAX_LINE = 4096
"""Longest accepted line in bytes, without its newline; longer lines get ``ERR line too long``."""

MAX_GOALS = 256
"""Most goals one SETGOAL may carry."""

MAX_COORDINATE = 1.0e6
"""Largest accepted magnitude of a coordinate (metres) or heading (degrees): far beyond any map."""

# ASCII digits only: without re.ASCII, \d (and float()) would also take Arabic-Indic or full-width digits.
_NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z", re.ASCII)
_REASON_MAX = 200


@dataclass(frozen=True, slots=True)
class SetPos:
    """``SETPOS x y theta``: the reactive layer's idea of where the robot is (its goal becomes that pose)."""

    pose: Pose


@dataclass(frozen=True, slots=True)
class GetPos:
    """``GETPOS``: ask for the reactive layer's pose estimate."""


@dataclass(frozen=True, slots=True)
class SetGoal:
    """``SETGOAL x y theta [; ...]``: replace the goal list (at least one goal, at most :data:`MAX_GOALS`)."""

    goals: tuple[Pose, ...]


@dataclass(frozen=True, slots=True)
class GetStat:
    """``GETSTAT``: ask for MOVING, GOAL or BLOCKED."""


@dataclass(frozen=True, slots=True)
class GetTime:
    """``GETTIME``: ask for the robot's clock (seconds), the time base of its sensor stamps."""


@dataclass(frozen=True, slots=True)
class GetSonar:
    """``GETSONAR``: ask for the last sonar ring's ranges (m from the rim, in the order of ``spec/robot.toml``'s
    bearings): the supervisor's evidence for a blockage."""


Request = SetPos | GetPos | SetGoal | GetStat | GetTime | GetSonar


@dataclass(frozen=True, slots=True)
class Ok:
    """``OK [n1 n2 ...]``: success, with the reply's numbers (GETPOS: x, y, theta in degrees)."""

    values: tuple[float, ...] = ()


@dataclass(frozen=True, slots=True)
class StatusReply:
    """``MOVING``, ``GOAL`` or ``BLOCKED``: the answer to GETSTAT."""

    status: Status


@dataclass(frozen=True, slots=True)
class Err:
    """``ERR <reason>``: the request was refused; the server's state is untouched."""

    reason: str


Reply = Ok | StatusReply | Err


def _number(token: str, what: str) -> float:
    if not _NUMBER.match(token):
        raise ProtocolError(f"{what}: not a number: {_clip(token)!r}")
    value = float(token)
    if not math.isfinite(value) or abs(value) > MAX_COORDINATE:
        raise ProtocolError(f"{what}: out of range: {_clip(token)!r}")
    return value


def _clip(text: str, limit: int = 40) -> str:
    return text if len(text) <= limit else text[:limit] + "..."


def _pose(tokens: Sequence[str], what: str) -> Pose:
    if len(tokens) != 3:
        raise ProtocolError(f"{what}: expected 3 numbers (x y theta), got {len(tokens)}")
    x = _number(tokens[0], f"{what} x")
    y = _number(tokens[1], f"{what} y")
    theta_deg = _number(tokens[2], f"{what} theta")
    return Pose(x, y, math.radians(theta_deg))


def _no_args(verb: str, rest: str) -> None:
    if rest.strip():
        raise ProtocolError(f"{verb} takes no arguments")


def _strip_line(line: str) -> str:
    if line.endswith("\n"):
        line = line[:-1]
    if line.endswith("\r"):
        line = line[:-1]
    if len(line.encode("utf-8", "surrogatepass")) > MAX_LINE:
        raise ProtocolError("line too long")
    if "\n" in line or "\r" in line:
        raise ProtocolError("one request per line")
    if any(c != "\t" and not c.isprintable() for c in line):
        raise ProtocolError("control characters in line")
    return line


def parse_request(line: str) -> Request:
    """Parse one request line (trailing ``\\n`` / ``\\r\\n`` allowed); raise :class:`ProtocolError` if malformed.

    Requests are ASCII: any other character (a digit of another script, a full-width letter, a non-breaking
    space) is refused, naming its code point.
    """
    text = _strip_line(line).strip(" \t")
    if not text:
        raise ProtocolError("empty line")
    if not text.isascii():
        odd = next(c for c in text if not c.isascii())
        raise ProtocolError(f"non-ASCII character U+{ord(odd):04X} in request (requests are ASCII)")
    verb, _, rest = text.replace("\t", " ").partition(" ")
    if verb == "GETPOS":
        _no_args(verb, rest)
        return GetPos()
    if verb == "GETSTAT":
        _no_args(verb, rest)
        return GetStat()
    if verb == "GETTIME":
        _no_args(verb, rest)
        return GetTime()
    if verb == "GETSONAR":
        _no_args(verb, rest)
        return GetSonar()
    if verb == "SETPOS":
        return SetPos(_pose(rest.split(), "SETPOS"))
    if verb == "SETGOAL":
        parts = rest.split(";")
        if len(parts) > MAX_GOALS:
            raise ProtocolError(f"SETGOAL: at most {MAX_GOALS} goals")
        goals = tuple(_pose(part.split(), f"SETGOAL goal {i + 1}") for i, part in enumerate(parts))
        return SetGoal(goals)
    raise ProtocolError(f"unknown request {_clip(verb)!r}")


def format_number(value: float) -> str:
    """The wire form of a finite number: the shortest decimal that reads back to the same float."""
    if not math.isfinite(value):
        raise ProtocolError(f"cannot send a non-finite number {value!r}")
    text = repr(float(value))
    return "0" if text == "-0.0" else text


def _format_pose(pose: Pose) -> str:
    return " ".join(format_number(v) for v in (pose.x, pose.y, math.degrees(pose.theta)))


def format_request(request: Request) -> str:
    """The request's line, without the newline; :func:`parse_request` reads it back."""
    if isinstance(request, SetPos):
        return "SETPOS " + _format_pose(request.pose)
    if isinstance(request, SetGoal):
        if not 1 <= len(request.goals) <= MAX_GOALS:
            raise ProtocolError(f"SETGOAL needs 1 to {MAX_GOALS} goals, got {len(request.goals)}")
        return "SETGOAL " + " ; ".join(_format_pose(g) for g in request.goals)
    if isinstance(request, GetPos):
        return "GETPOS"
    if isinstance(request, GetStat):
        return "GETSTAT"
    if isinstance(request, GetSonar):
        return "GETSONAR"
    return "GETTIME"


def format_reply(reply: Reply) -> str:
    """The reply's line, without the newline; :func:`parse_reply` reads it back."""
    if isinstance(reply, Ok):
        return " ".join(["OK", *(format_number(v) for v in reply.values)])
    if isinstance(reply, StatusReply):
        return reply.status.value
    reason = " ".join(reply.reason.split()) or "error"  # one line, whatever the reason's text
    return "ERR " + _clip(reason, _REASON_MAX)


def parse_reply(line: str) -> Reply:
    """Parse one reply line; raise :class:`ProtocolError` if it is not a reply this protocol defines."""
    text = _strip_line(line).strip(" \t")
    head, _, rest = text.partition(" ")
    if head == "OK":
        return Ok(tuple(_number(tok, "OK value") for tok in rest.split()))
    if head == "ERR":
        return Err(rest.strip() or "error")
    for status in Status:
        if text == status.value:
            return StatusReply(status)
    raise ProtocolError(f"not a reply: {_clip(text)!r}")


def pose_from_values(values: Sequence[float]) -> Pose:
    """The pose of an ``OK x y theta`` reply (theta in degrees on the wire)."""
    if len(values) != 3:
        raise ProtocolError(f"expected OK x y theta, got {len(values)} numbers")
    return Pose(values[0], values[1], math.radians(values[2]))


def pose_values(pose: Pose) -> tuple[float, float, float]:
    """The numbers of an ``OK x y theta`` reply for ``pose`` (theta in degrees on the wire)."""
    return (pose.x, pose.y, math.degrees(pose.theta))
