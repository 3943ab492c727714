"""The avoid behaviour: stops the robot and turns it away from an object in, or entering, its swept corridor.

Modes (an explicit state machine):

* ``IDLE``: inactive. Avoid *sees a threat* (:func:`threat`) when the free distance ahead along the
  robot's swept corridor (:func:`ark.behaviours.common.free_distance`, the governor's own bound) is below
  ``avoid_distance``, or when a *flank* sonar (a forward sonar whose beam leaves the corridor within the
  blanking distance: the +-60 degree ones) reads below ``avoid_distance * cos(bearing)`` (something beside
  the corridor's mouth, about to enter it, such as a door panel sliding across). An echo on the other
  forward beams that lies outside the corridor (a door frame or a wall passing alongside) is no threat,
  however near. On a threat go to ``TURNING``, committed to a side: the goal's side (left when its bearing
  is not negative; with no goal, the side of the previous avoidance, initially left), unless the nearest
  forward range on the other side exceeds that side's by more than the robot's radius (then the other side).
  Turning away on the goal's side keeps the goal within move's reach once avoid is done: a fixed side turns a
  robot in a corridor round, away from the goal, as often as not, and move turns it back into what it avoided.
  The side is chosen again whenever, turning, a front sonar reads below the escape distance
  (:func:`chooses_side`), starting from the turn under way.
* ``TURNING``: speed 0, turn at ``max_turn_rate`` in the chosen direction (kept while turning); it stays
  active until no threat is seen and the corridor is free beyond ``avoid_distance + radius``
  (hysteresis), then goes to ``PASSING``.
* ``PASSING``: turn 0, forward at ``max_speed`` (the governor clamps it) for ``avoid_distance /
  max_speed`` seconds of percept time, then ``IDLE``; a threat sends it back to ``TURNING`` the same way.
  Without it move would turn straight back into what was just avoided, and the two would alternate
  in place.

Avoid proposes a forward speed only in ``PASSING`` and never while it sees a threat; the safety
argument is the governor's, not avoid's.
"""

from __future__ import annotations

import enum
from typing import Any, Generic, NamedTuple, TypeVar

from ark.behaviours.common import Behaviour, Derived, Inputs, Proposal, free_distance
from ark.verify.ops import Ops

__all__ = ["AVOID", "AvoidMode", "AvoidState", "away", "chooses_side", "flank_threat", "goal_side", "init", "step",
           "threat"]

R = TypeVar("R")
B = TypeVar("B")


class AvoidMode(enum.IntEnum):
    """Avoid's modes."""

    IDLE = 0
    TURNING = 1
    PASSING = 2


class AvoidState(NamedTuple, Generic[R]):
    """Mode, turn direction (+1 left, -1 right; remembered from one avoidance to the next) and the stamp at
    which ``PASSING`` began."""

    mode: R
    direction: R
    since: Any = 0.0


# module constants: an enum member lookup costs more than a global one
_IDLE, _TURNING, _PASSING = AvoidMode.IDLE, AvoidMode.TURNING, AvoidMode.PASSING


def init(d: Derived[R], ops: Ops[R, Any]) -> AvoidState[R]:
    """Avoid starts ``IDLE``."""
    return AvoidState(ops.const(AvoidMode.IDLE), ops.const(1), ops.const(0))


def threat(ranges: tuple[R, ...], d: Derived[R], ops: Ops[R, B]) -> B:
    """Whether something sensed lies in the swept corridor within the avoid distance, or on a flank sonar within
    ``avoid_distance * cos(bearing)`` (beside the corridor's mouth, about to enter it)."""
    return ops.or_(ops.lt(free_distance(ranges, d.ahead_terms, d, ops), d.avoid_distance), flank_threat(ranges, d, ops))


def flank_threat(ranges: tuple[R, ...], d: Derived[R], ops: Ops[R, B]) -> B:
    """The flank part of :func:`threat`: a flank sonar within ``avoid_distance * cos(bearing)``."""
    return ops.or_(*[ops.lt(ranges[i], limit) for i, limit in zip(d.flank, d.flank_threshold, strict=True)])


