"""``ark run`` and ``ark serve`` end to end, a server killed mid-task, and the demo."""

from __future__ import annotations

import itertools
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from executor_worlds import two_door_world

from ark.cli import main
from ark.world.printer import print_world

ARK = [sys.executable, "-m", "ark.cli"]


@pytest.fixture(scope="module")
def map_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("maps") / "two-doors.ark"
    path.write_text(print_world(two_door_world()), encoding="utf-8")
    return path


def test_run_in_process_replans(map_file: Path, capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """EXEC-16, EXEC-23: ``ark run`` in process: door_a (unknown in the map) is shut in the simulation, one
    replan, SUCCESS."""
    log = tmp_path / "events.jsonl"
    plot = tmp_path / "run.png"
    code = main(["run", str(map_file), "--from", "Start", "--to", "Goal", "--json", "--log", str(log),
                 "--plot", str(plot)])
    report = json.loads(capsys.readouterr().out)
    assert code == 0, report
    assert report["outcome"] == "SUCCESS"
    assert [b["door"] for b in report["blockages"]] == ["door_a"]
    assert report["blockages"][0]["evidence"] and report["blockages"][0]["expires_at"] is not None
    assert report["first_plan"]["certificate"]["checked"] is True
    # EXEC-23: the time to goal against the first plan's length at top speed
    bound = report["first_plan"]["length_m"] / 0.4
    assert report["time_lower_bound_s"] == pytest.approx(bound, abs=1e-3)
    assert report["time_ratio"] == pytest.approx(report["robot_time_s"] / bound, abs=1e-2) and report["time_ratio"] > 1
    kinds = [json.loads(line)["kind"] for line in log.read_text().splitlines()]
    assert "replan" in kinds and kinds[-1] == "done"
    assert plot.stat().st_size > 0


def test_run_bad_input_exits_2(map_file: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """EXEC-16: an unknown place or a missing map is bad input (exit 2) with a clear message."""
    assert main(["run", str(map_file), "--from", "Nowhere", "--to", "Goal"]) == 2
    assert "Nowhere" in capsys.readouterr().err
    assert main(["run", str(map_file) + ".missing", "--from", "Start", "--to", "Goal"]) == 2
    assert main(["run", str(map_file), "--to", "Goal", "--connect", "localhost"]) == 2
    assert main(["run", str(map_file), "--to", "Goal", "--connect", "localhost:1", "--plot", "x.png"]) == 2


def _serve(map_file: Path, speed: float) -> tuple[subprocess.Popen[str], int]:
    proc = subprocess.Popen([*ARK, "serve", "--world", str(map_file), "--start", "Start", "--port", "0",
                             "--speed", str(speed)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    line = proc.stdout.readline()
    assert line.startswith("serving on "), line + (proc.stderr.read() if proc.stderr else "")
    return proc, int(line.rsplit(":", 1)[1])


def test_run_against_a_server(map_file: Path) -> None:
    """EXEC-8, PROTO-1: ``ark run --connect`` drives ``ark serve`` over TCP to SUCCESS."""
    proc, port = _serve(map_file, 25.0)
    try:
        done = subprocess.run([*ARK, "run", str(map_file), "--to", "Goal", "--connect", f"127.0.0.1:{port}",
                               "--time-scale", "25", "--json"], capture_output=True, text=True, timeout=120)
    finally:
        proc.kill()
        proc.wait(10)
    assert done.returncode == 0, done.stdout + done.stderr
    assert json.loads(done.stdout)["outcome"] == "SUCCESS"


def test_server_killed_mid_task(map_file: Path, tmp_path: Path) -> None:
    """EXEC-7: killing the server mid-task makes ``ark run`` end with a clear failure (exit 1), never hang."""
    proc, port = _serve(map_file, 2.0)
    log = tmp_path / "events.jsonl"
    runner = subprocess.Popen([*ARK, "run", str(map_file), "--to", "Goal", "--connect", f"127.0.0.1:{port}",
                               "--time-scale", "2", "--timeout", "2", "--log", str(log)], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (log.exists() and '"subgoals"' in log.read_text()):
        time.sleep(0.1)  # wait until the task is under way: the goals have been sent
    time.sleep(0.5)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(10)
    start = time.monotonic()
    out, err = runner.communicate(timeout=30)
    assert runner.returncode == 1, out + err
    assert "FAILED" in out + err and "lost" in out + err
    assert time.monotonic() - start < 15


def test_serve_bad_input_exits_2(tmp_path: Path) -> None:
    """PROTO-7: ``ark serve`` on a missing map or a bad option exits 2 with a message."""
    assert main(["serve", "--world", str(tmp_path / "none.ark"), "--port", "0"]) == 2
    assert main(["serve", "--world", str(tmp_path / "none.ark"), "--port", "70000"]) == 2


def _walk() -> list[tuple[float, float]]:
    from ark.executor.demo import demo_scenario
    from ark.types import Pose

    return [tuple(p) for p in demo_scenario(None, Pose(0.0, 0.0, 0.0)).people[0].path]


def _events_path(log: Path) -> list[list[float]]:
    """The polled robot poses of the event log's status and subgoal events, as (t, x, y) rows."""
    rows = [json.loads(line) for line in log.read_text().splitlines()]
    return [[r["t"], r["pose"][0], r["pose"][1]] for r in rows if "pose" in r]


def _polylines_cross(a: list[tuple[float, float]], b: list[tuple[float, float]]) -> bool:
    def side(p: tuple[float, float], q: tuple[float, float], r: tuple[float, float]) -> float:
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    return any(side(a0, a1, b0) * side(a0, a1, b1) < 0 and side(b0, b1, a0) * side(b0, b1, a1) < 0
               for a0, a1 in itertools.pairwise(a) for b0, b1 in itertools.pairwise(b))


def test_demo_writes_its_outputs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """EXEC-17: the demo succeeds with one replan around hall_fire_door and writes figure, log and report; on
    the way avoid and door transit act, and the walker's diagonal crosses the robot's path, all without a
    contact. (Whether escape also acts at the railing's tip hinges on centimetres of the wait pose at the
    fire door, so it is reported, not asserted; escape itself is tested in tests/reactive and tests/sim.)"""
    from ark.executor.demo import run_demo

    assert run_demo(tmp_path / "out") == 0
    out = tmp_path / "out"
    for name in ("figure.png", "events.jsonl", "report.md", "report.json"):
        assert (out / name).stat().st_size > 0
    report = json.loads((out / "report.json").read_text())
    assert report["outcome"] == "SUCCESS"
    assert [b["door"] for b in report["blockages"]] == ["hall_fire_door"]
    assert report["recoveries"] == []  # no stall on the way: the replan's turn in the hallway is clean
    assert all(e["map_range"] > e["range"] for e in report["blockages"][0]["evidence"])
    assert report["first_plan"]["certificate"]["checked"] is True
    assert report["contacts"] == 0
    assert report["winners"].get("avoid", 0) > 0 and report["winners"].get("door_transit", 0) > 0
    assert "avoid" in (out / "report.md").read_text()
    assert _polylines_cross(_walk(), [tuple(p[1:3]) for p in _events_path(out / "events.jsonl")])
    assert report["total_wall_s"] < 60
    assert "SUCCESS" in capsys.readouterr().out


def test_serve_a_scenario_speaks_the_protocol(tmp_path: Path) -> None:
    """PROTO-1: ``ark serve --scenario`` puts the robot at the scenario's start and answers over TCP."""
    from ark.executor.client import RemoteReactive

    scenario = tmp_path / "scenario.json"
    york = Path(__file__).resolve().parents[2] / "maps" / "york-lab.ark"
    scenario.write_text(json.dumps({"map": str(york), "start": [33.4, 17.0, -90], "goals": [[35.0, 15.45]],
                                    "railings": [{"name": "r", "start": [35.8, 16.4], "end": [36.6, 17.4]}]}))
    proc = subprocess.Popen([*ARK, "serve", "--scenario", str(scenario), "--port", "0", "--speed", "5"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        assert line.startswith("serving on "), line
        with RemoteReactive("127.0.0.1", int(line.rsplit(":", 1)[1]), timeout=5.0) as link:
            pose = link.getpos()
            assert (round(pose.x, 3), round(pose.y, 3)) == (33.4, 17.0)
            t0 = link.now()
            time.sleep(0.3)
            assert link.now() > t0  # the simulation runs behind the server
    finally:
        proc.kill()
        proc.wait(10)


def test_york_hallway_turn_after_the_fire_door(capsys: pytest.CaptureFixture[str]) -> None:
    """EXEC-11, EXEC-20, EXEC-21: RoboticsLab -> Jenkin on the bundled map: the fire door (shut in the world) is the
    one blockage, made from the echoes on its line; after it the robot turns round in the 1.8 m hallway and goes
    through the common room with no stall and no other blockage; --permanent-blockages keeps the door for good."""
    york = Path(__file__).resolve().parents[2] / "maps" / "york-lab.ark"
    code = main(["run", str(york), "--from", "RoboticsLab", "--to", "Jenkin", "--json", "--permanent-blockages"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and report["outcome"] == "SUCCESS", report["reason"]
    assert [(b["kind"], b["door"], b["expires_at"]) for b in report["blockages"]] == [
        ("door", "hall_fire_door", None)]
    assert report["recoveries"] == []
    assert all(abs(e["at"][0] - 32.0) < 0.25 for e in report["blockages"][0]["evidence"])
