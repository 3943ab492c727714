"""Task-level fuzzing: generated tasks, the ground-truth oracle and its classes, campaigns, corpus and replay."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ark.executor.tasks as tasks_module
from ark.cli import main
from ark.errors import InvalidArgument
from ark.executor.supervisor import Outcome
from ark.executor.task import TaskRun
from ark.executor.tasks import (
    COUNTEREXAMPLES,
    GroundTruth,
    TaskTally,
    free_cells,
    judge,
    replay_task,
    run_task_campaign,
    run_task_chunk,
    sensing_berth,
    true_world,
)
from ark.params import load as load_params
from ark.planner.api import plan
from ark.sim.scenario import Box, DoorSchedule, Person, Scenario, scenario_to_json
from ark.sim.strategies import floorplans, tasks
from ark.world.model import Door, Wall, World

P = load_params()
FEW = settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck), database=None)


def _room(w: float = 5.0, h: float = 3.0, *, partition: str | None = None) -> World:
    """A ``w`` x ``h`` room; with ``partition`` (a door state) a wall across it at x = w/2 with a 1 m door."""
    c = ((0.0, 0.0), (w, 0.0), (w, h), (0.0, h))
    walls = [Wall(f"wall{i}", c[i], c[(i + 1) % 4]) for i in range(4)]
    doors: tuple[Door, ...] = ()
    if partition is not None:
        x = w / 2
        walls += [Wall("lower", (x, 0.0), (x, 1.0)), Wall("upper", (x, 2.0), (x, h))]
        doors = (Door("door", (x, 1.0), (x, 2.0), partition),)  # type: ignore[arg-type]
    return World("room", (0.0, w), (0.0, h), obstacles=tuple(walls), doors=doors)


def _task(world: World, start: tuple[float, float, float], goal: tuple[float, float], **extra: Any) -> Scenario:
    return Scenario(start=start, goal=(goal[0], goal[1], None), world=world, metric="clearance", **extra)


# --- the strategies -------------------------------------------------------------------------------------------

def test_task_strategy_bounds_are_validated_eagerly() -> None:
    """SIM-TASK-1: bad bounds raise InvalidArgument when the strategy is built, before anything is drawn."""
    for bad in ({"min_rooms": 0}, {"max_rooms": 7}, {"min_rooms": 3, "max_rooms": 2}, {"max_boxes": -1},
                {"max_people": -1}, {"max_railings": -1}):
        with pytest.raises(InvalidArgument):
            tasks(**bad)
    with pytest.raises(InvalidArgument):
        floorplans(min_rooms=2, max_rooms=1)
    with pytest.raises(InvalidArgument):
        run_task_campaign(1, max_rooms=0, corpus=None)


@FEW
@given(st.data())
def test_tasks_are_well_formed(data: st.DataObject) -> None:
    """SIM-TASK-1: start and goal 1 m apart, clear and inside the plan; static tasks have no people or schedules;
    every door's open pocket stays in its own wall; people walk inside the plan no faster than person_speed."""
    static = data.draw(st.booleans())
    s = data.draw(tasks(moving=not static, doors=not static))
    w = s.world
    assert w is not None and s.goal is not None and not s.goals and s.metric == "clearance"
    assert isinstance(s.start, tuple) and isinstance(s.goal, tuple)
    (sx, sy, _), (gx, gy, _) = s.start, s.goal
    assert math.dist((sx, sy), (gx, gy)) >= 1.0
    for x, y in ((sx, sy), (gx, gy)):
        e = 0.4 - 1e-9  # decimetres in binary
        assert w.x_range[0] + e <= x <= w.x_range[1] - e and w.y_range[0] + e <= y <= w.y_range[1] - e
    if static:
        assert not s.people and not s.doors
    for p in s.people:
        assert p.speed <= P.person_speed
        assert all(w.x_range[0] <= x <= w.x_range[1] and w.y_range[0] <= y <= w.y_range[1] for x, y in p.path)
    for d in w.doors:
        (ax, ay), (bx, by) = d.start, d.end
        pocket = (ax - (bx - ax), ay - (by - ay))  # where an open door's panel slides to
        assert w.x_range[0] <= pocket[0] and w.y_range[0] <= pocket[1]
        others = [o for o in w.doors if o is not d]
        assert all(not (min(o.start[0], o.end[0]) < ax and max(o.start[0], o.end[0]) > pocket[0]
                        and o.start[1] == ay == o.end[1]) for o in others)


