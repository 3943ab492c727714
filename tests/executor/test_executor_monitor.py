"""The assumption monitor (MON-1): synthetic percept sequences trip it; the shipped runs never do."""

from __future__ import annotations

from ark.executor import monitor
from ark.params import load
from ark.types import Command, Percept, Pose

P = load()
C = monitor.config_for(P)
DT = P.control_period
FAR = (3.0,) * P.sonar_count


def _percept(t: float, v: float, ranges: tuple[float, ...] = FAR, omega: float = 0.0) -> Percept:
    return Percept(ranges, P.sonar_bearings, Pose(v * t, 0.0, 0.0), v, omega, t)


def _run(seq: list[tuple[float, Percept, Command]]) -> list[monitor.Violation]:
    state, found = monitor.initial(), []
    for now, percept, command in seq:
        state, new = monitor.step(state, percept, now, command, C)
        found += new
    assert (state.tripped is None) == (not found)
    return found


def test_a_plant_that_brakes_at_b_passes_and_one_braking_slower_trips() -> None:
    """MON-1: after a stop command the speed must fall by b dt a cycle; b/2 trips ``braking``."""
    v0 = 0.4
    ok = [(0.0, _percept(0.0, v0), Command(0.0, 0.0)), (DT, _percept(DT, v0 - P.max_brake * DT), Command(0.0, 0.0))]
    assert _run(ok) == []
    slow = [(0.0, _percept(0.0, v0), Command(0.0, 0.0)),
            (DT, _percept(DT, v0 - 0.5 * P.max_brake * DT), Command(0.0, 0.0))]
    assert [v.kind for v in _run(slow)] == ["braking"]


def test_accelerating_faster_than_a_trips() -> None:
    """MON-1: the speed may grow by at most A dt a cycle."""
    seq = [(0.0, _percept(0.0, 0.0), Command(0.4, 0.0)), (DT, _percept(DT, 2.0 * P.max_accel * DT), Command(0.4, 0.0))]
    assert [v.kind for v in _run(seq)] == ["accel"]


def test_a_late_cycle_and_a_stale_reading_trip() -> None:
    """MON-1: a cycle longer than the control period, or sensing age + cycle above tau, trips ``cycle``."""
    assert _run([(0.0, _percept(0.0, 0.0), Command(0.0, 0.0)), (DT, _percept(DT, 0.0), Command(0.0, 0.0))]) == []
    late = [(0.0, _percept(0.0, 0.0), Command(0.0, 0.0)), (2.5 * DT, _percept(2.5 * DT, 0.0), Command(0.0, 0.0))]
    assert {v.kind for v in _run(late)} == {"cycle"}
    stale = [(0.0, _percept(0.0, 0.0), Command(0.0, 0.0)), (DT, _percept(DT - 1.5 * DT, 0.0), Command(0.0, 0.0))]
    assert {v.kind for v in _run(stale)} == {"cycle"}


def test_an_obstacle_closing_faster_than_person_speed_trips_at_rest() -> None:
    """MON-1: at rest, a range shrinking at 3 V trips ``closing``; at 0.8 V it does not."""
    def seq(speed: float) -> list[tuple[float, Percept, Command]]:
        out = []
        for k in range(3):
            ranges = (0.8 - speed * k * DT, *FAR[1:])
            out.append((k * DT, _percept(k * DT, 0.0, ranges), Command(0.0, 0.0)))
        return out

    assert _run(seq(0.8 * P.person_speed)) == []
    found = _run(seq(3.0 * P.person_speed))
    assert found and found[0].kind == "closing" and "sonar 0" in found[0].detail


def test_a_tripped_monitor_stops_the_loop_and_the_trace_says_why() -> None:
    """MON-1: in the loop, the first violation stops the robot for good; observers see ``monitor:<kind>``."""
    from ark.sim import runner
    from ark.sim.scenario import Box, Scenario
    from ark.world.model import Wall, World

    room = World("room", (0.0, 6.0), (0.0, 4.0), obstacles=(
        Wall("s", (0.0, 0.0), (6.0, 0.0)), Wall("e", (6.0, 0.0), (6.0, 4.0)),
        Wall("n", (6.0, 4.0), (0.0, 4.0)), Wall("w", (0.0, 4.0), (0.0, 0.0))))
    s = Scenario(start=(1.0, 2.0, 0.0), goals=((5.0, 2.0, None),), world=room,
                 boxes=(Box("box", (3.0, 2.0), (0.4, 0.6), 0.0),), duration=10.0)
    weak = P.replace(max_brake=P.max_brake / 4.0)
    original = runner.SimRobot

    def weak_robot(sim, params, start, **kw):  # type: ignore[no-untyped-def]
        return original(sim, weak, start, **kw)

    runner.SimRobot = weak_robot  # the base brakes at b/4 while the controller assumes b
    try:
        r = runner.simulate(s)
    finally:
        runner.SimRobot = original
    assert r.violations and r.violations[0].kind == "braking"
    stopped = [row for row in r.trace.rows if row.winner.startswith("monitor:")]
    assert stopped and all(row.cmd_v == 0.0 for row in stopped)
    assert r.trace.rows[-1].winner == "monitor:braking"


def test_the_shipped_controller_never_trips_it_over_a_fuzz_campaign() -> None:
    """MON-1: generated scenarios (people, doors, boxes) run with the monitor silent (3 here; `ark fuzz`: more)."""
    from ark.sim.fuzz import run_campaign

    result = run_campaign(3, seed=11, corpus=None)
    assert result.scenarios >= 3 and result.monitor_trips == 0
