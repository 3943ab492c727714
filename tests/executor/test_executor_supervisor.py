"""The supervisor: success, replanning around a closed door, certified failure, termination, speculation."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import Any

import pytest
from executor_worlds import two_door_world
from hypothesis import given, settings
from hypothesis import strategies as st

from ark.executor.events import EventLog
from ark.executor.evidence import ARC_POINTS
from ark.executor.planning import GridRoutePlanner
from ark.executor.server import ReactiveServer, ServerThread, paced
from ark.executor.simsession import SimSession
from ark.executor.supervisor import Outcome, Supervisor, SupervisorConfig, segment_time
from ark.params import RobotParams
from ark.planner.grid import Grid
from ark.sim.scenario import DoorSchedule, Scenario
from ark.types import Pose, Status
from ark.world.model import Wall, World

START = Pose(1.5, 1.5, 0.0)


def _doors(closed: Sequence[str]) -> tuple[DoorSchedule, ...]:
    """Door schedules: the named doors shut from the start, the others open (the map leaves door_a unknown)."""
    return tuple(DoorSchedule(n, ((0.0, "closed" if n in closed else "open"),)) for n in ("door_a", "door_b"))


def _session(world: World, params: RobotParams, closed: Sequence[str] = ()) -> SimSession:
    scenario = Scenario(start=(START.x, START.y, 0.0), world=world, doors=_doors(closed))
    return SimSession.create(world, params, START, scenario)


def _planner(world: World, params: RobotParams, resolution: float = 0.05) -> GridRoutePlanner:
    grid = Grid.from_world(world, resolution=resolution, headings=16)
    return GridRoutePlanner.for_grid(grid, "Goal", params, metric="clearance")


def test_success_without_replans(world: World, params: RobotParams) -> None:
    """EXEC-1: with every door open the task ends SUCCESS at the goal, on the first (certified) plan."""
    session = _session(world, params)
    log = EventLog()
    result = Supervisor(params, log=log).run(_planner(world, params), session.loop)
    assert result.outcome is Outcome.SUCCESS, result.reason
    assert result.replans == ()
    assert result.routes[0].certificate["checked"] is True
    final = session.robot.pose
    assert math.hypot(final.x - 6.5, final.y - 1.5) <= 1.5 * params.goal_tolerance
    assert session.contacts == 0
    kinds = [e["kind"] for e in log.events]
    assert kinds[0] == "plan" and kinds[1] == "subgoals" and kinds[-1] == "done"
    assert log.events[-1]["outcome"] == "SUCCESS"


def test_one_ring_read_a_poll(world: World, params: RobotParams) -> None:
    """EXEC-27: the views, the sightings and a failure's evidence share one poll's ring: the supervisor reads the
    sonar at most once between two polls (over TCP, one GETSONAR a poll), save where a failure needs a fresh ring
    after it, and it does read it (the views)."""
    session = _session(world, params, closed=("door_a",))  # a replan: the failure's evidence is read too

    class Counted:
        def __init__(self, loop: Any) -> None:
            self.loop, self.reads, self.per_poll = loop, 0, [0]

        def __getattr__(self, name: str) -> Any:
            return getattr(self.loop, name)

        def getstat(self) -> Any:
            self.per_poll.append(0)
            return self.loop.getstat()

        def sonar(self) -> Any:
            self.reads += 1
            self.per_poll[-1] += 1
            return self.loop.sonar()

    link = Counted(session.loop)
    result = Supervisor(params, SupervisorConfig(concurrent=False)).run(_planner(world, params), link)
    assert result.outcome is Outcome.SUCCESS and result.replans, result.reason
    assert link.reads > 0
    assert sum(n > 1 for n in link.per_poll) <= len(result.replans) + len(result.recoveries), link.per_poll


def test_the_last_subgoal_is_the_goal_asked_for(world: World, params: RobotParams) -> None:
    """EXEC-1: the route ends on the goal's own point, not the centre of the cell the planner snapped it to."""
    grid = Grid.from_world(world, resolution=0.05, headings=16)
    goal = (6.512, 1.488)  # 1.2 cm and 1.2 cm off the nearest cell centre
    route = GridRoutePlanner.for_grid(grid, goal, params).plan(START)
    assert route.ok, route.reason
    end, last = route.poses[-1], route.subgoals[-1]
    assert (end.x, end.y) != goal and (last.x, last.y) == goal
    assert last.theta == end.theta


