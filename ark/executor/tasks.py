"""Task-level fuzzing: whole navigation tasks through the whole executor, judged against ground truth.

A task (:func:`ark.sim.strategies.tasks`: a floor plan of rooms, a corridor and doors, a start and one goal,
unmodelled boxes, and unless static people and door schedules) runs through
:func:`ark.executor.task.run_in_process`: planner, supervisor, reactive layer and simulator. It is then judged
against what the simulator knows to be true (:func:`judge`):

* the **oracle** plans with ark's planner (``shortest`` metric, its certificate checked by the independent
  checker) from the start to the goal on the *true world* at the end of the task: every surface the simulator
  holds (the map's walls and pillars, the unmodelled boxes and railings, each person where they stand, each
  door's panel where it is), the map's door states left out;
* **success**: the executor ended SUCCESS; **justified**: it ended otherwise and the oracle's checked
  certificate says no path exists; **unjustified**: it ended otherwise though the oracle found a path;
* each unjustified failure is also planned again with the *sensing berth* (:func:`ark.params.sensing_berth`): the robot
  widened by the sonar's minimum range. A rim nearer than that to a surface blanks a sonar, and a blanked sonar
  holds the governor at speed 0 (it counts a reading in the blanking range as range 0), so a path only
  the bare footprint fits (a 0.5 m gap between a box and a jamb, for the bundled robot) is one the reactive
  layer can never drive. The verdict stays unjustified (the oracle's footprint is the robot's); the split says
  which failures a better executor could still turn into successes (``within_berth``);
* orthogonally, a blockage (a replan's ``blocked_xy`` cells) is **phantom** when none of its cells has a true
  surface within the robot's radius (plus half a cell's diagonal, for rasterisation) at the time the blockage
  was added: it was put where there is nothing. One with some such cells *overreaches*: it closes free floor
  beside what it found. People and doors are replayed to that time in a fresh copy of the simulated world;
* contacts by class (SIM-8), recoveries, and the time to goal against the lower bound (the oracle's path
  length at ``max_speed``).

A campaign (:func:`run_task_campaign`) shares its chunks, workers, Dask scheduler and corpus with
:mod:`ark.sim.fuzz`. Each chunk first judges all its tasks (so every generated task is counted), then shrinks
its first counterexample (a sensed contact, an unjustified failure or a phantom blockage, in that order of
gravity) with Hypothesis under a budget of :data:`SHRINK_RUNS` tasks, and the result is written to the corpus
as scenario JSON. ``ark fuzz --tasks --replay FILE`` (:func:`replay_task`) runs such a file again and judges it;
``ark sim FILE`` runs only its reactive layer along the planned path.

The background replanner is off in these runs: it changes how soon a replan is ready, not which plan
(EXEC-6), and a sequential supervisor keeps each task reproducible from its seed for the shrinker.
"""

from __future__ import annotations

import contextlib
import math
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from hypothesis import given
from hypothesis import seed as hypothesis_seed
from hypothesis.errors import Flaky

from ark.errors import InvalidArgument
from ark.executor.supervisor import Outcome, SupervisorConfig
from ark.executor.task import TaskRun, run_in_process, target_pose
from ark.params import RobotParams, sensing_berth
from ark.params import load as load_params
from ark.planner.api import PlanResult, plan
from ark.sim.fuzz import check_campaign, chunk_settings, chunks, map_chunks, write_failure
from ark.sim.runner import classify_contacts
from ark.sim.scenario import Box, Scenario, load_scenario, scenario_to_json
from ark.sim.strategies import tasks
from ark.sim.world import SimWorld
from ark.types import Pose
from ark.world.model import Cylinder, Obstacle, Wall, World

__all__ = ["COUNTEREXAMPLES", "CRASHED", "MAX_REPLANS", "SHRINK_RUNS", "TASK_CHUNK", "GroundTruth", "Judgement",
           "TaskCampaign", "TaskChunk", "TaskTally", "free_cells", "judge", "replay_task", "run_task_campaign",
           "run_task_chunk", "sensing_berth", "summary_table", "true_world"]

