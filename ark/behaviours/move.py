"""The move behaviour: steers towards the current goal (the paper's Figure 6 takes goals from a list).

Modes (an explicit state machine):

* ``IDLE``: no goal, or the goal is reached (within ``goal_tolerance``, and, when ``align_goal`` is
  set, within ``heading_tolerance`` of the goal's theta): inactive.
* ``TURNING``: the goal's bearing is outside the drive cone (``|bearing| > pi/4``, or still above
  ``heading_tolerance`` after turning began): turn in place towards it at ``max_turn_rate``.
* ``DRIVING``: drive at ``min(max_speed, approach_gain * distance) * (1 - |bearing| / (pi/4))``,
  steering ``max_turn_rate * bearing / (pi/4)``.
* ``ALIGNING``: within tolerance of a goal whose theta is honoured: turn in place to the goal's theta.

The controller pops the goal when move reports it reached; move itself keeps no goal list.
"""

from __future__ import annotations

import enum
from typing import Any, Generic, NamedTuple, TypeVar

from ark.behaviours.common import DRIVE_CONE, Behaviour, Derived, Inputs, Proposal, clamp
from ark.verify.ops import Ops

__all__ = ["MOVE", "MoveMode", "MoveState", "init", "reached", "step"]

R = TypeVar("R")
B = TypeVar("B")


class MoveMode(enum.IntEnum):
    """Move's modes."""

    IDLE = 0
    TURNING = 1
    DRIVING = 2
    ALIGNING = 3


class MoveState(NamedTuple, Generic[R]):
    """Move's mode."""

    mode: R


def init(d: Derived[R], ops: Ops[R, Any]) -> MoveState[R]:
    """Move starts ``IDLE``."""
    return MoveState(ops.const(MoveMode.IDLE))


def within_tolerance(inputs: Inputs[R, B], d: Derived[R], ops: Ops[R, B]) -> B:
    """Whether the goal's position is within ``goal_tolerance`` (compared squared: no root needed)."""
    dist_sq = ops.add(ops.mul(inputs.goal_dx, inputs.goal_dx), ops.mul(inputs.goal_dy, inputs.goal_dy))
    return ops.le(dist_sq, d.goal_tol_sq)


def reached(inputs: Inputs[R, B], d: Derived[R], ops: Ops[R, B]) -> B:
    """Whether the current goal is reached: within tolerance, and aligned when its theta is honoured."""
    aligned = ops.le(ops.abs(inputs.goal_dtheta), d.heading_tol)
    return ops.and_(inputs.has_goal, within_tolerance(inputs, d, ops),
                    ops.or_(ops.not_(inputs.align_goal), aligned))


def step(state: MoveState[R], inputs: Inputs[R, B], d: Derived[R],
         ops: Ops[R, B]) -> tuple[MoveState[R], Proposal[R, B]]:
    """One cycle of move (see the module docstring for the transitions)."""
    bearing = inputs.goal_bearing
    near = within_tolerance(inputs, d, ops)
    done = reached(inputs, d, ops)
    aligning = ops.and_(inputs.has_goal, near, ops.not_(done))
    was_turning = ops.eq(state.mode, MoveMode.TURNING)
    turn_limit = ops.ite(was_turning, d.heading_tol, d.drive_cone)  # hysteresis: turn until well aimed
    turning = ops.gt(ops.abs(bearing), turn_limit)
    mode = ops.ite(ops.or_(ops.not_(inputs.has_goal), done), MoveMode.IDLE,
                   ops.ite(aligning, MoveMode.ALIGNING,
                           ops.ite(turning, MoveMode.TURNING, MoveMode.DRIVING)))
    is_driving = ops.eq(mode, MoveMode.DRIVING)
    is_turning = ops.eq(mode, MoveMode.TURNING)
    is_aligning = ops.eq(mode, MoveMode.ALIGNING)

    distance = ops.sqrt(ops.add(ops.mul(inputs.goal_dx, inputs.goal_dx), ops.mul(inputs.goal_dy, inputs.goal_dy)))
    cone_fraction = ops.div_const(bearing, DRIVE_CONE)
    speed = ops.mul(ops.min(d.max_speed, ops.mul(d.approach_gain, distance)),
                    ops.max(d.zero, ops.sub(d.one, ops.abs(cone_fraction))))
    steer = clamp(ops.mul(d.max_turn_rate, cone_fraction), ops.neg(d.max_turn_rate), d.max_turn_rate, ops)
    turn_bearing = ops.ite(ops.ge(bearing, d.zero), d.max_turn_rate, ops.neg(d.max_turn_rate))
    turn_theta = ops.ite(ops.ge(inputs.goal_dtheta, d.zero), d.max_turn_rate, ops.neg(d.max_turn_rate))
    proposal = Proposal(
        active=ops.or_(is_driving, is_turning, is_aligning),
        v=ops.ite(is_driving, speed, d.zero),
        omega=ops.ite(is_driving, steer, ops.ite(is_turning, turn_bearing, ops.ite(is_aligning, turn_theta, d.zero))),
    )
    return MoveState(mode), proposal


MOVE = Behaviour("move", init, step)
