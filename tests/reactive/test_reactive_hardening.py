"""The blanking clamp, passive safety in every direction, the goal-list and hold fixes of the BLOCKED rule."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st
from reactive_support import FAR, PARAMS, D, N, percept, ranges_with

from ark.arbiter.controller import ReactiveController
from ark.arbiter.governor import govern
from ark.behaviours.common import free_distance
from ark.types import Pose, Status
from ark.verify.ops import FLOAT

SETTINGS = settings(max_examples=150, deadline=None)
MIN = PARAMS.sonar_min_range


def test_reactive_blanking_reading_allows_no_motion_towards_it() -> None:
    """SAFE-1, SAFE-4: a front reading at the minimum range is zero free distance ahead: no forward speed."""
    for passive in (False, True):
        g = govern(0.4, 0.0, ranges_with(s0=MIN), D, FLOAT, passive=passive)
        assert g.v_ahead == 0.0 and g.v == 0.0
        # just beyond the blanking distance the reading is a real range again
        assert govern(0.4, 0.0, ranges_with(s0=MIN + 0.05), D, FLOAT, passive=passive).v_ahead > 0.0
    assert free_distance(ranges_with(s0=MIN), D.ahead_terms, D, FLOAT) == 0.0
    # a side beam whose echo would be outside the corridor at its range may still hide one inside it
    assert free_distance(ranges_with(s2=MIN), D.ahead_terms, D, FLOAT) == 0.0
    assert free_distance(ranges_with(s2=0.3), D.ahead_terms, D, FLOAT) == free_distance(ranges_with(), D.ahead_terms,
                                                                                    D, FLOAT)


def test_reactive_blanking_reading_behind_stops_reversing() -> None:
    """SAFE-6: a rear reading at the minimum range allows no reverse speed."""
    g = govern(-0.15, 0.0, ranges_with(s6=MIN), D, FLOAT)
    assert g.v_behind == 0.0 and g.v == 0.0


def _need(speed: float, rel: float) -> float:
    """SAFE-2, written out independently: how near an echo on relative bearing ``rel`` may be at ``speed``."""
    p = PARAMS
    a_, b, tau, big_v, m = p.max_accel, p.max_brake, p.reaction_latency, p.person_speed, p.governor_margin
    half = p.sonar_beam_width / 2
    towards = max(0.0, math.cos(max(0.0, rel - half))) if rel - half < math.pi / 2 else 0.0
    stop = speed * speed / (2 * b) + (a_ / b + 1) * (a_ * tau * tau / 2 + tau * speed)
    closing = big_v * speed / b + (a_ / b + 1) * tau * big_v
    return towards * stop + closing + m


@SETTINGS
@given(st.floats(-0.5, 0.6), st.lists(st.one_of(st.just(MIN), st.just(FAR), st.floats(MIN, 1.5)),
                                      min_size=N, max_size=N).map(tuple))
def test_reactive_passive_governor_guards_every_sonar(v: float, ranges: tuple[float, ...]) -> None:
    """SAFE-2: with moving obstacles the governed speed lets the robot stop before any echo, at any bearing,
    could reach it: ``need(|v|) <= cos(w/2) r`` for every sonar (0 in the blanking distance)."""
    g = govern(v, 0.0, ranges, D, FLOAT, passive=True)
    heading = 0.0 if g.v >= 0 else math.pi
    gain = math.cos(PARAMS.sonar_beam_width / 2)
    if g.v != 0.0:
        for r, bearing in zip(ranges, PARAMS.sonar_bearings, strict=True):
            rel = abs(math.remainder(bearing - heading, 2 * math.pi))
            gap = 0.0 if r <= MIN else gain * r
            assert _need(abs(g.v), rel) <= gap + 1e-9
    # never faster than the static governor allows
    static = govern(v, 0.0, ranges, D, FLOAT)
    assert g.v_ahead <= static.v_ahead and g.v_behind <= static.v_behind


def test_reactive_passive_governor_slows_for_a_person_at_the_side() -> None:
    """SAFE-2: an echo 0.3 m to the side slows the passive governor (it used to guard only ahead and behind)."""
    side = ranges_with(s3=0.3)
    assert govern(0.4, 0.0, side, D, FLOAT).v == PARAMS.max_speed  # static: not in the corridor
    passive = govern(0.4, 0.0, side, D, FLOAT, passive=True)
    assert 0.0 < passive.v < 0.2
    assert _need(passive.v, math.pi / 2) <= math.cos(PARAMS.sonar_beam_width / 2) * 0.3 + 1e-9
    # backing away from a person in front is bounded as well
    front = govern(-0.15, 0.0, ranges_with(s0=0.2), D, FLOAT, passive=True)
    assert -PARAMS.max_reverse_speed < front.v < 0.0
    # open space: no clamp
    assert govern(0.4, 0.0, ranges_with(), D, FLOAT, passive=True).v == PARAMS.max_speed


DT = PARAMS.control_period


def _run(c: ReactiveController, pose: Pose, t: float, seconds: float) -> tuple[Pose, float, list[Status]]:
    """Ideal unicycle kinematics in open space for ``seconds``; the statuses seen each cycle."""
    seen = []
    for _ in range(round(seconds / DT)):
        cmd = c.step(percept(pose, t, v=0.0))
        pose = Pose(pose.x + cmd.v * math.cos(pose.theta) * DT, pose.y + cmd.v * math.sin(pose.theta) * DT,
                    pose.theta + cmd.omega * DT)
        t += DT
        seen.append(c.getstat())
    return pose, t, seen


def test_reactive_goal_list_second_leg_is_not_blocked() -> None:
    """CTL-6: after a goal is popped the window measures progress to the next goal, so a long second leg
    driven steadily never reports BLOCKED (it did, ``blocked_window`` after the first goal)."""
    c = ReactiveController()
    c.setpos(Pose(0.0, 0.0))
    leg = PARAMS.max_speed * PARAMS.blocked_window * 1.5  # the second leg takes longer than the window
    c.setgoal([Pose(1.0, 0.0), Pose(1.0 + leg, 0.0)])
    pose, _, seen = _run(c, Pose(0.0, 0.0), 0.0, (1.0 + leg) / PARAMS.max_speed + 10.0)
    assert Status.BLOCKED not in seen
    assert seen[-1] is Status.GOAL and abs(pose.x - (1.0 + leg)) <= PARAMS.goal_tolerance


def test_reactive_holding_at_the_goal_stays_goal() -> None:
    """CTL-5, CTL-6: a robot resting at its last goal keeps answering GOAL, however long it waits."""
    c = ReactiveController()
    c.setpos(Pose(0.0, 0.0))
    c.setgoal(Pose(1.0, 0.0))
    pose, t, seen = _run(c, Pose(0.0, 0.0), 0.0, 10.0)
    assert seen[-1] is Status.GOAL
    pose, t, seen = _run(c, pose, t, 3 * PARAMS.blocked_window)
    assert set(seen) == {Status.GOAL}
    # and after SETPOS (the goal is the pose itself) likewise
    c.setpos(Pose(2.0, 2.0))
    _, _, seen = _run(c, pose, t, 2 * PARAMS.blocked_window)
    assert set(seen) == {Status.GOAL}


def test_reactive_pushed_off_the_hold_pose_and_stuck_is_blocked() -> None:
    """CTL-6, CTL-LIVE: away from the held goal with no way back, BLOCKED still fires within the window."""
    c = ReactiveController()
    c.setpos(Pose(0.0, 0.0))
    t = 0.0
    for _ in range(3):
        c.step(percept(Pose(0.0, 0.0), t))
        t += DT
    assert c.getstat() is Status.GOAL
    # the robot is displaced 1 m and its wheels no longer move it: no progress towards the hold pose
    cycles = 0
    while c.getstat() is not Status.BLOCKED:
        c.step(percept(Pose(1.0, 0.0), t))
        t += DT
        cycles += 1
        assert cycles <= math.ceil(PARAMS.blocked_window / DT) + 2
