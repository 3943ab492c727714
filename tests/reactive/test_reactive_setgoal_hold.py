"""SETGOAL in detail: the exact errors, the pose an empty goal list holds, and the fresh progress window."""

from __future__ import annotations

import math

import pytest
from reactive_support import PARAMS, percept

from ark import ReactiveController
from ark.errors import InvalidArgument
from ark.types import Command, Pose, Status
from ark.verify.ops import FLOAT

DT = PARAMS.control_period


def test_setgoal_errors_name_what_was_given() -> None:
    """CTL-8: the error says what SETGOAL needs and the type it got."""
    c = ReactiveController()
    with pytest.raises(InvalidArgument, match=r"^setgoal needs a Pose or a sequence of Poses, got int$"):
        c.setgoal(7)  # type: ignore[arg-type]
    with pytest.raises(InvalidArgument, match=r"^setgoal needs Poses, got tuple$"):
        c.setgoal([Pose(1, 2), (3, 4)])  # type: ignore[list-item]
    with pytest.raises(InvalidArgument, match=r"^pose components must be finite numbers, got Pose\(x=nan, y=0"):
        c.setgoal(Pose(math.nan, 0))


def _moved_then_emptied() -> ReactiveController:
    """A controller anchored at the origin, given a far goal, seen 1 m along, then given no goals."""
    c = ReactiveController()
    c.setpos(Pose(0.0, 0.0, 0.0))
    c.step(percept(Pose(0.0, 0.0, 0.0), 0.0))
    c.setgoal(Pose(5.0, 0.0))
    c.step(percept(Pose(1.0, 0.0, 0.0), DT))
    assert c.getstat() is Status.MOVING and c.getpos() == Pose(1.0, 0.0, 0.0)
    c.setgoal([])
    return c


def test_empty_goal_list_holds_the_pose_at_setgoal() -> None:
    """CTL-2: SETGOAL([]) holds the pose estimate of that moment: there it is at GOAL and still ..."""
    c = _moved_then_emptied()
    c.step(percept(Pose(1.0, 0.0, 0.0), 2 * DT))
    assert c.getstat() is Status.GOAL and c.last_decision is not None
    assert c.last_decision.command == Command(0.0, 0.0)


def test_empty_goal_list_does_not_follow_the_robot() -> None:
    """... and pushed 0.5 m on, the robot is no longer at its hold pose (the pose at SETGOAL, not the latest)."""
    c = _moved_then_emptied()
    c.step(percept(Pose(1.5, 0.0, 0.0), 2 * DT))
    assert c.getstat() is Status.MOVING


def test_new_goals_open_a_fresh_progress_window() -> None:
    """CTL-5: after a while at rest, a new goal's progress is measured from the distance at SETGOAL: a robot
    driving steadily towards it is never BLOCKED, even well past blocked_window."""
    c = ReactiveController()
    c.setpos(Pose(0.0, 0.0, 0.0))
    stamp = 0.0
    for _ in range(5):
        c.step(percept(Pose(0.0, 0.0, 0.0), stamp))
        stamp += DT
    assert c.getstat() is Status.GOAL
    c.setgoal(Pose(40.0, 0.0))
    pose = Pose(0.0, 0.0, 0.0)
    while stamp < PARAMS.blocked_window + 3.0:
        cmd = c.step(percept(pose, stamp, v=0.3))
        assert c.getstat() is Status.MOVING, stamp
        pose = Pose(pose.x + cmd.v * math.cos(pose.theta) * DT, pose.y + cmd.v * math.sin(pose.theta) * DT,
                    pose.theta + cmd.omega * DT)
        stamp += DT
    assert pose.x > 2.0


def test_a_new_controller_has_no_goals_is_at_goal_and_inits_with_the_derived_constants() -> None:
    """CTL-2: before any message: no goals, GETSTAT GOAL; every behaviour's init is given the derived
    constants of the controller's parameters."""
    from ark.arbiter.arbiter import DEFAULT_BEHAVIOURS
    from ark.behaviours.common import Behaviour, derive, idle_proposal
    seen: list[object] = []

    def init(d: object, ops: object) -> tuple[float]:
        seen.append(d)
        return (0.0,)

    probe = Behaviour("probe", init, lambda state, inputs, d, ops: (state, idle_proposal(ops)))
    c = ReactiveController(behaviours=(*DEFAULT_BEHAVIOURS, probe))
    assert c.goals == () and c.getstat() is Status.GOAL and c.last_decision is None
    assert seen and all(d == derive(PARAMS, FLOAT) for d in seen)
