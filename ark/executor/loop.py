"""The reactive loop: the same code over any :class:`~ark.robot.Robot`, simulated or real.

Each cycle reads the sonar ring and odometry into a percept, asks the controller for a command, sends it,
and lets one control period pass (``robot.wait``). The loop is also a
:class:`~ark.executor.interface.ReactiveLink`: its four messages go to the controller, ``now()`` is the
robot's clock and ``wait(seconds)`` runs cycles, so the supervisor drives it in process exactly as it drives
a remote server.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from typing import Protocol

from ark.errors import InvalidArgument
from ark.executor import monitor as monitor_mod
from ark.params import RobotParams
from ark.robot import Robot, read_percept
from ark.types import STOP, Command, Decision, Percept, Pose, Status
from ark.verify import gate

__all__ = ["Controller", "CycleObserver", "ReactiveLoop"]


class Controller(Protocol):
    """What the loop needs of a reactive controller (``ark.arbiter.controller.ReactiveController`` fits)."""

    def step(self, percept: Percept) -> Command:
        """One control cycle: percept in, command out."""
        ...

    def setpos(self, pose: Pose) -> None:
        """SETPOS."""
        ...

    def getpos(self) -> Pose:
        """GETPOS."""
        ...

    def setgoal(self, goals: Sequence[Pose]) -> None:
        """SETGOAL."""
        ...

    def getstat(self) -> Status:
        """GETSTAT."""
        ...


CycleObserver = Callable[[Percept, Command, "Decision | None"], None]
"""Called after every cycle with the percept, the command sent and the controller's decision (if it has one)."""


class ReactiveLoop:
    """Run ``controller`` over ``robot`` every ``params.control_period`` seconds of robot time.

    The parameters pass the proof gate first (:func:`ark.verify.gate.require`: refused with
    :class:`~ark.verify.gate.UnprovedParams` unless ``unproved``; ``proof`` says which). Every cycle the
    assumption monitor (:mod:`ark.executor.monitor`) judges the measurements; violations are kept in
    ``violations``, and the first stops the robot from then on (observers see the winner ``monitor:<kind>``).
    """

    def __init__(self, robot: Robot, controller: Controller, params: RobotParams, *, unproved: bool = False) -> None:
        self.proof = gate.require(params, unproved=unproved)
        self.robot = robot
        self.controller = controller
        self.period = params.control_period
        self.cycles = 0
        self.observers: list[CycleObserver] = []
        self.violations: list[monitor_mod.Violation] = []
        self._monitor = monitor_mod.config_for(params)
        self._watch = monitor_mod.initial()
        self.last_percept: Percept | None = None
        self._now = robot.read_odometry().stamp

    def cycle(self) -> Command:
        """One control cycle; returns the command sent."""
        percept = read_percept(self.robot)
        self.last_percept = percept
        command = self.controller.step(percept)
        decision: Decision | None = getattr(self.controller, "last_decision", None)
        self._watch, found = monitor_mod.step(self._watch, percept, self._now, command, self._monitor)
        self.violations += found
        if self._watch.tripped is not None:  # the model no longer describes this robot: stop
            decision = Decision(STOP, f"monitor:{self._watch.tripped.kind}", False, command)
            command = STOP
            self._watch = dataclasses.replace(self._watch, command=STOP)  # what the plant is judged against
        self.robot.send(command)
        for observer in self.observers:
            observer(percept, command, decision)
        self.robot.wait(self.period)
        self.cycles += 1
        self._now = self.robot.read_odometry().stamp
        return command

    def run_for(self, seconds: float) -> None:
        """Run cycles for ``seconds`` of robot time (rounded up to whole periods)."""
        if not math.isfinite(seconds) or seconds < 0:
            raise InvalidArgument(f"cannot run for {seconds!r} seconds")
        for _ in range(math.ceil(seconds / self.period - 1e-9)):
            self.cycle()

    def halt(self) -> None:
        """Stop the robot (the controller's state is kept)."""
        self.robot.send(STOP)
        self.robot.stop()

    # ReactiveLink: the supervisor drives the loop through these.
    def setpos(self, pose: Pose) -> None:
        """SETPOS, to the controller."""
        self.controller.setpos(pose)

    def getpos(self) -> Pose:
        """GETPOS, from the controller."""
        return self.controller.getpos()

    def setgoal(self, goals: Sequence[Pose]) -> None:
        """SETGOAL, to the controller."""
        self.controller.setgoal(tuple(goals))

    def getstat(self) -> Status:
        """GETSTAT, from the controller."""
        return self.controller.getstat()

    def now(self) -> float:
        """The robot's clock: the stamp of the latest odometry reading."""
        return self._now

    def sonar(self) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
        """The last cycle's sonar ranges and bearings (``None`` before the first cycle): the supervisor's evidence."""
        p = self.last_percept
        return None if p is None else (tuple(p.ranges), tuple(p.bearings))

    def wait(self, seconds: float) -> None:
        """Let ``seconds`` of robot time pass by running the loop."""
        self.run_for(seconds)
