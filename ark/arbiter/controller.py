"""The reactive controller and its message interface (SETPOS, GETPOS, SETGOAL, GETSTAT).

:class:`ReactiveController` wraps the pure cycle :func:`cycle` (``ControllerState`` x ``Percept`` ->
``ControllerState`` x ``Decision``) with the paper's messages. Time enters only as the percept's stamp.

Pose estimate: SETPOS(P) anchors the controller's frame: with ``O`` the odometry pose of the percept
seen when SETPOS arrived (or, before any percept, of the next one), the estimate for odometry ``Q`` is
``P (+) (O^-1 (+) Q)``: the odometry motion since the anchor, replayed from ``P``. Before any SETPOS
the estimate is the odometry pose itself.

Targets: ``goals`` are the remaining goals; move steers to ``goals[0]``. Reaching a goal (within
``goal_tolerance``; and ``heading_tolerance`` of its theta when ``align_theta`` is set and it is the
last) pops it; the last goal reached becomes the *hold* pose, which move then keeps the robot at.
SETPOS(P) clears the goals and makes P the hold pose. Status: ``BLOCKED`` when the rule of
:mod:`ark.arbiter.progress` holds; else ``GOAL`` when no goals remain and the hold pose is reached;
else ``MOVING``. At rest (no goals, the hold pose reached) the command is a stop unless escape acts: a robot at
GOAL stays still until it is given a goal. The rule sees a goal (``has_goal``) while goals remain or the hold
pose is not reached, so a robot resting at its last goal is never BLOCKED; when a goal is popped, the new window
opens at the distance to the next goal.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any, NamedTuple

from ark.arbiter import progress
from ark.arbiter.arbiter import DEFAULT_BEHAVIOURS, Arbitration, arbitrate, initial_states
from ark.arbiter.fastpath import compile_transition
from ark.behaviours import escape, move
from ark.behaviours.common import Behaviour, Derived, Inputs, derive
from ark.behaviours.escape import EscapeMode
from ark.behaviours.move import MoveMode, reached
from ark.errors import InvalidArgument
from ark.params import RobotParams, load
from ark.types import STOP, Command, Decision, Percept, Pose, Status
from ark.verify.ops import FLOAT

__all__ = ["ControllerConfig", "ControllerState", "FastArbitrate", "ReactiveController", "compile_arbitrate", "cycle",
           "estimate_pose", "initial_state"]


# (behaviour states, inputs) -> (new states, arbitration): the traced arbitrate of a configuration
FastArbitrate = Callable[[tuple[Any, ...], Inputs[float, bool]], tuple[tuple[Any, ...], Arbitration[float, bool]]]


@dataclass(frozen=True)
class ControllerConfig:
    """What a controller is made of: parameters, their derived constants, the priority list, options."""

    params: RobotParams
    derived: Derived[float]
    behaviours: tuple[Behaviour, ...]
    align_theta: bool = False
    passive: bool = False
    escape_index: int = -1  # where the shipped escape sits (its escapes feed the BLOCKED rule); -1: absent
    move_index: int = -1  # where the shipped move sits (its IDLE mode means "reached"); -1: absent
    # arbitrate traced into straight-line Python (ark.arbiter.fastpath), bit-identical to the float
    # interpretation; None: the interpreted path (a behaviour the tracer cannot follow, or fast=False)
    fast: FastArbitrate | None = None


class ControllerState(NamedTuple):
    """The frozen controller state (what a trace records); immutable, ``_replace`` makes a changed copy."""

    behaviour_states: tuple[Any, ...]
    progress: progress.ProgressState[float, bool] | None
    goals: tuple[Pose, ...]
    hold: Pose | None
    anchor: Pose | None  # the SETPOS pose
    anchor_odometry: Pose | None  # the odometry pose it corresponds to (None: take the next percept's)
    estimate: Pose | None
    odometry: Pose | None  # the last percept's odometry pose
    stamp: float | None  # the last percept's stamp (stamps never go backwards)
    goal_changed: bool
    status: Status


def initial_state(config: ControllerConfig) -> ControllerState:
    """A controller that has seen nothing: no goals, no anchor, status ``GOAL`` (nothing to do)."""
    return ControllerState(initial_states(config.behaviours, config.derived, FLOAT), None, (), None, None, None,
                           None, None, None, True, Status.GOAL)


_IDLE = EscapeMode.IDLE
_MOVE_IDLE = MoveMode.IDLE


def _shape(value: Any) -> Any:
    if isinstance(value, tuple):
        return (type(value), tuple(_shape(v) for v in value))
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return (type(value), tuple(_shape(getattr(value, f.name)) for f in dataclasses.fields(value)))
    return None if value is None else "leaf"


def compile_arbitrate(behaviours: tuple[Behaviour, ...], states: tuple[Any, ...], d: Derived[float],
                      passive: bool) -> FastArbitrate | None:
    """``arbitrate`` for these behaviours traced into straight-line Python, or ``None`` when not traceable.

    The trace is kept only if one step maps the states to states of the same shape, so the generated
    unpacking stays valid for every later cycle.
    """
    example = Inputs(tuple([d.max_range] * len(d.bearings)), 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, True, False)
    fn = compile_transition(lambda st, inp, ops: arbitrate(behaviours, st, inp, d, ops, passive=passive),
                            (states, example), "arbitrate")
    if fn is None or _shape(fn(states, example)[0]) != _shape(states):
        return None
    return fn


def _index_of(behaviours: tuple[Behaviour, ...], step: Any) -> int:
    return next((i for i, b in enumerate(behaviours) if b.step is step), -1)


def _wrap(angle: float) -> float:
    return math.remainder(angle, 2.0 * math.pi)


def estimate_pose(anchor: Pose | None, anchor_odometry: Pose | None, odometry: Pose) -> Pose:
    """``anchor (+) (anchor_odometry^-1 (+) odometry)``; the odometry itself without an anchor."""
    if anchor is None or anchor_odometry is None:
        return odometry
    c, s = math.cos(anchor_odometry.theta), math.sin(anchor_odometry.theta)
    ox, oy = odometry.x - anchor_odometry.x, odometry.y - anchor_odometry.y
    lx, ly = c * ox + s * oy, -s * ox + c * oy  # motion in the anchor-odometry frame
    ca, sa = math.cos(anchor.theta), math.sin(anchor.theta)
    return Pose(anchor.x + ca * lx - sa * ly, anchor.y + sa * lx + ca * ly,
                _wrap(anchor.theta + odometry.theta - anchor_odometry.theta))


def _check_percept(percept: Percept, params: RobotParams, last_stamp: float | None) -> None:
    if len(percept.ranges) != params.sonar_count:
        raise InvalidArgument(f"percept has {len(percept.ranges)} ranges, the robot has {params.sonar_count} sonars")
    values = (*percept.ranges, percept.pose.x, percept.pose.y, percept.pose.theta, percept.v, percept.stamp)
    if not all(map(math.isfinite, values)):
        raise InvalidArgument("percept has a non-finite range, pose, speed or stamp")
    bearings = percept.bearings
    if bearings is not params.sonar_bearings and not (
            len(bearings) == params.sonar_count
            and all(math.isclose(a, b, abs_tol=1e-9) for a, b in zip(bearings, params.sonar_bearings, strict=True))):
        raise InvalidArgument("percept bearings differ from the robot's sonar bearings (spec/robot.toml)")
    if last_stamp is not None and percept.stamp < last_stamp:
        raise InvalidArgument(f"percept stamp {percept.stamp} is earlier than the last one, {last_stamp}")


def _inputs(estimate: Pose, target: Pose, percept: Percept, align: bool) -> Inputs[float, bool]:
    dx, dy = target.x - estimate.x, target.y - estimate.y
    c, s = math.cos(estimate.theta), math.sin(estimate.theta)
    fx, fy = c * dx + s * dy, -s * dx + c * dy
    # positional: ranges, x, y, v, stamp, goal_dx, goal_dy, goal_bearing, goal_dtheta, has_goal, align_goal
    return Inputs(tuple(percept.ranges), estimate.x, estimate.y, percept.v, percept.stamp, fx, fy, math.atan2(fy, fx),
                  _wrap(target.theta - estimate.theta), True, align)


def cycle(config: ControllerConfig, state: ControllerState,
          percept: Percept) -> tuple[ControllerState, Decision, Arbitration[float, bool]]:
    """One controller cycle on floats: estimate the pose, arbitrate, govern, pop goals, update BLOCKED."""
    _check_percept(percept, config.params, state.stamp)
    d = config.derived
    anchor_odometry = state.anchor_odometry
    if state.anchor is not None and anchor_odometry is None:
        anchor_odometry = percept.pose
    estimate = estimate_pose(state.anchor, anchor_odometry, percept.pose)
    hold = state.hold if state.hold is not None else estimate
    goals = state.goals
    target = goals[0] if goals else hold
    align = config.align_theta and len(goals) <= 1
    inputs = _inputs(estimate, target, percept, align)

    if config.fast is not None:
        new_states, arb = config.fast(state.behaviour_states, inputs)
    else:
        new_states, arb = arbitrate(config.behaviours, state.behaviour_states, inputs, d, FLOAT,
                                    passive=config.passive)
    # move's IDLE means exactly "no goal or reached" (there is always a goal here): reuse it when present
    m = config.move_index
    at_target = new_states[m].mode == _MOVE_IDLE if m >= 0 else reached(inputs, d, FLOAT)
    goal_changed = state.goal_changed
    dist = math.hypot(inputs.goal_dx, inputs.goal_dy)
    if at_target and goals:
        goals = goals[1:]
        if not goals:
            hold = target
        goal_changed = True
        # the new window measures progress towards the goal now current, not the one just reached
        current = goals[0] if goals else hold
        dist = math.hypot(current.x - estimate.x, current.y - estimate.y)

    k = config.escape_index
    escape_started = k >= 0 and state.behaviour_states[k].mode == _IDLE and new_states[k].mode != _IDLE
    prog = state.progress if state.progress is not None else progress.init(percept.stamp, FLOAT)
    # holding still at the reached (last) goal is nothing to do, not a lack of progress
    prog = progress.step(prog, dist=dist, stamp=percept.stamp, has_goal=bool(goals) or not at_target,
                         goal_changed=goal_changed, escape_started=escape_started,
                         no_room=progress.boxed_in(inputs.ranges, d, FLOAT), d=d, ops=FLOAT)
    if prog.blocked:
        status = Status.BLOCKED
    elif not goals and at_target:
        # no goals left and this cycle's target (the last goal, or the hold pose) is reached
        status = Status.GOAL
    else:
        status = Status.MOVING

    g = arb.governed
    command = Command(g.v, g.omega)
    index = int(arb.winner)
    winner = config.behaviours[index].name if index < len(config.behaviours) else "none"
    clamped = bool(g.clamped)
    decision = Decision(command, winner, clamped, Command(arb.v, arb.omega) if clamped else command)
    if not state.goals and at_target and index != k:
        # at rest (no goals, the hold pose reached): the robot stays still until it is given a goal. Only escape
        # (something within the escape distance) may move it; avoid's reflex turn-and-pass at a wall or door in
        # front would carry it off the hold pose, and move would then drive it back, for ever
        decision = Decision(STOP, "none", False, command)
        command = STOP
    new_state = ControllerState(new_states, prog, goals, hold, state.anchor, anchor_odometry, estimate,
                                percept.pose, percept.stamp, False, status)
    return new_state, decision, arb


class ReactiveController:
    """The reactive layer: behaviours in priority order, the arbiter, the safety governor, and the messages.

    ``params`` defaults to ``ark.params.load()``; ``behaviours`` to escape > avoid > move (highest
    priority first). ``align_theta`` makes move honour the last goal's theta; ``passive`` makes the
    governor allow for moving obstacles no faster than ``safety.person_speed``; ``fast=False`` keeps
    the interpreted float path instead of the traced one (same results, bit for bit).
    """

    def __init__(self, params: RobotParams | None = None, behaviours: Sequence[Behaviour] | None = None, *,
                 align_theta: bool = False, passive: bool = False, fast: bool = True) -> None:
        p = params if params is not None else load()
        chosen = tuple(behaviours) if behaviours is not None else DEFAULT_BEHAVIOURS
        if not chosen:
            raise InvalidArgument("a controller needs at least one behaviour")
        names = [b.name for b in chosen]
        if len(set(names)) != len(names):
            raise InvalidArgument(f"behaviour names must be unique, got {names}")
        d = derive(p, FLOAT)
        config = ControllerConfig(p, d, chosen, align_theta, passive, _index_of(chosen, escape.step),
                                  _index_of(chosen, move.step))
        self._state = initial_state(config)
        if fast:
            config = replace(config, fast=compile_arbitrate(chosen, self._state.behaviour_states, d, passive))
        self.config = config
        self.last_decision: Decision | None = None

    @property
    def params(self) -> RobotParams:
        """The robot parameters in use."""
        return self.config.params

    @property
    def state(self) -> ControllerState:
        """The frozen controller state."""
        return self._state

    @property
    def goals(self) -> tuple[Pose, ...]:
        """The remaining goals, the current one first."""
        return self._state.goals

    def step(self, percept: Percept) -> Command:
        """Run one cycle on ``percept`` and return the governed command (``last_decision`` says who won)."""
        self._state, decision, _ = cycle(self.config, self._state, percept)
        self.last_decision = decision
        return decision.command

    def setpos(self, pose: Pose) -> None:
        """SETPOS: the robot is at ``pose`` (anchors the frame); the goal list is cleared, the goal becomes ``pose``."""
        if not isinstance(pose, Pose):
            raise InvalidArgument(f"setpos needs a Pose, got {type(pose).__name__}")
        _check_pose(pose)
        s = self._state
        self._state = s._replace(anchor=pose, anchor_odometry=s.odometry, estimate=pose, goals=(), hold=pose,
                                 goal_changed=True, status=Status.GOAL, progress=None)

    def getpos(self) -> Pose:
        """GETPOS: the current pose estimate (the origin before any percept or SETPOS)."""
        return self._state.estimate if self._state.estimate is not None else Pose(0.0, 0.0, 0.0)

    def setgoal(self, goal: Pose | Sequence[Pose]) -> None:
        """SETGOAL: replace the goals by one pose or a sequence of poses (empty: hold the current pose)."""
        try:
            goals = (goal,) if isinstance(goal, Pose) else tuple(goal)
        except TypeError:
            raise InvalidArgument(f"setgoal needs a Pose or a sequence of Poses, got {type(goal).__name__}") from None
        for g in goals:
            if not isinstance(g, Pose):
                raise InvalidArgument(f"setgoal needs Poses, got {type(g).__name__}")
            _check_pose(g)
        s = self._state
        hold = s.hold if goals else (s.estimate if s.estimate is not None else s.hold)
        self._state = s._replace(goals=goals, hold=hold, goal_changed=True, progress=None,
                                 status=Status.MOVING if goals else Status.GOAL)

    def getstat(self) -> Status:
        """GETSTAT: ``MOVING``, ``GOAL`` (at the last goal) or ``BLOCKED`` (see :mod:`ark.arbiter.progress`)."""
        return self._state.status


def _check_pose(pose: Pose) -> None:
    if not all(isinstance(v, int | float) and math.isfinite(v) for v in (pose.x, pose.y, pose.theta)):
        raise InvalidArgument(f"pose components must be finite numbers, got {pose}")
