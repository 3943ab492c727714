"""Unit tests, one per mode transition of escape, avoid and move."""

from __future__ import annotations

import math
from typing import Any

import pytest
from reactive_support import FAR, PARAMS, D, inputs, ranges_with

from ark.behaviours import avoid, escape, move
from ark.behaviours.avoid import AvoidMode, AvoidState
from ark.behaviours.common import Proposal
from ark.behaviours.escape import EscapeMode, EscapeState
from ark.behaviours.move import MoveMode
from ark.verify.ops import FLOAT

NEAR_FRONT = PARAMS.escape_distance - 0.05
BEHIND = 6  # the sonar straight behind (bearing pi)


def _escape(state: EscapeState[float], **kw: Any) -> tuple[EscapeState[float], Proposal[float, bool]]:
    return escape.step(state, inputs(**kw), D, FLOAT)


IDLE_ESCAPE = escape.init(D, FLOAT)


def test_reactive_escape_idle_stays_idle_when_front_clear() -> None:
    """BEH-3: escape stays IDLE and inactive while nothing is directly in front within the escape distance."""
    state, p = _escape(IDLE_ESCAPE, ranges=ranges_with(s0=PARAMS.escape_distance + 0.01, s1=0.16))
    assert state.mode == EscapeMode.IDLE and not p.active


def test_reactive_escape_idle_to_backing() -> None:
    """BEH-3: an obstacle directly in front within the escape distance, room behind: BACKING, reversing."""
    state, p = _escape(IDLE_ESCAPE, ranges=ranges_with(s0=NEAR_FRONT), x=1.0, y=2.0)
    assert state.mode == EscapeMode.BACKING and (state.x0, state.y0) == (1.0, 2.0)
    assert p.active and p.v == -PARAMS.max_reverse_speed and p.omega == 0.0


def test_reactive_escape_idle_to_turning_without_room_behind() -> None:
    """BEH-4: with the rear sonar inside backup + clearance, escape turns instead of backing up."""
    ranges = ranges_with(s0=NEAR_FRONT, s6=PARAMS.backup_distance + PARAMS.rear_clearance - 0.02)
    state, p = _escape(IDLE_ESCAPE, ranges=ranges, stamp=3.0)
    assert state.mode == EscapeMode.TURNING and state.t0 == 3.0
    assert p.v == 0.0 and p.omega != 0.0


def test_reactive_escape_backing_continues_then_turns_after_distance() -> None:
    """BEH-5: BACKING continues until the odometry shows backup_distance travelled, then TURNING while the
    corridor ahead is still short of the avoid distance, and IDLE once it is free beyond (what was in front has
    moved away: a door panel swung open)."""
    near = ranges_with(s0=PARAMS.avoid_distance - 0.1)  # still in the way after backing
    backing = EscapeState(EscapeMode.BACKING, 0.0, 0.0, 0.0, 1.0, 0.0)
    state, p = _escape(backing, ranges=near, x=-(PARAMS.backup_distance - 0.01))
    assert state.mode == EscapeMode.BACKING and p.v < 0
    state, p = _escape(backing, ranges=near, x=-(PARAMS.backup_distance + 0.001), stamp=7.0)
    assert state.mode == EscapeMode.TURNING and state.t0 == 7.0 and p.v == 0.0
    state, p = _escape(backing, x=-(PARAMS.backup_distance + 0.001), stamp=7.0)  # the way ahead open
    assert state.mode == EscapeMode.IDLE and not p.active


