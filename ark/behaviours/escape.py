"""The escape behaviour: backs out of what is directly in front, then turns to the most open direction.

Modes (an explicit state machine):

* ``IDLE``: inactive. When a front sonar (``|bearing| <= front_half_angle``) reads below the escape
  distance, go to ``BACKING`` if the free distance behind exceeds ``backup_distance + rear_clearance``,
  else straight to ``TURNING``.
* ``BACKING``: reverse at ``max_reverse_speed``. When the odometry shows ``backup_distance`` travelled
  from where backing started, or the room behind falls to ``backup_distance + rear_clearance`` or
  less, go to ``TURNING``.
* ``TURNING``: turn in place towards the most open sonar direction (chosen on entry) at
  ``max_turn_rate`` for ``|bearing| / max_turn_rate`` seconds of percept time, then ``IDLE``.

It gets the robot out of the corners where avoid alone deadlocks.
"""

from __future__ import annotations

import enum
from typing import Any, Generic, NamedTuple, TypeVar

from ark.behaviours.common import Behaviour, Derived, Inputs, Proposal, free_distance, min_of
from ark.verify.ops import Ops

__all__ = ["ESCAPE", "EscapeMode", "EscapeState", "init", "most_open", "step"]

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


def init(d: Derived[R], ops: Ops[R, Any]) -> EscapeState[R]:
    """Escape starts ``IDLE``."""
    zero = ops.const(0)
    return EscapeState(ops.const(EscapeMode.IDLE), zero, zero, zero, ops.const(1), zero)


def most_open(ranges: tuple[R, ...], d: Derived[R], ops: Ops[R, Any]) -> tuple[R, R]:
    """``(direction, duration)`` of the turn to the sonar with the longest range other than straight ahead.

    Ties go to the lower sonar index; ``direction`` is +1 (left) for bearings in (0, pi], else -1.
    """
    candidates = d.turn_candidates
    best_range = ranges[candidates[0]]
    best_bearing = d.bearing_values[candidates[0]]
    for i in candidates[1:]:
        better = ops.gt(ranges[i], best_range)
        best_range = ops.ite(better, ranges[i], best_range)
        best_bearing = ops.ite(better, d.bearing_values[i], best_bearing)
    direction = ops.ite(ops.gt(best_bearing, d.zero), d.one, d.minus_one)
    duration = ops.mul(ops.abs(best_bearing), d.seconds_per_radian)
    return direction, duration


def step(state: EscapeState[R], inputs: Inputs[R, B], d: Derived[R],
         ops: Ops[R, B]) -> tuple[EscapeState[R], Proposal[R, B]]:
    """One cycle of escape (see the module docstring for the transitions)."""
    ranges = inputs.ranges
    threat = ops.lt(min_of(tuple(ranges[i] for i in d.front), ops), d.escape_distance)
    room_behind = ops.gt(free_distance(ranges, d.behind_terms, d, ops), d.rear_needed)
    dx, dy = ops.sub(inputs.x, state.x0), ops.sub(inputs.y, state.y0)
    backed = ops.ge(ops.add(ops.mul(dx, dx), ops.mul(dy, dy)), d.backup_sq)
    turned = ops.ge(ops.sub(inputs.stamp, state.t0), state.duration)
    idle, backing, turning = (ops.eq(state.mode, EscapeMode.IDLE), ops.eq(state.mode, EscapeMode.BACKING),
                              ops.eq(state.mode, EscapeMode.TURNING))

    start_backing = ops.and_(idle, threat, room_behind)
    start_turning = ops.or_(ops.and_(idle, threat, ops.not_(room_behind)),
                            ops.and_(backing, ops.or_(backed, ops.not_(room_behind))))
    keep_backing = ops.and_(backing, ops.not_(backed), room_behind)
    keep_turning = ops.and_(turning, ops.not_(turned))

    mode = ops.ite(start_backing, EscapeMode.BACKING,
                   ops.ite(keep_backing, EscapeMode.BACKING,
                           ops.ite(ops.or_(start_turning, keep_turning), EscapeMode.TURNING, EscapeMode.IDLE)))
    new_direction, new_duration = most_open(ranges, d, ops)
    new_state = EscapeState(
        mode=mode,
        x0=ops.ite(start_backing, inputs.x, state.x0),
        y0=ops.ite(start_backing, inputs.y, state.y0),
        t0=ops.ite(start_turning, inputs.stamp, state.t0),
        direction=ops.ite(start_turning, new_direction, state.direction),
        duration=ops.ite(start_turning, new_duration, state.duration),
    )
    is_backing = ops.eq(mode, EscapeMode.BACKING)
    is_turning = ops.eq(mode, EscapeMode.TURNING)
    proposal = Proposal(
        active=ops.or_(is_backing, is_turning),
        v=ops.ite(is_backing, ops.neg(d.max_reverse_speed), d.zero),
        omega=ops.ite(is_turning, ops.mul(new_state.direction, d.max_turn_rate), d.zero),
    )
    return new_state, proposal


ESCAPE = Behaviour("escape", init, step)
