"""A naive controller: turn towards the current goal and drive straight at it, ignoring the sonars.

It stands for any untrusted controller (a learned policy, say). Unguarded it drives into whatever lies
on the straight line; ``ark fuzz --controller examples.straight_line:factory --guard`` runs it with the
proved governor applied to each command (``ark.guard``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from ark.params import RobotParams
from ark.types import Command, Percept, Pose, Status


class StraightLine:
    """Heads for ``goals[0]`` at top speed, turning proportionally to the bearing error; no obstacle sense."""

    def __init__(self, params: RobotParams) -> None:
        self.p = params
        self.pose = Pose(0.0, 0.0, 0.0)
        self.goals: list[Pose] = []
        self.status = Status.GOAL

    def step(self, percept: Percept) -> Command:
        """Drive at the goal."""
        self.pose = percept.pose
        while self.goals and math.hypot(self.goals[0].x - self.pose.x, self.goals[0].y - self.pose.y) \
                < self.p.goal_tolerance:
            self.goals.pop(0)
        if not self.goals:
            self.status = Status.GOAL
            return Command(0.0, 0.0)
        g = self.goals[0]
        error = math.remainder(math.atan2(g.y - self.pose.y, g.x - self.pose.x) - self.pose.theta, 2.0 * math.pi)
        omega = max(-self.p.max_turn_rate, min(self.p.max_turn_rate, 2.0 * error))
        v = self.p.max_speed if abs(error) < 0.5 else 0.0
        return Command(v, omega)

    def setpos(self, pose: Pose) -> None:
        """SETPOS."""
        self.pose = pose

    def getpos(self) -> Pose:
        """GETPOS."""
        return self.pose

    def setgoal(self, goals: Sequence[Pose]) -> None:
        """SETGOAL."""
        self.goals = list(goals)
        self.status = Status.MOVING if self.goals else Status.GOAL

    def getstat(self) -> Status:
        """GETSTAT."""
        return self.status


def factory(params: RobotParams) -> StraightLine:
    """``ark fuzz --controller examples.straight_line:factory``."""
    return StraightLine(params)