@settings(max_examples=8, deadline=None, suppress_health_check=list(HealthCheck), database=None)
@given(floorplans(max_rooms=2))
def test_floorplans_connect_every_area_with_their_doors_open(world: World) -> None:
    """SIM-TASK-1: with every door open, the planner joins the corridor to each room."""
    opened = dataclasses.replace(world, doors=tuple(dataclasses.replace(d, state="open") for d in world.doors))
    corridor = (0.5, min(d.start[1] for d in world.doors if d.name.startswith("door")) / 2)
    for d in world.doors:
        if d.name.startswith("door"):  # each room's centre, above its corridor door
            room = ((d.start[0] + d.end[0]) / 2, (world.y_range[1] + d.start[1]) / 2)
            assert plan(opened, corridor, room).ok


# --- ground truth ---------------------------------------------------------------------------------------------

def test_free_cells_against_walls_boxes_and_people_in_time() -> None:
    """SIM-TASK-3: a cell is free when no true surface is within the radius (plus half a cell's diagonal); inside a
    box is not free; a person counts where they are at the blockage's time, not at the end."""
    world = _room()
    box = Box("box", (2.0, 1.5), (0.8, 0.8))
    walker = Person("walker", ((1.0, 2.5), (4.0, 2.5)), 0.5)
    truth = GroundTruth(world, _task(world, (0.5, 0.5, 0.0), (4.5, 0.5), boxes=(box,), people=(walker,)), P)
    early = truth.surfaces_at(0.0)
    reach = P.radius + 0.05 * math.sqrt(0.5)
    assert free_cells(((2.0, 1.5),), early, (box,), P.radius) == 0  # inside the box
    assert free_cells(((2.4 + reach - 0.01, 1.5),), early, (box,), P.radius) == 0  # just within reach
    assert free_cells(((2.4 + reach + 0.01, 1.5),), early, (box,), P.radius) == 1  # just beyond it
    assert free_cells(((0.1, 1.5),), early, (box,), P.radius) == 0  # by the wall
    assert free_cells(((2.5, 2.5),), early, (box,), P.radius) == 1  # the walker is still at x = 1
    later = truth.surfaces_at(3.0)  # 1.5 m further on: at x = 2.5
    assert free_cells(((2.5, 2.5),), later, (box,), P.radius) == 0
    assert free_cells((), later, (box,), P.radius) == 0


def test_true_world_is_what_the_simulator_holds() -> None:
    """SIM-TASK-2: the true world has every surface (boxes, people, door panels where they are), not the map's
    door states: a map-open door scheduled shut blocks the oracle, an unmodelled box shows up."""
    world = _room(partition="open")
    shut = DoorSchedule("door", ((0.0, "closed"),), speed=1.0)
    truth = GroundTruth(world, _task(world, (1.0, 1.5, 0.0), (4.0, 1.5), doors=(shut,)), P)
    assert plan(true_world(world, truth.surfaces_at(0.0)), (1.0, 1.5), (4.0, 1.5)).ok  # the door starts open
    closed = true_world(world, truth.surfaces_at(5.0))
    result = plan(closed, (1.0, 1.5), (4.0, 1.5))
    assert not result.ok and result.checked and result.certificate.kind == "unreachable"
    assert not closed.doors
    boxed = GroundTruth(world, _task(world, (1.0, 1.5, 0.0), (4.0, 1.5), boxes=(Box("b", (2.5, 1.5), (0.4, 1.2)),)), P)
    assert not plan(true_world(world, boxed.surfaces_at(0.0)), (1.0, 1.5), (4.0, 1.5)).ok


# --- judging whole tasks --------------------------------------------------------------------------------------

def test_an_open_room_task_succeeds_near_its_lower_bound() -> None:
    """SIM-TASK-2: a straight task in an empty room is a success with a path, and its time ratio is at least the
    bound's (the robot cannot beat top speed) and not far above it."""
    j, run = judge(_task(_room(), (1.0, 1.5, 0.0), (4.0, 1.5)))
    assert run is not None and j.outcome == "SUCCESS" and j.verdict == "success" and j.path_exists
    assert j.lower_bound == pytest.approx(3.0 / P.max_speed, rel=0.02)
    assert j.time_ratio is not None and 0.95 <= j.time_ratio < 3.0
    assert j.phantoms == 0 and not j.counterexamples and j.contacts == {"sensed": 0, "unsensed": 0, "moving": 0}