COUNTEREXAMPLES = ("crash", "sensed-contact", "unjustified", "phantom")  # most serious first: a chunk shrinks that
CRASHED = "CRASHED"  # the outcome of a task whose executor raised
TASK_CHUNK = 5  # tasks per Hypothesis run
MAX_REPLANS = 12  # a task that needs more replans than this ends FAILED (and is judged like any failure)
SHRINK_RUNS = 24  # tasks the shrinker may run per counterexample (each one is a whole task)
VERDICTS = ("success", "justified", "unjustified")
RESOLUTION = 0.05  # m: the planning grid of the executor and of the oracle (``ark run``'s default)

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Judgement:
    """One task judged against ground truth (see the module docstring for each class)."""

    outcome: str  # the executor's: SUCCESS, CANNOT_COMPLETE or FAILED (or CRASHED: it raised)
    verdict: str  # success, justified or unjustified
    reason: str  # the executor's reason
    path_exists: bool  # the oracle found a path on the true world
    oracle: str  # the oracle's reason ("ok", "unreachable", "goal-in-collision", ...)
    certificate: str  # the oracle certificate's kind
    checked: bool  # the independent checker accepted the oracle's certificate
    lower_bound: float | None  # seconds: the oracle's path length at max_speed (None: no path)
    blockages: int
    phantoms: int  # blockages with no true surface within the robot's radius of any of their cells
    permanent_phantoms: int  # of those, the ones the map keeps for good (the rest lapse, EXEC-19, EXEC-21)
    overreaching: int  # blockages with some such free cells, but not only such
    blocked_cells: int
    phantom_cells: int  # cells of all blockages with nothing within the robot's radius
    recoveries: int
    contacts: dict[str, int]
    robot_time: float
    wall_time: float
    notes: tuple[str, ...] = ()  # one "kind: detail" line per counterexample found
    # for an unjustified failure with a path: whether the true world has one with the sensing berth too
    within_berth: bool | None = None

    @property
    def counterexamples(self) -> tuple[str, ...]:
        """The counterexample kinds this task shows, most serious first."""
        found = {n.split(":", 1)[0] for n in self.notes}
        return tuple(k for k in COUNTEREXAMPLES if k in found)

    @property
    def time_ratio(self) -> float | None:
        """Time to goal over the lower bound, for a success where the true world has a path."""
        if self.verdict != "success" or not self.lower_bound:
            return None
        return self.robot_time / self.lower_bound

    def to_json(self) -> dict[str, Any]:
        """JSON-ready form (``ark fuzz --tasks --replay FILE --json``)."""
        return {"outcome": self.outcome, "verdict": self.verdict, "reason": self.reason,
                "path_exists": self.path_exists, "oracle": self.oracle, "certificate": self.certificate,
                "checked": self.checked, "lower_bound_s": self.lower_bound, "time_ratio": self.time_ratio,
                "blockages": self.blockages, "phantoms": self.phantoms,
                "permanent_phantoms": self.permanent_phantoms, "overreaching": self.overreaching,
                "blocked_cells": self.blocked_cells,
                "phantom_cells": self.phantom_cells, "recoveries": self.recoveries, "contacts": self.contacts,
                "robot_time_s": self.robot_time, "wall_time_s": self.wall_time, "within_berth": self.within_berth,
                "counterexamples": list(self.counterexamples), "notes": list(self.notes)}


def _surfaces(sim: SimWorld) -> tuple[FloatArray, FloatArray]:
    """Copies of every surface in ``sim`` now: segments ``(N, 4)`` and circles ``(M, 3)``, robot excluded."""
    segments, circles, _, _ = sim.sonar_arrays()
    return segments.copy(), circles.copy()


