"""Run a scenario: build the space and the robot, drive the reactive loop, record the trace and contacts.

Timing: the controller runs every ``params.control_period`` through :class:`ark.executor.loop.ReactiveLoop`
over a :class:`~ark.sim.robot.SimRobot`, and sees a sonar ring whose age is exactly one period (the worst
case), so an event is reacted to at most ``age + period = 2 * control_period <= reaction_latency`` later.

A contact at time ``t`` is *sensed* when the obstacle gave an echo (was the nearest echo of some beam,
within range) in every ring fired from ``t - tau - H`` to ``t - tau``, where ``tau`` is the reaction
latency and ``H = max_speed / max_brake + tau`` the longest time the robot needs to stop: the controller
had it in view for a whole stopping time, and the latency bound to react. Otherwise the contact is
*unsensed* (never seen, lost to specular reflection, or seen too late); contacts with people, with a
scheduled door that moved at some time from ``t - tau - H`` to ``t``, and any contact begun at base speed 0 while
a scheduled door moved in that time (the robot pressed, not driving), are *moving*.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ark.errors import ArkError, ScenarioError
from ark.executor.loop import Controller, ReactiveLoop
from ark.executor.monitor import Violation
from ark.params import RobotParams
from ark.params import load as load_params
from ark.sim.geometry import ObstacleInfo
from ark.sim.robot import SimRobot
from ark.sim.scenario import Scenario, Target
from ark.sim.trace import Row, Trace
from ark.sim.world import SimWorld, person_position
from ark.types import Command, Decision, Percept, Pose, Status
from ark.verify.gate import UNPROVED
from ark.world.endpoints import endpoint_problem
from ark.world.model import World

__all__ = ["Contact", "ControllerFactory", "SimResult", "classify_contacts", "default_controller", "resolve_goals",
           "simulate", "stopping_time"]

ControllerFactory = Callable[[RobotParams], Controller]


def stopping_time(p: RobotParams) -> float:
    """The longest time the robot needs to stop once it reacts: braking from top speed, plus the latency."""
    return p.max_speed / p.max_brake + p.reaction_latency


@dataclass(frozen=True, slots=True)
class Contact:
    """The robot started touching an obstacle.

    ``cls`` is ``"sensed"``, ``"unsensed"`` or ``"moving"`` (see the module docstring); ``first_sensed`` the
    time of the obstacle's first echo (None: never); ``v`` the base's forward speed and ``cmd_v`` the
    commanded one at the moment of contact.
    """

    time: float
    obstacle: str
    kind: str
    cls: str
    first_sensed: float | None
    v: float
    cmd_v: float
    pose: Pose
    closing: float = 0.0  # for people: the robot's speed towards them (negative: moving away)

    @property
    def stopped(self) -> bool:
        """Whether the robot was not translating when the contact began."""
        return self.v == 0.0


@dataclass
class SimResult:
    """The outcome of one run."""

    scenario: Scenario
    outcome: str  # "GOAL", "BLOCKED" or "timeout"
    time: float
    distance: float
    contacts: list[Contact]
    trace: Trace
    start: Pose
    goals: tuple[Pose, ...]
    planned: tuple[tuple[float, float], ...]
    obstacles: list[ObstacleInfo]
    world: World
    params: RobotParams
    passive: bool = False
    extra: dict[str, Any] = field(default_factory=dict)
    proof: str = "proved"  # the gate's label: "proved" or "UNPROVED: <the obligation that fails>"
    violations: tuple[Violation, ...] = ()  # what the assumption monitor saw (the first one stopped the robot)

    def counts(self) -> dict[str, int]:
        """Contacts by class."""
        out = {"sensed": 0, "unsensed": 0, "moving": 0}
        for c in self.contacts:
            out[c.cls] += 1
        return out


def default_controller(world: World, params: RobotParams, *, passive: bool = False) -> Controller:
    """The shipped reactive layer, as the executor runs it: escape > avoid > (door transit) > move, governed.

    Door transit joins when the world has a door the robot fits through; ``passive`` makes the governor
    allow for people (moving obstacles no faster than ``person_speed``).
    """
    from ark.executor.simsession import controller_for

    return controller_for(world, params, passive=passive)


def _pose(world: World, target: Target, field_name: str, source: str) -> Pose:
    if isinstance(target, str):
        try:
            place = world.place(target)
        except KeyError as exc:
            raise ScenarioError(str(exc.args[0]), path=source, field=field_name) from None
        return Pose(place.x, place.y, 0.0)
    x, y, theta = target
    return Pose(x, y, 0.0 if theta is None else math.radians(theta))


def resolve_goals(scenario: Scenario, world: World,
                  start: Pose) -> tuple[tuple[Pose, ...], tuple[tuple[float, float], ...]]:
    """The goal list and the planned path: the scenario's goals, or the planner's subgoals to its goal."""
    if scenario.goal is None:
        goals = tuple(_pose(world, g, f"goals[{i}]", scenario.source) for i, g in enumerate(scenario.goals))
        return goals, ((start.x, start.y), *((g.x, g.y) for g in goals))
    goal = _pose(world, scenario.goal, "goal", scenario.source)
    import ark

    try:
        result = ark.plan(world, start, goal, metric=scenario.metric)
    except ArkError as exc:
        raise ScenarioError(f"cannot plan: {exc}", path=scenario.source, field="goal") from None
    if not result.ok:
        raise ScenarioError("the planner finds no path from start to goal", path=scenario.source, field="goal")
    subgoals = tuple(result.subgoals())
    return subgoals, tuple((p.x, p.y) for p in result.poses)


def simulate(
    scenario: Scenario,
    params: RobotParams | None = None,
    *,
    controller: ControllerFactory | None = None,
    duration: float | None = None,
    observe: Callable[[SimRobot, Percept, Command, Decision | None], None] | None = None,
    stop_on_status: bool = True,
    unproved: bool = False,
) -> SimResult:
    """Run ``scenario`` until GETSTAT says GOAL or BLOCKED (``stop_on_status``), or its duration runs out.

    ``controller`` builds the controller from the parameters (default: the shipped one, passive when the
    scenario has people); ``observe`` is called after every cycle. Without ``stop_on_status`` the run
    lasts the whole duration and the outcome is the last status seen (a robot holding its goal, say).
    Parameters the proofs do not hold for raise :class:`~ark.verify.gate.UnprovedParams` unless
    ``unproved``; such a run's result, trace and plot say UNPROVED.
    """
    p = params if params is not None else load_params()
    world = scenario.resolve_world()
    start = _pose(world, scenario.start, "start", scenario.source)
    targets = [("goal", scenario.goal)] if scenario.goal is not None else [
        (f"goals[{i}]", g) for i, g in enumerate(scenario.goals)]
    for field_name, pose in [("start", start), *((f, _pose(world, t, f, scenario.source)) for f, t in targets)]:
        problem = endpoint_problem(world, pose.x, pose.y, p.radius, "start" if field_name == "start" else "goal")
        if problem is not None:
            raise ScenarioError(problem, path=scenario.source, field=field_name)
    goals, planned = resolve_goals(scenario, world, start)
    for person in scenario.people:
        if person.speed > p.person_speed:
            raise ScenarioError(f"person {person.name!r} walks at {person.speed:g} m/s, above safety.person_speed "
                                f"{p.person_speed:g}", path=scenario.source, field="people")
    sim = SimWorld(world, scenario)
    robot = SimRobot(sim, p, start, seed=scenario.seed, noise=scenario.noise, specular_deg=scenario.specular_deg,
                     odometry_drift=scenario.odometry_drift, substeps=scenario.substeps)
    # with people or moving doors about, the governor allows for them (passive safety); a custom factory decides
    moving = bool(scenario.people or scenario.doors)  # people, and doors that move on a schedule
    ctl = controller(p) if controller is not None else default_controller(world, p, passive=moving)
    ctl.setpos(start)
    ctl.setgoal(goals)
    loop = ReactiveLoop(robot, ctl, p, unproved=unproved)
    trace = Trace(mark="" if loop.proof.proved else f"{UNPROVED}: {loop.proof.reason}")

    def record(percept: Percept, command: Command, decision: Decision | None) -> None:
        pose = robot.pose
        trace.rows.append(Row(sim.time, pose.x, pose.y, pose.theta, robot.v, command.v, command.omega,
                              decision.winner if decision is not None else "", bool(decision and decision.clamped),
                              percept.stamp, percept.ranges))
        if observe is not None:
            observe(robot, percept, command, decision)

    loop.observers.append(record)
    limit = scenario.duration if duration is None else duration
    outcome = "timeout"
    while sim.time < limit - 1e-9:
        loop.cycle()
        status = ctl.getstat()
        if status in (Status.GOAL, Status.BLOCKED):
            outcome = status.value
            if stop_on_status:
                break
        else:
            outcome = "timeout"
    contacts = classify_contacts(sim, robot, p)
    # which governor bound the controller ran under (the shipped controller keeps it in its config)
    passive = getattr(getattr(ctl, "config", None), "passive", getattr(ctl, "passive", False))
    return SimResult(scenario, outcome, sim.time, robot.distance, contacts, trace, start, goals, planned,
                     sim.obstacles, world, p, passive=bool(passive),
                     proof=trace.mark or "proved", violations=tuple(loop.violations))


def classify_contacts(sim: SimWorld, robot: SimRobot, p: RobotParams) -> list[Contact]:
    """Every contact ``robot`` began in ``sim`` so far, classed (see the module docstring)."""
    return [_classify(sim, robot, p, *entry) for entry in robot.contact_log]


def _classify(sim: SimWorld, robot: SimRobot, p: RobotParams, t: float, ident: int, v: float, cmd_v: float,
              pose: Pose) -> Contact:
    info = sim.obstacles[ident]
    first = robot.first_sensed.get(ident)
    seen_until = t - p.reaction_latency
    closing = 0.0
    # a door in motion within the stopping time before the contact is a moving obstacle, like a person
    if info.moving or sim.door_moved(ident, seen_until - stopping_time(p), t):
        cls = "moving"
        for person, pid, _ in sim.people:
            if pid == ident:
                px, py = person_position(person, t)
                dist = math.hypot(px - pose.x, py - pose.y)
                if dist > 0:  # the robot's own speed towards the person (negative: backing away)
                    closing = v * ((px - pose.x) * math.cos(pose.theta) + (py - pose.y) * math.sin(pose.theta)) / dist
    elif v == 0.0 and any(d.moved_between(seen_until - stopping_time(p), t) for d in sim.doors):
        cls = "moving"  # not driving: a moving door pressed the robot into it, which no braking could prevent
    elif seen_until >= 0 and robot.sensed_throughout(ident, seen_until - stopping_time(p), seen_until):
        cls = "sensed"
    else:
        cls = "unsensed"
    return Contact(t, info.name, info.kind, cls, first, v, cmd_v, pose, closing)