def test_a_sealed_doorway_is_a_justified_failure() -> None:
    """SIM-TASK-2: an unmodelled box across the only doorway: the task cannot succeed, and the oracle's checked
    certificate says no path exists, so the failure is justified (whatever the executor blocked on the way)."""
    world = _room(partition="open")
    seal = Box("seal", (2.5, 1.5), (0.3, 1.3))
    j, run = judge(_task(world, (1.0, 1.5, 0.0), (4.0, 1.5), boxes=(seal,)))
    assert j.outcome != "SUCCESS" and j.verdict == "justified"
    assert not j.path_exists and j.checked and j.certificate == "unreachable" and j.oracle == "unreachable"
    assert "unjustified" not in j.counterexamples
    assert run is not None and run.result.replans  # the robot met the seal and replanned


def test_replans_record_the_cells_their_blockage_occupied() -> None:
    """EXEC-TASK-1: each replan's ``blocked_xy`` are the centres of exactly the cells its blockage made
    occupied: free in the grid before, occupied in the grid its new route was planned on."""
    world = _room(partition="open")
    seal = Box("seal", (2.5, 1.5), (0.3, 1.3))
    # permanent blockages: each grid then holds every earlier one (an expiring one would leave it again)
    _, run = judge(_task(world, (1.0, 1.5, 0.0), (4.0, 1.5), boxes=(seal,)), blockages="permanent")
    assert run is not None and run.result.replans
    before = run.planner.grid
    for r in run.result.replans:
        after = r.route.result.grid
        assert r.blocked_xy and r.expires_at is None
        cells = {after.cell_of(x, y) for x, y in r.blocked_xy}
        assert len(cells) == len(r.blocked_xy)
        assert all(after.occupied[c] and not before.occupied[c] for c in cells if c is not None)
        assert int((after.occupied & ~before.occupied).sum()) == len(cells)
        before = after
    assert run.result.recoveries == ()


def _doctored(monkeypatch: pytest.MonkeyPatch, change: Any) -> None:
    """Make the executor's result what ``change(result)`` returns (to judge outcomes the executor avoids)."""
    real = tasks_module.run_in_process

    def fake(*args: Any, **kwargs: Any) -> TaskRun:
        run = real(*args, **kwargs)
        return dataclasses.replace(run, result=change(run.result))

    monkeypatch.setattr(tasks_module, "run_in_process", fake)


def test_a_failure_with_a_path_is_unjustified(monkeypatch: pytest.MonkeyPatch) -> None:
    """SIM-TASK-2: a task the executor gives up on in an empty room is an unjustified failure, noted as such."""
    _doctored(monkeypatch, lambda r: dataclasses.replace(r, outcome=Outcome.CANNOT_COMPLETE, reason="gave up"))
    j, _ = judge(_task(_room(), (1.0, 1.5, 0.0), (4.0, 1.5)))
    assert j.verdict == "unjustified" and j.path_exists and j.counterexamples == ("unjustified",)
    assert "gave up" in j.notes[0] and j.time_ratio is None


def test_unjustified_failures_are_split_by_the_sensing_berth(monkeypatch: pytest.MonkeyPatch) -> None:
    """SIM-TASK-2: an unjustified failure is planned again with the footprint widened by the sonar's minimum range:
    a doorway a box narrows to 0.45 m (wider than the robot, too narrow for its sonars to stay out of blanking)
    has no path at that berth; the open doorway has one."""
    _doctored(monkeypatch, lambda r: dataclasses.replace(r, outcome=Outcome.CANNOT_COMPLETE, reason="gave up"))
    assert sensing_berth(P) == P.sonar_min_range
    gap = 2 * P.radius + 0.18  # between the footprint (0.27 m) and the berth's 0.57 m
    narrowed = Box("narrowing", (2.5, 1.0 + (1.0 - gap) / 2), (0.3, 1.0 - gap))
    world = _room(partition="open")
    j, _ = judge(_task(world, (1.0, 1.5, 0.0), (4.0, 1.5), boxes=(narrowed,)))
    assert j.verdict == "unjustified" and j.path_exists and j.within_berth is False
    assert "none with the 0.15 m sensing berth" in j.notes[0]
    j, _ = judge(_task(world, (1.0, 1.5, 0.0), (4.0, 1.5)))
    assert j.verdict == "unjustified" and j.within_berth is True and "one with the" in j.notes[0]
    tally = TaskTally()
    tally.add(j)
    assert tally.to_json()["unjustified_within_berth"] == 1