def true_world(world: World, surfaces: tuple[FloatArray, FloatArray]) -> World:
    """The world as it truly is: one wall per surface segment, one pillar per surface circle, no doors.

    ``surfaces`` are the simulator's (``SimWorld.sonar_arrays``): thick walls and doors as the two sides and
    two end circles of their capsules, boxes as their edges, people as circles. The map's places are kept.
    """
    segments, circles = surfaces
    items: list[Obstacle] = [Wall(f"surface{i}", (float(s[0]), float(s[1])), (float(s[2]), float(s[3])))
                             for i, s in enumerate(segments)]
    items += [Cylinder(f"round{i}", (float(c[0]), float(c[1])), float(c[2])) for i, c in enumerate(circles) if c[2] > 0]
    return World("truth", world.x_range, world.y_range, obstacles=tuple(items), places=world.places)


def _clearance(points: FloatArray, surfaces: tuple[FloatArray, FloatArray], boxes: tuple[Box, ...]) -> FloatArray:
    """Distance from each point ``(K, 2)`` to the nearest true surface (0 inside a box or a circle)."""
    segments, circles = surfaces
    px, py = points[:, 0:1], points[:, 1:2]
    best = np.full(len(points), math.inf)
    if len(segments):
        x0, y0, x1, y1 = (segments[:, i] for i in range(4))
        dx, dy = x1 - x0, y1 - y0
        n = dx * dx + dy * dy
        t = np.clip(((px - x0) * dx + (py - y0) * dy) / np.where(n > 0, n, 1.0), 0.0, 1.0)
        best = np.minimum(best, np.hypot(px - (x0 + t * dx), py - (y0 + t * dy)).min(axis=1))
    if len(circles):
        gap = np.hypot(px - circles[:, 0], py - circles[:, 1]) - circles[:, 2]
        best = np.minimum(best, np.maximum(gap, 0.0).min(axis=1))
    for box in boxes:  # a convex polygon, counter-clockwise: inside when left of every edge
        corners = box.corners()
        inside = np.ones(len(points), dtype=bool)
        for (ax, ay), (bx, by) in zip(corners, corners[1:] + corners[:1], strict=True):
            inside &= ((bx - ax) * (points[:, 1] - ay) - (by - ay) * (points[:, 0] - ax)) >= 0
        best = np.where(inside, 0.0, best)
    return best


def free_cells(cells: tuple[tuple[float, float], ...], surfaces: tuple[FloatArray, FloatArray],
               boxes: tuple[Box, ...], radius: float) -> int:
    """How many of the grid ``cells`` (centres) have no true surface within ``radius`` plus half a cell's
    diagonal (a surface anywhere in a cell may have made it occupied): the phantom cells of a blockage."""
    if not cells:
        return 0
    reach = radius + RESOLUTION * math.sqrt(0.5)
    return int((_clearance(np.array(cells, dtype=np.float64), surfaces, boxes) > reach).sum())


class GroundTruth:
    """A fresh copy of a task's simulated world, stepped as the robot's run stepped it, without the robot.

    People and scheduled doors move on their own (the robot never moves them), so this holds exactly where
    they were at any cycle of the run.
    """

    def __init__(self, world: World, scenario: Scenario, params: RobotParams) -> None:
        self.sim = SimWorld(world, scenario)
        self.steps = max(1, scenario.substeps)
        self.dt = params.control_period / self.steps  # what SimRobot.wait steps per control period

    def surfaces_at(self, t: float) -> tuple[FloatArray, FloatArray]:
        """Every true surface at robot time ``t`` (times must not decrease from call to call)."""
        while self.sim.time < t - 1e-9:
            for _ in range(self.steps):
                self.sim.step(self.dt)
        return _surfaces(self.sim)


def _oracle(world: World, surfaces: tuple[FloatArray, FloatArray], start: Pose, goal: Pose,
            margin: float = 0.0) -> PlanResult:
    """The oracle: the shortest certified plan from ``start`` to ``goal`` on the true world of ``surfaces`` for the
    footprint widened by ``margin``."""
    return plan(true_world(world, surfaces), (start.x, start.y), (goal.x, goal.y), metric="shortest",
                resolution=RESOLUTION, margin=margin)


