"""A user's own controller: ark's reactive layer, but never faster than a walking pace near people.

This is what a user of ark writes: a factory ``make_controller(params)`` that builds the controller their
robot runs. ``test_my_robot.py`` beside it checks it in CI with ark's pytest plugin.
"""

from __future__ import annotations

from collections.abc import Sequence

from ark import Command, Percept, Pose, ReactiveController, RobotParams, Status


class GentleController:
    """ark's shipped controller (passive governor), with forward speed capped at ``cap`` m/s."""

    def __init__(self, params: RobotParams, cap: float = 0.3) -> None:
        self.inner = ReactiveController(params, passive=True)
        self.cap = cap

    def setpos(self, pose: Pose) -> None:
        self.inner.setpos(pose)

    def setgoal(self, goals: Pose | Sequence[Pose]) -> None:
        self.inner.setgoal(goals)

    def getstat(self) -> Status:
        return self.inner.getstat()

    def step(self, percept: Percept) -> Command:
        command = self.inner.step(percept)
        return Command(min(command.v, self.cap), command.omega)


def make_controller(params: RobotParams) -> GentleController:
    """The factory ark calls: one fresh controller per scenario."""
    return GentleController(params)