@pytest.mark.parametrize("sense_ahead", [False, True])
def test_closed_door_wait_then_replan_without_it(world: World, params: RobotParams, sense_ahead: bool) -> None:
    """EXEC-2, EXEC-9, EXEC-25: door_a is shut: the robot waits before it, BLOCKED follows, the supervisor walls the
    door off and the second route through door_b reaches the goal; sensing ahead, the door's echoes wall it off
    as soon as they are seen, with no BLOCKED."""
    session = _session(world, params, closed=["door_a"])
    result = Supervisor(params, SupervisorConfig(sense_ahead=sense_ahead)).run(_planner(world, params), session.loop)
    assert result.outcome is Outcome.SUCCESS, result.reason
    assert len(result.replans) == 1
    replan = result.replans[0]
    assert replan.cause == ("sensed ahead" if sense_ahead else "BLOCKED")
    assert replan.blockage.kind == "door" and replan.blockage.door == "door_a"
    assert replan.blockage.cells_removed > 0
    assert replan.route.length_m > result.routes[0].length_m  # the longer way round
    assert session.winners.get("door_transit", 0) > 0
    assert session.contacts == 0
    # it waited in front of door_a, outside avoid's threshold, rather than pressing on
    assert replan.pose.x < 4.0 - params.radius - params.avoid_distance + 0.05


def test_no_route_left_is_certified(world: World, params: RobotParams) -> None:
    """EXEC-3: both doors shut: CANNOT_COMPLETE, carrying the planner's checked certificate that no path remains."""
    session = _session(world, params, closed=["door_a", "door_b"])
    result = Supervisor(params).run(_planner(world, params), session.loop)
    assert result.outcome is Outcome.CANNOT_COMPLETE
    assert {r.blockage.door for r in result.replans} == {"door_a", "door_b"}
    final = result.final_route
    assert not final.ok and final.reason == "unreachable"
    assert final.certificate == {"kind": "unreachable", "checked": True, "labelled_states": final.certificate[
        "labelled_states"]}


class StuckLink:
    """A reactive layer whose robot never moves: it reports ``status`` forever (BLOCKED or MOVING)."""

    def __init__(self, pose: Pose, status: Status, wall_per_robot_second: float = 0.0,
                 ranges: tuple[float, ...] | None = None) -> None:
        self.pose = pose
        self.ranges = ranges
        self.status = status
        self.t = 0.0
        self.goals: list[Pose] = []
        self.setgoals = 0
        self.scale = wall_per_robot_second

    def setpos(self, pose: Pose) -> None:
        self.pose = pose

    def getpos(self) -> Pose:
        return self.pose

    def setgoal(self, goals: Sequence[Pose]) -> None:
        self.goals = list(goals)
        self.setgoals += 1

    def getstat(self) -> Status:
        return self.status

    def now(self) -> float:
        return self.t

    def sonar(self) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
        from ark.params import load

        return None if self.ranges is None else (self.ranges, load().sonar_bearings)

    def wait(self, seconds: float) -> None:
        self.t += seconds
        if self.scale:
            time.sleep(seconds * self.scale)


def _wall_ahead(distance: float) -> tuple[float, ...]:
    """A ring that reads ``distance`` on the front sonar and nothing elsewhere (something just ahead)."""
    from ark.params import load

    p = load()
    return tuple(distance if i == 0 else p.sonar_max_range for i in range(p.sonar_count))


@settings(max_examples=4, deadline=None)
@given(st.floats(min_value=0.6, max_value=3.4), st.floats(min_value=0.6, max_value=4.4),
       st.floats(min_value=-math.pi, max_value=math.pi))