def _crashed(scenario: Scenario, world: World, start: Pose, goal: Pose, p: RobotParams, wall: float,
             notes: list[str]) -> Judgement:
    """The judgement of a task whose executor raised: judged on the world as it was at the start."""
    oracle = _oracle(world, _surfaces(SimWorld(world, scenario)), start, goal)
    verdict = "unjustified" if oracle.ok or not oracle.checked else "justified"
    if verdict == "unjustified":
        notes.append("unjustified: the executor raised though the true world has a path" if oracle.ok else
                     "unjustified: the executor raised; the oracle's no-path certificate was rejected")
    return Judgement(outcome=CRASHED, verdict=verdict,
                     reason=notes[0], path_exists=oracle.ok, oracle=oracle.reason,
                     certificate=oracle.certificate.kind, checked=oracle.checked,
                     lower_bound=oracle.length_m / p.max_speed if oracle.ok else None, blockages=0, phantoms=0,
                     permanent_phantoms=0, overreaching=0, blocked_cells=0, phantom_cells=0, recoveries=0,
                     contacts={"sensed": 0, "unsensed": 0, "moving": 0}, robot_time=0.0, wall_time=wall,
                     notes=tuple(notes))


def judge(scenario: Scenario, params: RobotParams | None = None, *, max_replans: int = MAX_REPLANS,
          log_path: str | Path | None = None, blockages: str = "transient") -> tuple[Judgement, TaskRun | None]:
    """Run ``scenario`` as a task through the whole executor and judge it against ground truth.

    ``scenario`` needs one planner goal (``goal``); it runs with its own metric, the background replanner
    off, at most ``max_replans`` replans, and ``blockages`` (``transient`` or ``permanent``, see
    :class:`~ark.executor.supervisor.SupervisorConfig`). Returns the judgement and the executor's run (for plots
    and logs), or None when the executor raised: that is judged a ``CRASHED`` outcome, the ``crash``
    counterexample, on the world as it was at the start.
    """
    p = params if params is not None else load_params()
    if scenario.goal is None:
        raise InvalidArgument("a task needs one planner goal ('goal'), not a goal list ('goals')")
    world = scenario.resolve_world()
    start = target_pose(world, scenario.start, "start")
    goal = target_pose(world, scenario.goal, "goal")
    config = SupervisorConfig(concurrent=False, max_replans=max_replans, blockages=blockages)
    t0 = time.perf_counter()
    try:
        run: TaskRun | None = run_in_process(world, start, goal, p, scenario=scenario, metric=scenario.metric,
                                             resolution=RESOLUTION, config=config, log_path=log_path)
    except Exception as exc:  # an executor that raises is a finding to record, not the end of the campaign
        run, crash = None, f"{type(exc).__name__}: {exc}"
    wall = time.perf_counter() - t0
    notes: list[str] = []
    contacts = {"sensed": 0, "unsensed": 0, "moving": 0}
    if run is None:
        notes.append(f"crash: the executor raised {crash}")
        return _crashed(scenario, world, start, goal, p, wall, notes), None
    result, sim = run.result, run.session.sim
    end = _surfaces(sim)
    oracle = _oracle(world, end, start, goal)
    for c in classify_contacts(sim, run.session.robot, p):
        contacts[c.cls] += 1
        if c.cls == "sensed":
            notes.append(f"sensed-contact: touched {c.kind} {c.obstacle!r} at t={c.time:.2f} s, v={c.v:.3f} m/s")
    within_berth: bool | None = None
    if result.outcome is Outcome.SUCCESS:
        verdict = "success"
    elif oracle.ok:
        verdict = "unjustified"
        within_berth = _oracle(world, end, start, goal, sensing_berth(p)).ok
        berth = "one" if within_berth else "none"
        notes.append(f"unjustified: {result.outcome.value} ({result.reason}) though the true world has a "
                     f"{oracle.length_m:.2f} m path ({berth} with the {sensing_berth(p):.2f} m sensing berth)")
    else:
        # no path, and the certificate is the evidence; a certificate the checker rejects proves nothing
        verdict = "justified" if oracle.checked else "unjustified"
        if not oracle.checked:
            notes.append(f"unjustified: {result.outcome.value}; the oracle's no-path certificate was rejected")
    replay = GroundTruth(world, scenario, p) if scenario.people or scenario.doors else None
    phantoms = permanent = overreaching = blocked = phantom_cells = 0
    for r in result.replans:
        if not r.blocked_xy:
            continue
        truth = replay.surfaces_at(r.t) if replay is not None else end
        free = free_cells(r.blocked_xy, truth, scenario.boxes, p.radius)
        blocked += len(r.blocked_xy)
        phantom_cells += free
        if free == len(r.blocked_xy):
            phantoms += 1
            permanent += r.expires_at is None
            notes.append(f"phantom: the blockage at t={r.t:.1f} s ({r.cause}) has nothing within {p.radius:.3f} m "
                         f"of any of its {free} cells")
        elif free:
            overreaching += 1
    judgement = Judgement(
        outcome=result.outcome.value, verdict=verdict, reason=result.reason, path_exists=oracle.ok,
        oracle=oracle.reason, certificate=oracle.certificate.kind, checked=oracle.checked,
        lower_bound=oracle.length_m / p.max_speed if oracle.ok else None, blockages=len(result.replans),
        phantoms=phantoms, permanent_phantoms=permanent, overreaching=overreaching, blocked_cells=blocked,
        phantom_cells=phantom_cells, recoveries=len(result.recoveries),
        contacts=contacts, robot_time=result.robot_time, wall_time=wall, notes=tuple(notes),
        within_berth=within_berth)
    return judgement, run


