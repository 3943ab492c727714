"""The reactive layer over the simulator, assembled once for ``ark run``, ``ark serve`` and the demo.

A :class:`SimSession` holds the pymunk world of a :class:`~ark.world.model.World` plus a scenario's extras
(unmodelled obstacles, people, door schedules), the simulated robot (a :class:`~ark.robot.Robot`),
the reactive controller with door transit slotted between avoid and move, and the reactive loop that runs
it. It records the true path and the sonar hits that made avoid or escape act, for pictures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ark.arbiter.controller import ReactiveController
from ark.doors.controller import controller_for
from ark.executor.loop import Controller, ReactiveLoop
from ark.params import RobotParams
from ark.sim.robot import SimRobot
from ark.sim.scenario import Scenario
from ark.sim.world import SimWorld
from ark.types import Command, Decision, Percept, Pose
from ark.world.endpoints import check_endpoints
from ark.world.model import World

__all__ = ["SimSession", "controller_for"]  # controller_for: re-exported from ark.doors.controller


@dataclass
class SimSession:
    """The simulated robot, its controller and the loop (see the module docstring)."""

    world: World
    scenario: Scenario
    params: RobotParams
    sim: SimWorld
    robot: SimRobot
    controller: ReactiveController | Controller
    loop: ReactiveLoop
    path: list[tuple[float, float, float]] = field(default_factory=list)  # (t, x, y) true positions
    avoid_hits: list[tuple[float, float]] = field(default_factory=list)
    escape_hits: list[tuple[float, float]] = field(default_factory=list)
    winners: dict[str, int] = field(default_factory=dict)

    @classmethod
    def create(cls, world: World, params: RobotParams, start: Pose, scenario: Scenario | None = None, *,
               unproved: bool = False, controller: Controller | None = None) -> SimSession:
        """A session with the robot at ``start``; the controller is told ``start`` with SETPOS.

        With people or scheduled doors in the scenario the governor allows for them (passive safety), as the
        simulator does.
        The parameters pass the proof gate (``unproved``: see :class:`~ark.executor.loop.ReactiveLoop`).
        ``controller`` replaces the shipped one (a user's controller, guarded or not: ``ark.guard``).
        A start outside the map or in collision raises ``InvalidArgument`` (``check_endpoints``).
        """
        check_endpoints(world, params.radius, start=(start.x, start.y))
        scen = scenario if scenario is not None else Scenario(start=(start.x, start.y, math.degrees(start.theta)))
        sim = SimWorld(world, scen)
        robot = SimRobot(sim, params, start, seed=scen.seed, noise=scen.noise, specular_deg=scen.specular_deg,
                         odometry_drift=scen.odometry_drift, substeps=scen.substeps)
        moving = bool(scen.people or scen.doors)  # people, and doors that move on a schedule
        ctl = controller if controller is not None else controller_for(world, params, passive=moving)
        ctl.setpos(start)
        loop = ReactiveLoop(robot, ctl, params, unproved=unproved)
        session = cls(world, scen, params, sim, robot, ctl, loop)
        loop.observers.append(session._record)
        return session

    def _record(self, percept: Percept, command: Command, decision: Decision | None) -> None:
        pose = self.robot.pose
        if not self.path or self.sim.time - self.path[-1][0] >= 0.2:
            self.path.append((self.sim.time, pose.x, pose.y))
        if decision is None:
            return
        self.winners[decision.winner] = self.winners.get(decision.winner, 0) + 1
        p = self.params
        hits = {"avoid": (self.avoid_hits, p.avoid_distance), "escape": (self.escape_hits, p.escape_distance)}
        if decision.winner in hits:
            target, threshold = hits[decision.winner]
            for r, b in zip(percept.ranges, percept.bearings, strict=True):
                if r < threshold:
                    a = pose.theta + b
                    target.append((pose.x + (p.radius + r) * math.cos(a), pose.y + (p.radius + r) * math.sin(a)))

    @property
    def contacts(self) -> int:
        """How many contacts with obstacles began so far."""
        return len(self.robot.contact_log)
