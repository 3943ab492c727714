"""The certified executor: plan, send subgoals, watch the reactive layer, replan until done.

:func:`Supervisor.run` takes a :class:`~ark.executor.planning.RoutePlanner` (the planner over a grid, with a
fixed goal) and a :class:`~ark.executor.interface.ReactiveLink` (the in-process loop over the simulator or a
robot, or a remote server). It plans from the robot's pose, sends the peephole subgoal list with SETGOAL,
and polls GETSTAT, GETPOS and the robot clock every ``poll_period`` seconds of robot time.

* Each segment (subgoal to subgoal) gets an expected time from its length at ``max_speed`` and its turn at
  ``max_turn_rate``; it is allowed ``time_factor`` times that plus ``time_slack`` seconds (default: the
  controller's ``blocked_window``, so a robot waiting at a closed door is given up on in the same time the
  controller takes to call BLOCKED).
* On BLOCKED, or when a segment takes too long, the supervisor reads the sonar ring (a link with ``sonar()``; the
  in-process loop has it) and keeps the echoes the map does not explain (:mod:`ark.executor.evidence`).
  With such evidence, in ``transient`` mode it first holds the robot still for ``patience`` seconds and reads
  again (a person who steps aside leaves nothing behind: a ``wait`` recovery); evidence that persists becomes a
  blockage placed where it was sensed (:meth:`RoutePlanner.sensed`: the door the echo lies on, else discs at the
  echoes), which expires ``blockage_lifetime`` seconds later in ``transient`` mode and stays for good in
  ``permanent`` mode (the paper's semantics), and the planner runs again from the robot's pose.
* While a segment runs, every fifteen control periods, a ring with unexplained echoes on the route ahead is kept as
  a *sighting*. A failure whose own ring shows no evidence (avoid turned the robot away from what stopped it, and
  the no-progress window ran out elsewhere) takes the latest sighting confirmed by an earlier one at the same place
  (not someone walking past) as its evidence, read again against the current map (EXEC-26).
* With ``sense_ahead``: while a segment runs, every three control periods, unexplained echoes within
  ``radius + 0.1`` m of the route ahead are a *sensed ahead* blockage (expiring or permanent by the same rules)
  and the robot replans at once, before the reactive layer must turn from an obstacle the map lacks (EXEC-25).
* Without evidence the failure is a *stall* (the controller's, not the map's): it is recovered without touching
  the map, by replanning from the pose (the first stall at a place) or by backing off to a pose of the driven
  path ``backoff_distance`` behind and replanning from there (later ones). Stalls are counted per *place* (a square
  of side ``place_size``); the ``stalls_per_place``-th stall at a place closes the passage ahead on the route
  instead (:meth:`RoutePlanner.stalled`: the surfaces the ring shows beside it widened to avoid's passing berth, else
  the untraversed cells ahead; evidence "k stalls here"), expiring like an evidence blockage while the place has
  expiring ones left (the two kinds counted together), for good after that.
* Termination (EXEC-4): every failure is one of (a) a recovery without a map change, at most ``stalls_per_place - 1``
  per place before that place's failures close cells; (b) a permanent blockage (a failure's, a sensed-ahead one or a
  stall closure), which removes at least one free cell of the permanent grid; (c) an expiring blockage or stall
  closure, at most ``transient_per_place`` per place (later ones at the place are permanent). With ``F`` free cells
  and ``P`` places, a task sees at most ``F + P * (stalls_per_place - 1 + transient_per_place)`` failures
  (``transient_per_place`` counts 0 in ``permanent`` mode), each after a finite allowance or wait, so it ends: SUCCESS
  at the goal, CANNOT_COMPLETE with the planner's certificate that no path remains, or FAILED when a closure removes
  no cell.
"""

from __future__ import annotations

import concurrent.futures
import enum
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

from ark.errors import InvalidArgument, ProtocolError
from ark.executor.events import EventLog
from ark.executor.evidence import Echo, View, sensed_at, views_at
from ark.executor.interface import ReactiveLink
from ark.executor.planning import Blockage, Route, RoutePlanner, evidence_reach, route_ahead
from ark.params import RobotParams
from ark.types import Pose, Status

__all__ = ["BLOCKAGE_MODES", "Outcome", "Recovery", "Replan", "Supervisor", "SupervisorConfig", "TaskResult",
           "segment_time", "termination_bound"]


