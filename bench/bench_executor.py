"""Executor: time from BLOCKED to a new plan, with and without concurrent (background) replanning.

Run as ``python -m bench.bench_executor``. The task is the demo's: ``maps/york-lab.ark``, RoboticsLab to
Jenkin with the clearance metric, ``hall_fire_door`` shut in the simulation, so the robot waits at it, the
controller reports BLOCKED and the supervisor replans without the door. Measured side by side in one run:

* in process: the supervisor drives the simulator's reactive loop directly (the background worker shares
  the interpreter with the simulation);
* over the wire: ``ark serve`` in its own process, the supervisor over TCP (the worker has the supervisor's
  process to itself between polls).

The latency is wall time from the poll that saw BLOCKED to the new plan in hand (the baseline is the
sequential supervisor, which plans only then). Also printed: the whole task's wall time, for the cost of
running the worker alongside.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
from pathlib import Path

from ark.executor.client import RemoteReactive
from ark.executor.demo import demo_scenario
from ark.executor.supervisor import SupervisorConfig
from ark.executor.task import TaskRun, run_in_process, run_over
from ark.params import load
from ark.types import Pose
from ark.world.parser import load_world

ROOT = Path(__file__).resolve().parents[1]
MAP = ROOT / "maps" / "york-lab.ark"
RUNS = 3
SPEED = 10.0


def _latencies(run: TaskRun) -> list[float]:
    return [r.latency_s * 1000 for r in run.result.replans]


def _in_process(concurrent: bool) -> tuple[list[float], list[float], int]:
    params = load()
    world = load_world(MAP)
    lab, jenkin = world.place("RoboticsLab"), world.place("Jenkin")
    start = Pose(lab.x, lab.y, 0.0)
    latencies, walls, hits = [], [], 0
    for _ in range(RUNS):
        run = run_in_process(world, start, Pose(jenkin.x, jenkin.y), params, scenario=demo_scenario(world, start),
                             config=SupervisorConfig(concurrent=concurrent))
        assert run.result.ok, run.result.reason
        latencies += _latencies(run)
        walls.append(run.result.wall_time)
        hits += sum(1 for r in run.result.replans if r.speculative)
    return latencies, walls, hits


def _remote(concurrent: bool) -> tuple[list[float], list[float], int]:
    params = load()
    world = load_world(MAP)
    jenkin = world.place("Jenkin")
    proc = subprocess.Popen([sys.executable, "-m", "ark.cli", "serve", "--world", str(MAP), "--start", "RoboticsLab",
                             "--port", "0", "--speed", str(SPEED)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None
        port = int(proc.stdout.readline().rsplit(":", 1)[1])
        with RemoteReactive("127.0.0.1", port, time_scale=SPEED) as link:
            run = run_over(link, world, None, Pose(jenkin.x, jenkin.y), params,
                           config=SupervisorConfig(concurrent=concurrent))
    finally:
        proc.kill()
        proc.wait(10)
    assert run.result.ok, run.result.reason
    return _latencies(run), [run.result.wall_time], sum(1 for r in run.result.replans if r.speculative)


def _row(name: str, seq: tuple[list[float], list[float], int], con: tuple[list[float], list[float], int]) -> None:
    s_lat, c_lat = statistics.median(seq[0]), statistics.median(con[0])
    ratio = s_lat / c_lat if c_lat > 0 else float("inf")
    print(f"{name:12s} BLOCKED -> new plan: sequential {s_lat:8.1f} ms, concurrent {c_lat:8.2f} ms "
          f"(x{ratio:,.0f} faster; background plan used {con[2]} of {len(con[0])} replans)")
    print(f"{'':12s} task wall time:      sequential {statistics.median(seq[1]):8.2f} s,  concurrent "
          f"{statistics.median(con[1]):8.2f} s")


def main() -> None:
    """Measure and print both settings side by side."""
    print(f"york-lab RoboticsLab -> Jenkin, hall_fire_door shut; medians over {RUNS} in-process runs, "
          f"1 remote run (server at {SPEED:g}x)")
    _row("in process", _in_process(False), _in_process(True))
    _row("over TCP", _remote(False), _remote(True))


if __name__ == "__main__":
    main()