def test_reactive_escape_backing_stops_when_room_behind_goes() -> None:
    """BEH-4: an obstacle appearing behind while BACKING ends the back-up at once (no reverse speed)."""
    backing = EscapeState(EscapeMode.BACKING, 0.0, 0.0, 0.0, 1.0, 0.0)
    for sonar in (5, 6, 7):  # the sonars within a beam width of straight behind (150, 180, 210 degrees)
        state, p = _escape(backing, ranges=ranges_with(s0=0.4, **{f"s{sonar}": PARAMS.backup_distance}), x=-0.05)
        assert state.mode == EscapeMode.TURNING and p.v == 0.0
    state, p = _escape(backing, ranges=ranges_with(s3=PARAMS.backup_distance), x=-0.05)  # 90 degrees: beside
    assert state.mode == EscapeMode.BACKING and p.v < 0


def test_reactive_escape_turns_to_most_open_direction_for_its_duration() -> None:
    """BEH-5: the turn heads for the longest-range sonar (ties: lowest index) and lasts |bearing| / max_turn_rate
    plus the time the base takes to reverse a full-rate turn, 2 max_turn_rate / max_turn_accel."""
    ranges = tuple(2.0 if i == 9 else 0.5 for i in range(PARAMS.sonar_count))  # sonar 9: bearing -90 degrees
    direction, duration = escape.most_open(ranges, D, FLOAT)
    assert direction == -1.0
    reversal = 2 * PARAMS.max_turn_rate / PARAMS.max_turn_accel
    assert duration == pytest.approx(abs(PARAMS.sonar_bearings[9]) / PARAMS.max_turn_rate + reversal)
    turning = EscapeState(EscapeMode.TURNING, 0.0, 0.0, 10.0, -1.0, duration)
    state, p = _escape(turning, stamp=10.0 + duration / 2)
    assert state.mode == EscapeMode.TURNING and p.omega == -PARAMS.max_turn_rate
    state, p = _escape(turning, stamp=10.0 + duration + 1e-6)
    assert state.mode == EscapeMode.IDLE and not p.active


IDLE_AVOID = avoid.init(D, FLOAT)


def test_reactive_avoid_idle_without_threat() -> None:
    """BEH-6: avoid stays IDLE when nothing sensed lies in the swept corridor within the avoid distance."""
    # a door frame or wall alongside: near echoes on the side beams, all outside the corridor
    for near in ({"s2": 0.35}, {"s10": 0.35}, {"s1": 0.3, "s11": 0.3}, {"s3": 0.16, "s9": 0.16}, {"s0": 0.65}):
        state, p = avoid.step(IDLE_AVOID, inputs(ranges_with(**near)), D, FLOAT)
        assert state.mode == AvoidMode.IDLE and not p.active, near


@pytest.mark.parametrize(("near", "direction"), [({"s0": 0.3}, 1.0), ({"s1": 0.2}, -1.0), ({"s11": 0.2}, 1.0),
                                                 ({"s0": 0.5, "s1": 0.2}, -1.0)])
def test_reactive_avoid_idle_to_turning_away(near: dict[str, float], direction: float) -> None:
    """BEH-6: something in the corridor within the avoid distance: TURNING with speed 0; the side is the goal's
    (straight ahead: left) unless the other side has more room by over the robot's radius."""
    state, p = avoid.step(IDLE_AVOID, inputs(ranges_with(**near)), D, FLOAT)
    assert state.mode == AvoidMode.TURNING and state.direction == direction
    assert p.active and p.v == 0.0 and p.omega == direction * PARAMS.max_turn_rate


def test_reactive_avoid_commits_to_its_side() -> None:
    """BEH-6: a new avoidance turns to the goal's side, whatever side it turned the last time, unless the other side
    is clearly more open; with no goal it keeps the previous side, on the same rule."""
    after_left = AvoidState(AvoidMode.IDLE, 1.0)
    right_goal = (2.0, -1.0)
    state, _ = avoid.step(after_left, inputs(ranges_with(s0=0.3, s1=0.5, s11=0.45), goal=right_goal), D, FLOAT)
    assert state.direction == -1.0  # the goal is on the right; the left is a little more open: not enough
    state, _ = avoid.step(after_left, inputs(ranges_with(s0=0.3, s1=0.5, s11=0.3), goal=right_goal), D, FLOAT)
    assert state.direction == 1.0  # more room on the left by over the radius
    after_right = AvoidState(AvoidMode.IDLE, -1.0)
    state, _ = avoid.step(after_right, inputs(ranges_with(s0=0.3, s1=0.5, s11=0.45), has_goal=False), D, FLOAT)
    assert state.direction == -1.0  # no goal: the previous side, the left not open enough to change
    state, _ = avoid.step(after_right, inputs(ranges_with(s0=0.3, s1=0.5, s11=0.45)), D, FLOAT)
    assert state.direction == 1.0  # the goal straight ahead counts as the left