def test_a_blockage_in_open_floor_is_a_phantom(monkeypatch: pytest.MonkeyPatch) -> None:
    """SIM-TASK-3: a replan whose blocked cells all lie in free floor is phantom; one on the wall is not; one
    from the wall into the floor overreaches (its free cells are counted) without being phantom; a phantom that
    lapses is counted apart from one the map keeps for good."""
    on_wall = SimpleNamespace(t=1.0, cause="BLOCKED", blocked_xy=((2.0, 0.05), (2.05, 0.05)), expires_at=None)
    in_floor = SimpleNamespace(t=2.0, cause="segment timeout", blocked_xy=((2.5, 1.5), (2.55, 1.5)), expires_at=None)
    across = SimpleNamespace(t=3.0, cause="BLOCKED", blocked_xy=((2.0, 0.05), (2.0, 1.0)), expires_at=None)
    lapsing = SimpleNamespace(t=4.0, cause="BLOCKED", blocked_xy=((3.0, 1.5),), expires_at=64.0)
    _doctored(monkeypatch, lambda r: dataclasses.replace(r, replans=(on_wall, in_floor, across, lapsing)))
    j, _ = judge(_task(_room(), (1.0, 1.5, 0.0), (4.0, 1.5)))
    assert j.verdict == "success" and j.blockages == 4 and j.phantoms == 2 and j.overreaching == 1
    assert j.permanent_phantoms == 1 and j.to_json()["permanent_phantoms"] == 1
    assert j.blocked_cells == 7 and j.phantom_cells == 4 and j.counterexamples == ("phantom",)
    assert "t=2.0 s (segment timeout)" in j.notes[0]
    tally = TaskTally()
    tally.add(j)
    assert tally.to_json()["permanent_phantom_blockages"] == 1 and tally.to_json()["phantom_blockages"] == 2


def test_an_executor_that_raises_is_a_crash_not_the_end(monkeypatch: pytest.MonkeyPatch) -> None:
    """SIM-TASK-2: an exception from the executor is recorded as a CRASHED outcome and the crash counterexample."""
    def boom(*args: Any, **kwargs: Any) -> TaskRun:
        raise IndexError("tuple index out of range")

    monkeypatch.setattr(tasks_module, "run_in_process", boom)
    j, run = judge(_task(_room(), (1.0, 1.5, 0.0), (4.0, 1.5)))
    assert run is None and j.outcome == "CRASHED" and j.path_exists and j.verdict == "unjustified"
    assert j.counterexamples == ("crash", "unjustified")
    assert "IndexError" in j.notes[0]


def test_a_goal_list_is_not_a_task() -> None:
    """SIM-TASK-2: judging needs one planner goal."""
    with pytest.raises(InvalidArgument):
        judge(Scenario(start=(1.0, 1.5, 0.0), goals=((4.0, 1.5, None),), world=_room()))


# --- campaigns ------------------------------------------------------------------------------------------------

def _consistent(doc: dict[str, Any]) -> None:
    """The classes of a campaign summary add up."""
    n = doc["tasks"]
    v, o, cx = doc["verdicts"], doc["outcomes"], doc["counterexamples"]
    assert sum(v.values()) == sum(o.values()) == n > 0
    assert v["success"] == o["SUCCESS"]
    assert v["unjustified"] <= doc["with_path"] <= n
    assert v["justified"] <= n - doc["with_path"]  # justified: no path
    assert cx["unjustified"] == v["unjustified"] and cx["phantom"] == doc["phantom_tasks"]
    assert cx["crash"] == o["CRASHED"] and cx["sensed-contact"] <= doc["contacts"]["sensed"]
    assert doc["phantom_tasks"] <= doc["phantom_blockages"]
    assert doc["phantom_blockages"] + doc["overreaching_blockages"] <= doc["blockages"]
    assert doc["phantom_cells"] <= doc["blocked_cells"]
    assert doc["time_ratio"]["n"] <= v["success"]
    rate = doc["success_rate_with_path"]
    assert rate is None or 0.0 <= rate <= 1.0
    assert doc["throughput"] > 0 and doc["robot_hours"] >= 0 and doc["executor_seconds_per_task"] > 0


