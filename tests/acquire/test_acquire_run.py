"""Executing the acquisition task over the simulator, and ``ark run --acquire`` (ACQ-7..ACQ-10, TERM-1)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from acquire_worlds import free_standing_dial, room_behind_walls

from ark.cli import main
from ark.executor.acquire import run_acquire
from ark.executor.supervisor import Outcome
from ark.params import load as load_params
from ark.sim.camera import camera_sees
from ark.sim.scenario import Box, Scenario
from ark.types import Pose
from ark.world.printer import print_world
from ark.world.visibility import Camera

PARAMS = load_params()
CAMERA = Camera.from_params(PARAMS)


def test_acq_7_drive_stop_pan_tilt_and_the_simulator_confirms() -> None:
    """ACQ-7: over 1.2 m walls the robot drives round the screen, stops, slews the camera at its rates and the
    simulator's frustum test on the true world confirms the dial is in view; the report names the landmark, the
    pose, the pan and tilt and the time."""
    world = room_behind_walls(1.2)
    report, session = run_acquire(world, Pose(1.0, 3.0, 0.0), "dial", PARAMS, resolution=0.1)
    assert report.outcome is Outcome.SUCCESS, report.reason
    doc = report.to_json()
    assert doc["landmark"] == "dial" and doc["pose"] is not None and doc["pan_deg"] is not None
    assert report.pose is not None and report.true_pose is not None and report.pan is not None
    assert report.tilt is not None and report.tilt > 0  # looking up, over the wall
    assert camera_sees(world, session.scenario, report.time_s, report.true_pose, report.pan, report.tilt,
                       world.landmarks[0], CAMERA)
    assert not camera_sees(world, session.scenario, report.time_s, report.true_pose, report.pan + math.pi / 2,
                           report.tilt, world.landmarks[0], CAMERA)  # the frustum matters: look away, see nothing
    drove = report.rounds[0].robot_time
    assert report.time_s >= drove + CAMERA.slew_time(report.pan, report.tilt) - 1e-6
    assert report.plan is not None and report.plan.checked


def test_acq_8_sealed_room_cannot_with_a_checked_certificate() -> None:
    """ACQ-8: sealed by 2.5 m walls, the task ends CANNOT_COMPLETE at once, with the checked closed-set proof."""
    report, _ = run_acquire(room_behind_walls(2.5), Pose(1.0, 3.0, 0.0), "dial", PARAMS, resolution=0.1)
    assert report.outcome is Outcome.CANNOT_COMPLETE
    assert report.plan is not None and report.plan.checked and report.plan.certificate.kind == "unreachable"
    assert report.to_json()["certificate"]["checked"] is True


def test_acq_9_an_unmodelled_obstacle_hiding_the_dial_makes_the_robot_look_elsewhere() -> None:
    """ACQ-9: a tall box the map does not know stands between the first acquisition pose and the dial: the true-world
    check fails there, the robot moves on to another pose of the goal set and acquires the dial from it."""
    world = free_standing_dial()
    start = Pose(1.0, 1.0, 0.0)
    box = Box("crate", (3.3, 1.55), (0.3, 0.3))
    scenario = Scenario(start=(1.0, 1.0, 0.0), world=world, boxes=(box,), duration=600.0)
    report, session = run_acquire(world, start, "dial", PARAMS.replace(camera_range=3.0), scenario=scenario,
                                  resolution=0.1, metric="shortest")
    assert report.outcome is Outcome.SUCCESS, report.reason
    assert len(report.rounds) >= 2  # the first pose's view was blocked
    assert report.true_pose is not None and report.pan is not None and report.tilt is not None
    assert camera_sees(world, session.scenario, report.time_s, report.true_pose, report.pan, report.tilt,
                       world.landmarks[0], Camera.from_params(PARAMS.replace(camera_range=3.0)))


def test_term_1_a_landmark_never_in_view_ends_cannot_complete_in_finite_time() -> None:
    """TERM-1: with the dial boxed in by an unmodelled crate, no pose ever sees it: every round removes the cells
    round the pose reached from the goal set, until the planner certifies that no acquiring pose remains."""
    world = free_standing_dial()
    crate = Box("crate", (4.5, 2.0), (0.3, 0.3))
    scenario = Scenario(start=(1.0, 1.0, 0.0), world=world, boxes=(crate,), duration=600.0)
    params = PARAMS.replace(camera_range=1.0)
    report, _ = run_acquire(world, Pose(1.0, 1.0, 0.0), "dial", params, scenario=scenario, resolution=0.1,
                            metric="shortest")
    assert report.outcome is Outcome.CANNOT_COMPLETE, report.reason
    assert len(report.rounds) >= 2
    # the last plan's checked certificate: no acquiring pose reachable, or (after the blockages sensed round the
    # crate have closed in on the robot) no free cell to start from
    assert report.plan is not None and report.plan.checked
    assert report.plan.certificate.kind in ("unreachable", "endpoint")


@pytest.fixture(scope="module")
def room_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("maps") / "room.ark"
    path.write_text(print_world(room_behind_walls(1.2)), encoding="utf-8")
    return path


def test_acq_10_cli_exit_codes(room_file: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """ACQ-10: ``ark run --acquire`` exits 0 on SUCCESS (JSON report with the landmark, pose, pan, tilt, time), 2 on
    an unknown landmark (listing the known ones) or on --to with --acquire."""
    code = main(["run", str(room_file), "--from", "Start", "--acquire", "dial", "--resolution", "0.1", "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and doc["outcome"] == "SUCCESS" and doc["landmark"] == "dial"
    assert {"pose", "pan_deg", "tilt_deg", "time_s"} <= doc.keys()
    assert main(["run", str(room_file), "--from", "Start", "--acquire", "dial_9"]) == 2
    err = capsys.readouterr().err
    assert "dial_9" in err and "known: dial" in err and "Traceback" not in err
    assert main(["run", str(room_file), "--from", "Start", "--acquire", "dial", "--to", "Far"]) == 2
    assert main(["run", str(room_file), "--from", "Start"]) == 2


def test_acq_11_blockages_replan_as_for_place_goals() -> None:
    """ACQ-11: the acquisition planner adds a blockage exactly as the place planner does (same grid change, same
    cells removed) and plans round it to the goal set; the replan count keeps the free-cell bound."""
    from ark.executor.acquire import AcquireRoutePlanner
    from ark.executor.planning import GridRoutePlanner
    from ark.planner.grid import Grid

    world = room_behind_walls(1.2)
    grid = Grid.from_world(world, resolution=0.1, headings=16)
    inner = GridRoutePlanner.for_grid(grid, (1.0, 3.0), PARAMS)
    planner = AcquireRoutePlanner(inner, "dial", CAMERA)
    start = Pose(1.0, 3.0, math.pi / 2)
    route = planner.plan(start)
    assert route.ok and route.certificate["checked"]
    blocked, blockage = planner.stalled(start, route, 3)  # the cells ahead closed after three stalls here
    _, same = inner.stalled(start, route, 3)
    assert isinstance(blocked, AcquireRoutePlanner) and blockage == same and blockage.cells_removed > 0
    assert blocked.free_cells() == planner.free_cells() - blockage.cells_removed
    again = blocked.plan(start)
    assert again.ok and again.certificate["checked"] and again.poses != route.poses


def test_acq_7_the_demo_points_the_camera_at_dial_3(tmp_path: Path) -> None:
    """ACQ-7: the demo's dial-3 task on the industrial bay succeeds and writes its figure and report."""
    from ark.executor.acquire_demo import run_acquire_demo

    assert run_acquire_demo(tmp_path) == 0
    doc = json.loads((tmp_path / "acquire.json").read_text(encoding="utf-8"))
    assert doc["outcome"] == "SUCCESS" and doc["landmark"] == "dial_3" and doc["certificate"]["checked"]
    assert (tmp_path / "acquire.png").stat().st_size > 10_000


def test_exec_24_a_start_in_a_wall_is_refused_before_anything_runs() -> None:
    """EXEC-24: run_acquire checks its start as every other entry point does, with the same error."""
    from ark.errors import InvalidArgument

    world = room_behind_walls(1.2)
    with pytest.raises(InvalidArgument, match="start"):
        run_acquire(world, Pose(-1.0, 3.0, 0.0), "dial", PARAMS, resolution=0.1)
