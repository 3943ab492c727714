"""The reactive controller and its messages: SETPOS, GETPOS, SETGOAL, GETSTAT, BLOCKED, provenance."""

from __future__ import annotations

import math

import pytest
from reactive_support import PARAMS, percept, ranges_with

from ark import Behaviour, Proposal, ReactiveController
from ark.arbiter.arbiter import DEFAULT_BEHAVIOURS, with_behaviour
from ark.errors import InvalidArgument
from ark.types import Command, Percept, Pose, Status

DT = PARAMS.control_period


def _drive(c: ReactiveController, pose: Pose, stamp: float, cmd: Command) -> tuple[Pose, float]:
    """Ideal unicycle kinematics for one period (the test's stand-in for a robot)."""
    th = pose.theta + cmd.omega * DT
    return Pose(pose.x + cmd.v * math.cos(pose.theta) * DT, pose.y + cmd.v * math.sin(pose.theta) * DT, th), \
        stamp + DT


def test_reactive_setpos_clears_goals_and_anchors() -> None:
    """CTL-2: SETPOS sets the pose estimate, clears the goals and makes the pose the goal (status GOAL)."""
    c = ReactiveController()
    c.setgoal([Pose(1, 0), Pose(2, 0)])
    assert c.goals == (Pose(1, 0), Pose(2, 0)) and c.getstat() is Status.MOVING
    c.setpos(Pose(5.0, 6.0, 1.0))
    assert c.goals == () and c.getpos() == Pose(5.0, 6.0, 1.0) and c.getstat() is Status.GOAL
    c.step(percept(Pose(0.0, 0.0, 0.0), 0.0))
    assert c.getpos() == Pose(5.0, 6.0, 1.0) and c.getstat() is Status.GOAL
    assert c.last_decision is not None and c.last_decision.command == Command(0.0, 0.0)


def test_reactive_pose_estimate_replays_odometry_from_anchor() -> None:
    """CTL-3: after SETPOS(P) at odometry O, odometry Q gives the estimate P (+) (O^-1 (+) Q)."""
    c = ReactiveController()
    c.step(percept(Pose(1.0, 1.0, math.pi / 2), 0.0))
    c.setpos(Pose(10.0, 0.0, 0.0))
    c.step(percept(Pose(1.0, 2.0, math.pi), DT))  # one metre "forward" in odometry, then a left quarter turn
    est = c.getpos()
    assert est.x == pytest.approx(11.0) and est.y == pytest.approx(0.0) and est.theta == pytest.approx(math.pi / 2)


def test_reactive_estimate_is_odometry_without_setpos() -> None:
    """CTL-3: before any SETPOS the estimate is the odometry pose."""
    c = ReactiveController()
    c.step(percept(Pose(2.0, -1.0, 0.5), 0.0))
    assert c.getpos() == Pose(2.0, -1.0, 0.5)


def test_reactive_reaches_goal_list_and_reports_goal_only_within_tolerance() -> None:
    """CTL-4, CTL-5: the controller works through the goal list; GETSTAT says GOAL only within tolerance."""
    c = ReactiveController()
    pose, t = Pose(0.0, 0.0, 0.0), 0.0
    c.setpos(pose)
    goals = [Pose(2.0, 0.0), Pose(2.0, 1.5), Pose(0.5, 1.0)]
    c.setgoal(goals)
    seen_goal = False
    for _ in range(2000):
        cmd = c.step(percept(pose, t))
        dist = math.hypot(pose.x - goals[-1].x, pose.y - goals[-1].y)
        if c.getstat() is Status.GOAL:
            assert dist <= PARAMS.goal_tolerance and c.goals == ()
            seen_goal = True
            break
        assert c.getstat() is Status.MOVING
        pose, t = _drive(c, pose, t, cmd)
    assert seen_goal


def test_reactive_setgoal_validates() -> None:
    """CTL-8: SETGOAL accepts a Pose or a sequence of Poses and rejects anything else with InvalidArgument."""
    c = ReactiveController()
    c.setgoal(Pose(1, 2))
    assert c.goals == (Pose(1, 2),)
    with pytest.raises(InvalidArgument):
        c.setgoal([Pose(1, 2), (3, 4)])  # type: ignore[list-item]
    with pytest.raises(InvalidArgument):
        c.setgoal(Pose(math.nan, 0))
    with pytest.raises(InvalidArgument):
        c.setpos((1, 2))  # type: ignore[arg-type]
    with pytest.raises(InvalidArgument):
        c.setgoal(7)  # type: ignore[arg-type]
    c.setgoal([])  # no goals: hold where the robot is
    assert c.goals == () and c.getstat() is Status.GOAL


