"""The remote reactive interface: the wire protocol's client side, a :class:`ReactiveLink` over TCP.

Every socket operation has a timeout, so a server that dies or stalls mid-task surfaces as a
:class:`LinkError` within ``timeout`` seconds, never as a hang. ``ERR`` replies raise
:class:`~ark.errors.ProtocolError` with the server's reason.
"""

from __future__ import annotations

import socket
import time
from collections.abc import Sequence

from ark.errors import ArkError, InvalidArgument, ProtocolError
from ark.executor.protocol import (
    MAX_LINE,
    Err,
    GetPos,
    GetSonar,
    GetStat,
    GetTime,
    Ok,
    Reply,
    Request,
    SetGoal,
    SetPos,
    StatusReply,
    format_request,
    parse_reply,
    pose_from_values,
)
from ark.types import Pose, Status

__all__ = ["LinkError", "RemoteReactive", "parse_address"]


class LinkError(ArkError, ConnectionError):
    """The reactive layer could not be reached, went away, or did not answer in time."""


def parse_address(text: str) -> tuple[str, int]:
    """``host:port`` (or ``:port`` for 127.0.0.1) to ``(host, port)``; raises :class:`InvalidArgument`."""
    host, sep, port_text = text.rpartition(":")
    if not sep or not port_text.isdigit() or not 0 < int(port_text) < 65536:
        raise InvalidArgument(f"expected HOST:PORT, got {text!r}")
    return (host or "127.0.0.1"), int(port_text)


class RemoteReactive:
    """Talk to an ``ark serve`` reactive layer at ``host:port``.

    ``time_scale`` is how many robot seconds pass per wall second on the server (its ``--speed``): ``wait``
    sleeps ``seconds / time_scale`` of wall time. ``now()`` asks the server's robot clock (GETTIME).
    """

    def __init__(self, host: str, port: int, *, timeout: float = 5.0, time_scale: float = 1.0) -> None:
        if not timeout > 0 or not time_scale > 0:
            raise InvalidArgument("timeout and time_scale must be > 0")
        self.timeout = timeout
        self.time_scale = time_scale
        try:
            self._sock = socket.create_connection((host, port), timeout=timeout)
        except OSError as exc:
            raise LinkError(f"cannot connect to {host}:{port}: {exc}") from exc
        self._sock.settimeout(timeout)
        self._buffer = bytearray()
        self._closed = False

    def close(self) -> None:
        """Close the connection (idempotent)."""
        if not self._closed:
            self._closed = True
            self._sock.close()

    def __enter__(self) -> RemoteReactive:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def request(self, request: Request) -> Reply:
        """Send one request and read its reply; raises :class:`LinkError` on a dead or silent server."""
        if self._closed:
            raise LinkError("connection closed")
        try:
            self._sock.sendall((format_request(request) + "\n").encode("utf-8"))
            line = self._read_line()
        except TimeoutError as exc:
            self.close()
            raise LinkError(f"no reply within {self.timeout} s") from exc
        except OSError as exc:
            self.close()
            raise LinkError(f"connection lost: {exc}") from exc
        try:
            return parse_reply(line)
        except ProtocolError as exc:
            self.close()
            raise LinkError(f"bad reply from server: {exc}") from exc

    def _read_line(self) -> str:
        deadline = time.monotonic() + self.timeout
        while (newline := self._buffer.find(b"\n")) < 0:
            if len(self._buffer) > MAX_LINE + 1:
                raise OSError("reply line too long")
            self._sock.settimeout(max(deadline - time.monotonic(), 1e-3))
            chunk = self._sock.recv(65536)
            if not chunk:
                raise OSError("server closed the connection")
            self._buffer += chunk
            if time.monotonic() > deadline and self._buffer.find(b"\n") < 0:
                raise TimeoutError
        raw = bytes(self._buffer[:newline])
        del self._buffer[: newline + 1]
        return raw.decode("utf-8", "replace")

    def _ok(self, request: Request) -> Ok:
        reply = self.request(request)
        if isinstance(reply, Err):
            raise ProtocolError(f"server refused {format_request(request).split()[0]}: {reply.reason}")
        if not isinstance(reply, Ok):
            raise LinkError(f"unexpected reply {reply!r}")
        return reply

    def setpos(self, pose: Pose) -> None:
        """SETPOS."""
        self._ok(SetPos(pose))

    def getpos(self) -> Pose:
        """GETPOS."""
        return pose_from_values(self._ok(GetPos()).values)

    def setgoal(self, goals: Sequence[Pose]) -> None:
        """SETGOAL (the whole list in one line)."""
        self._ok(SetGoal(tuple(goals)))

    def getstat(self) -> Status:
        """GETSTAT."""
        reply = self.request(GetStat())
        if not isinstance(reply, StatusReply):
            raise LinkError(f"unexpected reply to GETSTAT: {reply!r}")
        return reply.status

    def now(self) -> float:
        """The server robot's clock (GETTIME)."""
        values = self._ok(GetTime()).values
        if len(values) != 1:
            raise LinkError(f"unexpected reply to GETTIME: {values!r}")
        return values[0]

    def sonar(self) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
        """The server's last sonar ranges (GETSONAR) with the ring's bearings from ``spec/robot.toml``; ``None`` when
        the server has none to give (an ERR reply)."""
        reply = self.request(GetSonar())
        if not isinstance(reply, Ok):
            return None
        bearings = self._bearings()
        if len(reply.values) != len(bearings):
            raise LinkError(f"GETSONAR gave {len(reply.values)} ranges, the robot has {len(bearings)} sonars")
        return reply.values, bearings

    def _bearings(self) -> tuple[float, ...]:
        from ark.params import load

        return load().sonar_bearings

    def wait(self, seconds: float) -> None:
        """Sleep while ``seconds`` of robot time pass on the server."""
        time.sleep(max(seconds, 0.0) / self.time_scale)
