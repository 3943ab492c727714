"""The wire-protocol server: any :class:`~ark.executor.interface.ReactiveInterface` behind asyncio TCP.

Several clients are served at once. Every request is handled to completion, synchronously, inside the one
event-loop thread, so the controller's state is serialised: no two requests (and no reactive cycle run by a
``background`` task on the same loop) interleave. Lines longer than :data:`~ark.executor.protocol.MAX_LINE`
bytes, bytes that are not UTF-8, and malformed requests get ``ERR <reason>`` and the connection keeps being
served with the state untouched.

Slow and idle clients cannot hold the server: a line must be complete within ``line_timeout`` seconds of its
first byte (else ``ERR line timeout``); a client that has had no request answered without ERR for
``idle_timeout`` seconds is idle, whatever bytes it trickles (``ERR idle timeout``); and when every slot is
taken, a new client takes the slot of the client idle longest, if that one has been idle for at least
``evict_after`` seconds (it is sent ``ERR evicted: idle while the server is full``), and is refused with
``ERR too many clients`` only when every client is active.
"""

from __future__ import annotations

import asyncio
import contextlib
import math
import threading
import time
from collections.abc import Awaitable, Callable
from dataclasses import dataclass, field
from typing import Protocol

from ark.errors import ArkError, InvalidArgument
from ark.executor.interface import ReactiveInterface
from ark.executor.protocol import (
    MAX_LINE,
    Err,
    GetPos,
    GetSonar,
    GetStat,
    GetTime,
    Ok,
    Reply,
    SetGoal,
    SetPos,
    StatusReply,
    format_reply,
    parse_request,
    pose_values,
)

__all__ = ["ReactiveServer", "ServerThread", "handle_line", "handle_request_line", "paced"]

Background = Callable[[], Awaitable[None]]


def handle_request_line(iface: ReactiveInterface, line: str, clock: Callable[[], float]) -> Reply:
    """Parse ``line``, apply it to ``iface`` and return the reply; errors become :class:`Err` replies.

    A request is parsed completely before it touches ``iface``, so a malformed line leaves its state as it was.
    """
    try:
        request = parse_request(line)
        if isinstance(request, SetPos):
            iface.setpos(request.pose)
            return Ok()
        if isinstance(request, SetGoal):
            iface.setgoal(request.goals)
            return Ok((float(len(request.goals)),))
        if isinstance(request, GetPos):
            return Ok(pose_values(iface.getpos()))
        if isinstance(request, GetStat):
            return StatusReply(iface.getstat())
        if isinstance(request, GetTime):
            return Ok((clock(),))
        if isinstance(request, GetSonar):
            reading = getattr(iface, "sonar", lambda: None)()
            if reading is None:
                return Err("no sonar ring read yet")
            return Ok(tuple(float(r) for r in reading[0]))
    except (ArkError, ValueError) as exc:  # bad input, or the controller refusing a value
        return Err(str(exc))
    raise AssertionError(f"unhandled request {request!r}")  # pragma: no cover - Request is a closed union


def handle_line(iface: ReactiveInterface, line: str, clock: Callable[[], float] = time.monotonic) -> str:
    """The reply line (without newline) the server sends for ``line``."""
    return format_reply(handle_request_line(iface, line, clock))


def _default_clock(iface: ReactiveInterface) -> Callable[[], float]:
    now = getattr(iface, "now", None)
    if callable(now):
        return lambda: float(now())
    t0 = time.monotonic()
    return lambda: time.monotonic() - t0


