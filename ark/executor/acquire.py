"""The acquisition task: drive to a pose from which a landmark can be acquired, stop, pan and tilt, and check.

"Go and point the video sensor at dial 3" (paper, Section 1). :class:`AcquireRoutePlanner` is the supervisor's
planner for the goal set "every pose from which the landmark is acquirable" (``ark.plan_acquire``); blockages
are added exactly as for a place goal, so replanning works the same way. :func:`run_acquire` then runs, in
process over the simulator:

1. the supervisor to the planned pose (SUCCESS, or CANNOT_COMPLETE with the planner's certificate, or FAILED);
2. the camera: the pan and tilt that aim at the landmark from the pose the robot believes it has, reached at the
   camera's rates while the robot holds still (the slew time passes on the simulator's clock);
3. the check, in the simulator, against the true world (unmodelled obstacles, people, doors as they are): is the
   landmark in the camera's field of view (:func:`ark.sim.camera.camera_sees`)? If it is, SUCCESS.
   If not, the cell the robot stopped in is removed from the goal set and the task goes on from 1.

Termination: every round either ends the task or removes at least one cell from the goal set (which is finite),
and each supervisor run is itself finite (its failures are bounded as ``spec/SPEC.md`` EXEC-4 states);
so the task ends with SUCCESS or CANNOT_COMPLETE (or FAILED, a lost reactive layer) after finitely many rounds.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ark.doors.approach import through_doors
from ark.executor.events import EventLog
from ark.executor.evidence import Echo, View
from ark.executor.planning import Blockage, GridRoutePlanner, Route, route_from_result
from ark.executor.supervisor import Outcome, Supervisor, SupervisorConfig, TaskResult
from ark.executor.task import watched
from ark.params import RobotParams
from ark.planner.acquire import AcquirePlan, plan_acquire
from ark.planner.api import PlanResult
from ark.planner.grid import Grid
from ark.types import Pose
from ark.world.endpoints import check_endpoints
from ark.world.model import World
from ark.world.visibility import Camera, find_landmark, landmark_elevation, sight

__all__ = ["AcquireReport", "AcquireRoutePlanner", "run_acquire"]


@dataclass(frozen=True)
class AcquireRoutePlanner:
    """Plans to the landmark's goal set on ``inner``'s grid, less the ``exclude`` cells (``RoutePlanner``)."""

    inner: GridRoutePlanner
    landmark: str
    camera: Camera
    exclude: tuple[tuple[int, int], ...] = ()

    def _answer(self, start: Pose | tuple[float, float]) -> AcquirePlan:
        p = self.inner.params
        return plan_acquire(self.inner.grid, start, self.landmark, metric=self.inner.metric, camera=self.camera,
                            exclude=self.exclude, margin=_reach(p), heading_margin=p.heading_tolerance)

    def plan(self, start: Pose) -> Route:
        """Plan from ``start`` (from the nearest free cell if the robot strayed into collision, as for places)."""
        t0 = time.perf_counter()
        answer = self._answer(start)
        if not answer.ok and answer.plan.reason == "start-in-collision":
            nearest = self.inner._nearest_free(start)
            if nearest is not None:
                answer = self._answer(nearest)
        route = route_from_result(answer.plan, (time.perf_counter() - t0) * 1e3)
        if not route.ok:
            return route
        end = answer.plan.poses[-1]
        goals = list(route.subgoals) or [end]
        goals[-1] = Pose(goals[-1].x, goals[-1].y, end.theta)  # arrive facing as planned: the pan stops need it
        closed = self.inner._closed_doors()
        doors = [d for d in self.inner.doors if d.name not in closed]
        return replace(route, subgoals=through_doors(tuple(goals), route.poses, doors, self.inner.params,
                                                     self.inner.clearance))

    def free_cells(self) -> int:
        """Cells free for at least one heading."""
        return self.inner.free_cells()

    def places(self, size: float) -> int:
        """Places (squares of side ``size``) holding a free cell, as for a place goal."""
        return self.inner.places(size)

    def echoes(self, pose: Pose, ranges: Sequence[float], bearings: Sequence[float]) -> tuple[Echo, ...]:
        """The readings the map does not explain, as for a place goal."""
        return self.inner.echoes(pose, ranges, bearings)

    def evidence_key(self, pose: Pose, echoes: Sequence[Echo], route: Route, views: Sequence[View] = ()) -> Any:
        """As for a place goal (see :class:`~ark.executor.planning.GridRoutePlanner`)."""
        return self.inner.evidence_key(pose, echoes, route, views)

    def sensed(self, pose: Pose, echoes: Sequence[Echo], expires_at: float | None,
               views: Sequence[View] = ()) -> tuple[AcquireRoutePlanner, Blockage]:
        """The same planner with the sensed obstacle added to its grid, as for a place goal."""
        inner, blockage = self.inner.sensed(pose, echoes, expires_at, views)
        return replace(self, inner=inner), blockage

    def stalled(self, pose: Pose, route: Route, stalls: int,
                reading: tuple[Sequence[float], Sequence[float]] | None = None, *,
                expires_at: float | None = None) -> tuple[AcquireRoutePlanner, Blockage]:
        """The same planner with the passage ahead closed after ``stalls`` stalls, as for a place goal."""
        inner, blockage = self.inner.stalled(pose, route, stalls, reading, expires_at=expires_at)
        return replace(self, inner=inner), blockage

    def expire(self, t: float) -> AcquireRoutePlanner:
        """The same planner without the transient blockages that have lapsed by robot time ``t``."""
        return replace(self, inner=self.inner.expire(t))

    def next_expiry(self) -> float | None:
        """When the earliest transient blockage lapses, as for a place goal."""
        return self.inner.next_expiry()

    def with_blockages(self, result: TaskResult) -> AcquireRoutePlanner:
        """This planner with every permanent blockage a finished supervisor run added, for the next round (the
        transient ones have lapsed or will: the next round's evidence adds them again if they are still there)."""
        inner = self.inner
        for r in result.replans:
            if r.blockage.expires_at is not None:
                continue
            inner = inner.with_items(r.blockage.items, r.blockage.door, None)[0]
        return replace(self, inner=inner)

    def without(self, pose: Pose) -> AcquireRoutePlanner:
        """This planner with the cells within the arrival tolerance of ``pose`` removed from the goal set."""
        grid = self.inner.grid
        reach = math.ceil(_reach(self.inner.params) / grid.resolution)
        here = grid.cell_of(pose.x, pose.y)
        if here is None:
            return self
        rows, cols = grid.shape
        cells = [(r, c) for r in range(max(0, here[0] - reach), min(rows, here[0] + reach + 1))
                 for c in range(max(0, here[1] - reach), min(cols, here[1] + reach + 1))
                 if math.dist(grid.centre_of(r, c), (pose.x, pose.y)) <= _reach(self.inner.params) + grid.resolution]
        return replace(self, exclude=(*self.exclude, *cells))


def _reach(p: RobotParams) -> float:
    """How far from a subgoal the supervisor accepts arrival: the goal set keeps this margin to its edge."""
    return 1.5 * p.goal_tolerance


@dataclass(frozen=True)
class AcquireReport:
    """The end of an acquisition task: the outcome and reason, the landmark, the pose the camera looked from (the
    robot's belief) and the true pose, the pan and tilt (radians), the robot time (s), each round's supervisor
    result, and the last plan (an ``ark.PlanResult``: its certificate proves CANNOT_COMPLETE)."""

    outcome: Outcome
    reason: str
    landmark: str
    pose: Pose | None
    true_pose: Pose | None
    pan: float | None
    tilt: float | None
    time_s: float
    rounds: tuple[TaskResult, ...]
    plan: PlanResult | None

    def to_json(self) -> dict[str, Any]:
        """The task report as a JSON-ready dict."""
        def pose(p: Pose | None) -> list[float] | None:
            return None if p is None else [round(p.x, 4), round(p.y, 4), round(p.theta_deg, 2)]

        plan = self.plan
        return {
            "outcome": self.outcome.value,
            "reason": self.reason,
            "landmark": self.landmark,
            "pose": pose(self.pose),
            "true_pose": pose(self.true_pose),
            "pan_deg": None if self.pan is None else round(math.degrees(self.pan), 3),
            "tilt_deg": None if self.tilt is None else round(math.degrees(self.tilt), 3),
            "time_s": round(self.time_s, 3),
            "rounds": len(self.rounds),
            "replans": sum(len(r.replans) for r in self.rounds),
            "certificate": None if plan is None else {
                "kind": plan.certificate.kind, "checked": plan.checked,
                "labelled_states": plan.certificate.labelled_states,
            },
        }


def run_acquire(
    world: World,
    start: Pose,
    landmark: str,
    params: RobotParams,
    *,
    scenario: Any = None,
    metric: str = "clearance",
    resolution: float = 0.05,
    config: SupervisorConfig | None = None,
    log_path: str | Path | None = None,
    max_rounds: int | None = None,
) -> tuple[AcquireReport, Any]:
    """Carry out "point the camera at ``landmark``" from ``start`` over the simulator (module docstring).

    Returns the report and the simulator session (for pictures). An unknown landmark, or a start outside the map
    or in collision (``check_endpoints``), raises :class:`~ark.errors.InvalidArgument` before anything runs (the
    landmark's error lists the known ones).
    """
    from ark.executor.simsession import SimSession
    from ark.sim.camera import camera_sees

    lm = find_landmark(world, landmark)
    check_endpoints(world, params.radius, start=(start.x, start.y))  # before the grid is built, not after
    camera = Camera.from_params(params)
    grid = Grid.from_world(world, resolution=resolution, headings=16)
    planner = AcquireRoutePlanner(GridRoutePlanner.for_grid(grid, (start.x, start.y), params, metric=metric),
                                  landmark, camera)
    session = SimSession.create(world, params, start, scenario)
    rounds: list[TaskResult] = []
    z0, z1 = landmark_elevation(world, lm, camera)
    with EventLog(log_path) as log:
        watched(session.loop, log)
        while True:
            result = Supervisor(params, config or SupervisorConfig(), log=log).run(planner, session.loop)
            rounds.append(result)
            final = result.routes[-1].result if result.routes else None
            plan = final if isinstance(final, PlanResult) else None
            t = session.loop.now()
            if result.outcome is not Outcome.SUCCESS:
                return AcquireReport(result.outcome, result.reason, landmark, None, session.robot.pose, None, None,
                                     t, tuple(rounds), plan), session
            believed = session.loop.getpos()
            aim = sight(world, (believed.x, believed.y, believed.theta), lm, camera)
            if aim.visible:
                pan, tilt = aim.pan, aim.tilt
            else:  # stopped a little off the planned pose: aim at the landmark's middle anyway
                d = math.hypot(lm.position[0] - believed.x, lm.position[1] - believed.y)
                pan = math.remainder(math.atan2(lm.position[1] - believed.y, lm.position[0] - believed.x)
                                     - believed.theta, 2 * math.pi)
                tilt = math.atan2((z0 + z1) / 2 - camera.height, d)
            pan = min(max(pan, camera.pan_min), camera.pan_max)
            tilt = min(max(tilt, camera.tilt_min), camera.tilt_max)
            slew = camera.slew_time(pan, tilt)
            session.loop.setgoal([believed])  # hold still while the camera turns
            session.loop.run_for(slew)
            t = session.loop.now()
            truth = session.robot.pose
            log.emit("camera", t, landmark=landmark, pan=pan, tilt=tilt, slew_s=slew, pose=believed)
            if camera_sees(world, session.scenario, t, truth, pan, tilt, lm, camera):
                log.emit("acquired", t, landmark=landmark)
                return AcquireReport(Outcome.SUCCESS, f"{landmark} in view", landmark, believed, truth, pan, tilt, t,
                                     tuple(rounds), plan), session
            log.emit("not_in_view", t, landmark=landmark, pose=believed)
            if max_rounds is not None and len(rounds) >= max_rounds:
                return AcquireReport(Outcome.FAILED, f"{landmark} not in view from the pose reached", landmark,
                                     believed, truth, pan, tilt, t, tuple(rounds), plan), session
            planner = planner.with_blockages(result).without(believed)