def test_reactive_bad_percepts_are_rejected() -> None:
    """CTL-8: wrong range count, a non-finite value, foreign bearings or a stamp going back: InvalidArgument."""
    c = ReactiveController()
    with pytest.raises(InvalidArgument, match="ranges"):
        c.step(Percept((1.0,) * 3, (0.0,) * 3, Pose(0, 0)))
    with pytest.raises(InvalidArgument, match="non-finite"):
        c.step(percept(Pose(0, 0), math.inf))
    wrong = Percept(ranges_with(), tuple(b + 0.1 for b in PARAMS.sonar_bearings), Pose(0, 0))
    with pytest.raises(InvalidArgument, match="bearings"):
        c.step(wrong)
    c.step(percept(Pose(0, 0), 2.0))
    c.step(percept(Pose(0, 0), 2.0))  # an equal stamp is fine
    with pytest.raises(InvalidArgument, match="earlier"):
        c.step(percept(Pose(0, 0), 1.0))


def test_reactive_blocked_after_window_without_progress() -> None:
    """CTL-6, CTL-LIVE: a robot that does not move towards its goal is BLOCKED within blocked_window / dt + 1 cycles."""
    c = ReactiveController()
    c.setpos(Pose(0, 0))
    c.setgoal(Pose(3.0, 0.0))
    bound = math.ceil(PARAMS.blocked_window / DT) + 1
    cycles = 0
    while c.getstat() is not Status.BLOCKED:
        c.step(percept(Pose(0, 0), cycles * DT))  # wheels spin, the robot stays put
        cycles += 1
        assert cycles <= bound
    assert cycles >= bound - 1  # and not much earlier: no escapes, room everywhere


def test_reactive_blocked_after_repeated_escapes() -> None:
    """CTL-6: max_escapes escapes in one window without progress make the controller BLOCKED early."""
    c = ReactiveController()
    c.setpos(Pose(0, 0))
    c.setgoal(Pose(3.0, 0.0))
    wall = ranges_with(s0=PARAMS.escape_distance - 0.05, s6=0.16)  # something in front, no room behind
    t, escapes, previous = 0.0, 0, "none"
    while c.getstat() is not Status.BLOCKED and t < PARAMS.blocked_window:
        c.step(percept(Pose(0, 0), t, wall))
        assert c.last_decision is not None
        if c.last_decision.winner == "escape" and previous != "escape":
            escapes += 1
        previous = c.last_decision.winner
        t += DT
    assert c.getstat() is Status.BLOCKED and t < PARAMS.blocked_window
    assert escapes == PARAMS.max_escapes


def test_reactive_blocked_when_boxed_in_and_cleared_by_new_goal() -> None:
    """CTL-6: with every sonar below the escape distance BLOCKED fires at once; SETGOAL clears it."""
    c = ReactiveController()
    c.setgoal(Pose(3.0, 0.0))
    box = tuple([PARAMS.escape_distance - 0.01] * PARAMS.sonar_count)
    c.step(percept(Pose(0, 0), 0.0, box))
    assert c.getstat() is Status.BLOCKED
    c.setgoal(Pose(-3.0, 0.0))
    assert c.getstat() is Status.MOVING
    c.step(percept(Pose(0, 0), DT))
    assert c.getstat() is Status.MOVING


def test_reactive_progress_keeps_moving() -> None:
    """CTL-6: steady progress towards the goal never reports BLOCKED, however long the trip."""
    c = ReactiveController()
    c.setpos(Pose(0, 0))
    c.setgoal(Pose(100.0, 0.0))
    pose, t = Pose(0.0, 0.0), 0.0
    for _ in range(int(3 * PARAMS.blocked_window / DT)):
        pose, t = _drive(c, pose, t, c.step(percept(pose, t)))
        assert c.getstat() is Status.MOVING


def test_reactive_decision_provenance_and_clamp() -> None:
    """ARB-1, SAFE-1: the decision names the winner and says when the governor clamped the proposal."""
    c = ReactiveController()
    c.setpos(Pose(0, 0))
    c.setgoal(Pose(5.0, 0.0))
    c.step(percept(Pose(0, 0), 0.0))
    d = c.last_decision
    assert d is not None and d.winner == "move" and not d.clamped and d.command == d.proposed
    # an obstacle ahead, beyond the avoid disc but near enough that full speed would not stop in time
    c2 = ReactiveController(PARAMS.replace(max_speed=1.5, avoid_distance=0.32))
    c2.setpos(Pose(0, 0))
    c2.setgoal(Pose(5.0, 0.0))
    c2.step(percept(Pose(0, 0), 0.0, ranges_with(s0=0.5)))
    d = c2.last_decision
    assert d is not None and d.winner == "move" and d.clamped
    assert d.proposed is not None and d.command.v < d.proposed.v


