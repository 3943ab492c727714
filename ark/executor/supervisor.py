"""The certified executor: plan, send subgoals, watch the reactive layer, replan until done.

:func:`Supervisor.run` takes a :class:`~ark.executor.planning.RoutePlanner` (the planner over a grid, with a
fixed goal) and a :class:`~ark.executor.interface.ReactiveLink` (the in-process loop over the simulator or a
robot, or a remote server). It plans from the robot's pose, sends the peephole subgoal list with SETGOAL,
and polls GETSTAT, GETPOS and the robot clock every ``poll_period`` seconds of robot time.

* Each segment (subgoal to subgoal) gets an expected time from its length at ``max_speed`` and its turn at
  ``max_turn_rate``; it is allowed ``time_factor`` times that plus ``time_slack`` seconds (default: the
  controller's ``blocked_window``, so a robot waiting at a closed door is given up on in the same time the
  controller takes to call BLOCKED).
* On BLOCKED, or when a segment takes too long, a permanent obstacle is put directly in front of the robot
  (:meth:`RoutePlanner.blocked_ahead`: the door it faces if it waits at one, else a short wall across its
  heading where the sonars see the blockage) and the planner runs again from where the robot is.
* Termination: every replan removes at least one cell from the free cells of the grid (a blockage that
  would remove none is moved onto the next cell of the current route, which is free), so there are at most
  as many replans as free cells at the start; every segment has a deadline; so the task ends, with SUCCESS
  at the goal or CANNOT_COMPLETE carrying the planner's certificate that no path remains.
* Concurrent replanning: while a segment executes, a background thread plans the alternative that assumes
  the segment fails just ahead of the robot, for each pose where the robot comes to a stop (standing for
  a thirtieth of ``blocked_window``): BLOCKED needs that whole window without progress, so it finds the
  robot there (a driving robot's key changes every cell, and plans for it would go unused). When failure
  comes at that pose the supervisor switches to the precomputed plan at once; otherwise it plans then.
"""

from __future__ import annotations

import concurrent.futures
import enum
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ark.errors import InvalidArgument, ProtocolError
from ark.executor.events import EventLog
from ark.executor.interface import ReactiveLink
from ark.executor.planning import Blockage, Route, RoutePlanner
from ark.params import RobotParams
from ark.types import Pose, Status

__all__ = ["Outcome", "Supervisor", "SupervisorConfig", "TaskResult", "segment_time"]


class Outcome(enum.Enum):
    """How a task ended."""

    SUCCESS = "SUCCESS"
    CANNOT_COMPLETE = "CANNOT_COMPLETE"  # the planner certifies that no path remains
    FAILED = "FAILED"  # the reactive layer was lost (dead server, dropped link) or refused the plan


