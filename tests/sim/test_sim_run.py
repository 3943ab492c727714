"""Whole simulated runs: the drive model, determinism, contacts and their classes, and properties that can fail."""

from __future__ import annotations

import math
from collections.abc import Sequence

import pytest
from sim_testkit import CHARGE, blind

import ark.params
from ark.arbiter.controller import ReactiveController
from ark.params import RobotParams
from ark.robot import Robot
from ark.sim.properties import check, time_bound
from ark.sim.robot import SimRobot
from ark.sim.runner import simulate
from ark.sim.scenario import Box, DoorSchedule, Person, Scenario
from ark.sim.world import SimWorld
from ark.types import Command, Percept, Pose, Status
from ark.world.model import Door, Wall, World

P = ark.params.load()
ROOM = World("room", (0.0, 8.0), (0.0, 6.0), obstacles=(
    Wall("s", (0.0, 0.0), (8.0, 0.0)), Wall("e", (8.0, 0.0), (8.0, 6.0)),
    Wall("n", (8.0, 6.0), (0.0, 6.0)), Wall("w", (0.0, 6.0), (0.0, 0.0))))
CRATE = Box("crate", (4.0, 3.0), (0.6, 0.6), 45.0)  # met corner first: every face is oblique


def test_simulated_robot_implements_the_robot_seam() -> None:
    """SIM-6: SimRobot satisfies the executor's Robot protocol."""
    robot = SimRobot(SimWorld(ROOM, Scenario(start=(1.0, 1.0, 0.0), goals=((2.0, 2.0, None),), world=ROOM)), P,
                     Pose(1.0, 1.0, 0.0))
    assert isinstance(robot, Robot)


def test_drive_respects_speed_and_acceleration_limits() -> None:
    """SIM-5: the base accelerates at most at max_accel, never exceeds max_speed, and reverses slowly."""
    robot = SimRobot(SimWorld(ROOM, Scenario(start=(1.0, 3.0, 0.0), goals=((2.0, 2.0, None),), world=ROOM)), P,
                     Pose(1.0, 3.0, 0.0))
    robot.send(Command(10.0, 10.0))
    speeds = []
    for _ in range(60):
        robot.wait(P.control_period)
        speeds.append(robot.read_odometry().v)
    assert all(b - a <= P.max_accel * P.control_period + 1e-12 for a, b in zip([0.0, *speeds], speeds, strict=False))
    assert max(speeds) == pytest.approx(P.max_speed) and max(speeds) <= P.max_speed
    assert abs(robot.read_odometry().omega) <= P.max_turn_rate
    robot.send(Command(-10.0, 0.0))
    for _ in range(60):
        robot.wait(P.control_period)
    assert robot.read_odometry().v == pytest.approx(-P.max_reverse_speed)


def test_odometry_has_no_drift_by_default_and_drifts_when_asked() -> None:
    """SIM-5: without drift odometry tracks the true pose in free space; a drift makes them part."""
    def drive(drift: tuple[float, float]) -> tuple[Pose, Pose]:
        s = Scenario(start=(2.0, 3.0, 0.0), goals=((2.0, 2.0, None),), world=ROOM)
        robot = SimRobot(SimWorld(ROOM, s), P, Pose(2.0, 3.0, 0.0), odometry_drift=drift)
        robot.send(Command(0.3, 0.4))
        for _ in range(90):
            robot.wait(P.control_period)
        return robot.pose, robot.read_odometry().pose

    true, odo = drive((0.0, 0.0))
    assert math.dist((true.x, true.y), (odo.x, odo.y)) < 1e-9 and abs(true.theta - odo.theta) < 1e-9
    true, odo = drive((0.05, -0.05))
    assert math.dist((true.x, true.y), (odo.x, odo.y)) > 0.02


