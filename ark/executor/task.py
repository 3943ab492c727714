"""One navigation task, end to end: the pieces ``ark run``, ``ark serve`` and the demo share.

:func:`parse_pose` reads a place name or ``x,y[,theta_deg]``; :func:`run_in_process` builds the grid, the
planner and the simulated reactive layer and runs the supervisor over them; :func:`summary` turns a
:class:`~ark.executor.supervisor.TaskResult` into the JSON-ready report the CLI prints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ark.errors import InvalidArgument
from ark.executor.events import EventLog
from ark.executor.interface import ReactiveLink
from ark.executor.planning import GridRoutePlanner
from ark.executor.supervisor import Supervisor, SupervisorConfig, TaskResult
from ark.params import RobotParams
from ark.types import Pose
from ark.world.endpoints import check_endpoints
from ark.world.model import World

__all__ = ["TaskRun", "parse_pose", "run_in_process", "run_over", "summary", "target_pose", "watched"]


def parse_pose(world: World, text: str, what: str = "pose") -> Pose:
    """A place of ``world`` by name, or ``x,y`` / ``x,y,theta_deg``; raises :class:`InvalidArgument`."""
    names = {p.name for p in world.places}
    if text in names:
        place = world.place(text)
        return Pose(place.x, place.y, 0.0)
    parts = text.split(",")
    try:
        values = [float(v) for v in parts]
    except ValueError:
        values = []
    if len(values) not in (2, 3) or not all(math.isfinite(v) for v in values):
        known = ", ".join(sorted(names)) or "none"
        raise InvalidArgument(f"{what}: {text!r} is neither a place (known: {known}) nor x,y[,theta_deg]")
    return Pose(values[0], values[1], math.radians(values[2]) if len(values) == 3 else 0.0)


def target_pose(world: World, target: object, what: str = "target") -> Pose:
    """A scenario target (a place name or ``(x, y, theta_deg or None)``) as a pose."""
    if isinstance(target, str):
        return parse_pose(world, target, what)
    if isinstance(target, tuple | list) and len(target) == 3:
        x, y, theta = target
        return Pose(float(x), float(y), 0.0 if theta is None else math.radians(float(theta)))
    raise InvalidArgument(f"{what}: cannot read {target!r} as a pose")


@dataclass
class TaskRun:
    """A finished task with what ran it: the result, the starting planner, the event log and the session."""

    result: TaskResult
    planner: GridRoutePlanner
    log: EventLog
    session: Any = None  # the SimSession when run in process


def _planner(world: World, goal: Pose, params: RobotParams, metric: str, resolution: float) -> GridRoutePlanner:
    from ark.planner.grid import Grid

    grid = Grid.from_world(world, resolution=resolution, headings=16)
    return GridRoutePlanner.for_grid(grid, (goal.x, goal.y), params, metric=metric)


def run_in_process(
    world: World,
    start: Pose,
    goal: Pose,
    params: RobotParams,
    *,
    scenario: Any = None,
    metric: str = "clearance",
    resolution: float = 0.05,
    config: SupervisorConfig | None = None,
    log_path: str | Path | None = None,
    unproved: bool = False,
) -> TaskRun:
    """Plan and execute from ``start`` to ``goal`` over the simulator (with ``scenario``'s extras, if any).

    The parameters pass the proof gate (``unproved``: run anyway); the event log opens with a ``proof``
    event (``proof``: proved or UNPROVED, ``reason``) and gets a ``monitor`` event per assumption violation.
    A start or goal outside the map or in collision raises ``InvalidArgument`` (``check_endpoints``).
    """
    from ark.executor.simsession import SimSession

    check_endpoints(world, params.radius, start=(start.x, start.y), goal=(goal.x, goal.y))
    session = SimSession.create(world, params, start, scenario, unproved=unproved)
    planner = _planner(world, goal, params, metric, resolution)
    with EventLog(log_path) as log:
        loop = watched(session.loop, log)
        supervisor = Supervisor(params, config or SupervisorConfig(), log=log)
        result = supervisor.run(planner, loop)
    return TaskRun(result, planner, log, session)


def watched(loop: Any, log: EventLog) -> Any:
    """``loop`` with ``log`` opened by its ``proof`` event and fed a ``monitor`` event per assumption violation,
    as it happens (so the log stays in time order); every in-process task logs this way."""
    log.emit("proof", loop.now(), **loop.proof.as_dict())
    logged = [0]

    def log_violations(*_: Any) -> None:
        for v in loop.violations[logged[0]:]:
            log.emit("monitor", v.stamp, violation=v.kind, measured=v.measured, bound=v.bound, detail=v.detail)
        logged[0] = len(loop.violations)

    loop.observers.append(log_violations)
    return loop


def run_over(
    link: ReactiveLink,
    world: World,
    start: Pose | None,
    goal: Pose,
    params: RobotParams,
    *,
    metric: str = "clearance",
    resolution: float = 0.05,
    config: SupervisorConfig | None = None,
    log_path: str | Path | None = None,
) -> TaskRun:
    """Plan and execute over an existing reactive link (e.g. a remote server); SETPOS ``start`` if given."""
    check_endpoints(world, params.radius, start=None if start is None else (start.x, start.y), goal=(goal.x, goal.y))
    planner = _planner(world, goal, params, metric, resolution)
    with EventLog(log_path) as log:
        result = Supervisor(params, config or SupervisorConfig(), log=log).run(planner, link, start=start)
    return TaskRun(result, planner, log)


def summary(run: TaskRun) -> dict[str, Any]:
    """The task's report as a JSON-ready dict."""
    r = run.result
    first = r.routes[0] if r.routes else None
    latencies = [round(p.latency_s * 1000, 3) for p in r.replans]
    # the lower bound on the time to goal: the first plan's length at top speed
    bound_s = first.length_m / run.planner.params.max_speed if first is not None and first.ok else None
    return {
        "outcome": r.outcome.value,
        "reason": r.reason,
        "replans": len(r.replans),
        "replan_bound": r.replan_bound,
        "blockages": [p.blockage.describe() | {"cause": p.cause, "t": round(p.t, 3)} for p in r.replans],
        "recoveries": [{"t": round(c.t, 3), "kind": c.kind, "cause": c.cause, "place": list(c.place),
                        "count": c.count, "pose": [round(c.pose.x, 4), round(c.pose.y, 4)]} for c in r.recoveries],
        "replan_latency_ms": latencies,
        "speculative_hits": sum(1 for p in r.replans if p.speculative),
        "robot_time_s": round(r.robot_time, 3),
        "time_lower_bound_s": None if bound_s is None else round(bound_s, 3),
        "time_ratio": None if not bound_s or not r.ok else round(r.robot_time / bound_s, 3),
        "wall_time_s": round(r.wall_time, 3),
        "first_plan": None if first is None else {
            "ok": first.ok, "cost": first.cost, "length_m": first.length_m, "certificate": first.certificate,
            "plan_ms": round(first.plan_ms, 3),
        },
        "final_plan": None if not r.routes else {
            "ok": r.final_route.ok, "reason": r.final_route.reason, "cost": r.final_route.cost,
            "length_m": r.final_route.length_m, "certificate": r.final_route.certificate,
        },
    }