def test_reactive_avoid_chooses_again_from_the_turn_under_way() -> None:
    """BEH-6: turning right into something within the escape distance, with the goal on the left and no side
    clearly more open, avoid keeps turning right (a side chosen again starts from the turn under way, not from the
    goal's side); passing with the same echo ahead, it turns to the side it passed on, the other side's room
    notwithstanding."""
    ranges = ranges_with(s0=0.25, s1=0.5, s11=0.5)
    turning = AvoidState(AvoidMode.TURNING, -1.0)
    state, p = avoid.step(turning, inputs(ranges, goal=(2.0, 1.0)), D, FLOAT)
    assert state.mode == AvoidMode.TURNING and state.direction == -1.0 and p.omega < 0
    passing = AvoidState(AvoidMode.PASSING, -1.0, 0.0)
    roomier_left = ranges_with(s0=0.25, s1=0.9, s11=0.3)
    state, p = avoid.step(passing, inputs(roomier_left, stamp=0.1), D, FLOAT)
    assert state.mode == AvoidMode.TURNING and state.direction == -1.0 and p.omega < 0


def test_reactive_avoid_keeps_direction_then_idles() -> None:
    """BEH-6: while turning the direction is kept (no dithering); avoid returns to IDLE only once the corridor
    is free beyond avoid_distance + radius (hysteresis)."""
    turning = AvoidState(AvoidMode.TURNING, -1.0)
    state, p = avoid.step(turning, inputs(ranges_with(s0=0.3, s11=0.2)), D, FLOAT)  # the right side is now nearer
    assert state.mode == AvoidMode.TURNING and state.direction == -1.0 and p.omega < 0
    # beyond the avoid distance but within the hysteresis band: still turning
    state, p = avoid.step(turning, inputs(ranges_with(s0=0.65)), D, FLOAT)
    assert state.mode == AvoidMode.TURNING and p.active and p.omega < 0
    state, p = avoid.step(turning, inputs(ranges_with(s0=0.8), stamp=3.0), D, FLOAT)
    assert state.mode == AvoidMode.PASSING and state.direction == -1.0 and state.since == 3.0


def test_reactive_avoid_passes_then_idles() -> None:
    """BEH-6: after a turn has cleared the corridor, avoid drives straight ahead for avoid_distance / max_speed
    seconds, then goes IDLE; a threat while passing turns it again to the same side."""
    passing = AvoidState(AvoidMode.PASSING, -1.0, 3.0)
    pass_time = PARAMS.avoid_distance / PARAMS.max_speed
    state, p = avoid.step(passing, inputs(stamp=3.0 + pass_time / 2), D, FLOAT)
    assert state.mode == AvoidMode.PASSING and p.active and p.v == PARAMS.max_speed and p.omega == 0.0
    state, p = avoid.step(passing, inputs(stamp=3.0 + pass_time + 0.01), D, FLOAT)
    assert state.mode == AvoidMode.IDLE and not p.active
    state, p = avoid.step(passing, inputs(ranges_with(s0=0.3, s11=0.2), stamp=3.1), D, FLOAT)
    assert state.mode == AvoidMode.TURNING and p.v == 0.0 and p.omega == -PARAMS.max_turn_rate