class Outcome(enum.Enum):
    """How a task ended."""

    SUCCESS = "SUCCESS"
    CANNOT_COMPLETE = "CANNOT_COMPLETE"  # the planner certifies that no path remains
    FAILED = "FAILED"  # the reactive layer was lost (dead server, dropped link) or refused the plan


BLOCKAGE_MODES = ("transient", "permanent")


@dataclass(frozen=True, slots=True)
class SupervisorConfig:
    """Tuning of the supervisor (none of these is a physical constant: those come from ``robot.toml``).

    ``time_factor`` and ``time_slack`` give each segment its allowance (``time_slack=None``: the
    controller's ``blocked_window``); ``poll_period`` (``None``: three control periods) is how often the
    reactive layer is polled; ``concurrent`` switches the background replanner on; ``max_replans``
    (``None``: the termination bound) caps replans and recoveries together; ``stall_timeout`` is how many wall
    seconds the robot clock may stand still before the task is abandoned (a frozen reactive layer that still
    answers).

    Blockages and stalls (module docstring): ``blockages`` is ``transient`` (evidence blockages expire after
    ``blockage_lifetime`` seconds, at most ``transient_per_place`` per place, then permanent) or ``permanent``;
    ``patience`` (``None``: half the ``blocked_window`` in ``transient`` mode, 0 in ``permanent`` mode) is how long
    the robot is held still before evidence becomes a blockage; ``stalls_per_place`` stalls at a ``place_size``
    square close cells there; a back-off goes ``backoff_distance`` back along the driven path. ``sense_ahead`` (off
    by default: measured, it trades phantoms for unjustified failures, docs/LIVENESS.md) maps unexplained echoes on
    the route ahead while the robot drives (EXEC-25); off, only a failure asks the sonars.
    """

    time_factor: float = 2.0
    time_slack: float | None = None
    poll_period: float | None = None
    concurrent: bool = True
    max_replans: int | None = None
    stall_timeout: float = 10.0
    blockages: str = "transient"
    patience: float | None = None
    blockage_lifetime: float = 60.0
    transient_per_place: int = 3
    stalls_per_place: int = 3
    place_size: float = 1.0
    backoff_distance: float = 0.5
    sense_ahead: bool = False

    def __post_init__(self) -> None:
        if not self.time_factor >= 1.0:
            raise InvalidArgument(f"time_factor must be >= 1, got {self.time_factor!r}")
        for name in ("time_slack", "poll_period", "stall_timeout", "blockage_lifetime", "place_size",
                     "backoff_distance"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise InvalidArgument(f"{name} must be > 0, got {value!r}")
        if self.patience is not None and not (math.isfinite(self.patience) and self.patience >= 0):
            raise InvalidArgument(f"patience must be >= 0, got {self.patience!r}")
        if self.max_replans is not None and self.max_replans < 0:
            raise InvalidArgument("max_replans must be >= 0")
        if self.blockages not in BLOCKAGE_MODES:
            raise InvalidArgument(f"blockages must be one of {', '.join(BLOCKAGE_MODES)}, got {self.blockages!r}")
        if self.stalls_per_place < 1 or self.transient_per_place < 0:
            raise InvalidArgument("stalls_per_place must be >= 1 and transient_per_place >= 0")

    @property
    def transient(self) -> bool:
        """Whether evidence blockages expire."""
        return self.blockages == "transient"

    def patience_s(self, params: RobotParams) -> float:
        """The wait before evidence becomes a blockage (s)."""
        if self.patience is not None:
            return self.patience
        return params.blocked_window / 2 if self.transient else 0.0


@dataclass(frozen=True, slots=True)
class Replan:
    """One replan: why, where, the blockage added (with its evidence), how long switching took, whether it was
    precomputed, whether its evidence is a sighting made before the failure (``recalled``, EXEC-26);
    ``blocked_xy`` and ``expires_at`` repeat the blockage's."""

    t: float
    cause: str
    pose: Pose
    blockage: Blockage
    latency_s: float
    speculative: bool
    route: Route
    recalled: bool = False

    @property
    def blocked_xy(self) -> tuple[tuple[float, float], ...]:
        """Centres (m) of the grid cells the blockage newly made occupied."""
        return self.blockage.blocked_xy

    @property
    def expires_at(self) -> float | None:
        """When the blockage is dropped (robot time), ``None`` for a permanent one."""
        return self.blockage.expires_at


@dataclass(frozen=True, slots=True)
class Recovery:
    """A failure handled without changing the map: ``kind`` is ``wait`` (the unexplained echo went away while the
    robot was held), ``replan`` (replanned from the pose) or ``backoff`` (back along the driven path, then
    replanned); ``count`` is the stalls counted at ``place`` so far."""

    t: float
    pose: Pose
    kind: str
    cause: str
    place: tuple[int, int]
    count: int


@dataclass(frozen=True, slots=True)
class TaskResult:
    """The end of a task: outcome, reason, the plans, replans and recoveries, the path driven, robot/wall times."""

    outcome: Outcome
    reason: str
    routes: tuple[Route, ...]
    replans: tuple[Replan, ...]
    path: tuple[tuple[float, Pose], ...]
    robot_time: float
    wall_time: float
    replan_bound: int
    recoveries: tuple[Recovery, ...] = ()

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
_SIGHTING_PERIODS = 15  # control periods between two rings read for sightings while driving (EXEC-26)
_CONFIRM_S = 0.3  # a sighting is confirmed by one at least this much older (s) ...
_CONFIRM_M = 0.1  # ... with an echo within this distance (m) of one of its own
_VIEWS = 40  # rings kept to narrow a sensed echo's arc: the latest ones read from distinct poses (EXEC-27)


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


def termination_bound(free_cells: int, places: int, config: SupervisorConfig) -> int:
    """The most failures (replans and recoveries) a task can see (EXEC-4): ``F + P (k - 1 + m)``."""
    m = config.transient_per_place if config.transient else 0
    return free_cells + places * (config.stalls_per_place - 1 + m)


@dataclass
class _Speculation:
    """A background replan for the evidence read at one stop."""

    key: Any
    future: concurrent.futures.Future[tuple[RoutePlanner, Blockage, Route]]


@dataclass(frozen=True, slots=True)
class _Sighting:
    """A ring read while driving that held unexplained echoes on the route ahead: when, where, the reading, and
    where those echoes were sensed."""

    t: float
    pose: Pose
    reading: tuple[tuple[float, ...], tuple[float, ...]]
    at: tuple[tuple[float, float], ...]


@dataclass
class _Progress:
    """Where the robot is along the current route, and what it sensed on it (the sightings of EXEC-26)."""

    route: Route
    index: int = 0  # the subgoal being driven to
    deadline: float = 0.0
    started: float = 0.0
    seen: list[_Sighting] = field(default_factory=list)


Sonar = Callable[[], "tuple[tuple[float, ...], tuple[float, ...]] | None"]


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
        self._recoveries: list[Recovery] = []
        self._stalls: dict[tuple[int, int], int] = {}
        self._transients: dict[tuple[int, int], int] = {}
        self._views: list[View] = []
        self._path: list[tuple[float, Pose]] = []
        self._t = 0.0
        bound = termination_bound(planner.free_cells(), planner.places(self.config.place_size), self.config)
        limit = bound if self.config.max_replans is None else min(bound, self.config.max_replans)
        pool = concurrent.futures.ThreadPoolExecutor(1, "ark-replan") if self.config.concurrent else None
        try:
            outcome, reason = self._execute(planner, link, start, limit, pool)
        except _FrozenClock as exc:
            outcome, reason = Outcome.FAILED, str(exc)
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
            recoveries=tuple(self._recoveries),
        )
        self.log.emit(
            "done",
            self._t,
            outcome=outcome.value,
            reason=reason,
            replans=len(self._replans),
            recoveries=len(self._recoveries),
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
        sonar: Sonar | None = getattr(link, "sonar", None)
        self._t = link.now()
        pose = link.getpos()
        self._path.append((self._t, pose))
        route = planner.plan(pose)
        self._log_route("plan", route)
        if not route.ok:
            return Outcome.CANNOT_COMPLETE, f"no path: {route.reason}"
        spec: _Speculation | None = None
        progress = self._send(link, route, pose)
        self._clock_seen = (self._t, time.monotonic())
        last_status: Status | None = None
        still_since = self._t
        next_look = self._t
        while True:
            status, pose = self._poll(link)
            ring = _read_once(sonar)  # the view, sightings, sensing ahead and a failure's evidence share one ring
            if ring is not None:
                self._look(pose, ring)
            if status is not last_status:
                self.log.emit("status", self._t, status=status.value, pose=pose, segment=progress.index)
                last_status = status
            if status is Status.GOAL and self._at_goal(pose, progress.route):
                return Outcome.SUCCESS, "at the goal"
            if self._advance(progress, pose):
                # hand the reactive layer the remaining list afresh: its no-progress window then measures
                # progress towards the new current subgoal from this moment
                link.setgoal(list(progress.route.subgoals[progress.index :]))
            timed_out = self._t > progress.deadline
            if status is not Status.BLOCKED and not timed_out and ring is not None and self.config.sense_ahead \
                    and self._t >= next_look and len(self._replans) + len(self._recoveries) < limit:
                next_look = self._t + self.params.control_period * 3
                sensed = self._sense_ahead(planner, pose, progress, ring)
                if sensed is not None:
                    planner, route = sensed
                    self._log_route("plan", route)
                    planner, pose, route, resumed = self._resume(link, planner, pose, route)
                    if resumed is None:
                        return self._no_path(link, pose, route)
                    progress, still_since = resumed, self._t
                    continue
            if status is not Status.BLOCKED and not timed_out and ring is not None and not self.config.sense_ahead \
                    and self._t >= next_look:
                next_look = self._t + self.params.control_period * _SIGHTING_PERIODS
                self._sight(planner, pose, progress, ring)
            if status is not Status.BLOCKED and not timed_out:
                if pool is not None and ring is not None:
                    if len(self._path) < 2 or not _same_place(self._path[-2][1], pose):
                        still_since = self._t
                    # standing for a thirtieth of the no-progress window: a stop, not a pause between two motions
                    if self._t - still_since >= self.params.blocked_window / 30:
                        spec = self._speculate(pool, planner, pose, progress.route, spec, ring)
                continue
            cause = "BLOCKED" if status is Status.BLOCKED else "segment timeout"
            self.log.emit("failure", self._t, cause=cause, status=status.value, pose=pose, segment=progress.index)
            if len(self._replans) + len(self._recoveries) >= limit:
                return Outcome.FAILED, f"replan limit {limit} reached"
            planner = planner.expire(self._t)
            found = self._evidence(planner, pose, ring)
            seen_at, recalled = pose, False
            if not found:
                # the reactive layer may have turned the robot away from what stopped it before the failure came
                sighting = self._recall(planner, progress)
                if sighting is not None:
                    (seen_at, found), recalled = sighting, True
            place = self._place(pose)
            patience = self.config.patience_s(self.params)
            waited_out = False
            if found and patience > 0 and not recalled:
                link.setgoal([pose])  # hold still: a person in the way may step aside
                waited_from = self._t
                while self._t - waited_from < patience:
                    status, pose = self._poll(link)
                found = self._evidence(planner, pose, sonar)
                seen_at = pose  # held still, it may yet have turned (escape acts at rest): the arcs are this ring's
                waited_out = not found  # it went away: counted at the place like a stall, the map untouched
            detected = time.monotonic()
            blockage: Blockage | None = None
            hit = False
            if found:
                expires = self._expiry(place)
                views = tuple(self._views)
                key = (planner.evidence_key(seen_at, found, progress.route, views), expires is None)
                if spec is not None and spec.key == key and not recalled:
                    new_planner, blockage, route = spec.future.result()  # planned in the background for this
                    hit = True
                else:
                    new_planner, blockage = planner.sensed(seen_at, found, expires, views)
                    route = new_planner.plan(pose) if blockage.cells_removed > 0 else route
                if blockage.cells_removed == 0:
                    blockage = None  # the echoes fall on cells already closed: nothing to add, a stall after all
                else:
                    self._count_expiring(place, blockage)
            if spec is not None:
                spec.future.cancel()
                spec = None
            if blockage is None:
                count = self._stalls.get(place, 0) + 1
                self._stalls[place] = count
                if count < self.config.stalls_per_place:
                    kind = "wait" if waited_out else "replan" if count == 1 else "backoff"
                    route = self._recover(link, planner, pose, cause, place, kind)
                    planner, pose, route, resumed = self._resume(link, planner, pose, route)
                    if resumed is None:
                        return self._no_path(link, pose, route)
                    progress, still_since = resumed, self._t
                    continue
                # the weakest evidence of all ("k stalls here") lapses like a sensed blockage while the place has
                # expiring ones left: a door leaf or a person resting beside the passage is not a wall
                expires = self._expiry(place)
                new_planner, blockage = planner.stalled(pose, progress.route, count,
                                                        sonar() if sonar is not None else None, expires_at=expires)
                route = new_planner.plan(pose) if blockage.cells_removed > 0 else route
                if blockage.cells_removed > 0:
                    self._count_expiring(place, blockage)
            planner = new_planner
            self._record_replan(cause, pose, blockage, detected, hit, route, recalled=recalled)
            if blockage.cells_removed == 0:
                link.setgoal([pose])
                return Outcome.FAILED, "closing the cells ahead after the stalls here removed no free cell"
            self._log_route("plan", route)
            planner, pose, route, resumed = self._resume(link, planner, pose, route)
            if resumed is None:
                return self._no_path(link, pose, route)
            progress, still_since = resumed, self._t  # the robot sets off on the new route: not a stop to plan for

    def _sense_ahead(self, planner: RoutePlanner, pose: Pose, progress: _Progress,
                     sonar: Sonar) -> tuple[RoutePlanner, Route] | None:
        """Unexplained echoes that close the route ahead: the planner holding them and the route replanned."""
        planner = planner.expire(self._t)
        found = self._evidence(planner, pose, sonar)
        if not found:
            return None
        if not self._on_route(found, route_ahead(progress.route, pose)):
            return None
        place = self._place(pose)
        expires = self._expiry(place)
        detected = time.monotonic()
        new_planner, blockage = planner.sensed(pose, found, expires, tuple(self._views))
        if blockage.cells_removed == 0:
            return None
        self._count_expiring(place, blockage)
        route = new_planner.plan(pose)
        self._record_replan("sensed ahead", pose, blockage, detected, False, route)
        return new_planner, route

    def _on_route(self, found: tuple[Echo, ...], ahead: tuple[Pose, ...]) -> tuple[Echo, ...]:
        """The echoes of ``found`` sensed within ``radius + 0.1`` m of a pose of ``ahead`` (the route ahead)."""
        return tuple(e for e in found if self._near(e.x, e.y, ahead))

    def _near(self, x: float, y: float, poses: tuple[Pose, ...]) -> bool:
        near = self.params.radius + 0.1
        return any(math.hypot(x - q.x, y - q.y) <= near for q in poses)

    def _sight(self, planner: RoutePlanner, pose: Pose, progress: _Progress, sonar: Sonar) -> None:
        """Note the ring if it holds unexplained echoes on the route ahead (EXEC-26); forget sightings older than
        twice the no-progress window."""
        reading = sonar()
        if reading is None:
            return
        horizon = self._t - 2 * self.params.blocked_window
        progress.seen[:] = [s for s in progress.seen if s.t >= horizon]
        # only a reading within the evidence reach whose echo lies on the route ahead can be such an echo: most
        # rings have none, and then the map's ranges (rays cast over the grid) are not needed
        ahead = route_ahead(progress.route, pose)
        reach = evidence_reach(self.params)
        ranges, bearings = reading
        if not any(r <= reach and self._near(*sensed_at(pose, r, b, self.params), ahead)
                   for r, b in zip(ranges, bearings, strict=True)):
            return
        on = self._on_route(planner.expire(self._t).echoes(pose, *reading), ahead)
        if on:
            progress.seen.append(_Sighting(self._t, pose, reading, tuple((e.x, e.y) for e in on)))

    def _recall(self, planner: RoutePlanner, progress: _Progress) -> tuple[Pose, tuple[Echo, ...]] | None:
        """The latest confirmed sighting on this route, read again against the current map: its pose and the echoes
        that are still unexplained and on the route ahead of it (``None`` when there is none). A sighting is
        confirmed by an earlier one, at least ``_CONFIRM_S`` older, with an echo within ``_CONFIRM_M`` of one of its
        own: an obstacle that stays put, not a person walking past."""
        seen = progress.seen
        for i in range(len(seen) - 1, 0, -1):
            s = seen[i]
            confirmed = any(e.t <= s.t - _CONFIRM_S and any(math.dist(a, b) <= _CONFIRM_M for a in e.at for b in s.at)
                            for e in seen[:i])
            if not confirmed:
                continue
            found = self._on_route(planner.echoes(s.pose, *s.reading), route_ahead(progress.route, s.pose))
            if found:
                return s.pose, found
        return None

    def _poll(self, link: ReactiveLink) -> tuple[Status, Pose]:
        """Let a poll period pass; read status, pose and clock; record the pose (FAILED on a frozen clock)."""
        link.wait(self.config.poll_period or 3 * self.params.control_period)
        status = link.getstat()
        pose = link.getpos()
        self._t = link.now()
        if self._t != self._clock_seen[0]:
            self._clock_seen = (self._t, time.monotonic())
        elif time.monotonic() - self._clock_seen[1] > self.config.stall_timeout:
            raise _FrozenClock(f"the robot clock stopped at t = {self._t:.3f} s")
        self._path.append((self._t, pose))
        if self.on_poll is not None:
            self.on_poll(self._t, pose, status)
        return status, pose

    def _look(self, pose: Pose, sonar: Sonar) -> None:
        """Keep the ring as a view (EXEC-27) when the robot has moved or turned since the last one: rings read from
        other poses and headings are what narrow a sensed echo's arc. A robot standing still adds none, so a replan
        planned in the background while it stands is still the one its failure needs."""
        if views_at(self._views[-1:], pose):
            return
        reading = sonar()
        if reading is None:
            return
        self._views.append(View(pose, tuple(reading[0]), tuple(reading[1])))
        del self._views[:-_VIEWS]

    def _evidence(self, planner: RoutePlanner, pose: Pose, sonar: Sonar | None) -> tuple[Echo, ...]:
        """The unexplained echoes of the latest ring (none from a link that has no sonar to show)."""
        reading = sonar() if sonar is not None else None
        if reading is None:
            return ()
        return planner.echoes(pose, *reading)

    def _place(self, pose: Pose) -> tuple[int, int]:
        size = self.config.place_size
        return math.floor(pose.x / size), math.floor(pose.y / size)

    def _recover(self, link: ReactiveLink, planner: RoutePlanner, pose: Pose, cause: str, place: tuple[int, int],
                 kind: str) -> Route:
        """A recovery that leaves the map alone: replan from the pose, or from a pose ``backoff_distance`` back
        along the driven path (driven to first); logged and counted."""
        retreat = self._retreat(pose) if kind == "backoff" else None
        if kind == "backoff" and retreat is None:
            kind = "replan"  # nowhere known to back off to (the path so far is shorter)
        route = planner.plan(retreat if retreat is not None else pose)
        if retreat is not None and route.ok:
            route = replace(route, subgoals=(retreat, *route.subgoals))
        count = self._stalls.get(place, 0)
        self._recoveries.append(Recovery(self._t, pose, kind, cause, place, count))
        self.log.emit("recovery", self._t, recovery=kind, cause=cause, pose=pose, place=list(place), stalls=count,
                      retreat=retreat, number=len(self._recoveries))
        self._log_route("plan", route)
        return route

    def _retreat(self, pose: Pose) -> Pose | None:
        """The latest driven pose at least ``backoff_distance`` from ``pose``, facing the way the robot came."""
        for _, q in reversed(self._path):
            if math.hypot(q.x - pose.x, q.y - pose.y) >= self.config.backoff_distance:
                return Pose(q.x, q.y, math.atan2(q.y - pose.y, q.x - pose.x))
        return None

    def _expiry(self, place: tuple[int, int]) -> float | None:
        """When a blockage made now at ``place`` lapses: ``None`` (for good) in permanent mode or once the place has
        had its ``transient_per_place`` expiring ones (EXEC-21)."""
        if self.config.transient and self._transients.get(place, 0) < self.config.transient_per_place:
            return self._t + self.config.blockage_lifetime
        return None

    def _count_expiring(self, place: tuple[int, int], blockage: Blockage) -> None:
        """Count an expiring blockage made at ``place`` (sensed, sensed ahead or a stall closure) against the place's
        ``transient_per_place`` (EXEC-4)."""
        if blockage.expires_at is not None:
            self._transients[place] = self._transients.get(place, 0) + 1

    def _record_replan(self, cause: str, pose: Pose, blockage: Blockage, detected: float, speculative: bool,
                       route: Route, *, recalled: bool = False) -> None:
        """List the replan in the result and log it (latency from ``detected``, a ``time.monotonic`` reading;
        ``recalled``: its evidence is a sighting made before the failure, EXEC-26)."""
        latency = time.monotonic() - detected
        self._replans.append(Replan(self._t, cause, pose, blockage, latency, speculative, route, recalled))
        self.log.emit("replan", self._t, cause=cause, pose=pose, blockage=blockage.describe(),
                      cells_removed=blockage.cells_removed, latency_ms=round(latency * 1000, 3),
                      speculative=speculative, recalled=recalled, number=len(self._replans))

    def _resume(self, link: ReactiveLink, planner: RoutePlanner, pose: Pose,
                route: Route) -> tuple[RoutePlanner, Pose, Route, _Progress | None]:
        """After a replan or recovery: wait out expiring blockages if no path is left (:meth:`_outwait`), then send
        the route; the progress is ``None`` when there is still no path."""
        planner, pose, route = self._outwait(link, planner, pose, route)
        return planner, pose, route, self._send(link, route, pose) if route.ok else None

    def _outwait(self, link: ReactiveLink, planner: RoutePlanner, pose: Pose,
                 route: Route) -> tuple[RoutePlanner, Pose, Route]:
        """No path while expiring blockages are held: hold still until the earliest lapses, drop it, plan again.

        A person who stood in the way and left must not end the task CANNOT_COMPLETE. Each wait ends at least one
        expiring blockage, and a task makes finitely many (EXEC-21), so there are finitely many waits.
        """
        while not route.ok:
            until = planner.next_expiry()
            if until is None:
                break
            link.setgoal([pose])
            self.log.emit("outwait", self._t, until=round(until, 3), pose=pose)
            while self._t < until:
                _, pose = self._poll(link)
            planner = planner.expire(self._t)
            route = planner.plan(pose)
            self._log_route("plan", route)
        return planner, pose, route

    def _no_path(self, link: ReactiveLink, pose: Pose, route: Route) -> tuple[Outcome, str]:
        link.setgoal([pose])  # hold position: nothing left to try
        return Outcome.CANNOT_COMPLETE, f"no path after {len(self._replans)} replans: {route.reason}"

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
        sonar: Sonar,
    ) -> _Speculation | None:
        """Keep the background replan for the evidence at this stop up to date, planning as little as that needs.

        A robot standing still is where BLOCKED (no progress for ``blocked_window``) or a timeout will find it;
        with unexplained echoes there, the replan they would cause is planned at once (an earlier one not yet
        started is dropped). Without echoes there is nothing to plan: a failure there is a stall.
        """
        planner = planner.expire(self._t)
        found = self._evidence(planner, pose, sonar)
        if not found:
            return spec
        place = self._place(pose)
        expires = self._expiry(place)
        views = tuple(self._views)
        key = (planner.evidence_key(pose, found, route, views), expires is None)
        if spec is not None and spec.key == key:
            return spec  # up to date
        if spec is not None:
            spec.future.cancel()  # drops it if it has not started
        future = pool.submit(_plan_sensed, planner, pose, found, expires, views)
        return _Speculation(key, future)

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


def _read_once(sonar: Sonar | None) -> Sonar | None:
    """``sonar``, read at most once: one poll's ring, whoever asks for it (over TCP, one GETSONAR a poll)."""
    if sonar is None:
        return None
    held: list[tuple[tuple[float, ...], tuple[float, ...]] | None] = []

    def ring() -> tuple[tuple[float, ...], tuple[float, ...]] | None:
        if not held:
            held.append(sonar())
        return held[0]

    return ring


class _FrozenClock(Exception):
    """The robot clock stood still too long while the layer kept answering."""


def _plan_sensed(planner: RoutePlanner, pose: Pose, found: tuple[Echo, ...], expires: float | None,
                 views: tuple[View, ...]) -> tuple[RoutePlanner, Blockage, Route]:
    """Add the sensed blockage and plan from ``pose``: the replan, whether foreground or background."""
    new_planner, blockage = planner.sensed(pose, found, expires, views)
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