@dataclass
class TaskTally:
    """Counts over judged tasks; two tallies add up (chunks into a campaign)."""

    tasks: int = 0
    verdicts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(VERDICTS, 0))
    outcomes: dict[str, int] = field(default_factory=lambda: {o.value: 0 for o in Outcome} | {CRASHED: 0})
    with_path: int = 0  # tasks whose true world has a path
    success_with_path: int = 0
    unjustified_within_berth: int = 0  # unjustified failures whose true world has a path with the sensing berth
    blockages: int = 0
    phantoms: int = 0
    permanent_phantoms: int = 0
    phantom_tasks: int = 0
    overreaching: int = 0
    blocked_cells: int = 0
    phantom_cells: int = 0
    recoveries: int = 0
    contacts: dict[str, int] = field(default_factory=lambda: {"sensed": 0, "unsensed": 0, "moving": 0})
    counterexamples: dict[str, int] = field(default_factory=lambda: dict.fromkeys(COUNTEREXAMPLES, 0))
    ratios: list[float] = field(default_factory=list)
    robot_seconds: float = 0.0
    task_seconds: float = 0.0  # wall time spent in the executor

    def add(self, j: Judgement) -> None:
        """Count one judged task."""
        self.tasks += 1
        self.verdicts[j.verdict] += 1
        self.outcomes[j.outcome] += 1
        self.with_path += j.path_exists
        self.success_with_path += j.path_exists and j.verdict == "success"
        self.unjustified_within_berth += j.within_berth is True
        self.blockages += j.blockages
        self.phantoms += j.phantoms
        self.permanent_phantoms += j.permanent_phantoms
        self.phantom_tasks += j.phantoms > 0
        self.overreaching += j.overreaching
        self.blocked_cells += j.blocked_cells
        self.phantom_cells += j.phantom_cells
        self.recoveries += j.recoveries
        for k, v in j.contacts.items():
            self.contacts[k] += v
        for k in j.counterexamples:
            self.counterexamples[k] += 1
        if j.time_ratio is not None:
            self.ratios.append(j.time_ratio)
        self.robot_seconds += j.robot_time
        self.task_seconds += j.wall_time

    def merge(self, other: TaskTally) -> None:
        """Add another tally's counts to this one."""
        for name in ("tasks", "with_path", "success_with_path", "unjustified_within_berth", "blockages", "phantoms",
                     "permanent_phantoms", "phantom_tasks", "overreaching", "blocked_cells", "phantom_cells",
                     "recoveries", "robot_seconds", "task_seconds"):
            setattr(self, name, getattr(self, name) + getattr(other, name))
        for mine, theirs in ((self.verdicts, other.verdicts), (self.outcomes, other.outcomes),
                             (self.contacts, other.contacts), (self.counterexamples, other.counterexamples)):
            for k, v in theirs.items():
                mine[k] += v
        self.ratios += other.ratios

    @property
    def success_rate_with_path(self) -> float | None:
        """SUCCESS among the tasks whose true world has a path (None: there were none)."""
        return self.success_with_path / self.with_path if self.with_path else None

    def ratio_stats(self) -> dict[str, float | int | None]:
        """Median, 90th percentile and worst time-to-goal ratio over the successes with a path."""
        r = sorted(self.ratios)
        if not r:
            return {"n": 0, "median": None, "p90": None, "max": None}
        return {"n": len(r), "median": statistics.median(r), "p90": r[min(len(r) - 1, math.ceil(0.9 * len(r)) - 1)],
                "max": r[-1]}

    def to_json(self) -> dict[str, Any]:
        """JSON-ready counts."""
        return {"tasks": self.tasks, "verdicts": dict(self.verdicts), "outcomes": dict(self.outcomes),
                "with_path": self.with_path, "success_rate_with_path": self.success_rate_with_path,
                "unjustified_within_berth": self.unjustified_within_berth,
                "blockages": self.blockages, "phantom_blockages": self.phantoms, "phantom_tasks": self.phantom_tasks,
                "permanent_phantom_blockages": self.permanent_phantoms,
                "overreaching_blockages": self.overreaching,
                "blocked_cells": self.blocked_cells, "phantom_cells": self.phantom_cells,
                "recoveries": self.recoveries, "contacts": dict(self.contacts),
                "counterexamples": dict(self.counterexamples), "time_ratio": self.ratio_stats(),
                "robot_hours": self.robot_seconds / 3600.0,
                "executor_seconds_per_task": self.task_seconds / self.tasks if self.tasks else None}


