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