def test_bench_small_mode_is_self_consistent(tmp_path: Path) -> None:
    """SIM-TASK-4, SIM-TASK-5: the bench's campaigns in small mode: the classes add up, each shrunk
    counterexample lands in the corpus and replays as a counterexample of the kind it was written for, and the
    report names every target."""
    from bench.bench_tasks import campaigns, report

    docs = campaigns(5, 5, corpus=str(tmp_path), max_rooms=1, shrink_runs=1)
    assert set(docs) == {"static", "mixed"}
    for doc in docs.values():
        _consistent(doc)
        assert len(doc["corpus"]) == len(doc["failures"]) <= 1  # one chunk of five: at most one counterexample
    text = report(docs)
    assert "unjustified failures = 0" in text and ">= 98 %" in text and "sensed contacts = 0" in text
    for path in (p for d in docs.values() for p in d["corpus"]):
        kind = Path(path).name.removeprefix("task-")
        j, _ = replay_task(path)
        assert any(kind.startswith(k) for k in j.counterexamples), (path, j.notes)
        assert kind.startswith(json.loads(Path(path).read_text(encoding="utf-8"))["comment"][0].split(":")[0])


def test_task_campaign_counts_the_same_in_process_over_workers_and_on_dask(monkeypatch: pytest.MonkeyPatch) -> None:
    """SIM-TASK-4: the same tally in process, over two worker processes and on a Dask cluster (two chunks)."""
    monkeypatch.setattr(tasks_module, "TASK_CHUNK", 1)  # two tasks, two chunks

    def tally(**how: Any) -> dict[str, Any]:
        doc = run_task_campaign(2, seed=4, static=True, corpus=None, max_rooms=1, shrink_runs=0, **how).to_json()
        timings = ("wall_seconds", "throughput", "corpus", "executor_seconds_per_task")
        return {k: v for k, v in doc.items() if k not in timings}

    one = tally()
    assert one == tally(workers=2)
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        assert tally(scheduler=cluster.scheduler_address) == one


def test_a_chunk_shrinks_its_counterexample(monkeypatch: pytest.MonkeyPatch) -> None:
    """SIM-TASK-4: with every task made to fail, a chunk still counts every task and shrinks the first failure to a
    smaller task that fails the same way (written with its notes, the shrunk kind first)."""
    _doctored(monkeypatch, lambda r: dataclasses.replace(r, outcome=Outcome.FAILED, reason="doctored"))
    chunk = run_task_chunk(7, 2, static=True, max_rooms=1, shrink_runs=2)
    assert chunk.tally.tasks == 2 and chunk.failure is not None
    comment = chunk.failure["comment"]
    assert comment[0].split(":")[0] in COUNTEREXAMPLES and "not shrunk" not in " ".join(comment)
    assert chunk.failure["goal"] and chunk.failure["world"]


# --- the command line -----------------------------------------------------------------------------------------

def test_fuzz_tasks_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    """SIM-TASK-4: ``ark fuzz --tasks`` prints the classes (JSON or a table), replays a task file and judges it,
    and refuses options that do not go together with exit 2."""
    monkeypatch.setattr(tasks_module, "SHRINK_RUNS", 1)  # a counterexample, if any, is shrunk only a little
    code = main(["fuzz", "--tasks", "--static", "--examples", "2", "--seed", "3", "--corpus", str(tmp_path),
                 "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == (1 if doc["failures"] else 0) and doc["tasks"] == 2 and doc["mode"] == "static"
    task = tmp_path / "open-room.json"
    task.write_text(json.dumps(scenario_to_json(_task(_room(), (1.0, 1.5, 0.0), (4.0, 1.5)))), encoding="utf-8")
    assert main(["fuzz", "--tasks", "--replay", str(task), "--json"]) == 0
    replayed = json.loads(capsys.readouterr().out)
    assert replayed["verdict"] == "success" and replayed["counterexamples"] == []
    plot = tmp_path / "replay.png"
    assert main(["fuzz", "--tasks", "--replay", str(task), "--plot", str(plot)]) == 0
    assert "SUCCESS" in capsys.readouterr().out and plot.stat().st_size > 0
    assert main(["fuzz", "--tasks", "--replay", str(tmp_path / "missing.json")]) == 2
    assert main(["fuzz", "--static"]) == 2
    assert main(["fuzz", "--tasks", "--plot", str(plot)]) == 2
    assert main(["fuzz", "--tasks", "--controller", "x:y"]) == 2
    assert main(["fuzz", "--tasks", "--examples", "0"]) == 2
    capsys.readouterr()
    assert main(["fuzz", "--help"]) == 0
    assert "--replay" in capsys.readouterr().out
