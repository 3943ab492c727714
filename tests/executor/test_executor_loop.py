"""The robot seam and the reactive loop: the same loop over any Robot; the event log."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ark.errors import InvalidArgument
from ark.executor.events import EventLog, read_events
from ark.executor.interface import ReactiveLink
from ark.executor.loop import ReactiveLoop
from ark.executor.simsession import SimSession
from ark.params import RobotParams
from ark.robot import Odometry, Robot, SonarReading, read_percept
from ark.types import STOP, Command, Percept, Pose, Status
from ark.world.model import World


class ScriptedRobot:
    """A user's driver in miniature: a base that records what it is told and reports canned readings."""

    def __init__(self, params: RobotParams) -> None:
        self.params = params
        self.clock = 10.0
        self.calls: list[str] = []
        self.sent: list[Command] = []

    def read_sonar(self) -> SonarReading:
        self.calls.append("sonar")
        return SonarReading((2.0,) * self.params.sonar_count, self.params.sonar_bearings, self.clock - 0.01)

    def read_odometry(self) -> Odometry:
        self.calls.append("odometry")
        return Odometry(Pose(1.0, 2.0, 0.0), 0.1, 0.0, self.clock)

    def send(self, command: Command) -> None:
        self.calls.append("send")
        self.sent.append(command)

    def stop(self) -> None:
        self.calls.append("stop")

    def wait(self, seconds: float) -> None:
        self.calls.append("wait")
        self.clock += seconds


class EchoController:
    """A controller that drives at the speed it is told by the percept's range, recording percepts."""

    def __init__(self) -> None:
        self.percepts: list[Percept] = []
        self.goals: tuple[Pose, ...] = ()

    def step(self, percept: Percept) -> Command:
        self.percepts.append(percept)
        return Command(percept.ranges[0] / 10, 0.0)

    def setpos(self, pose: Pose) -> None:
        self.goals = (pose,)

    def getpos(self) -> Pose:
        return Pose(0.0, 0.0, 0.0)

    def setgoal(self, goals: tuple[Pose, ...]) -> None:
        self.goals = goals

    def getstat(self) -> Status:
        return Status.MOVING


def test_robot_protocol_is_what_the_simulator_implements(world: World, params: RobotParams) -> None:
    """EXEC-13: the simulated robot and a user's driver both satisfy the Robot protocol."""
    session = SimSession.create(world, params, Pose(1.5, 1.5, 0.0))
    assert isinstance(session.robot, Robot)
    assert isinstance(ScriptedRobot(params), Robot)
    assert isinstance(session.loop, ReactiveLink)


def test_percept_takes_the_sonar_stamp(params: RobotParams) -> None:
    """EXEC-13: a percept joins the ring and odometry; its stamp is the (older) sonar stamp."""
    robot = ScriptedRobot(params)
    percept = read_percept(robot)
    assert percept.stamp == pytest.approx(9.99)
    assert percept.pose == Pose(1.0, 2.0, 0.0) and percept.v == 0.1
    assert percept.bearings == params.sonar_bearings


def test_cycle_order_and_timing(params: RobotParams) -> None:
    """EXEC-14: each cycle reads, decides, sends, then lets one control period pass; run_for rounds up."""
    robot = ScriptedRobot(params)
    controller = EchoController()
    loop = ReactiveLoop(robot, controller, params)
    robot.calls.clear()
    loop.cycle()
    assert robot.calls == ["sonar", "odometry", "send", "wait", "odometry"]
    assert robot.sent == [Command(0.2, 0.0)]
    loop.run_for(2.5 * params.control_period)
    assert loop.cycles == 4
    assert loop.now() == pytest.approx(10.0 + 4 * params.control_period)
    loop.wait(0.0)
    assert loop.cycles == 4
    with pytest.raises(InvalidArgument):
        loop.run_for(-1.0)
    loop.halt()
    assert robot.sent[-1] == STOP and robot.calls[-1] == "stop"


def test_loop_passes_messages_and_notifies_observers(params: RobotParams) -> None:
    """EXEC-14: the loop's messages reach the controller, and observers see every cycle."""
    robot = ScriptedRobot(params)
    controller = EchoController()
    loop = ReactiveLoop(robot, controller, params)
    seen: list[Command] = []
    loop.observers.append(lambda percept, command, decision: seen.append(command))
    loop.setgoal([Pose(3.0, 3.0, 0.0)])
    assert controller.goals == (Pose(3.0, 3.0, 0.0),)
    assert loop.getstat() is Status.MOVING
    loop.run_for(3 * params.control_period)
    assert len(seen) == 3 and len(controller.percepts) == 3


def test_event_log_json_lines(tmp_path: Path) -> None:
    """EXEC-15: events are JSON lines with kind, robot time and wall time; poses as [x, y, theta_deg]."""
    path = tmp_path / "sub" / "events.jsonl"
    with EventLog(path) as log:
        log.emit("plan", 1.5, ok=True, cost=float("inf"), pose=Pose(1.0, 2.0, 3.141592653589793), status=Status.GOAL)
        log.emit("replan", 2.0, cells_removed=3)
    back = read_events(path)
    assert back == log.events
    assert back[0]["kind"] == "plan" and back[0]["t"] == 1.5 and back[0]["wall"] >= 0
    assert back[0]["pose"] == [1.0, 2.0, 180.0]
    assert back[0]["cost"] == "inf" and back[0]["status"] == "GOAL"
    assert [e["kind"] for e in log.of_kind("replan")] == ["replan"]
    for line in path.read_text().splitlines():
        json.loads(line)


def test_served_robot_at_goal_stays_still() -> None:
    """CTL-10: ``ark serve --world maps/york-lab.ark`` puts the robot at the map's first place (the Elevator,
    facing the shut elevator door half a metre away); with no goal it stays at GOAL and does not move or turn."""
    from pathlib import Path

    from ark.executor.simsession import SimSession
    from ark.executor.task import parse_pose
    from ark.params import load
    from ark.types import Status
    from ark.world.parser import load_world

    world = load_world(Path(__file__).resolve().parents[2] / "maps" / "york-lab.ark")
    start = parse_pose(world, world.places[0].name)
    session = SimSession.create(world, load(), start)
    for _ in range(round(5.0 / session.params.control_period)):
        session.loop.cycle()
        assert session.controller.getstat() is Status.GOAL
    pose = session.robot.pose
    assert abs(pose.x - start.x) < 1e-6 and abs(pose.y - start.y) < 1e-6 and abs(pose.theta - start.theta) < 0.01
