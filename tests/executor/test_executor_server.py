"""The asyncio server and the client over real sockets on 127.0.0.1."""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Iterator, Sequence

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ark.errors import ProtocolError
from ark.executor.client import LinkError, RemoteReactive, parse_address
from ark.executor.protocol import MAX_LINE
from ark.executor.server import ReactiveServer, ServerThread
from ark.types import Pose, Status


class Counter:
    """A reactive interface whose GETSTAT counts up, to see serialisation across clients."""

    def __init__(self) -> None:
        self.pose = Pose(0.0, 0.0, 0.0)
        self.goals: tuple[Pose, ...] = ()
        self.setgoals = 0
        self._inside = False
        self.overlaps = 0

    def _enter(self) -> None:
        if self._inside:
            self.overlaps += 1
        self._inside = True

    def setpos(self, pose: Pose) -> None:
        self._enter()
        self.pose, self.goals = pose, (pose,)
        self._inside = False

    def getpos(self) -> Pose:
        return self.pose

    def setgoal(self, goals: Sequence[Pose]) -> None:
        self._enter()
        time.sleep(0.001)  # widen the window in which an interleaving request would be seen
        self.goals = tuple(goals)
        self.setgoals += 1
        self._inside = False

    def getstat(self) -> Status:
        return Status.GOAL if self.goals and self.goals[-1] == self.pose else Status.MOVING


@pytest.fixture
def served() -> Iterator[tuple[Counter, ServerThread, tuple[str, int]]]:
    iface = Counter()
    thread = ServerThread(ReactiveServer(iface, idle_timeout=1.0))
    address = thread.start()
    yield iface, thread, address
    thread.stop()


def _raw(address: tuple[str, int], payload: bytes, expect_lines: int, timeout: float = 3.0) -> list[str]:
    with socket.create_connection(address, timeout=timeout) as sock:
        sock.sendall(payload)
        data = b""
        while data.count(b"\n") < expect_lines:
            chunk = sock.recv(65536)
            if not chunk:
                break
            data += chunk
    return data.decode().splitlines()


def test_client_round_trip(served: tuple[Counter, ServerThread, tuple[str, int]]) -> None:
    """PROTO-1: the client's four messages reach the interface over TCP and come back."""
    iface, _, (host, port) = served
    with RemoteReactive(host, port) as link:
        link.setpos(Pose(1.5, -2.0, 0.25))
        pose = link.getpos()
        assert (pose.x, pose.y) == (1.5, -2.0)
        assert abs(pose.theta - 0.25) < 1e-12
        assert link.getstat() is Status.GOAL
        link.setgoal([Pose(3.0, 3.0, 0.0), Pose(4.0, 4.0, 0.0)])
        assert link.getstat() is Status.MOVING
        assert link.now() >= 0.0
    assert iface.goals == (Pose(3.0, 3.0, 0.0), Pose(4.0, 4.0, 0.0))


def test_malformed_input_gets_err_and_service_continues(served: tuple[Counter, ServerThread, tuple[str, int]]) -> None:
    """PROTO-4: ERR for a bad line, an over-long line and non-UTF-8 bytes; the next request is served."""
    iface, _, address = served
    payload = b"SETPOS 1 2\n" + b"X" * (MAX_LINE + 10) + b"\n" + b"\xff\xfe\n" + b"SETPOS 1 2 0\n" + b"GETSTAT\n"
    lines = _raw(address, payload, 5)
    assert lines[0].startswith("ERR SETPOS: expected 3 numbers")
    assert lines[1] == "ERR line too long"
    assert lines[2] == "ERR line is not UTF-8"
    assert lines[3:] == ["OK", "GOAL"]
    assert iface.pose == Pose(1.0, 2.0, 0.0)


def test_long_line_in_pieces_is_discarded(served: tuple[Counter, ServerThread, tuple[str, int]]) -> None:
    """PROTO-4: a line over the bound sent in many chunks is refused once and then service resumes."""
    _, _, address = served
    with socket.create_connection(address, timeout=3.0) as sock:
        for _ in range(5):
            sock.sendall(b"9" * MAX_LINE)
        sock.sendall(b"\nGETPOS\n")
        data = b""
        while data.count(b"\n") < 2:
            data += sock.recv(4096)
    assert data.decode().splitlines() == ["ERR line too long", "OK 0.0 0.0 0.0"]