def test_same_scenario_and_seed_give_the_same_trace_bit_for_bit() -> None:
    """SIM-7: two runs of one scenario and seed hash alike; another seed changes the sonar noise."""
    s = Scenario(start=(1.0, 3.0, 0.0), goals=((5.0, 2.0, None),), world=ROOM, boxes=(CRATE,),
                 people=(Person("p", ((6.0, 1.0), (6.0, 5.0)), 0.5),), seed=7, duration=6.0)
    first, second = simulate(s), simulate(s)
    assert len(first.trace.rows) > 100
    assert first.trace.digest() == second.trace.digest()
    assert first.trace.to_csv() == second.trace.to_csv()
    assert simulate(s.with_(seed=8)).trace.digest() != first.trace.digest()


def test_shipped_controller_drives_round_a_box_without_sensed_contact() -> None:
    """SIM-9, SIM-10, SIM-12: the shipped controller passes a box with no sensed contact, within the governor's
    bound, and GETSTAT settles within the time bound."""
    s = Scenario(start=(1.0, 3.0, 0.0), goals=((6.5, 1.2, None),), world=ROOM,
                 boxes=(Box("box", (3.5, 3.0), (0.4, 0.6), 20.0),), duration=60.0)
    result = simulate(s)
    assert result.outcome in ("GOAL", "BLOCKED")
    assert result.distance > 1.0
    assert check(result) == []


def testblind_governor_hits_a_sensed_box_and_the_properties_say_so() -> None:
    """SIM-9, SIM-10: with the governor misled about braking, the robot hits a box it sensed all along: the
    sensed-contact and governor properties fail (they can fail)."""
    s = Scenario(start=(1.0, 3.0, 0.0), goals=((6.5, 3.0, None),), world=ROOM,
                 boxes=(Box("box", (3.0, 3.0), (0.4, 0.4)),), duration=8.0)
    result = simulate(s, controller=blind)
    assert [c.cls for c in result.contacts][:1] == ["sensed"]
    failed = {f.prop for f in check(result)}
    assert {"sensed-contact", "governor"} <= failed


def test_specular_loss_contacts_are_reported_unsensed_never_hidden() -> None:
    """SIM-4, SIM-8: with specular loss on, the robot hits a crate met corner first, and the contact is reported,
    as unsensed; without specular loss the same run has no contact."""
    base = Scenario(start=(1.5, 3.0, 0.0), goals=((6.5, 3.0, None),), world=ROOM, boxes=(CRATE,), duration=12.0)
    lossy = simulate(base.with_(specular_deg=30.0))
    assert lossy.contacts, "the contact must be recorded"
    assert {c.cls for c in lossy.contacts} == {"unsensed"}
    assert check(lossy, ("sensed-contact",)) == []
    assert simulate(base).contacts == []


def test_person_walking_into_a_stopped_robot_is_a_moving_contact_while_stopped() -> None:
    """SIM-8, SIM-11: a person walks into a robot holding its goal: a moving contact, the robot stopped."""
    s = Scenario(start=(4.0, 3.0, 0.0), goals=((4.0, 3.0, None),), world=ROOM,
                 people=(Person("walker", ((4.0, 5.5), (4.0, 0.5)), 0.5),), duration=8.0)
    result = simulate(s, stop_on_status=False)
    assert [(c.obstacle, c.cls, c.stopped) for c in result.contacts][:1] == [("walker", "moving", True)]
    assert check(result, ("moving-contact",)) == []


def test_robot_driving_into_a_person_fails_the_moving_contact_property() -> None:
    """SIM-11: a robot charging at a person (governor misled) touches them while moving: the property fails."""
    s = Scenario(start=(1.0, 3.0, 0.0), goals=((6.5, 3.0, None),), world=ROOM,
                 people=(Person("walker", ((3.0, 3.0), (3.0, 3.2)), 0.1),), duration=8.0)
    result = simulate(s, controller=blind)
    assert any(c.cls == "moving" and not c.stopped for c in result.contacts)
    assert "moving-contact" in {f.prop for f in check(result)}


