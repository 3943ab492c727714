"""PROTO-9..12: ASCII-only requests, a whole-line deadline, idle clients dropped while trickling, fair slots."""

from __future__ import annotations

import contextlib
import socket
import time
import unicodedata
from collections.abc import Iterator, Sequence

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ark.errors import ProtocolError
from ark.executor.protocol import parse_request
from ark.executor.server import ReactiveServer, ServerThread
from ark.types import Pose, Status


class Plain:
    """A reactive interface that only records what it is told."""

    def __init__(self) -> None:
        self.pose = Pose(1.0, 2.0, 0.0)
        self.goals: tuple[Pose, ...] = ()
        self.calls = 0

    def setpos(self, pose: Pose) -> None:
        self.calls += 1
        self.pose = pose

    def getpos(self) -> Pose:
        return self.pose

    def setgoal(self, goals: Sequence[Pose]) -> None:
        self.calls += 1
        self.goals = tuple(goals)

    def getstat(self) -> Status:
        return Status.GOAL


def _serve(**options: float) -> Iterator[tuple[Plain, ServerThread, tuple[str, int]]]:
    iface = Plain()
    thread = ServerThread(ReactiveServer(iface, **options))  # type: ignore[arg-type]
    address = thread.start()
    try:
        yield iface, thread, address
    finally:
        thread.stop()


@pytest.fixture
def quick() -> Iterator[tuple[Plain, ServerThread, tuple[str, int]]]:
    yield from _serve(idle_timeout=0.8, line_timeout=0.4, evict_after=0.3)


def _connect(address: tuple[str, int]) -> socket.socket:
    sock = socket.create_connection(address, timeout=5)
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    return sock


def _line(sock: socket.socket) -> str:
    data = b""
    while not data.endswith(b"\n"):
        chunk = sock.recv(1)  # one byte at a time: the next reply stays in the socket
        if not chunk:
            break
        data += chunk
    return data.decode("utf-8").rstrip("\n")


@pytest.mark.parametrize(
    "line",
    [
        "SETPOS \u0661 6.61 12.75",  # Arabic-Indic one
        "SETPOS \uff11 6.61 12.75",  # full-width one
        "SETPOS 1 \u06f6.61 12.75",  # extended Arabic-Indic six
        "SETGOAL 1 2 3 ; \u0967 2 3",  # Devanagari one
        "SETPOS 1\u00a02 3",  # non-breaking space
        "GET\uff30OS",
    ],
)
def test_proto_8_non_ascii_requests_are_refused(line: str) -> None:
    """PROTO-9: a request with any non-ASCII character, digits of other scripts included, is ERR."""
    with pytest.raises(ProtocolError, match=r"non-ASCII|control"):
        parse_request(line)


def test_proto_8_over_the_wire_state_untouched(quick: tuple[Plain, ServerThread, tuple[str, int]]) -> None:
    """PROTO-9: `SETPOS ١ 6.61 12.75` is answered ERR and does not move the pose."""
    iface, _, address = quick
    with _connect(address) as sock:
        sock.sendall("SETPOS \u0661 6.61 12.75\nSETPOS \uff11 2 3\nGETPOS\n".encode())
        assert _line(sock).startswith("ERR non-ASCII character U+0661")
        assert _line(sock).startswith("ERR non-ASCII character U+FF11")
        assert _line(sock) == "OK 1.0 2.0 0.0"
    assert iface.calls == 0


_CATEGORIES = ("Nd", "No", "Nl", "Zs", "Lu", "Ll", "Lo", "Po", "Sm", "Sc", "Mn", "Cf", "Cc", "Co", "Pd")


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    lines=st.lists(
        st.tuples(
            st.sampled_from(["SETPOS ", "SETGOAL ", "GETPOS", "GETSTAT", "", "SETPOS 1 2 "]),
            st.one_of(
                st.text(st.characters(categories=_CATEGORIES), max_size=12),
                st.sampled_from(_CATEGORIES).flatmap(lambda c: st.text(st.characters(categories=[c]), max_size=6)),
                st.text(st.sampled_from("0123456789 .-e;"), max_size=12),
            ),
        ),
        min_size=1,
        max_size=6,
    )
)
def test_proto_11_fuzz_unicode_categories(
    quick: tuple[Plain, ServerThread, tuple[str, int]], lines: list[tuple[str, str]]
) -> None:
    """PROTO-12: lines mixing verbs with text of many Unicode categories get one reply line each; every
    line that is not pure ASCII is ERR and changes nothing."""
    iface, _, address = quick
    texts = [(verb + tail).replace("\n", " ").replace("\r", " ") for verb, tail in lines]
    before = iface.calls
    with _connect(address) as sock:
        sock.sendall("".join(t + "\n" for t in texts).encode("utf-8"))
        replies = [_line(sock) for _ in texts]
    for text, reply in zip(texts, replies, strict=True):
        assert reply and "\n" not in reply
        if not text.strip(" \t").isascii():
            assert reply.startswith("ERR"), (text, reply, [unicodedata.category(c) for c in text])
    oks = sum(1 for t, r in zip(texts, replies, strict=True) if r.startswith("OK") and t.startswith("SET"))
    assert iface.calls - before == oks


