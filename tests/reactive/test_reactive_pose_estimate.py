"""The pose estimate (SETPOS anchor composed with odometry) at any angles, and SETPOS and percept checks in detail."""

from __future__ import annotations

import math
import random

import pytest
from reactive_support import PARAMS, percept

from ark import ReactiveController
from ark.arbiter.controller import estimate_pose
from ark.errors import InvalidArgument
from ark.types import Percept, Pose, Status

DT = PARAMS.control_period


def _compose(a: Pose, b: Pose) -> tuple[float, float, float]:
    """a (+) b by rotation matrices (the reference the closed form must match)."""
    c, s = math.cos(a.theta), math.sin(a.theta)
    return a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, a.theta + b.theta


def _inverse(a: Pose) -> Pose:
    c, s = math.cos(a.theta), math.sin(a.theta)
    return Pose(-(c * a.x + s * a.y), s * a.x - c * a.y, -a.theta)


def test_estimate_is_anchor_composed_with_relative_odometry_at_any_angles() -> None:
    """CTL-3: estimate = anchor (+) (anchor_odometry^-1 (+) odometry), theta wrapped into (-pi, pi]."""
    rng = random.Random(7)
    for _ in range(200):
        anchor, anchor_odo, odo = (Pose(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-3, 3)) for _ in range(3))
        rel = _compose(_inverse(anchor_odo), odo)
        x, y, th = _compose(anchor, Pose(*rel))
        est = estimate_pose(anchor, anchor_odo, odo)
        assert math.isclose(est.x, x, abs_tol=1e-9) and math.isclose(est.y, y, abs_tol=1e-9)
        assert -math.pi <= est.theta <= math.pi
        assert math.isclose(math.remainder(est.theta - th, 2 * math.pi), 0.0, abs_tol=1e-9)
    turned = estimate_pose(Pose(0, 0, 3.0), Pose(0, 0, 0.0), Pose(0, 0, 2.0))
    assert math.isclose(turned.theta, 5.0 - 2 * math.pi)


def test_without_an_anchor_or_its_odometry_the_estimate_is_the_odometry() -> None:
    """CTL-3: no anchor, or no anchor odometry yet: the odometry itself."""
    odo = Pose(1.0, 2.0, 0.5)
    assert estimate_pose(None, None, odo) is odo
    assert estimate_pose(None, Pose(3.0, 1.0, 1.0), odo) is odo
    assert estimate_pose(Pose(3.0, 1.0, 1.0), None, odo) is odo


def test_setpos_error_and_percept_errors_are_exact() -> None:
    """CTL-8: the messages name the fault."""
    c = ReactiveController()
    with pytest.raises(InvalidArgument, match=r"^setpos needs a Pose, got tuple$"):
        c.setpos((1, 2))  # type: ignore[arg-type]
    with pytest.raises(InvalidArgument, match=r"^percept has a non-finite range, pose, speed or stamp$"):
        c.step(percept(Pose(0, 0), math.nan))


def test_bearings_equal_to_within_1e_9_absolute_are_accepted() -> None:
    """CTL-8: a percept's bearings may differ from robot.toml's by rounding (absolute 1e-9, also at bearing 0)."""
    c = ReactiveController()
    near = tuple(b + 1e-12 for b in PARAMS.sonar_bearings)
    c.step(Percept(percept(Pose(0, 0), 0.0).ranges, near, Pose(0, 0)))
    far = tuple(b + 1e-6 for b in PARAMS.sonar_bearings)
    with pytest.raises(InvalidArgument, match=r"^percept bearings differ from the robot's sonar bearings \(spec/robot"):
        c.step(Percept(percept(Pose(0, 0), 1.0).ranges, far, Pose(0, 0), stamp=1.0))


def test_setpos_holds_the_given_pose() -> None:
    """CTL-2: after SETPOS(P) the robot holds P: odometry 0.5 m on puts it off its goal (MOVING)."""
    c = ReactiveController()
    c.step(percept(Pose(2.0, 0.0, 0.0), 0.0))
    c.setpos(Pose(0.0, 0.0, 0.0))
    c.step(percept(Pose(2.5, 0.0, 0.0), DT))
    assert c.getpos() == Pose(0.5, 0.0, 0.0) and c.getstat() is Status.MOVING


def test_setpos_opens_a_fresh_progress_window() -> None:
    """CTL-5: a robot 5 m from its SETPOS pose drives back steadily and is never BLOCKED, past blocked_window."""
    c = ReactiveController()
    c.step(percept(Pose(0.0, 0.0, 0.0), 0.0))
    for _ in range(3):
        c.step(percept(Pose(0.0, 0.0, 0.0), DT))
    c.setpos(Pose(0.0, 0.0, 0.0))  # anchored at the last odometry, the origin
    odo, stamp, seen_moving = Pose(5.0, 0.0, math.pi), DT, 0.0
    while stamp < PARAMS.blocked_window + 2.0:
        stamp += DT
        cmd = c.step(percept(odo, stamp, v=0.3))
        assert c.getstat() is not Status.BLOCKED, stamp
        if c.getstat() is Status.GOAL:
            break
        seen_moving = stamp
        odo = Pose(odo.x + cmd.v * math.cos(odo.theta) * DT, odo.y + cmd.v * math.sin(odo.theta) * DT,
                   odo.theta + cmd.omega * DT)
    assert seen_moving > PARAMS.blocked_window