def _rooms(ranges: tuple[R, ...], d: Derived[R], ops: Ops[R, B]) -> tuple[R, R]:
    left = ops.min_n([ranges[i] for i in d.forward_left]) if d.forward_left else d.max_range
    right = ops.min_n([ranges[i] for i in d.forward_right]) if d.forward_right else d.max_range
    return left, right


def away(ranges: tuple[R, ...], d: Derived[R], ops: Ops[R, B]) -> R:
    """+1 (left) when the nearest forward-left range is at least the nearest forward-right one, else -1."""
    left, right = _rooms(ranges, d, ops)
    return ops.ite(ops.ge(left, right), d.one, d.minus_one)


def goal_side(inputs: Inputs[R, B], d: Derived[R], ops: Ops[R, B]) -> R:
    """+1 (left) when the goal's bearing is not negative, else -1."""
    return ops.ite(ops.ge(inputs.goal_bearing, d.zero), d.one, d.minus_one)


def committed(previous: R, ranges: tuple[R, ...], d: Derived[R], ops: Ops[R, B]) -> R:
    """The side to turn to: ``previous`` (the preferred side) unless the other side has more room by over
    ``avoid_hysteresis``."""
    left, right = _rooms(ranges, d, ops)
    was_left = ops.eq(previous, d.one)
    kept, other = ops.ite(was_left, left, right), ops.ite(was_left, right, left)
    return ops.ite(ops.gt(other, ops.add(kept, d.avoid_hysteresis)), ops.neg(previous), previous)


def chooses_side(mode: R, seen: B, ranges: tuple[R, ...], d: Derived[R], ops: Ops[R, B]) -> B:
    """Whether avoid picks its side (:func:`committed`) this cycle: when a threat appears (from ``IDLE``), and again
    while ``TURNING`` whenever a front sonar reads below the escape distance. Escape then takes over and turns
    to the most open side; a turn kept to the old side would undo escape's as soon as it ends, and the two would
    hold the robot in a pocket for ever."""
    blocked_ahead = ops.or_(*[ops.lt(ranges[i], d.escape_distance) for i in d.front])  # false with no front sonar
    return ops.or_(ops.and_(ops.eq(mode, _IDLE), seen), ops.and_(ops.eq(mode, _TURNING), blocked_ahead))


def step(state: AvoidState[R], inputs: Inputs[R, B], d: Derived[R],
         ops: Ops[R, B]) -> tuple[AvoidState[R], Proposal[R, B]]:
    """One cycle of avoid (see the module docstring for the transitions)."""
    ranges = inputs.ranges
    seen = threat(ranges, d, ops)
    turning = ops.eq(state.mode, _TURNING)
    still = ops.and_(turning, ops.lt(free_distance(ranges, d.ahead_terms, d, ops), d.avoid_clear))
    active = ops.or_(seen, still)
    start = chooses_side(state.mode, seen, ranges, d, ops)
    # a fresh avoidance starts from the goal's side; one chosen again while turning, from the turn under way
    fresh = ops.and_(ops.eq(state.mode, _IDLE), inputs.has_goal)
    preferred = ops.ite(fresh, goal_side(inputs, d, ops), state.direction)
    direction = ops.select(start, lambda: committed(preferred, ranges, d, ops), lambda: state.direction)
    # a turn that has cleared the corridor is followed by a short pass straight ahead, so move does not turn
    # straight back into what was just avoided
    cleared = ops.and_(turning, ops.not_(active))
    passing = ops.and_(ops.not_(active), ops.or_(cleared, ops.and_(
        ops.eq(state.mode, _PASSING), ops.lt(ops.sub(inputs.stamp, state.since), d.avoid_pass_time))))
    mode = ops.ite(active, _TURNING, ops.ite(passing, _PASSING, _IDLE))
    since = ops.ite(cleared, inputs.stamp, state.since)
    new_state = AvoidState(mode, direction, since)
    proposal = Proposal(ops.or_(active, passing), ops.ite(passing, d.max_speed, d.zero),
                        ops.ite(active, ops.mul(direction, d.max_turn_rate), d.zero))
    return new_state, proposal


AVOID = Behaviour("avoid", init, step)