@dataclass
class TaskChunk:
    """What one chunk judged, and its first counterexample shrunk (scenario JSON, ``comment`` the notes)."""

    seed: int
    tally: TaskTally = field(default_factory=TaskTally)
    failure: dict[str, Any] | None = None


class _Counterexample(Exception):
    """Raised inside the shrinking run for a task that shows the counterexample being shrunk."""


class _BudgetSpent(BaseException):
    """Raised inside the shrinking run once the budget is spent: not an ``Exception``, so Hypothesis does not take
    it for a failure to shrink but lets it end the run at once (drawing alone costs milliseconds a candidate, and
    the shrinker would go on proposing hundreds)."""


def run_task_chunk(seed: int, examples: int, static: bool = False, specular: bool = False, max_rooms: int = 3,
                   shrink_runs: int | None = None) -> TaskChunk:
    """Judge ``examples`` Hypothesis-generated tasks from ``seed``; shrink the first counterexample.

    Generation runs to the end whatever it finds (every task is counted); then a second run from the same seed
    replays generation without running tasks up to the counterexample and shrinks it, running at most
    ``shrink_runs`` candidate tasks (None: :data:`SHRINK_RUNS`). ``static``: no people, no door schedules;
    ``max_rooms``: the floor plans'.
    """
    strategy = tasks(max_rooms=max_rooms, moving=not static, doors=not static, specular=specular)
    out = TaskChunk(seed)
    first: list[tuple[Scenario, Judgement]] = []
    seen: dict[Scenario, Judgement] = {}  # Hypothesis may draw a task twice: it counts twice, runs once

    @hypothesis_seed(seed)
    @chunk_settings(examples, shrink=False)
    @given(strategy)
    def survey(s: Scenario) -> None:
        j = seen.get(s) or judge(s)[0]
        seen[s] = j
        out.tally.add(j)
        if j.counterexamples and not first:
            first.append((s, j))

    survey()
    budget = SHRINK_RUNS if shrink_runs is None else shrink_runs
    if first and budget > 0:
        out.failure = _shrink(seed, examples, strategy, *first[0], budget)
    elif first:
        out.failure = _failure_data(*first[0], first[0][1].counterexamples[0], shrunk=False)
    return out


