"""The wire protocol's lines: parsing, formatting, and a fuzz of malformed input."""

from __future__ import annotations

import math
from collections.abc import Sequence

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ark.errors import ProtocolError
from ark.executor.protocol import (
    MAX_GOALS,
    MAX_LINE,
    Err,
    GetPos,
    GetStat,
    GetTime,
    Ok,
    SetGoal,
    SetPos,
    StatusReply,
    format_reply,
    format_request,
    parse_reply,
    parse_request,
)
from ark.executor.server import handle_line
from ark.types import Pose, Status


class Recorder:
    """A minimal reactive interface that records every message it receives."""

    def __init__(self) -> None:
        self.pose = Pose(1.0, 2.0, 0.5)
        self.goals: tuple[Pose, ...] = ()
        self.calls: list[str] = []

    def setpos(self, pose: Pose) -> None:
        self.calls.append("setpos")
        self.pose = pose
        self.goals = (pose,)

    def getpos(self) -> Pose:
        self.calls.append("getpos")
        return self.pose

    def setgoal(self, goals: Sequence[Pose]) -> None:
        self.calls.append("setgoal")
        self.goals = tuple(goals)

    def getstat(self) -> Status:
        self.calls.append("getstat")
        return Status.MOVING

    def now(self) -> float:
        return 12.5


def test_parse_each_request() -> None:
    """PROTO-1: the five requests parse to their values; theta is degrees on the wire."""
    assert parse_request("GETPOS") == GetPos()
    assert parse_request("GETSTAT\r\n") == GetStat()
    assert parse_request("  GETTIME  \n") == GetTime()
    setpos = parse_request("SETPOS 1 -2.5 90")
    assert isinstance(setpos, SetPos)
    assert (setpos.pose.x, setpos.pose.y) == (1.0, -2.5)
    assert math.isclose(setpos.pose.theta, math.pi / 2)
    goal = parse_request("SETGOAL 1 2 0 ; 3 4 180;5\t6 -90")
    assert isinstance(goal, SetGoal)
    assert [(g.x, g.y) for g in goal.goals] == [(1.0, 2.0), (3.0, 4.0), (5.0, 6.0)]
    assert math.isclose(goal.goals[2].theta, -math.pi / 2)


@pytest.mark.parametrize(
    ("line", "reason"),
    [
        ("", "empty line"),
        ("   ", "empty line"),
        ("getpos", "unknown request"),
        ("MOVE 1 2", "unknown request"),
        ("GETPOS 1", "takes no arguments"),
        ("SETPOS 1 2", "expected 3 numbers"),
        ("SETPOS 1 2 3 4", "expected 3 numbers"),
        ("SETPOS 1 nan 3", "not a number"),
        ("SETPOS 1 inf 3", "not a number"),
        ("SETPOS 1 1_0 3", "not a number"),
        ("SETPOS 1 0x10 3", "not a number"),
        ("SETPOS 1 1e400 3", "out of range"),
        ("SETPOS 1 2e6 3", "out of range"),
        ("SETGOAL", "goal 1: expected 3 numbers"),
        ("SETGOAL 1 2 3 ;", "goal 2: expected 3 numbers"),
        ("SETGOAL 1 2 3 ; ; 4 5 6", "goal 2"),
        ("SETPOS 1 2 3\x00", "control characters"),
        ("GETPOS\nGETPOS", "one request per line"),
        ("SETPOS " + "1" * MAX_LINE, "line too long"),
    ],
)
def test_malformed_requests_are_refused_with_a_reason(line: str, reason: str) -> None:
    """PROTO-2: every malformed line raises ProtocolError naming what is wrong."""
    with pytest.raises(ProtocolError, match=reason):
        parse_request(line)


def test_too_many_goals() -> None:
    """PROTO-2: SETGOAL carries at most MAX_GOALS goals."""
    line = "SETGOAL " + " ; ".join(["1 2 3"] * (MAX_GOALS + 1))
    with pytest.raises(ProtocolError, match="at most"):
        parse_request(line)
    assert isinstance(parse_request("SETGOAL " + " ; ".join(["1 2 3"] * MAX_GOALS)), SetGoal)


finite = st.floats(min_value=-1e5, max_value=1e5, allow_nan=False, allow_infinity=False)
poses = st.builds(Pose, finite, finite, st.floats(min_value=-3.2, max_value=3.2))


