"""The escape behaviour: backs out of what is directly in front, then turns to the most open direction.

Modes (an explicit state machine):

* ``IDLE``: inactive. When a front sonar (``|bearing| <= front_half_angle``) reads below the escape
  distance, go to ``BACKING`` if the free distance behind (``free_distance`` over the rear beams, as the
  governor uses) exceeds ``backup_distance + rear_clearance``,
  else straight to ``TURNING``.
* ``BACKING``: reverse at ``max_reverse_speed``. When the odometry shows ``backup_distance`` travelled
  from where backing started, or the free distance behind falls to ``backup_distance + rear_clearance`` or
  less, go to ``TURNING``; or to ``IDLE`` if the corridor ahead is by then free beyond ``avoid_distance``
  (:func:`reopened`: what was in front has moved away, like a door panel swinging open).
* ``TURNING``: turn in place towards the most open sonar direction (chosen on entry) at
  ``max_turn_rate`` for ``|bearing| / max_turn_rate + 2 max_turn_rate / max_turn_accel`` seconds of percept
  time (the second term: the base reversing a full-rate turn), then ``IDLE``.

It gets the robot out of the corners where avoid alone deadlocks.
"""

from __future__ import annotations

import enum
from typing import Any, Generic, NamedTuple, TypeVar

from ark.behaviours.common import Behaviour, Derived, Inputs, Proposal, free_distance
from ark.verify.ops import Ops

__all__ = ["ESCAPE", "EscapeMode", "EscapeState", "init", "most_open", "reopened", "step"]

R = TypeVar("R")
B = TypeVar("B")


class EscapeMode(enum.IntEnum):
    """Escape's modes."""

    IDLE = 0
    BACKING = 1
    TURNING = 2


class EscapeState(NamedTuple, Generic[R]):
    """Mode, where backing started (``x0``, ``y0``), and the turn: start stamp, direction (+1 left), duration."""

    mode: R
    x0: R
    y0: R
    t0: R
    direction: R
    duration: R


# module constants: an enum member lookup costs more than a global one, and a cycle makes many
_IDLE, _BACKING, _TURNING = EscapeMode.IDLE, EscapeMode.BACKING, EscapeMode.TURNING


def init(d: Derived[R], ops: Ops[R, Any]) -> EscapeState[R]:
    """Escape starts ``IDLE``."""
    zero = ops.const(0)
    return EscapeState(ops.const(EscapeMode.IDLE), zero, zero, zero, ops.const(1), zero)


def most_open(ranges: tuple[R, ...], d: Derived[R], ops: Ops[R, Any]) -> tuple[R, R]:
    """``(direction, duration)`` of the turn to the sonar with the longest range other than straight ahead.

    Ties go to the lower sonar index; ``direction`` is +1 (left) for bearings in (0, pi], else -1.
    """
    best_bearing = ops.pick_max([ranges[i] for i in d.turn_candidates], d.turn_bearings)
    direction = ops.ite(ops.gt(best_bearing, d.zero), d.one, d.minus_one)
    # plus the time the base needs to reverse a full-rate turn (the plant's turn acceleration): an escape that
    # begins while avoid turns the other way would otherwise end before the robot has turned at all
    duration = ops.add(ops.mul(ops.abs(best_bearing), d.seconds_per_radian), d.turn_reversal)
    return direction, duration


def reopened(ranges: tuple[R, ...], d: Derived[R], ops: Ops[R, Any]) -> Any:
    """Whether the swept corridor ahead is free beyond the avoid distance (what escape backed off has gone)."""
    return ops.ge(free_distance(ranges, d.ahead_terms, d, ops), d.avoid_distance)


def step(state: EscapeState[R], inputs: Inputs[R, B], d: Derived[R],
         ops: Ops[R, B]) -> tuple[EscapeState[R], Proposal[R, B]]:
    """One cycle of escape (see the module docstring for the transitions)."""
    ranges = inputs.ranges
    threat = ops.lt(ops.min_n([ranges[i] for i in d.front]), d.escape_distance)
    room_behind = ops.gt(free_distance(ranges, d.behind_terms, d, ops), d.rear_needed)
    dx, dy = ops.sub(inputs.x, state.x0), ops.sub(inputs.y, state.y0)
    backed = ops.ge(ops.add(ops.mul(dx, dx), ops.mul(dy, dy)), d.backup_sq)
    turned = ops.ge(ops.sub(inputs.stamp, state.t0), state.duration)
    idle, backing, turning = ops.eq(state.mode, _IDLE), ops.eq(state.mode, _BACKING), ops.eq(state.mode, _TURNING)

    triggered = ops.and_(idle, threat)
    start_backing = ops.and_(triggered, room_behind)
    end_backing = ops.and_(backing, ops.or_(backed, ops.not_(room_behind)))
    # backed off something that has since moved away (a door panel swinging open): the way ahead is open, so no
    # turn from it (a turn would point the robot away from an open doorway for the whole of its duration)
    start_turning = ops.or_(ops.and_(triggered, ops.not_(room_behind)),
                            ops.and_(end_backing, ops.not_(reopened(ranges, d, ops))))
    is_backing = ops.or_(start_backing, ops.and_(backing, ops.not_(end_backing)))
    is_turning = ops.or_(start_turning, ops.and_(turning, ops.not_(turned)))
    mode = ops.ite(is_backing, _BACKING, ops.ite(is_turning, _TURNING, _IDLE))

    # the most open direction matters only when a turn starts: select skips it on floats otherwise
    direction, duration = ops.select(start_turning, lambda: most_open(ranges, d, ops),
                                     lambda: (state.direction, state.duration))
    new_state = EscapeState(mode, ops.ite(start_backing, inputs.x, state.x0),
                            ops.ite(start_backing, inputs.y, state.y0), ops.ite(start_turning, inputs.stamp, state.t0),
                            direction, duration)
    proposal = Proposal(ops.or_(is_backing, is_turning), ops.ite(is_backing, ops.neg(d.max_reverse_speed), d.zero),
                        ops.ite(is_turning, ops.mul(direction, d.max_turn_rate), d.zero))
    return new_state, proposal


ESCAPE = Behaviour("escape", init, step)