def _shrink(seed: int, examples: int, strategy: Any, target: Scenario, found: Judgement,
            budget: int) -> dict[str, Any]:
    kind = found.counterexamples[0]
    best = [(target, found)]
    state = {"reached": False, "runs": 0}

    @hypothesis_seed(seed)
    @chunk_settings(examples)
    @given(strategy)
    def shrink(s: Scenario) -> None:
        shows = s == best[-1][0]  # known to: the target when generation reaches it, or the best shrink so far
        if shows:
            state["reached"] = True
        elif not state["reached"]:
            return  # generation before the target: not run
        elif state["runs"] >= budget:
            raise _BudgetSpent
        else:
            state["runs"] += 1
            j, _ = judge(s)
            # a failure the sensing berth leaves a path for stays one: shrinking would otherwise squeeze the gap
            # below the berth, the limit of the sensors rather than the executor's fault
            shows = kind in j.counterexamples and (found.within_berth is not True or j.within_berth is True)
            if shows:
                best.append((s, j))
        if shows:  # raised from this one line: Hypothesis must see a single failure, not several to shrink apart
            raise _Counterexample(kind)

    # shrinking is best effort: whatever Hypothesis reports at the end (the failure, a Flaky replay, a group of
    # them), the best shrink so far is in ``best``
    with contextlib.suppress(_Counterexample, _BudgetSpent, Flaky, ExceptionGroup):
        shrink()
    scenario, judgement = best[-1]
    return _failure_data(scenario, judgement, kind, shrunk=bool(state["reached"]))


def _failure_data(scenario: Scenario, judgement: Judgement, kind: str, *, shrunk: bool) -> dict[str, Any]:
    """The corpus file of a counterexample: the task's scenario JSON, its notes in ``comment``, ``kind`` first."""
    data = scenario_to_json(scenario)
    data["comment"] = sorted(judgement.notes, key=lambda n: not n.startswith(kind + ":"))  # the kind names the file
    if not shrunk:
        data["comment"].append("not shrunk")
    return data


def _run_task_chunk_args(args: tuple[int, int, bool, bool, int, int | None]) -> TaskChunk:
    return run_task_chunk(*args)


@dataclass
class TaskCampaign:
    """A whole task campaign: the tally, wall time, shrunk counterexamples and the corpus files written."""

    static: bool
    tally: TaskTally
    wall_seconds: float
    failures: list[dict[str, Any]]
    written: list[str]

    @property
    def throughput(self) -> float:
        """Tasks per wall-clock second."""
        return self.tally.tasks / self.wall_seconds if self.wall_seconds > 0 else 0.0

    def to_json(self) -> dict[str, Any]:
        """Machine-readable summary (``ark fuzz --tasks --json``)."""
        return {"mode": "static" if self.static else "mixed", **self.tally.to_json(),
                "wall_seconds": self.wall_seconds, "throughput": self.throughput,
                "failures": [f["comment"] for f in self.failures], "corpus": self.written}