@settings(max_examples=150, deadline=None)
@given(st.one_of(st.builds(SetPos, poses), st.builds(SetGoal, st.lists(poses, min_size=1, max_size=8).map(tuple))))
def test_request_round_trip(request: SetPos | SetGoal) -> None:
    """PROTO-1: format then parse gives the request back (x, y exactly; theta to rounding of degrees)."""
    back = parse_request(format_request(request))
    assert type(back) is type(request)
    sent = (request.pose,) if isinstance(request, SetPos) else request.goals
    got = (back.pose,) if isinstance(back, SetPos) else back.goals  # type: ignore[union-attr]
    assert len(sent) == len(got)
    for a, b in zip(sent, got, strict=True):
        assert (a.x, a.y) == (b.x, b.y)
        assert math.isclose(a.theta, b.theta, rel_tol=1e-12, abs_tol=1e-12)


@settings(max_examples=100, deadline=None)
@given(
    st.one_of(
        st.builds(Ok, st.lists(finite, max_size=4).map(tuple)),
        st.builds(StatusReply, st.sampled_from(list(Status))),
        st.builds(Err, st.text(alphabet=st.characters(categories=("L", "N")), min_size=1, max_size=30)),
    )
)
def test_reply_round_trip(reply: Ok | StatusReply | Err) -> None:
    """PROTO-3: every reply formats to one line that parses back to it."""
    line = format_reply(reply)
    assert "\n" not in line
    assert parse_reply(line) == reply


def test_err_reason_is_one_line() -> None:
    """PROTO-3: an ERR reason with newlines is flattened to one line."""
    assert format_reply(Err("bad\nthing\r\nhere")) == "ERR bad thing here"


def test_handle_line_dispatch() -> None:
    """PROTO-1: each request reaches the interface and gets its documented answer."""
    rec = Recorder()
    assert handle_line(rec, "GETSTAT", rec.now) == "MOVING"
    assert handle_line(rec, "SETPOS 3 4 90", rec.now) == "OK"
    assert handle_line(rec, "GETPOS", rec.now) == "OK 3.0 4.0 90.0"
    assert handle_line(rec, "SETGOAL 1 1 0 ; 2 2 0", rec.now) == "OK 2.0"
    assert [(g.x, g.y) for g in rec.goals] == [(1.0, 1.0), (2.0, 2.0)]
    assert handle_line(rec, "GETTIME", rec.now) == "OK 12.5"


# Lines built from the protocol's own vocabulary, mutated: the fuzz explores near-misses, not only noise.
_tokens = st.sampled_from(
    ["SETPOS", "SETGOAL", "GETPOS", "GETSTAT", "GETTIME", ";", "1", "-2.5", "1e3", "nan", "inf", "x", "", " ", "\t"]
)
near_misses = st.lists(_tokens, max_size=12).map(" ".join)
noise = st.text(max_size=80)


@settings(max_examples=300, deadline=None)
@given(st.one_of(near_misses, noise))
def test_fuzz_malformed_lines_leave_state_untouched(line: str) -> None:
    """PROTO-2: any line gets OK/status or ERR, never an exception; an ERR leaves the interface untouched."""
    rec = Recorder()
    before = (rec.pose, rec.goals)
    reply = handle_line(rec, line, rec.now)
    assert "\n" not in reply
    parsed = parse_reply(reply)
    if isinstance(parsed, Err):
        assert (rec.pose, rec.goals) == before
        assert all(c in ("getpos", "getstat") for c in rec.calls)


def test_getsonar_reports_the_last_ring() -> None:
    """PROTO-8: GETSONAR answers the last ring's ranges, or ERR before the first ring; it parses back."""
    from ark.executor.protocol import GetSonar

    assert parse_request("GETSONAR") == GetSonar() and format_request(GetSonar()) == "GETSONAR"

    class Ringed(Recorder):
        ring: tuple[tuple[float, ...], tuple[float, ...]] | None = None

        def sonar(self) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
            return self.ring

    rec = Ringed()
    assert handle_line(rec, "GETSONAR", rec.now).startswith("ERR")
    rec.ring = ((0.5, 10.7), (0.0, 3.14))
    assert handle_line(rec, "GETSONAR", rec.now) == "OK 0.5 10.7"
    with pytest.raises(ProtocolError):
        parse_request("GETSONAR 1")