def test_reactive_deterministic() -> None:
    """CTL-7: the same percepts and messages give bit-identical commands (time enters only as stamps)."""
    def run() -> list[Command]:
        c = ReactiveController()
        c.setpos(Pose(0, 0))
        c.setgoal([Pose(1.0, 1.0), Pose(2.0, -1.0)])
        pose, t, out = Pose(0.0, 0.0), 0.0, []
        for k in range(300):
            ranges = ranges_with(s1=0.4) if 100 <= k < 120 else ranges_with()
            cmd = c.step(percept(pose, t, ranges))
            out.append(cmd)
            pose, t = _drive(c, pose, t, cmd)
        return out

    assert run() == run()


def _hold_still(state: object, inputs: object, d: object, ops: object) -> tuple[object, Proposal[float, bool]]:
    return state, Proposal(True, 0.0, 0.25)


def test_reactive_user_behaviour_between_avoid_and_move() -> None:
    """ARB-4: priorities come from a list; a fourth behaviour inserted after avoid outranks move only."""
    door = Behaviour("door_transit", lambda d, ops: None, _hold_still)  # type: ignore[arg-type]
    order = with_behaviour(DEFAULT_BEHAVIOURS, door, after="avoid")
    assert [b.name for b in order] == ["escape", "avoid", "door_transit", "move"]
    c = ReactiveController(behaviours=order)
    c.setgoal(Pose(5.0, 0.0))
    c.step(percept(Pose(0, 0), 0.0))
    assert c.last_decision is not None and c.last_decision.winner == "door_transit"
    c.step(percept(Pose(0, 0), DT, ranges_with(s0=0.2)))
    assert c.last_decision is not None and c.last_decision.winner == "escape"
    with pytest.raises(InvalidArgument, match="'door_transit' is already in the priority list"):
        with_behaviour(order, door, after="avoid")
    with pytest.raises(InvalidArgument, match="no behaviour named 'dance' in the priority list"):
        with_behaviour(DEFAULT_BEHAVIOURS, door, after="dance")
    with pytest.raises(InvalidArgument):
        ReactiveController(behaviours=())


def _count(state: int, inputs: object, d: object, ops: object) -> tuple[int, Proposal[float, bool]]:
    return state + 1, Proposal(False, 0.0, 0.0)


def test_reactive_cycle_steps_every_behaviour_once() -> None:
    """CTL-1: each percept is one cycle that steps every behaviour once, in priority order, within tau."""
    counters = tuple(Behaviour(f"count{i}", lambda d, ops: 0, _count) for i in range(3))  # type: ignore[arg-type]
    c = ReactiveController(behaviours=(*counters, *DEFAULT_BEHAVIOURS))
    for k in range(5):
        c.step(percept(Pose(0, 0), k * DT))
    assert c.state.behaviour_states[:3] == (5, 5, 5)
    assert PARAMS.sensing_age + PARAMS.control_period + PARAMS.actuation_delay <= PARAMS.reaction_latency + 1e-12


def test_reactive_robot_at_goal_stays_still() -> None:
    """CTL-10: resting at its held goal with a wall 0.5 m ahead (inside avoid's threshold, outside escape's), the
    controller commands a stop for seconds on end and stays at GOAL; something inside the escape distance still
    makes escape act; a new goal makes it move again."""
    ctl = ReactiveController(PARAMS)
    pose = Pose(1.0, 2.0, 0.0)
    ctl.setpos(pose)
    wall = ranges_with(s0=0.5, s1=0.53, s11=0.53)
    dt = PARAMS.control_period
    for i in range(150):
        assert ctl.step(percept(pose, i * dt, wall)) == Command(0.0, 0.0)
        assert ctl.getstat() is Status.GOAL
        assert ctl.last_decision is not None and ctl.last_decision.winner == "none"
    ctl.step(percept(pose, 150 * dt, ranges_with(s0=0.2)))
    assert ctl.last_decision is not None and ctl.last_decision.winner == "escape"
    fresh = ReactiveController(PARAMS)
    fresh.setpos(pose)
    fresh.setgoal([Pose(1.0, 4.0, 0.0)])
    assert fresh.step(percept(pose, 0.0, wall)) != Command(0.0, 0.0)  # with a goal the reflexes act again
    assert fresh.getstat() is Status.MOVING
