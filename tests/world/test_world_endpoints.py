"""PLAN-11, EXEC-24: one start and goal check, the same bad-input message from plan, run, sim and serve."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ark.cli import main
from ark.errors import InvalidArgument
from ark.params import load as load_params
from ark.types import Pose
from ark.world.endpoints import check_endpoints, endpoint_problem, point_of
from ark.world.model import Cylinder, Door, Place, Wall, World
from ark.world.parser import load_world

ROOT = Path(__file__).resolve().parents[2]
YORK = str(ROOT / "maps" / "york-lab.ark")
IN_WALL = "start (37.5, 17) is in collision: the robot (radius 0.135 m) there overlaps wall 'lab_east_n'"

ROOM = World(
    "room",
    (0.0, 10.0),
    (0.0, 10.0),
    places=(Place("P", 5.0, 5.0),),
    obstacles=(Wall("w", (2.0, 0.0), (2.0, 10.0)), Cylinder("c", (8.0, 8.0), 0.5)),
    doors=(Door("shut", (4.0, 0.0), (4.0, 2.0), "closed"), Door("ajar", (6.0, 0.0), (6.0, 2.0), "open")),
)


def test_exec_19_endpoint_problem_cases() -> None:
    """EXEC-24: outside, overlapping a wall, a cylinder or a closed door is a problem; touching, open doors not."""
    r = 0.2
    assert endpoint_problem(ROOM, 5.0, 5.0, r, "start") is None
    assert endpoint_problem(ROOM, 2.2, 5.0, r, "start") is None  # touching the wall
    assert "overlaps wall 'w'" in str(endpoint_problem(ROOM, 2.1, 5.0, r, "goal"))
    assert "overlaps cylinder 'c'" in str(endpoint_problem(ROOM, 8.6, 8.0, r, "goal"))
    assert "overlaps closed door 'shut'" in str(endpoint_problem(ROOM, 4.1, 1.0, r, "start"))
    assert endpoint_problem(ROOM, 6.1, 1.0, r, "start") is None
    assert str(endpoint_problem(ROOM, 10.5, 1.0, r, "goal")).startswith("goal (10.5, 1) is outside the map")
    assert "outside" in str(endpoint_problem(ROOM, float("nan"), 1.0, r, "goal"))
    assert "outside" in str(endpoint_problem(ROOM, 1e308, 1.0, r, "goal"))
    with pytest.raises(InvalidArgument, match=r"^goal"):
        check_endpoints(ROOM, r, start=(5.0, 5.0), goal=(2.0, 5.0))
    check_endpoints(ROOM, r, start=None, goal=(5.0, 5.0))
    assert point_of(ROOM, "P") == (5.0, 5.0) and point_of(ROOM, "nowhere") is None
    assert point_of(ROOM, (1, 2, 90)) == (1.0, 2.0) and point_of(ROOM, Pose(3.0, 4.0, 0.0)) == (3.0, 4.0)


def test_exec_19_york_wall_start_is_bad_input_everywhere(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """EXEC-24, PLAN-11: a start inside a York wall exits 2 from plan, run, sim and serve with one message."""
    assert endpoint_problem(load_world(YORK), 37.5, 17.0, load_params().radius, "start") == IN_WALL
    assert main(["plan", YORK, "--from", "37.5,17", "--to", "Jenkin"]) == 2
    assert IN_WALL in capsys.readouterr().err
    assert main(["run", YORK, "--from", "37.5,17", "--to", "Jenkin"]) == 2
    assert IN_WALL in capsys.readouterr().err
    assert main(["serve", "--world", YORK, "--start", "37.5,17", "--port", "0"]) == 2
    assert IN_WALL in capsys.readouterr().err
    scenario = tmp_path / "wall.json"
    scenario.write_text(json.dumps({"map": YORK, "start": [37.5, 17.0, 0.0], "goal": "Jenkin"}), encoding="utf-8")
    assert main(["sim", str(scenario)]) == 2
    err = capsys.readouterr().err
    assert IN_WALL in err and "start:" in err
    scenario.write_text(json.dumps({"map": YORK, "start": "RoboticsLab", "goal": [0.0, 0.0, 0.0]}), encoding="utf-8")
    assert main(["sim", str(scenario)]) == 2
    assert "goal: goal (0, 0) is outside the map" in capsys.readouterr().err


def test_exec_19_api_entry_points_refuse_bad_endpoints() -> None:
    """EXEC-24: the Python entry points (run_in_process, run_over, SimSession.create) apply the same check."""
    from ark.executor.simsession import SimSession
    from ark.executor.task import run_in_process, run_over

    world, params = load_world(YORK), load_params()
    bad, good = Pose(37.5, 17.0, 0.0), Pose(26.5, 23.4, 0.0)
    with pytest.raises(InvalidArgument, match="in collision"):
        run_in_process(world, bad, good, params)
    with pytest.raises(InvalidArgument, match=r"^goal"):
        run_over(None, world, None, bad, params)  # type: ignore[arg-type]  # refused before the link is used
    with pytest.raises(InvalidArgument, match="in collision"):
        SimSession.create(world, params, bad)