def test_failures_are_bounded_without_evidence(x: float, y: float, theta: float) -> None:
    """EXEC-4, EXEC-19: a robot that is BLOCKED wherever it is, with no echo to show, gets recoveries (at most
    stalls_per_place - 1 per place) and closures of the cells ahead ("k stalls here", each removing >= 1 free
    cell), never a sensed blockage; the first m closures at a place expire, later ones there are permanent; the
    task ends within the bound F + P (k - 1 + m)."""
    from ark.params import load

    params = load()
    world = two_door_world()
    planner = _planner(world, params, resolution=0.2)
    config = SupervisorConfig(concurrent=False)
    link = StuckLink(Pose(x, y, theta), Status.BLOCKED)
    result = Supervisor(params, config).run(planner, link)
    places = planner.places(config.place_size)
    assert result.replan_bound == planner.free_cells() + places * (config.stalls_per_place - 1
                                                                    + config.transient_per_place)
    assert len(result.replans) + len(result.recoveries) <= result.replan_bound
    assert all(r.blockage.kind == "stalls" and r.blockage.cells_removed >= 1 for r in result.replans)
    assert all(r.blockage.stalls >= config.stalls_per_place for r in result.replans)
    per_place: dict[tuple[int, int], int] = {}
    for rec in result.recoveries:
        per_place[rec.place] = per_place.get(rec.place, 0) + 1
    assert all(n <= config.stalls_per_place - 1 for n in per_place.values())
    expiring: dict[tuple[int, int], list[bool]] = {}
    for r in result.replans:
        expiring.setdefault(Supervisor(params, config)._place(r.pose), []).append(r.expires_at is not None)
    for place, flags in expiring.items():  # expiring while the place has them left, then for good
        m = config.transient_per_place
        assert flags == [True] * min(m, len(flags)) + [False] * max(0, len(flags) - m), (place, flags)
    assert any(r.expires_at is None for r in result.replans)  # certified: a wall of permanent closures
    assert result.outcome is Outcome.CANNOT_COMPLETE, result.reason
    assert result.final_route.certificate["checked"] is True


def test_segment_timeout_without_evidence_is_a_stall(world: World, params: RobotParams) -> None:
    """EXEC-5, EXEC-19: a robot that never gets anywhere but says MOVING is given up on when its segment's
    allowance (time_factor x expected time + time_slack) runs out; with no echo that is a stall, recovered by a
    replan from the pose and no change to the map."""
    planner = _planner(world, params, resolution=0.1)
    link = StuckLink(START, Status.MOVING)
    config = SupervisorConfig(time_factor=2.0, time_slack=3.0, concurrent=False, max_replans=1)
    result = Supervisor(params, config).run(planner, link)
    assert result.replans == ()
    first = result.recoveries[0]
    assert first.cause == "segment timeout" and first.kind == "replan" and first.count == 1
    goal = result.routes[0].subgoals[0]
    allowance = 2.0 * segment_time(START, goal, params) + 3.0
    poll = 3 * params.control_period
    assert allowance < first.t <= allowance + 2 * poll
    assert result.outcome is Outcome.FAILED and "replan limit" in result.reason