class _NeverBlocked:
    """A controller wrapper whose GETSTAT always says MOVING: the liveness property must catch it."""

    def __init__(self, params: RobotParams) -> None:
        self.inner = ReactiveController(params)
        self.last_decision = None

    def step(self, percept: Percept) -> Command:
        command = self.inner.step(percept)
        self.last_decision = self.inner.last_decision  # type: ignore[assignment]
        return command

    def setpos(self, pose: Pose) -> None:
        self.inner.setpos(pose)

    def getpos(self) -> Pose:
        return self.inner.getpos()

    def setgoal(self, goals: Sequence[Pose]) -> None:
        self.inner.setgoal(goals)

    def getstat(self) -> Status:
        return Status.MOVING


def test_liveness_bound_holds_for_the_shipped_controller_and_fails_for_a_silent_one() -> None:
    """SIM-12: GETSTAT reaches GOAL or BLOCKED within the bound; a controller that never says so fails."""
    p = P.replace(blocked_window=1.0)  # a short window keeps the bound, and the test, short
    walled = World("walled", ROOM.x_range, ROOM.y_range,
                   obstacles=(*ROOM.obstacles, Wall("x", (3.0, 0.0), (3.0, 6.0))))
    s = Scenario(start=(2.0, 3.0, 0.0), goals=((4.0, 3.0, None),), world=walled)
    bound = time_bound(2.0, 1, p)
    s = s.with_(duration=bound + 1.0)
    fine = simulate(s, p)
    assert fine.outcome == "BLOCKED" and check(fine, ("liveness",)) == []
    silent = simulate(s, p, controller=_NeverBlocked)
    assert silent.outcome == "timeout"
    assert [f.prop for f in check(silent, ("liveness",))] == ["liveness"]


def test_a_scheduled_door_closes_and_the_sonar_sees_it() -> None:
    """SIM-1: a door of the map slides shut on its schedule; the sonar then reads it where it stands."""
    world = World("door", ROOM.x_range, ROOM.y_range, obstacles=ROOM.obstacles,
                  doors=(Door("d", (3.0, 2.0), (3.0, 4.0), "open"),))
    s = Scenario(start=(1.5, 3.0, 0.0), goals=((1.5, 3.0, None),), world=world,
                 doors=(DoorSchedule("d", ((1.0, "closed"),)),))
    sim = SimWorld(world, s)
    robot = SimRobot(sim, P, Pose(1.5, 3.0, 0.0), noise=0.0)
    assert robot.latest.true.ranges[0] > 6.0  # open: the far wall
    for _ in range(round(9.0 / P.control_period)):
        robot.wait(P.control_period)
    assert robot.latest.true.ranges[0] == pytest.approx(3.0 - 1.5 - P.radius - s.wall_thickness / 2, abs=1e-6)
    assert sim.obstacles[int(robot.latest.true.obstacle[0])].name == "d"


def test_governor_property_uses_the_passive_bound_when_people_are_about() -> None:
    """SIM-10: with people the shipped controller runs its governor passive, and the property checks that bound."""
    s = Scenario(start=(1.0, 3.0, 0.0), goals=((6.5, 3.0, None),), world=ROOM,
                 boxes=(Box("box", (3.5, 3.0), (0.4, 1.0)),), people=(Person("p", ((7.0, 1.0), (7.0, 5.0)), 0.5),),
                 duration=8.0)
    result = simulate(s)
    assert result.passive
    assert check(result, ("governor",)) == []
    static = simulate(s, controller=lambda p: ReactiveController(p, passive=False))
    assert not static.passive
    # the static governor lets the robot go faster than the passive bound allows: the property catches it
    static.passive = True
    assert [f.prop for f in check(static, ("governor",))] == ["governor"]


def test_governor_alone_stops_a_charging_robot_short_of_a_sensed_box() -> None:
    """SIM-9: under the honest governor, even a behaviour that always charges must not touch a box it senses."""
    s = Scenario(start=(1.0, 3.0, 0.0), goals=((6.5, 3.0, None),), world=ROOM,
                 boxes=(Box("box", (3.0, 3.0), (0.4, 0.4)),), duration=8.0)
    result = simulate(s, controller=lambda p: ReactiveController(p, behaviours=(CHARGE,)))
    assert check(result, ("sensed-contact", "governor")) == []
