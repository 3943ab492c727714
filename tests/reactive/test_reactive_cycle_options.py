"""The controller's options as the cycle applies them: aligning to the last goal's theta, the passive governor
on the interpreted path, and reaching goals with a behaviour list that has no move."""

from __future__ import annotations

import math

from reactive_support import PARAMS, percept, ranges_with

from ark import ReactiveController
from ark.arbiter import governor
from ark.behaviours.avoid import AVOID
from ark.behaviours.common import derive
from ark.behaviours.escape import ESCAPE
from ark.types import Pose, Status
from ark.verify.ops import FLOAT


def _at(c: ReactiveController, pose: Pose, goals: list[Pose]) -> float:
    """Anchor ``c`` at ``pose``, give it ``goals`` and run one cycle there; the command's turn rate."""
    c.setpos(pose)
    c.step(percept(pose, 0.0))
    c.setgoal(goals)
    return c.step(percept(pose, PARAMS.control_period)).omega


def test_align_theta_turns_to_the_last_goals_theta() -> None:
    """CTL-4: with align_theta, a robot on its only goal but 1 rad off its theta turns towards it (right here)."""
    here = Pose(1.0, 1.0, 2.0)
    c = ReactiveController(align_theta=True)
    omega = _at(c, here, [Pose(1.0, 1.0, 1.0)])
    assert omega < 0 and c.getstat() is Status.MOVING and len(c.goals) == 1


def test_without_align_theta_the_position_is_enough() -> None:
    """CTL-4: without align_theta the same robot has reached its goal."""
    c = ReactiveController(align_theta=False)
    _at(c, Pose(1.0, 1.0, 2.0), [Pose(1.0, 1.0, 1.0)])
    assert c.getstat() is Status.GOAL and c.goals == ()


def test_align_theta_applies_to_the_last_goal_only() -> None:
    """CTL-4: an intermediate goal is passed on position alone, even with align_theta."""
    c = ReactiveController(align_theta=True)
    _at(c, Pose(1.0, 1.0, 2.0), [Pose(1.0, 1.0, 1.0), Pose(4.0, 1.0, 0.0)])
    assert c.goals == (Pose(4.0, 1.0, 0.0),) and c.getstat() is Status.MOVING


def test_passive_interpreted_controller_uses_the_passive_governor() -> None:
    """CTL-1: passive=True on the interpreted path clamps like the passive governor (as the traced path does)."""
    ranges = ranges_with(s3=0.6)  # beside the corridor: move drives, the passive bound clamps
    want = governor.govern(PARAMS.max_speed, 0.0, ranges, derive(PARAMS, FLOAT), FLOAT, passive=True).v
    assert want < governor.govern(PARAMS.max_speed, 0.0, ranges, derive(PARAMS, FLOAT), FLOAT, passive=False).v
    for fast in (False, True):
        c = ReactiveController(passive=True, fast=fast)
        c.setpos(Pose(0.0, 0.0, 0.0))
        c.step(percept(Pose(0.0, 0.0, 0.0), 0.0, ranges))
        c.setgoal(Pose(3.0, 0.0))
        cmd = c.step(percept(Pose(0.0, 0.0, 0.0), 0.1, ranges))
        assert math.isclose(cmd.v, want, rel_tol=0, abs_tol=0) and cmd.v > 0


def test_without_move_goals_are_reached_by_position() -> None:
    """CTL-2: with no move behaviour, a far goal keeps the status MOVING and a goal underfoot is reached."""
    for fast in (False, True):
        c = ReactiveController(behaviours=(ESCAPE, AVOID), fast=fast)
        _at(c, Pose(0.0, 0.0, 0.0), [Pose(3.0, 0.0)])
        assert c.getstat() is Status.MOVING and c.goals == (Pose(3.0, 0.0),)
        c = ReactiveController(behaviours=(ESCAPE, AVOID), fast=fast)
        _at(c, Pose(0.0, 0.0, 0.0), [Pose(0.02, 0.0)])
        assert c.getstat() is Status.GOAL and c.goals == ()


def _drive_route(goals: list[Pose], start: Pose, seconds: float) -> list[Status]:
    """Ideal kinematics along a route in open space; the status of every cycle."""
    c = ReactiveController()
    c.setpos(start)
    c.step(percept(start, 0.0))
    c.setgoal(goals)
    pose, stamp, seen = start, 0.0, []
    dt = PARAMS.control_period
    while stamp < seconds and c.getstat() is not Status.GOAL:
        stamp += dt
        cmd = c.step(percept(pose, stamp, v=0.3))
        seen.append(c.getstat())
        pose = Pose(pose.x + cmd.v * math.cos(pose.theta) * dt, pose.y + cmd.v * math.sin(pose.theta) * dt,
                    pose.theta + cmd.omega * dt)
    return seen


def test_progress_to_the_next_goal_is_measured_from_its_distance() -> None:
    """CTL-5: after a goal is popped, the window for the next is its true distance: a robot driving steadily
    across the origin to it (x or y) is never BLOCKED."""
    for goals, start in (([Pose(-5.0, 0.0), Pose(5.0, 0.0)], Pose(-5.5, 0.0, 0.0)),
                         ([Pose(0.0, -5.0), Pose(0.0, 5.0)], Pose(0.0, -5.5, math.pi / 2))):
        seen = _drive_route(goals, start, PARAMS.blocked_window + 4.0)
        assert Status.BLOCKED not in seen and len(seen) * PARAMS.control_period > PARAMS.blocked_window