def test_sensed_blockage_is_where_the_echo_was(world: World, params: RobotParams) -> None:
    """EXEC-2, EXEC-20: BLOCKED with an echo 0.4 m ahead that the map does not explain: after the patience wait
    the blockage is a disc where the echo was sensed, carrying the reading and the map's range; in transient mode
    it expires blockage_lifetime later, in permanent mode never."""
    for mode in ("transient", "permanent"):
        link = StuckLink(START, Status.BLOCKED, ranges=_wall_ahead(0.4))
        config = SupervisorConfig(concurrent=False, max_replans=1, blockages=mode)
        result = Supervisor(params, config).run(_planner(world, params, resolution=0.1), link)
        replan = result.replans[0]
        b = replan.blockage
        assert b.kind == "sensed" and len(b.items) == ARC_POINTS and b.cells_removed >= 1  # the echo's arc
        echo = b.evidence[0]
        assert echo.range == pytest.approx(0.4) and echo.expected > 1.0
        sensed_x = START.x + params.radius + 0.4
        assert b.items[ARC_POINTS // 2].center == pytest.approx((sensed_x, START.y))  # type: ignore[union-attr]
        arc_xy = [item.center for item in b.items]  # type: ignore[union-attr]
        assert replan.blocked_xy and all(min(math.dist(c, a) for a in arc_xy) <= 0.2 for c in replan.blocked_xy)
        if mode == "transient":
            patience = params.blocked_window / 2
            assert replan.t >= patience and replan.expires_at == pytest.approx(replan.t + config.blockage_lifetime)
        else:
            assert replan.expires_at is None and replan.t < 1.0  # no wait: the paper's semantics


def test_a_robot_that_turns_while_held_marks_the_echo_where_its_last_ring_saw_it(world: World,
                                                                                 params: RobotParams) -> None:
    """EXEC-2, EXEC-21: held still for the patience wait, the robot may still turn (escape acts at rest); the
    blockage is the echo of the ring read after the wait, placed from the pose it was read at, not the pose at
    the failure. Before, its arc was laid out at the old heading, on free floor, where the views saw through it."""

    class Turning(StuckLink):
        def wait(self, seconds: float) -> None:
            super().wait(seconds)
            if self.goals and self.goals[0] == START:  # held still: it turns half a right angle, once
                self.pose = Pose(START.x, START.y, math.radians(45.0))

    link = Turning(START, Status.BLOCKED, ranges=_wall_ahead(0.4))
    config = SupervisorConfig(concurrent=False, max_replans=1)
    result = Supervisor(params, config).run(_planner(world, params, resolution=0.1), link)
    b = result.replans[0].blockage
    assert b.kind == "sensed" and b.items
    for item in b.items:  # on the arc read at 45 degrees (the ring before the turn saw through part of it)
        x, y = item.center  # type: ignore[union-attr]
        assert math.hypot(x - START.x, y - START.y) == pytest.approx(params.radius + 0.4)
        assert 30.0 - 1e-6 <= math.degrees(math.atan2(y - START.y, x - START.x)) <= 60.0 + 1e-6


def test_transient_blockage_expires(world: World, params: RobotParams) -> None:
    """EXEC-21: an expiring blockage is dropped from the planner's grid once its time has come."""
    planner = _planner(world, params, resolution=0.1)
    echo_ranges = _wall_ahead(0.4)
    found = planner.echoes(START, echo_ranges, params.sonar_bearings)
    held, blockage = planner.sensed(START, found, 30.0)
    assert blockage.expires_at == 30.0 and blockage.cells_removed >= 1
    assert held.free_cells() == planner.free_cells()  # the permanent grid is untouched
    assert held.grid.occupied.sum() > planner.grid.occupied.sum()
    assert held.expire(29.0).grid is held.grid
    assert held.expire(30.0).grid.occupied.sum() == planner.grid.occupied.sum()
    assert held.echoes(START, echo_ranges, params.sonar_bearings) == ()  # the map now explains the echo


def test_person_who_steps_aside_leaves_no_blockage(world: World, params: RobotParams) -> None:
    """EXEC-21: an echo that is gone after the patience wait is a "wait" recovery: no blockage, the same route."""

    class Leaving(StuckLink):
        def wait(self, seconds: float) -> None:
            super().wait(seconds)
            if self.t > params.blocked_window / 4:  # within the patience wait (half the window)
                self.ranges = _wall_ahead(params.sonar_max_range)

    link = Leaving(START, Status.BLOCKED, ranges=_wall_ahead(0.4))
    config = SupervisorConfig(concurrent=False, max_replans=1, time_slack=float(params.blocked_window))
    result = Supervisor(params, config).run(_planner(world, params, resolution=0.1), link)
    assert result.replans == ()
    assert result.recoveries[0].kind == "wait" and result.recoveries[0].count == 1


def test_an_echo_that_keeps_coming_back_is_bounded(world: World, params: RobotParams) -> None:
    """EXEC-4, EXEC-21: an echo present at every failure and gone after every wait (someone stepping in and out)
    gives wait recoveries counted at the place like stalls; the stalls_per_place-th failure there closes cells,
    so the waits cannot go on for ever."""

    class Flicker(StuckLink):
        def wait(self, seconds: float) -> None:
            super().wait(seconds)
            self.ranges = _wall_ahead(0.4 if self.status is Status.BLOCKED and self.goals != [self.pose]
                                      else params.sonar_max_range)

    link = Flicker(START, Status.BLOCKED, ranges=_wall_ahead(0.4))
    config = SupervisorConfig(concurrent=False, max_replans=3)
    result = Supervisor(params, config).run(_planner(world, params, resolution=0.1), link)
    kinds = [r.kind for r in result.recoveries]
    assert kinds == ["wait"] * (config.stalls_per_place - 1)
    assert [r.blockage.kind for r in result.replans] == ["stalls"]


def test_speculative_replan_matches_foreground(world: World, params: RobotParams) -> None:
    """EXEC-6: the background worker's plan, taken on failure, is the plan the foreground would have made."""
    results = {}
    for concurrent in (False, True):
        link = StuckLink(START, Status.MOVING, wall_per_robot_second=0.02, ranges=_wall_ahead(0.4))
        config = SupervisorConfig(time_slack=2.0, concurrent=concurrent, max_replans=1, blockages="permanent",
                                  sense_ahead=False)  # the failure's replan, planned in the background or not
        results[concurrent] = Supervisor(params, config).run(_planner(world, params, resolution=0.1), link)
    plain, spec = results[False], results[True]
    assert [r.blockage.describe() for r in plain.replans] == [r.blockage.describe() for r in spec.replans]
    assert [r.route.cost for r in plain.replans] == [r.route.cost for r in spec.replans]
    assert not any(r.speculative for r in plain.replans)
    assert any(r.speculative for r in spec.replans)


def test_lost_server_ends_in_failure_not_a_hang(world: World, params: RobotParams) -> None:
    """EXEC-7: the server going away mid-task ends the task FAILED with the reason, within the link timeout."""
    from ark.executor.client import RemoteReactive

    session = _session(world, params)
    thread = ServerThread(ReactiveServer(session.loop, background=paced(session.loop, speed=20.0)))
    host, port = thread.start()
    polls = []

    def kill_after_some(t: float, pose: Pose, status: Status) -> None:
        polls.append(t)
        if len(polls) == 5:
            thread.stop()

    link = RemoteReactive(host, port, timeout=1.0, time_scale=20.0)
    start = time.monotonic()
    result = Supervisor(params, SupervisorConfig(concurrent=False), on_poll=kill_after_some).run(
        _planner(world, params), link)
    assert result.outcome is Outcome.FAILED
    assert "reactive layer lost" in result.reason
    assert time.monotonic() - start < 10.0


def test_remote_task_succeeds(world: World, params: RobotParams) -> None:
    """EXEC-8: the same task over the wire protocol (a real socket) ends SUCCESS, as in process."""
    from ark.executor.client import RemoteReactive

    session = _session(world, params)
    thread = ServerThread(ReactiveServer(session.loop, background=paced(session.loop, speed=25.0)))
    host, port = thread.start()
    try:
        with RemoteReactive(host, port, timeout=2.0, time_scale=25.0) as link:
            result = Supervisor(params).run(_planner(world, params), link)
    finally:
        thread.stop()
    assert result.outcome is Outcome.SUCCESS, result.reason
    assert session.contacts == 0


def test_config_is_validated() -> None:
    """EXEC-5: nonsense tuning is refused with a clear error."""
    with pytest.raises(ValueError, match="time_factor"):
        SupervisorConfig(time_factor=0.5)
    with pytest.raises(ValueError, match="poll_period"):
        SupervisorConfig(poll_period=-1.0)


class FrozenLink(StuckLink):
    """A reactive layer that answers every request but whose robot clock never moves."""

    def wait(self, seconds: float) -> None:
        time.sleep(0.005)


def test_frozen_clock_ends_the_task(world: World, params: RobotParams) -> None:
    """EXEC-7: a reactive layer that answers but whose clock has stopped ends the task FAILED, not in a hang."""
    start = time.monotonic()
    config = SupervisorConfig(stall_timeout=0.3, concurrent=False)
    result = Supervisor(params, config).run(_planner(world, params, resolution=0.1), FrozenLink(START, Status.MOVING))
    assert result.outcome is Outcome.FAILED and "clock stopped" in result.reason
    assert time.monotonic() - start < 5.0


def test_refused_request_is_a_failure(world: World, params: RobotParams) -> None:
    """EXEC-7: a reactive layer that refuses SETGOAL (ERR) ends the task FAILED with its reason."""
    from ark.errors import ProtocolError

    class Refusing(StuckLink):
        def setgoal(self, goals: Sequence[Pose]) -> None:
            raise ProtocolError("server refused SETGOAL: out of range")

    result = Supervisor(params, SupervisorConfig(concurrent=False)).run(
        _planner(world, params, resolution=0.1), Refusing(START, Status.MOVING))
    assert result.outcome is Outcome.FAILED and "refused" in result.reason


def _ramp_world() -> World:
    """The two-door world with a steep ramp (cost 5) just beyond door_a, on the short route."""
    from dataclasses import replace

    from ark.world.model import Region

    ramp = Region("ramp", "ramp", ((4.2, 0.0), (5.2, 0.0), (5.2, 2.6), (4.2, 2.6)), 5.0)
    return replace(two_door_world(door_a="open"), regions=(ramp,))


def _on_ramp(x: float, y: float) -> bool:
    return 4.2 <= x <= 5.2 and 0.0 <= y <= 2.6


def test_ramp_is_crossed_only_when_no_other_route(params: RobotParams) -> None:
    """EXEC-18: with both doors open the route avoids the ramp; with door_b shut the replan crosses it."""
    world = _ramp_world()
    runs = {}
    for closed in ((), ("door_b",)):
        session = _session(world, params, closed=closed)
        result = Supervisor(params).run(_planner(world, params), session.loop)
        assert result.outcome is Outcome.SUCCESS, result.reason
        runs[closed] = (result, session)
    open_result, open_session = runs[()]
    assert open_result.replans == ()
    assert not any(_on_ramp(p.x, p.y) for p in open_result.routes[0].poses)
    assert not any(_on_ramp(x, y) for _, x, y in open_session.path)
    shut_result, shut_session = runs[("door_b",)]
    assert [r.blockage.door for r in shut_result.replans] == ["door_b"]
    assert any(_on_ramp(p.x, p.y) for p in shut_result.final_route.poses)
    assert any(_on_ramp(x, y) for _, x, y in shut_session.path)


class DriveThenStopLink(StuckLink):
    """A robot that drives 5 cm per poll for ``drive_s`` robot seconds, then stands and reports BLOCKED after
    ``blocked_after`` seconds of standing."""

    def __init__(self, pose: Pose, drive_s: float, blocked_after: float) -> None:
        super().__init__(pose, Status.MOVING, ranges=_wall_ahead(0.4))
        self.drive_s, self.blocked_after = drive_s, blocked_after

    def wait(self, seconds: float) -> None:
        super().wait(seconds)
        if self.t <= self.drive_s:
            self.pose = Pose(self.pose.x + 0.05, self.pose.y, 0.0)
        elif self.t >= self.drive_s + self.blocked_after:
            self.status = Status.BLOCKED


class CountingPlanner:
    """A planner wrapper that counts the replans asked of it (foreground and background alike)."""

    def __init__(self, inner: GridRoutePlanner, counts: list[int]) -> None:
        self.inner, self.counts = inner, counts

    def plan(self, start: Pose) -> object:
        return self.inner.plan(start)

    def free_cells(self) -> int:
        return self.inner.free_cells()

    def __getattr__(self, name: str) -> object:
        return getattr(self.inner, name)

    def expire(self, t: float) -> CountingPlanner:
        return self

    def sensed(self, pose: Pose, found: object, expires: object, views: object = ()) -> tuple[object, object]:
        self.counts.append(1)
        new, blockage = self.inner.sensed(pose, found, expires, views)  # type: ignore[arg-type]
        return CountingPlanner(new, self.counts), blockage


def test_background_replans_only_where_the_robot_stops(world: World, params: RobotParams) -> None:
    """EXEC-6: a robot driving for 2 s (a new cell every poll) gets no background replans; when it stops, one is
    planned for that spot and used when BLOCKED comes: one replan computed in all, not one per polled pose."""
    counts: list[int] = []
    link = DriveThenStopLink(START, drive_s=2.0, blocked_after=params.blocked_window)
    config = SupervisorConfig(time_slack=30.0, max_replans=1, blockages="permanent", sense_ahead=False)
    planner = CountingPlanner(_planner(world, params, resolution=0.1), counts)
    result = Supervisor(params, config).run(planner, link)  # type: ignore[arg-type]
    assert result.replans and result.replans[0].cause == "BLOCKED"
    assert result.replans[0].speculative
    assert len(counts) == 1


def _corridor() -> World:
    """An 8 m corridor 0.6 m wide: one way from end to end."""
    walls = (Wall("s", (0.0, 1.2), (8.0, 1.2)), Wall("n", (8.0, 1.8), (0.0, 1.8)),
             Wall("w", (0.0, 1.8), (0.0, 1.2)), Wall("e", (8.0, 1.2), (8.0, 1.8)))
    return World("corridor", (0.0, 8.0), (0.0, 3.0), None, (), walls, (), (), ())


def test_a_person_who_blocks_the_only_way_is_waited_out(params: RobotParams) -> None:
    """EXEC-21: a person standing in the only corridor becomes an expiring blockage and leaves no path; the robot
    is held still until the blockage lapses and then planned through, not ended CANNOT_COMPLETE; in permanent
    mode the same blockage ends the task CANNOT_COMPLETE at once."""
    lifetime = 20.0

    class Leaves(StuckLink):
        """The person stands 0.4 m ahead for 12 s; once the corridor is clear the robot drives to the goal."""

        def wait(self, seconds: float) -> None:
            super().wait(seconds)
            if self.t > 12.0:
                self.ranges = _wall_ahead(params.sonar_max_range)
                self.status = Status.MOVING
            if self.status is Status.MOVING and self.goals and self.t > lifetime:
                self.pose = self.goals[-1]
                self.status = Status.GOAL

    grid = Grid.from_world(_corridor(), resolution=0.05, headings=16)
    for mode in ("transient", "permanent"):
        planner = GridRoutePlanner.for_grid(grid, (6.5, 1.5), params, metric="clearance")
        link = Leaves(START, Status.BLOCKED, ranges=_wall_ahead(0.4))
        log = EventLog()
        config = SupervisorConfig(concurrent=False, blockages=mode, blockage_lifetime=lifetime)
        result = Supervisor(params, config, log=log).run(planner, link)
        outwaits = [e for e in log.events if e["kind"] == "outwait"]
        if mode == "transient":
            assert result.outcome is Outcome.SUCCESS, result.reason
            assert len(result.replans) == 1 and result.replans[0].expires_at is not None
            assert not result.replans[0].route.ok  # the blockage left no way: the wait, not a give-up
            assert len(outwaits) == 1 and outwaits[0]["until"] == pytest.approx(result.replans[0].expires_at)
            assert result.routes[-1].ok
        else:
            assert result.outcome is Outcome.CANNOT_COMPLETE and not outwaits
