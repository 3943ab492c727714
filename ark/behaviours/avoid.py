"""The avoid behaviour: stops the robot and turns it away from an object seen on a forward sonar.

Modes (an explicit state machine):

* ``IDLE``: inactive. A forward-facing sonar ``i`` (``|bearing_i| <= forward_half_angle``) *sees a
  threat* when its range is below ``avoid_distance * cos(bearing_i)`` (a disc of diameter
  ``avoid_distance`` ahead of the robot, so a wall passing alongside does not trigger). On a threat go
  to ``TURNING``, choosing the side with more room: left (+1) when the nearest forward-left range is at
  least the nearest forward-right range, else right (-1).
* ``TURNING``: speed 0, turn at ``max_turn_rate`` in the chosen direction (kept while turning, so the
  robot does not dither); back to ``IDLE`` once no forward sonar sees a threat.

Avoid never proposes a forward speed.
"""

from __future__ import annotations

import enum
from typing import Any, Generic, NamedTuple, TypeVar

from ark.behaviours.common import Behaviour, Derived, Inputs, Proposal
from ark.verify.ops import Ops

__all__ = ["AVOID", "AvoidMode", "AvoidState", "away", "init", "step", "threat"]

R = TypeVar("R")
B = TypeVar("B")


class AvoidMode(enum.IntEnum):
    """Avoid's modes."""

    IDLE = 0
    TURNING = 1


class AvoidState(NamedTuple, Generic[R]):
    """Mode and turn direction (+1 left, -1 right)."""

    mode: R
    direction: R


# module constants: an enum member lookup costs more than a global one
_IDLE, _TURNING = AvoidMode.IDLE, AvoidMode.TURNING


def init(d: Derived[R], ops: Ops[R, Any]) -> AvoidState[R]:
    """Avoid starts ``IDLE``."""
    return AvoidState(ops.const(AvoidMode.IDLE), ops.const(1))


def threat(ranges: tuple[R, ...], d: Derived[R], ops: Ops[R, B]) -> B:
    """Whether some forward-facing sonar reads below its avoid threshold."""
    return ops.or_(*[ops.lt(ranges[i], limit) for i, limit in zip(d.forward, d.avoid_threshold, strict=True)])


def away(ranges: tuple[R, ...], d: Derived[R], ops: Ops[R, B]) -> R:
    """+1 (left) when the nearest forward-left range is at least the nearest forward-right one, else -1."""
    left = ops.min_n([ranges[i] for i in d.forward_left]) if d.forward_left else d.max_range
    right = ops.min_n([ranges[i] for i in d.forward_right]) if d.forward_right else d.max_range
    return ops.ite(ops.ge(left, right), d.one, d.minus_one)


def step(state: AvoidState[R], inputs: Inputs[R, B], d: Derived[R],
         ops: Ops[R, B]) -> tuple[AvoidState[R], Proposal[R, B]]:
    """One cycle of avoid (see the module docstring for the transitions)."""
    ranges = inputs.ranges
    seen = threat(ranges, d, ops)
    start = ops.and_(ops.eq(state.mode, _IDLE), seen)
    direction = ops.select(start, lambda: away(ranges, d, ops), lambda: state.direction)
    new_state = AvoidState(ops.ite(seen, _TURNING, _IDLE), direction)
    proposal = Proposal(seen, d.zero, ops.mul(direction, d.max_turn_rate))
    return new_state, proposal


AVOID = Behaviour("avoid", init, step)
