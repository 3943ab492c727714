"""Simulator speed: ark's simulated robot on york-lab.ark against raw pymunk, and fuzz throughput.

Run as ``python -m bench.bench_sim``. Prints, side by side in one run:

* real-time factor of the whole stack (space + exact 12-sonar cone ring + reactive controller + trace), of
  the simulator alone (a fixed command instead of the controller), and of raw pymunk stepping the same space
  with the same 12 sensor rays (``segment_query_first`` along each bearing): the ratio is ark's overhead;
* fuzz throughput in scenarios per second with 1 and 2 worker processes.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path

from ark.params import load as load_params
from ark.sim.fuzz import run_campaign
from ark.sim.robot import SimRobot
from ark.sim.runner import simulate
from ark.sim.scenario import Scenario, load_scenario
from ark.sim.world import OBSTACLE_FILTER, SimWorld
from ark.types import Command, Pose, Status

ROOT = Path(__file__).resolve().parents[1]
SIM_SECONDS = 60.0


class _Fixed:
    """A stand-in controller sending one fixed command: isolates the simulator's own cost."""

    last_decision = None

    def step(self, percept: object) -> Command:
        return Command(0.2, 0.3)

    def setpos(self, pose: Pose) -> None:
        pass

    def getpos(self) -> Pose:
        return Pose(0.0, 0.0, 0.0)

    def setgoal(self, goals: object) -> None:
        pass

    def getstat(self) -> Status:
        return Status.MOVING


def _scenario() -> Scenario:
    s = load_scenario(ROOT / "scenarios" / "york-lab-railing.json")
    world = s.resolve_world()
    return s.with_(world=world, map=None, people=(), duration=SIM_SECONDS)  # one robot, 12 sonars, the lab


def _timed(run: Callable[[], object]) -> tuple[float, float]:
    """(wall, CPU) seconds of ``run()``: CPU time is what "on one core" means on a shared, loaded machine."""
    w0, c0 = time.perf_counter(), time.process_time()
    run()
    return time.perf_counter() - w0, time.process_time() - c0


def _ratio_stack(s: Scenario, fixed: bool) -> tuple[float, float]:
    factory = (lambda p: _Fixed()) if fixed else None
    wall, cpu = _timed(lambda: simulate(s, controller=factory, stop_on_status=False))  # type: ignore[arg-type]
    return SIM_SECONDS / wall, SIM_SECONDS / cpu


def _ratio_raw_pymunk(s: Scenario) -> tuple[float, float]:
    """The same space and robot body, stepped by pymunk alone, with 12 axis rays per control period."""
    p = load_params()
    sim = SimWorld(s.resolve_world(), s)
    start = s.start
    assert not isinstance(start, str)
    robot = SimRobot(sim, p, Pose(start[0], start[1], math.radians(start[2] or 0.0)))
    body, space, period = robot.body, sim.space, p.control_period
    bearings, reach = p.sonar_bearings, p.sonar_max_range
    cycles = round(SIM_SECONDS / period)

    def run() -> None:
        for _ in range(cycles):
            step()

    def step() -> None:
        heading = body.angle
        body.velocity = (0.2 * math.cos(heading), 0.2 * math.sin(heading))
        body.angular_velocity = 0.3
        space.step(period)
        x, y = body.position
        for b in bearings:
            a = heading + b
            c, s_ = math.cos(a), math.sin(a)
            origin = (x + p.radius * c, y + p.radius * s_)
            space.segment_query_first(origin, (origin[0] + reach * c, origin[1] + reach * s_), 0.0, OBSTACLE_FILTER)

    wall, cpu = _timed(run)
    return SIM_SECONDS / wall, SIM_SECONDS / cpu


def main() -> None:
    """Measure and print."""
    s = _scenario()
    simulate(s, duration=1.0)  # load compiled kernels once, outside the timings
    stack = _ratio_stack(s, fixed=False)
    alone = _ratio_stack(s, fixed=True)
    raw = _ratio_raw_pymunk(s)
    print(f"york-lab, one robot, 12 sonars, {SIM_SECONDS:.0f} simulated seconds (control period "
          f"{load_params().control_period * 1e3:.1f} ms):")
    print("                                   wall clock      CPU (one core)")
    for label, (wall, cpu) in (("ark sim + reactive controller", stack), ("ark sim, fixed command", alone),
                               ("raw pymunk + 12 axis rays", raw)):
        print(f"  {label:30s}: {wall:8.0f} x      {cpu:8.0f} x real time")
    print(f"  target: >= 300 x real time for the first line; ark's layer vs raw pymunk: "
          f"{raw[1] / alone[1]:.2f} x the CPU (exact cones, noise, drive model, contacts, trace)")
    print("fuzz throughput (generated scenarios, all properties):")
    rates = {}
    for workers in (1, 2):
        result = run_campaign(24, workers=workers, seed=123, corpus=None)
        rates[workers] = result.throughput
        print(f"  {workers} worker{'s' if workers > 1 else ' '}                     : {result.throughput:8.2f} "
              f"scenarios/s ({result.sim_seconds / result.wall_seconds:.0f} x real time)")
    print(f"  2 workers vs 1                : {rates[2] / rates[1]:8.2f} x")


if __name__ == "__main__":
    main()