def test_proto_9_a_line_must_complete_within_the_deadline(quick: tuple[Plain, ServerThread, tuple[str, int]]) -> None:
    """PROTO-10: a client that trickles one line byte by byte is cut off line_timeout after its first byte."""
    _, _, address = quick
    with _connect(address) as sock:
        start = time.monotonic()
        reply = b""
        for ch in b"GETSTAT" * 10:
            try:
                sock.sendall(bytes([ch]))
            except OSError:
                break
            time.sleep(0.05)
            sock.settimeout(0.001)
            with contextlib.suppress(TimeoutError, BlockingIOError, OSError):
                reply += sock.recv(100)
            if reply:
                break
        sock.settimeout(5)
        if not reply.endswith(b"\n"):
            reply += sock.recv(100)
        assert reply == b"ERR line timeout\n"
        assert 0.35 <= time.monotonic() - start < 1.0


def test_proto_10_idle_while_sending_blank_lines(quick: tuple[Plain, ServerThread, tuple[str, int]]) -> None:
    """PROTO-11: blank lines (ERR) are not activity: the client is dropped idle_timeout after connecting."""
    _, _, address = quick
    with _connect(address) as sock:
        start = time.monotonic()
        replies = []
        while time.monotonic() - start < 2.0:
            try:
                sock.sendall(b"\n")
            except OSError:
                break
            reply = _line(sock)
            replies.append(reply)
            if reply != "ERR empty line":
                break
            time.sleep(0.1)
        assert replies[-1] == "ERR idle timeout"
        assert 0.7 <= time.monotonic() - start < 1.3


def test_proto_10_sixteen_trickling_clients_cannot_starve_a_new_one() -> None:
    """PROTO-11: 16 clients trickling bytes and blank lines hold every slot; a new client still gets served."""
    for _, thread, address in _serve(idle_timeout=30.0, line_timeout=30.0, evict_after=0.3, max_clients=16):
        tricklers = [_connect(address) for _ in range(16)]
        try:
            deadline = time.monotonic() + 0.5
            while time.monotonic() < deadline:  # keep trickling: half blanks, half bytes of an endless line
                for i, sock in enumerate(tricklers):
                    sock.sendall(b"\n" if i % 2 else b" ")
                time.sleep(0.05)
            assert thread.server.clients == 16
            served = []
            newcomers = [_connect(address) for _ in range(3)]  # each takes the slot of the client idle longest
            for sock in newcomers:
                sock.sendall(b"GETSTAT\n")
                served.append(_line(sock))
                tricklers.append(sock)
            assert served == ["GOAL"] * 3 and thread.server.clients == 16
            assert thread.server.evictions == 3
            evicted = 0
            for sock in tricklers[:16]:
                sock.settimeout(0.5)
                try:
                    data = sock.recv(65536)
                except (TimeoutError, OSError):
                    continue
                if b"ERR evicted" in data:
                    evicted += 1
            assert evicted == 3
        finally:
            for sock in tricklers:
                sock.close()


def test_proto_10_active_clients_keep_their_slots() -> None:
    """PROTO-11: when every client is active, a newcomer is refused and no one is evicted."""
    for _, thread, address in _serve(idle_timeout=30.0, evict_after=5.0, max_clients=4):
        busy = [_connect(address) for _ in range(4)]
        try:
            for sock in busy:
                sock.sendall(b"GETSTAT\n")
                assert _line(sock) == "GOAL"
            with _connect(address) as sock:
                assert _line(sock) == "ERR too many clients"
            assert thread.server.evictions == 0
            for sock in busy:
                sock.sendall(b"GETPOS\n")
                assert _line(sock).startswith("OK")
        finally:
            for sock in busy:
                sock.close()