def test_reactive_avoid_watches_the_flanks() -> None:
    """BEH-6: something on a flank sonar (+-60 degrees) within avoid_distance * cos(60) is about to enter the
    corridor: avoid turns, away from it."""
    state, p = avoid.step(IDLE_AVOID, inputs(ranges_with(s2=0.25)), D, FLOAT)
    assert state.mode == AvoidMode.TURNING and p.omega == -PARAMS.max_turn_rate
    state, p = avoid.step(IDLE_AVOID, inputs(ranges_with(s2=0.35)), D, FLOAT)
    assert state.mode == AvoidMode.IDLE and not p.active


IDLE_MOVE = move.init(D, FLOAT)


def test_reactive_move_idle_without_goal() -> None:
    """BEH-7: without a goal move is IDLE and inactive."""
    state, p = move.step(IDLE_MOVE, inputs(has_goal=False), D, FLOAT)
    assert state.mode == MoveMode.IDLE and not p.active


def test_reactive_move_drives_towards_goal_ahead() -> None:
    """BEH-7: a goal within the drive cone: DRIVING forward, at most max_speed, steering towards it."""
    state, p = move.step(IDLE_MOVE, inputs(goal=(3.0, 0.5)), D, FLOAT)
    assert state.mode == MoveMode.DRIVING and 0 < p.v <= PARAMS.max_speed and p.omega > 0


def test_reactive_move_turns_in_place_then_drives() -> None:
    """BEH-7: a goal behind: TURNING in place; it keeps turning until within the heading tolerance."""
    state, p = move.step(IDLE_MOVE, inputs(goal=(-1.0, -1.0)), D, FLOAT)
    assert state.mode == MoveMode.TURNING and p.v == 0.0 and p.omega == -PARAMS.max_turn_rate
    off = math.tan(PARAMS.heading_tolerance * 2)  # inside the drive cone, outside the heading tolerance
    state, p = move.step(state, inputs(goal=(1.0, off)), D, FLOAT)
    assert state.mode == MoveMode.TURNING
    state, p = move.step(state, inputs(goal=(1.0, 0.0)), D, FLOAT)
    assert state.mode == MoveMode.DRIVING and p.v > 0


def test_reactive_move_slows_near_goal_and_idles_within_tolerance() -> None:
    """BEH-8: move idles exactly when the goal is within goal_tolerance (theta ignored by default)."""
    tol = PARAMS.goal_tolerance
    state, p = move.step(IDLE_MOVE, inputs(goal=(tol * 1.01, 0.0), dtheta=2.0), D, FLOAT)
    assert state.mode == MoveMode.DRIVING and 0 < p.v < PARAMS.max_speed
    state, p = move.step(state, inputs(goal=(tol * 0.99, 0.0), dtheta=2.0), D, FLOAT)
    assert state.mode == MoveMode.IDLE and not p.active
    assert move.reached(inputs(goal=(tol * 0.99, 0.0), dtheta=2.0), D, FLOAT)


def test_reactive_move_aligns_to_theta_when_asked() -> None:
    """BEH-7, BEH-8: with align set, within tolerance but off in heading: ALIGNING in place, not yet reached."""
    near = (PARAMS.goal_tolerance / 2, 0.0)
    state, p = move.step(IDLE_MOVE, inputs(goal=near, dtheta=-1.0, align=True), D, FLOAT)
    assert state.mode == MoveMode.ALIGNING and p.v == 0.0 and p.omega == -PARAMS.max_turn_rate
    assert not move.reached(inputs(goal=near, dtheta=-1.0, align=True), D, FLOAT)
    state, p = move.step(state, inputs(goal=near, dtheta=PARAMS.heading_tolerance / 2, align=True), D, FLOAT)
    assert state.mode == MoveMode.IDLE and not p.active


def test_reactive_far_ranges_are_no_echo() -> None:
    """The helper's default percept reads no echo on every sonar (max range)."""
    assert all(r == FAR for r in ranges_with())