@dataclass
class ReactiveServer:
    """Serve ``iface`` on ``host:port`` (port 0 picks a free one) with bounded lines and idle timeouts.

    ``background``, if given, is a coroutine function run alongside the server on the same event loop (the
    reactive loop over the simulator); the server stops if it raises.
    """

    iface: ReactiveInterface
    host: str = "127.0.0.1"
    port: int = 0
    idle_timeout: float = 60.0
    max_line: int = MAX_LINE
    max_clients: int = 16
    background: Background | None = None
    line_timeout: float = 10.0
    evict_after: float = 5.0
    clients: int = field(default=0, init=False)
    evictions: int = field(default=0, init=False)
    requests: int = field(default=0, init=False)
    _server: asyncio.Server | None = field(default=None, init=False, repr=False)
    _task: asyncio.Task[None] | None = field(default=None, init=False, repr=False)
    _sessions: list[_Session] = field(default_factory=list, init=False, repr=False)

    def __post_init__(self) -> None:
        if not (self.idle_timeout > 0 and self.line_timeout > 0 and self.evict_after >= 0):
            raise InvalidArgument("idle_timeout and line_timeout must be > 0 and evict_after >= 0")
        if self.max_line < 16 or self.max_clients < 1:
            raise InvalidArgument("max_line must be >= 16 and max_clients >= 1")
        self._clock = _default_clock(self.iface)

    async def start(self) -> tuple[str, int]:
        """Start listening (and the background task); returns the bound ``(host, port)``."""
        self._server = await asyncio.start_server(self._serve_client, self.host, self.port)
        sock = self._server.sockets[0]
        host, port = sock.getsockname()[:2]
        if self.background is not None:
            self._task = asyncio.ensure_future(self.background())
        return str(host), int(port)

    async def serve_forever(self) -> None:
        """Serve until cancelled, or until the background task ends with an error."""
        assert self._server is not None, "call start() first"
        serving = asyncio.ensure_future(self._server.serve_forever())
        waiting: set[asyncio.Future[None]] = {serving}
        if self._task is not None:
            waiting.add(self._task)
        try:
            done, _ = await asyncio.wait(waiting, return_when=asyncio.FIRST_COMPLETED)
            for fut in done:
                fut.result()
        finally:
            serving.cancel()
            await self.close()

    async def close(self) -> None:
        """Stop listening and cancel the background task."""
        if self._task is not None:
            self._task.cancel()
            with contextlib.suppress(asyncio.CancelledError, Exception):
                await self._task
            self._task = None
        if self._server is not None:
            self._server.close()
            with contextlib.suppress(Exception):
                await self._server.wait_closed()
            self._server = None

    async def _serve_client(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        now = time.monotonic()
        if len(self._sessions) >= self.max_clients and not self._evict_one(now):
            writer.write(b"ERR too many clients\n")
            await _close(writer)
            return
        session = _Session(writer, now)
        self._sessions.append(session)
        self.clients = len(self._sessions)
        try:
            await self._converse(reader, session)
        except (ConnectionError, asyncio.IncompleteReadError):
            pass  # the client went away; nothing to answer
        finally:
            if session in self._sessions:
                self._sessions.remove(session)
            self.clients = len(self._sessions)
            await _close(writer)

    def _evict_one(self, now: float) -> bool:
        """Free the slot of the client idle longest, if idle for ``evict_after``; whether a slot was freed."""
        victim = min(self._sessions, key=lambda s: s.last_request)
        if now - victim.last_request < self.evict_after:
            return False
        self._sessions.remove(victim)
        self.clients = len(self._sessions)
        self.evictions += 1
        victim.evicted = True
        with contextlib.suppress(Exception):
            victim.writer.write(b"ERR evicted: idle while the server is full\n")
            victim.writer.close()  # its reader sees end of input and its conversation ends
        return True

    async def _converse(self, reader: asyncio.StreamReader, session: _Session) -> None:
        writer = session.writer
        buffer = bytearray()
        discarding = False  # inside an over-long line: drop bytes until its newline
        line_started: float | None = None  # when the first byte of the unfinished line came
        while not session.evicted:
            now = time.monotonic()
            idle_at = session.last_request + self.idle_timeout
            line_at = math.inf if line_started is None else line_started + self.line_timeout
            try:
                chunk = await asyncio.wait_for(reader.read(65536), max(0.0, min(idle_at, line_at) - now))
            except TimeoutError:
                reason = "line timeout" if line_at <= idle_at else "idle timeout"
                writer.write(f"ERR {reason}\n".encode())
                await writer.drain()
                return
            if not chunk or session.evicted:
                return
            arrived = time.monotonic()
            buffer += chunk
            replies: list[str] = []
            while (newline := buffer.find(b"\n")) >= 0:
                raw = bytes(buffer[:newline])
                del buffer[: newline + 1]
                line_started = None
                if discarding or len(raw.rstrip(b"\r")) > self.max_line:
                    discarding = False
                    replies.append("ERR line too long")
                    continue
                reply = self._reply(raw)
                if not reply.startswith("ERR"):
                    session.last_request = arrived
                replies.append(reply)
            if len(buffer) > self.max_line + 1:
                discarding = True
                buffer.clear()
            if (buffer or discarding) and line_started is None:
                line_started = arrived
            if replies:
                writer.write("".join(r + "\n" for r in replies).encode("utf-8"))
                await writer.drain()

    def _reply(self, raw: bytes) -> str:
        self.requests += 1
        try:
            line = raw.decode("utf-8")
        except UnicodeDecodeError:
            return "ERR line is not UTF-8"
        return handle_line(self.iface, line, self._clock)


@dataclass(eq=False)
class _Session:
    """One connected client: its writer and when it last had a request answered without ERR."""

    writer: asyncio.StreamWriter
    last_request: float
    evicted: bool = False


async def _close(writer: asyncio.StreamWriter) -> None:
    writer.close()
    with contextlib.suppress(Exception):
        await writer.wait_closed()


class ServerThread:
    """Run a :class:`ReactiveServer` on its own event loop in a daemon thread (for tests, demos, scripts).

    ``start()`` returns the bound ``(host, port)``; ``stop()`` shuts it down and joins the thread. Only
    the server thread touches the interface while it runs.
    """

    def __init__(self, server: ReactiveServer) -> None:
        self.server = server
        self.error: BaseException | None = None
        self._loop = asyncio.new_event_loop()
        self._ready = threading.Event()
        self._address: tuple[str, int] | None = None
        self._thread = threading.Thread(target=self._run, name="ark-serve", daemon=True)

    def start(self, timeout: float = 10.0) -> tuple[str, int]:
        """Start the thread and wait until the server listens."""
        self._thread.start()
        if not self._ready.wait(timeout) or self._address is None:
            raise ArkError(f"server did not start: {self.error!r}")
        return self._address

    def _run(self) -> None:
        asyncio.set_event_loop(self._loop)
        try:
            self._address = self._loop.run_until_complete(self.server.start())
            self._ready.set()
            self._loop.run_until_complete(self.server.serve_forever())
        except asyncio.CancelledError:
            pass
        except BaseException as exc:  # reported through .error; the thread must not die silently
            self.error = exc
        finally:
            self._ready.set()
            with contextlib.suppress(Exception):
                self._loop.run_until_complete(self.server.close())
            self._loop.close()

    def stop(self, timeout: float = 10.0) -> None:
        """Stop serving (connections are dropped) and join the thread."""
        if self._thread.is_alive():

            def cancel_all() -> None:
                for task in asyncio.all_tasks(self._loop):
                    task.cancel()

            with contextlib.suppress(RuntimeError):
                self._loop.call_soon_threadsafe(cancel_all)
            self._thread.join(timeout)


class _Cycling(Protocol):
    """What :func:`paced` needs: one reactive cycle, the robot clock and the control period."""

    period: float

    def cycle(self) -> object:
        """Run one control cycle."""
        ...

    def now(self) -> float:
        """The robot's clock."""
        ...


def paced(loop: _Cycling, speed: float = 1.0, *, max_batch: int = 1) -> Background:
    """A background coroutine function that runs ``loop`` with robot time at ``speed`` times wall time.

    Cycles run in batches of at most ``max_batch`` (default one) between yields to the event loop, so requests
    are served between any two cycles, and a poll sees every control period's pose even when the simulation
    cannot keep up with ``speed`` (it then runs as fast as it can).
    """
    if not speed > 0:
        raise InvalidArgument(f"speed must be > 0, got {speed!r}")

    async def run() -> None:
        wall0, robot0 = time.monotonic(), loop.now()
        while True:
            target = robot0 + (time.monotonic() - wall0) * speed
            batch = 0
            while loop.now() < target and batch < max_batch:
                loop.cycle()
                batch += 1
            await asyncio.sleep(0 if batch >= max_batch else loop.period / speed)

    return run