def run_task_campaign(examples: int, *, workers: int = 1, seed: int = 0, scheduler: str | None = None,
                      static: bool = False, specular: bool = False, corpus: str | Path | None = "corpus",
                      progress: Callable[[int, int], None] | None = None, max_rooms: int = 3,
                      shrink_runs: int | None = None) -> TaskCampaign:
    """Judge ``examples`` generated tasks; write each chunk's shrunk counterexample to ``corpus`` (None: don't).

    Chunks run in this process, in ``workers`` processes or on the Dask cluster at ``scheduler``, with the same
    counts whichever way. ``static``: no people and no door schedules; ``max_rooms`` bounds the floor plans;
    ``shrink_runs`` is the shrinker's budget of tasks per counterexample (None: :data:`SHRINK_RUNS`; 0: write
    it as found).
    """
    check_campaign(examples, workers)
    if shrink_runs is not None and shrink_runs < 0:
        raise InvalidArgument(f"shrink_runs must not be negative, got {shrink_runs}")
    tasks(max_rooms=max_rooms)  # validates the bound here rather than in every worker
    jobs = [(s, n, static, specular, max_rooms, shrink_runs) for s, n in chunks(examples, seed, TASK_CHUNK)]
    started = time.perf_counter()
    tally = TaskTally()
    failures: list[dict[str, Any]] = []
    results = map_chunks(_run_task_chunk_args, jobs, workers=workers, scheduler=scheduler)
    for done, chunk in enumerate(results, start=1):
        tally.merge(chunk.tally)
        if chunk.failure is not None:
            failures.append(chunk.failure)
        if progress is not None:
            progress(done, len(jobs))
    wall = time.perf_counter() - started
    written = [str(write_failure(f, corpus, prefix="task-")) for f in failures] if corpus is not None else []
    return TaskCampaign(static, tally, wall, failures, written)


def replay_task(path: str | Path, params: RobotParams | None = None,
                log_path: str | Path | None = None) -> tuple[Judgement, TaskRun | None]:
    """Load a task scenario file (a corpus entry, say) and :func:`judge` it again."""
    return judge(load_scenario(path), params, log_path=log_path)


def summary_table(doc: dict[str, Any]) -> str:
    """A task campaign's summary (:meth:`TaskCampaign.to_json`) as a plain-text table, one class a row."""
    v, o, c, r = doc["verdicts"], doc["outcomes"], doc["contacts"], doc["time_ratio"]
    rate = doc["success_rate_with_path"]

    def num(x: object, fmt: str) -> str:
        return "-" if x is None else format(x, fmt)

    rows = [
        ("tasks", f"{doc['tasks']} ({doc['mode']}) in {num(doc['wall_seconds'], '.1f')} s, "
                  f"{num(doc['throughput'], '.2f')} tasks/s, {num(doc['robot_hours'], '.2f')} robot hours, "
                  f"{num(doc['executor_seconds_per_task'], '.2f')} s of executor wall time a task"),
        ("outcomes", ", ".join(f"{k} {n}" for k, n in o.items())),
        ("success", f"{v['success']}"),
        ("justified failure", f"{v['justified']} (the true world has no path, certified)"),
        ("unjustified failure", f"{v['unjustified']} (a path existed; {doc['unjustified_within_berth']} of them "
                                f"with the sensing berth too)"),
        ("success where a path exists", "-" if rate is None else f"{rate:.1%} of {doc['with_path']}"),
        ("phantom blockages", f"{doc['phantom_blockages']} of {doc['blockages']} in {doc['phantom_tasks']} tasks "
                              f"({doc['permanent_phantom_blockages']} for good); "
                              f"{doc['overreaching_blockages']} more overreach ({doc['phantom_cells']} of "
                              f"{doc['blocked_cells']} cells free)"),
        ("recoveries", f"{doc['recoveries']}"),
        ("counterexample tasks", ", ".join(f"{k} {n}" for k, n in doc["counterexamples"].items())),
        ("contacts", f"{c['sensed']} sensed, {c['unsensed']} unsensed, {c['moving']} moving"),
        ("time to goal / bound", f"median {num(r['median'], '.2f')}, p90 {num(r['p90'], '.2f')}, "
                                 f"max {num(r['max'], '.2f')} over {r['n']} successes"),
    ]
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k.ljust(width)}  {val}" for k, val in rows)