def test_boxed_in_on_an_intermediate_goal_is_blocked_at_once() -> None:
    """CTL-5: goals remain after the one just reached, so no room all round is BLOCKED in that very cycle."""
    boxed = tuple([PARAMS.escape_distance / 2] * PARAMS.sonar_count)
    c = ReactiveController()
    c.setpos(Pose(0.0, 0.0, 0.0))
    c.step(percept(Pose(0.0, 0.0, 0.0), 0.0))
    c.setgoal([Pose(0.0, 0.0), Pose(3.0, 0.0)])
    c.step(percept(Pose(0.0, 0.0, 0.0), PARAMS.control_period, boxed))
    assert c.goals == (Pose(3.0, 0.0),) and c.getstat() is Status.BLOCKED


def test_decisions_record_the_proposal_when_clamped_and_the_stop_at_rest() -> None:
    """CTL-1: a clamped decision keeps the arbitrated proposal; at rest the stop is recorded as nobody's, not
    clamped, with the command it replaced."""
    from ark.types import Command, Decision
    c = ReactiveController(passive=True)
    c.setpos(Pose(0.0, 0.0, 0.0))
    near = ranges_with(s1=0.3)  # beside the corridor: move drives, the passive bound clamps it
    c.step(percept(Pose(0.0, 0.0, 0.0), 0.0, near))
    c.setgoal(Pose(3.0, 0.6))  # a little to the left: move drives and steers
    cmd = c.step(percept(Pose(0.0, 0.0, 0.0), 0.1, near))
    d = c.last_decision
    assert d is not None and d.clamped and d.winner == "move" and d.command == cmd
    assert d.proposed is not None and d.proposed.v > cmd.v > 0 and d.proposed.omega == cmd.omega > 0
    rest = ReactiveController()
    rest.setpos(Pose(0.0, 0.0, 0.0))
    wall = ranges_with(s0=PARAMS.avoid_distance / 2)  # avoid would turn away from it
    assert rest.step(percept(Pose(0.0, 0.0, 0.0), 0.0, wall)) == Command(0.0, 0.0)
    turned = rest.last_decision
    assert turned is not None and turned.command == Command(0.0, 0.0) and turned.proposed is not None
    assert turned == Decision(Command(0.0, 0.0), "none", False, turned.proposed) and turned.proposed.omega != 0.0


def test_fast_and_interpreted_agree_at_speed_near_obstacles() -> None:
    """CTL-1: the traced path takes the base's speed as an input like the interpreted one: where the governor's
    braking clause (a speed the bound no longer allows) changes the command, both give the same decision."""
    import random

    from ark.behaviours.move import MOVE
    rng = random.Random(4)
    d = derive(PARAMS, FLOAT)
    pair = tuple(ReactiveController(behaviours=(MOVE,), passive=True, fast=fast) for fast in (True, False))
    assert pair[0].config.fast is not None and pair[1].config.fast is None
    braking, stamp = 0, 0.0
    for _ in range(120):
        ranges = ranges_with(s0=rng.uniform(0.35, 0.5))
        v = rng.uniform(0.15, 0.35)
        for c in pair:
            c.setpos(Pose(0.0, 0.0, 0.0))
            c.step(percept(Pose(0.0, 0.0, 0.0), stamp, ranges, v=v))
            c.setgoal(Pose(3.0, 0.0))
            c.step(percept(Pose(0.0, 0.0, 0.0), stamp + 0.1, ranges, v=v))
        stamp += 0.2
        assert pair[0].last_decision == pair[1].last_decision
        with_speed = governor.govern(PARAMS.max_speed, 0.0, ranges, d, FLOAT, passive=True, speed=v).v
        braking += with_speed != governor.govern(PARAMS.max_speed, 0.0, ranges, d, FLOAT, passive=True).v
    assert braking > 20


def test_defaults_are_position_only_and_static_and_bad_lists_are_refused() -> None:
    """CTL-4: by default the controller neither aligns to theta nor allows for moving obstacles; an empty or
    ambiguous behaviour list is refused, saying why."""
    import pytest

    from ark.errors import InvalidArgument
    c = ReactiveController()
    _at(c, Pose(1.0, 1.0, 2.0), [Pose(1.0, 1.0, 1.0)])
    assert c.getstat() is Status.GOAL
    d = derive(PARAMS, FLOAT)
    near = ranges_with(s1=0.3)
    static = governor.govern(PARAMS.max_speed, 0.0, near, d, FLOAT).v
    assert static > governor.govern(PARAMS.max_speed, 0.0, near, d, FLOAT, passive=True).v
    c = ReactiveController()
    c.setpos(Pose(0.0, 0.0, 0.0))
    c.step(percept(Pose(0.0, 0.0, 0.0), 0.0, near))
    c.setgoal(Pose(3.0, 0.0))
    assert c.step(percept(Pose(0.0, 0.0, 0.0), 0.1, near)).v == static
    with pytest.raises(InvalidArgument, match=r"^a controller needs at least one behaviour$"):
        ReactiveController(behaviours=())
    with pytest.raises(InvalidArgument, match=r"^behaviour names must be unique, got \['avoid', 'avoid'\]$"):
        ReactiveController(behaviours=(AVOID, AVOID))