def test_idle_timeout_disconnects(served: tuple[Counter, ServerThread, tuple[str, int]]) -> None:
    """PROTO-5: a silent client gets ERR idle timeout and is disconnected; others are still served."""
    _, _, address = served
    with socket.create_connection(address, timeout=5.0) as sock:
        start = time.monotonic()
        data = sock.recv(4096)
        assert data == b"ERR idle timeout\n"
        assert sock.recv(4096) == b""
        assert 0.8 < time.monotonic() - start < 4.0
    assert _raw(address, b"GETSTAT\n", 1) == ["MOVING"]


def test_several_clients_are_serialised(served: tuple[Counter, ServerThread, tuple[str, int]]) -> None:
    """PROTO-6: concurrent clients are all served and no two requests interleave inside the interface."""
    iface, _, (host, port) = served
    errors: list[BaseException] = []

    def client(k: int) -> None:
        try:
            with RemoteReactive(host, port) as link:
                for i in range(20):
                    link.setgoal([Pose(float(k), float(i), 0.0)])
                    link.getstat()
        except BaseException as exc:  # collected for the main thread
            errors.append(exc)

    threads = [threading.Thread(target=client, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(20)
    assert not errors
    assert iface.setgoals == 80
    assert iface.overlaps == 0


def test_err_reply_raises_protocol_error(served: tuple[Counter, ServerThread, tuple[str, int]]) -> None:
    """PROTO-2: the client turns ERR into ProtocolError with the server's reason."""

    class Refusing(Counter):
        def setgoal(self, goals: Sequence[Pose]) -> None:
            raise ValueError("goal outside the map")

    thread = ServerThread(ReactiveServer(Refusing()))
    host, port = thread.start()
    try:
        with RemoteReactive(host, port) as link, pytest.raises(ProtocolError, match="goal outside the map"):
            link.setgoal([Pose(1.0, 1.0, 0.0)])
    finally:
        thread.stop()


def test_dead_server_is_a_link_error_not_a_hang() -> None:
    """EXEC-7: a server stopped mid-conversation makes the client raise LinkError within its timeout."""
    thread = ServerThread(ReactiveServer(Counter()))
    host, port = thread.start()
    link = RemoteReactive(host, port, timeout=1.0)
    assert link.getstat() is Status.MOVING
    thread.stop()
    start = time.monotonic()
    with pytest.raises(LinkError):
        for _ in range(3):
            link.getstat()
    assert time.monotonic() - start < 3.5
    with pytest.raises(LinkError):
        RemoteReactive(host, port, timeout=1.0)


def test_silent_server_times_out() -> None:
    """EXEC-7: a server that accepts but never answers makes the client fail after its timeout."""
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(1)
    host, port = listener.getsockname()
    try:
        link = RemoteReactive(host, port, timeout=0.5)
        start = time.monotonic()
        with pytest.raises(LinkError, match="no reply"):
            link.getstat()
        assert time.monotonic() - start < 2.0
    finally:
        listener.close()


def test_parse_address() -> None:
    """PROTO-1: HOST:PORT parsing."""
    assert parse_address("localhost:8000") == ("localhost", 8000)
    assert parse_address(":9") == ("127.0.0.1", 9)
    for bad in ("localhost", "h:0", "h:x", "h:70000"):
        with pytest.raises(ValueError):
            parse_address(bad)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.binary(max_size=200))
def test_fuzz_bytes_over_socket(served: tuple[Counter, ServerThread, tuple[str, int]], payload: bytes) -> None:
    """PROTO-4: arbitrary bytes never crash the server; it answers GETSTAT afterwards with the state intact."""
    iface, _, address = served
    before = iface.setgoals, iface.pose
    cleaned = payload.replace(b"SET", b"set")  # keep requests that could legitimately change state out
    lines = _raw(address, cleaned + b"\nGETSTAT\n", cleaned.count(b"\n") + 2)
    assert lines[-1] in ("MOVING", "GOAL")
    assert all(line.startswith(("ERR", "OK", "MOVING", "GOAL")) for line in lines)
    assert (iface.setgoals, iface.pose) == before