@dataclass(frozen=True, slots=True)
class SupervisorConfig:
    """Tuning of the supervisor (none of these is a physical constant: those come from ``robot.toml``).

    ``time_factor`` and ``time_slack`` give each segment its allowance (``time_slack=None``: the
    controller's ``blocked_window``); ``poll_period`` (``None``: three control periods) is how often the
    reactive layer is polled; ``concurrent`` switches the background replanner on; ``max_replans``
    (``None``: the free-cell bound of the grid) caps replans; ``stall_timeout`` is how many wall seconds the
    robot clock may stand still before the task is abandoned (a frozen reactive layer that still answers).
    """

    time_factor: float = 2.0
    time_slack: float | None = None
    poll_period: float | None = None
    concurrent: bool = True
    max_replans: int | None = None
    stall_timeout: float = 10.0

    def __post_init__(self) -> None:
        if not self.time_factor >= 1.0:
            raise InvalidArgument(f"time_factor must be >= 1, got {self.time_factor!r}")
        for name in ("time_slack", "poll_period", "stall_timeout"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise InvalidArgument(f"{name} must be > 0, got {value!r}")
        if self.max_replans is not None and self.max_replans < 0:
            raise InvalidArgument("max_replans must be >= 0")


@dataclass(frozen=True, slots=True)
class Replan:
    """One replan: why, where, the blockage added, how long switching took, whether it was precomputed."""

    t: float
    cause: str
    pose: Pose
    blockage: Blockage
    latency_s: float
    speculative: bool
    route: Route
    blocked_xy: tuple[tuple[float, float], ...] = ()  # centres (m) of the grid cells this blockage made occupied
    expires_at: float | None = None  # robot time at which the blockage lapses; None: permanent


@dataclass(frozen=True, slots=True)
class TaskResult:
    """The end of a task: outcome, reason, the plans and replans, the path driven, and robot/wall times."""

    outcome: Outcome
    reason: str
    routes: tuple[Route, ...]
    replans: tuple[Replan, ...]
    path: tuple[tuple[float, Pose], ...]
    robot_time: float
    wall_time: float
    replan_bound: int
    recoveries: tuple[Any, ...] = ()  # stall recoveries (each with t, pose, kind); none in this executor

    @property
    def ok(self) -> bool:
        """True for SUCCESS."""
        return self.outcome is Outcome.SUCCESS

    @property
    def final_route(self) -> Route:
        """The last route planned (the certified no-path result for CANNOT_COMPLETE)."""
        return self.routes[-1]


def segment_time(a: Pose, b: Pose, params: RobotParams) -> float:
    """Expected time (s) for the segment from ``a`` to ``b``: its length at top speed, its turn at top turn rate.

    The turn is the change of direction at ``a`` towards ``b`` plus, for a pure rotation, the heading change.
    """
    length = math.hypot(b.x - a.x, b.y - a.y)
    direction = math.atan2(b.y - a.y, b.x - a.x) if length > 0 else b.theta
    turn = abs(_wrap(direction - a.theta))
    if length == 0:
        turn = abs(_wrap(b.theta - a.theta))
    return length / params.max_speed + turn / params.max_turn_rate


_LOOKAHEAD = 6  # subgoals examined per poll when tracking progress along a route


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


@dataclass
class _Speculation:
    """A background replan for the blockage ahead of one pose."""

    key: Any
    future: concurrent.futures.Future[tuple[RoutePlanner, Blockage, Route]]


@dataclass
class _Progress:
    """Where the robot is along the current route."""

    route: Route
    index: int = 0  # the subgoal being driven to
    deadline: float = 0.0
    started: float = 0.0


@dataclass
class Supervisor:
    """Run a task to its end (see the module docstring for the rules)."""

    params: RobotParams
    config: SupervisorConfig = field(default_factory=SupervisorConfig)
    log: EventLog = field(default_factory=EventLog)
    on_poll: Callable[[float, Pose, Status], None] | None = None

    def run(self, planner: RoutePlanner, link: ReactiveLink, *, start: Pose | None = None) -> TaskResult:
        """Carry out the task of ``planner`` (its goal) over ``link``; SETPOS ``start`` first if given.

        Never raises for a lost link: an ``OSError`` (the client's ``LinkError``) or a refused request
        (:class:`~ark.errors.ProtocolError`) ends the task with FAILED and the reason, and so does a robot clock
        that stops advancing for ``config.stall_timeout`` seconds of wall time.
        """
        wall0 = time.monotonic()
        self._routes: list[Route] = []
        self._replans: list[Replan] = []
        self._path: list[tuple[float, Pose]] = []
        self._t = 0.0
        bound = planner.free_cells()
        limit = bound if self.config.max_replans is None else min(bound, self.config.max_replans)
        pool = concurrent.futures.ThreadPoolExecutor(1, "ark-replan") if self.config.concurrent else None
        try:
            outcome, reason = self._execute(planner, link, start, limit, pool)
        except OSError as exc:  # includes the client's LinkError: a dead, closed or silent server
            outcome, reason = Outcome.FAILED, f"reactive layer lost: {exc}"
            self.log.emit("link_lost", self._t, reason=str(exc))
        except ProtocolError as exc:  # the reactive layer answered ERR to a request of ours
            outcome, reason = Outcome.FAILED, f"reactive layer refused a request: {exc}"
            self.log.emit("link_refused", self._t, reason=str(exc))
        finally:
            if pool is not None:
                pool.shutdown(wait=True, cancel_futures=True)
        result = TaskResult(
            outcome=outcome,
            reason=reason,
            routes=tuple(self._routes),
            replans=tuple(self._replans),
            path=tuple(self._path),
            robot_time=self._t - (self._path[0][0] if self._path else self._t),
            wall_time=time.monotonic() - wall0,
            replan_bound=bound,
        )
        self.log.emit(
            "done",
            self._t,
            outcome=outcome.value,
            reason=reason,
            replans=len(self._replans),
            replan_bound=bound,
            robot_time=result.robot_time,
            wall_time=result.wall_time,
        )
        return result

    # -- the main loop -------------------------------------------------------------------------------------

    def _execute(
        self,
        planner: RoutePlanner,
        link: ReactiveLink,
        start: Pose | None,
        limit: int,
        pool: concurrent.futures.ThreadPoolExecutor | None,
    ) -> tuple[Outcome, str]:
        if start is not None:
            link.setpos(start)
        self._t = link.now()
        pose = link.getpos()
        self._path.append((self._t, pose))
        route = planner.plan(pose)
        self._log_route("plan", route)
        if not route.ok:
            return Outcome.CANNOT_COMPLETE, f"no path: {route.reason}"
        poll = self.config.poll_period or 3 * self.params.control_period
        spec: _Speculation | None = None
        progress = self._send(link, route, pose)
        clock_seen = (self._t, time.monotonic())
        last_status: Status | None = None
        still_since = self._t
        while True:
            link.wait(poll)
            status = link.getstat()
            pose = link.getpos()
            self._t = link.now()
            if self._t != clock_seen[0]:
                clock_seen = (self._t, time.monotonic())
            elif time.monotonic() - clock_seen[1] > self.config.stall_timeout:
                return Outcome.FAILED, f"the robot clock stopped at t = {self._t:.3f} s"
            self._path.append((self._t, pose))
            if self.on_poll is not None:
                self.on_poll(self._t, pose, status)
            if status is not last_status:
                self.log.emit("status", self._t, status=status.value, pose=pose, segment=progress.index)
                last_status = status
            if status is Status.GOAL and self._at_goal(pose, route):
                return Outcome.SUCCESS, "at the goal"
            if self._advance(progress, pose):
                # hand the reactive layer the remaining list afresh: its no-progress window then measures
                # progress towards the new current subgoal from this moment
                link.setgoal(list(progress.route.subgoals[progress.index :]))
            timed_out = self._t > progress.deadline
            if status is not Status.BLOCKED and not timed_out:
                if pool is not None:
                    if len(self._path) < 2 or not _same_place(self._path[-2][1], pose):
                        still_since = self._t
                    # standing for a tenth of the no-progress window: a stop, not a pause between two motions
                    still = self._t - still_since >= self.params.blocked_window / 30
                    spec = self._speculate(pool, planner, pose, progress.route, spec, still)
                continue
            cause = "BLOCKED" if status is Status.BLOCKED else "segment timeout"
            self.log.emit("failure", self._t, cause=cause, status=status.value, pose=pose, segment=progress.index)
            if len(self._replans) >= limit:
                return Outcome.FAILED, f"replan limit {limit} reached"
            detected = time.monotonic()
            before = planner
            planner, blockage, route, hit = self._replan(planner, pose, progress.route, spec)
            spec = None
            latency = time.monotonic() - detected
            replan = Replan(self._t, cause, pose, blockage, latency, hit, route, _cells_added(before, planner))
            self._replans.append(replan)
            self.log.emit(
                "replan",
                self._t,
                cause=cause,
                pose=pose,
                blockage=blockage.describe(),
                cells_removed=blockage.cells_removed,
                latency_ms=round(latency * 1000, 3),
                speculative=hit,
                number=len(self._replans),
            )
            self._log_route("plan", route)
            if blockage.cells_removed == 0:
                link.setgoal([pose])
                return Outcome.FAILED, "the blockage ahead removed no free cell: no way to make progress"
            if not route.ok:
                link.setgoal([pose])  # hold position: nothing left to try
                return Outcome.CANNOT_COMPLETE, f"no path after {len(self._replans)} replans: {route.reason}"
            progress = self._send(link, route, pose)
            still_since = self._t  # the robot sets off on the new route: not a stop to plan for

    def _send(self, link: ReactiveLink, route: Route, pose: Pose) -> _Progress:
        goals = list(route.subgoals)
        link.setgoal(goals)
        self._t = link.now()  # planning took time: the deadline counts from the moment the goals were sent
        self.log.emit("subgoals", self._t, subgoals=goals, count=len(goals))
        progress = _Progress(route=route, started=self._t)
        self._set_deadline(progress, pose)
        return progress

    def _allowance(self, a: Pose, b: Pose) -> float:
        slack = self.config.time_slack if self.config.time_slack is not None else self.params.blocked_window
        return self.config.time_factor * segment_time(a, b, self.params) + slack

    def _set_deadline(self, progress: _Progress, pose: Pose) -> None:
        goals = progress.route.subgoals
        target = goals[min(progress.index, len(goals) - 1)]
        progress.deadline = self._t + self._allowance(pose, target)

    def _advance(self, progress: _Progress, pose: Pose) -> bool:
        """Move the segment index past every subgoal the robot has reached or passed; True if it moved.

        Subgoal ``j`` counts as passed when the robot is within 1.5 goal tolerances of it, or beyond it along
        the segment ``j -> j+1`` and within that distance of the segment. The next few subgoals are looked at,
        not only the current one, so a poll that comes late (a short segment driven between two polls) does
        not leave the index behind the robot.
        """
        goals = progress.route.subgoals
        reach = self.params.goal_tolerance * 1.5  # a little beyond the controller's own tolerance
        index = progress.index
        for j in range(progress.index, min(progress.index + _LOOKAHEAD, len(goals) - 1)):
            g, nxt = goals[j], goals[j + 1]
            near = math.hypot(pose.x - g.x, pose.y - g.y) <= reach
            ahead = (pose.x - g.x) * (nxt.x - g.x) + (pose.y - g.y) * (nxt.y - g.y) > 0
            if near or (ahead and _distance_to_segment(pose, g, nxt) <= reach):
                index = j + 1
        if index == progress.index:
            return False
        progress.index = index
        self.log.emit("subgoal", self._t, index=index, pose=pose)
        self._set_deadline(progress, pose)
        return True

    def _at_goal(self, pose: Pose, route: Route) -> bool:
        goal = route.subgoals[-1]
        return math.hypot(pose.x - goal.x, pose.y - goal.y) <= self.params.goal_tolerance * 1.5

    # -- replanning ----------------------------------------------------------------------------------------

    def _speculate(
        self,
        pool: concurrent.futures.ThreadPoolExecutor,
        planner: RoutePlanner,
        pose: Pose,
        route: Route,
        spec: _Speculation | None,
        still: bool,
    ) -> _Speculation | None:
        """Keep the background replan where failure is likely to find the robot, planning as little as that needs.

        A robot standing still is where BLOCKED (no progress for ``blocked_window``) or a timeout will find
        it: a stop at a new pose gets its replan at once (an earlier one not yet started is dropped). While
        the robot drives, its key changes every cell, so a plan per polled pose would keep the worker (and,
        for the planner's Python parts, the interpreter) busy with plans that are never used: the last one
        is kept until the robot stops again.
        """
        if not still:
            return spec
        key = planner.blockage_key(pose, route)
        if spec is not None and spec.key == key:
            return spec  # up to date
        if spec is not None:
            spec.future.cancel()  # drops it if it has not started
        future = pool.submit(_plan_blocked, planner, pose, route)
        return _Speculation(key, future)

    def _replan(
        self, planner: RoutePlanner, pose: Pose, route: Route, spec: _Speculation | None
    ) -> tuple[RoutePlanner, Blockage, Route, bool]:
        if spec is not None and spec.key == planner.blockage_key(pose, route):
            # the background worker planned for exactly this blockage: switch to its plan (waiting if busy)
            new_planner, blockage, new_route = spec.future.result()
            return new_planner, blockage, new_route, True
        if spec is not None:
            spec.future.cancel()
        new_planner, blockage, new_route = _plan_blocked(planner, pose, route)
        return new_planner, blockage, new_route, False

    def _log_route(self, kind: str, route: Route) -> None:
        self._routes.append(route)
        self.log.emit(
            kind,
            self._t,
            ok=route.ok,
            reason=route.reason,
            cost=route.cost,
            length_m=route.length_m,
            subgoals=len(route.subgoals),
            certificate=route.certificate,
            plan_ms=route.plan_ms,
        )


def _plan_blocked(planner: RoutePlanner, pose: Pose, route: Route) -> tuple[RoutePlanner, Blockage, Route]:
    """Add the blockage ahead of ``pose`` and plan from ``pose``: the replan, whether foreground or background."""
    new_planner, blockage = planner.blocked_ahead(pose, route)
    return new_planner, blockage, new_planner.plan(pose)


def _same_place(a: Pose, b: Pose) -> bool:
    """Whether two polled poses show a robot standing still (within a centimetre and a degree)."""
    return math.hypot(a.x - b.x, a.y - b.y) < 0.01 and abs(_wrap(a.theta - b.theta)) < math.radians(1.0)


def _distance_to_segment(p: Pose, a: Pose, b: Pose) -> float:
    dx, dy = b.x - a.x, b.y - a.y
    n = dx * dx + dy * dy
    t = 0.0 if n == 0 else max(0.0, min(1.0, ((p.x - a.x) * dx + (p.y - a.y) * dy) / n))
    return math.hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy))


def _cells_added(before: RoutePlanner, after: RoutePlanner) -> tuple[tuple[float, float], ...]:
    """Centres of the grid cells occupied in ``after``'s grid but not in ``before``'s (none without grids)."""
    old, new = getattr(before, "grid", None), getattr(after, "grid", None)
    if old is None or new is None:
        return ()
    rows, cols = (new.occupied & ~old.occupied).nonzero()
    return tuple(new.centre_of(int(r), int(c)) for r, c in zip(rows, cols, strict=True))
