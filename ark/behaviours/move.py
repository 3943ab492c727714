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

from ark.behaviours.common import DRIVE_CONE, Behaviour, Derived, Inputs, Proposal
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


# module constants: an enum member lookup costs more than a global one
_IDLE, _TURNING, _DRIVING, _ALIGNING = MoveMode.IDLE, MoveMode.TURNING, MoveMode.DRIVING, MoveMode.ALIGNING


def init(d: Derived[R], ops: Ops[R, Any]) -> MoveState[R]:
    """Move starts ``IDLE``."""
    return MoveState(ops.const(MoveMode.IDLE))


def within_tolerance(inputs: Inputs[R, B], d: Derived[R], ops: Ops[R, B]) -> B:
    """Whether the goal's position is within ``goal_tolerance`` (compared squared: no root needed)."""
    dist_sq = ops.add(ops.mul(inputs.goal_dx, inputs.goal_dx), ops.mul(inputs.goal_dy, inputs.goal_dy))
    return ops.le(dist_sq, d.goal_tol_sq)


def _reached(near: B, inputs: Inputs[R, B], d: Derived[R], ops: Ops[R, B]) -> B:
    aligned = ops.le(ops.abs(inputs.goal_dtheta), d.heading_tol)
    return ops.and_(inputs.has_goal, near, ops.or_(ops.not_(inputs.align_goal), aligned))


def reached(inputs: Inputs[R, B], d: Derived[R], ops: Ops[R, B]) -> B:
    """Whether the current goal is reached: within tolerance, and aligned when its theta is honoured."""
    return _reached(within_tolerance(inputs, d, ops), inputs, d, ops)


def step(state: MoveState[R], inputs: Inputs[R, B], d: Derived[R],
         ops: Ops[R, B]) -> tuple[MoveState[R], Proposal[R, B]]:
    """One cycle of move (see the module docstring for the transitions)."""
    bearing = inputs.goal_bearing
    dist_sq = ops.add(ops.mul(inputs.goal_dx, inputs.goal_dx), ops.mul(inputs.goal_dy, inputs.goal_dy))
    near = ops.le(dist_sq, d.goal_tol_sq)
    idle = ops.or_(ops.not_(inputs.has_goal), _reached(near, inputs, d, ops))
    # hysteresis: once turning in place, keep turning until within the heading tolerance
    turn_limit = ops.ite(ops.eq(state.mode, _TURNING), d.heading_tol, d.drive_cone)
    turning = ops.gt(ops.abs(bearing), turn_limit)
    mode = ops.ite(idle, _IDLE, ops.ite(near, _ALIGNING, ops.ite(turning, _TURNING, _DRIVING)))
    driving = ops.eq(mode, _DRIVING)

    active = ops.not_(idle)
    v, omega = ops.select(driving, lambda: _drive(dist_sq, bearing, d, ops),
                          lambda: _spin(active, near, inputs, d, ops))
    return MoveState(mode), Proposal(active, v, omega)


def _drive(dist_sq: R, bearing: R, d: Derived[R], ops: Ops[R, B]) -> tuple[R, R]:
    """DRIVING's command; there ``|bearing| <= pi/4``, so the steering needs no clamp and the factor is >= 0."""
    cone_fraction = ops.div_const(bearing, DRIVE_CONE)
    speed = ops.mul(ops.min(d.max_speed, ops.mul(d.approach_gain, ops.sqrt(dist_sq))),
                    ops.sub(d.one, ops.abs(cone_fraction)))
    return speed, ops.mul(d.max_turn_rate, cone_fraction)


def _spin(active: B, near: B, inputs: Inputs[R, B], d: Derived[R], ops: Ops[R, B]) -> tuple[R, R]:
    """Turning in place (TURNING: towards the goal's bearing; ALIGNING: towards its theta), or nothing."""
    towards = ops.ite(near, inputs.goal_dtheta, inputs.goal_bearing)
    spin = ops.ite(ops.ge(towards, d.zero), d.max_turn_rate, ops.neg(d.max_turn_rate))
    return d.zero, ops.ite(active, spin, d.zero)


MOVE = Behaviour("move", init, step)
