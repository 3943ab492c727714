"""The goal-first behaviour: drive to a goal that lies nearer than what avoid reacts to.

Avoid turns the robot away from anything within ``avoid_distance`` in its swept corridor, so on its own the
paper's controller never reaches a goal closer than ``radius + avoid_distance`` to a wall it faces (a goal
0.4 m from a wall, which the planner finds free for the bundled robot). The executor's controller
(:func:`ark.doors.controller.controller_for`) places this behaviour just above avoid:

* it is active when the goal lies *first* in the swept corridor (:func:`first_in_corridor`: ahead,
  ``goal_dx > 0``, within the radius of the heading line, ``goal_dy^2 <= radius^2``, and no farther than
  the free distance ahead, the governor's own corridor bound), that free distance is below
  ``avoid_distance`` (avoid's corridor threat), no flank sonar sees avoid's flank threat, and move still has
  work to do (the goal not reached): what avoid would react to then lies beyond the goal, where the robot
  never goes. A flank echo is beside the robot already, and avoid keeps it off (driving on alongside it
  could bring it within the sonars' blanking range, where the governor allows no motion at all), unless the
  goal is *within reach* (:func:`within_reach`): nearer than the nearest echo lies beyond the blanking
  distance, so a straight drive to it brings no surface into the blanking range. Without that exception a
  goal 0.4 m from two walls is never reached: each turn towards it brings a wall onto a flank sonar, avoid
  turns the robot back, and the two alternate until BLOCKED;
* its proposal is move's (it runs move's transition on a state of its own), so the robot drives to the goal
  and stops there; the governor bounds the command as it bounds every other.

With an obstacle in the corridor short of the goal it is inactive, and avoid acts as in the paper.
"""

from __future__ import annotations

from typing import Any, TypeVar

from ark.behaviours import move
from ark.behaviours.avoid import flank_threat
from ark.behaviours.common import Behaviour, Derived, Inputs, Proposal, free_distance
from ark.verify.ops import Ops

__all__ = ["GOAL_FIRST", "first_in_corridor", "init", "step", "within_reach"]

R = TypeVar("R")
B = TypeVar("B")


def first_in_corridor(inputs: Inputs[R, B], d: Derived[R], ops: Ops[R, B]) -> B:
    """Whether the goal lies in the swept corridor ahead, no farther than the free distance there."""
    return ops.and_(inputs.has_goal, ops.gt(inputs.goal_dx, d.zero),
                    ops.le(ops.mul(inputs.goal_dy, inputs.goal_dy), d.corridor_sq),
                    ops.le(inputs.goal_dx, free_distance(inputs.ranges, d.ahead_terms, d, ops)))


def within_reach(inputs: Inputs[R, B], d: Derived[R], ops: Ops[R, B]) -> B:
    """Whether the goal is nearer than the nearest echo lies beyond the blanking distance."""
    dist_sq = ops.add(ops.mul(inputs.goal_dx, inputs.goal_dx), ops.mul(inputs.goal_dy, inputs.goal_dy))
    # the root move's drive takes too (one term in a proof): compared with it, the test stays linear
    return ops.le(ops.sqrt(dist_sq), ops.sub(ops.min_n(inputs.ranges), d.blanking))


def init(d: Derived[R], ops: Ops[R, Any]) -> move.MoveState[R]:
    """Goal first keeps a move state of its own (its turning hysteresis); it starts ``IDLE``."""
    return move.init(d, ops)


def step(state: move.MoveState[R], inputs: Inputs[R, B], d: Derived[R],
         ops: Ops[R, B]) -> tuple[move.MoveState[R], Proposal[R, B]]:
    """One cycle: move's transition, proposed only while the goal is first and avoid sees a threat."""
    new, proposal = move.step(state, inputs, d, ops)
    # only the corridor's part of avoid's threat lies beyond the goal; a flank echo is beside the robot now, and
    # keeps goal first off unless the goal is within reach
    ahead = ops.lt(free_distance(inputs.ranges, d.ahead_terms, d, ops), d.avoid_distance)
    flank_clear = ops.or_(ops.not_(flank_threat(inputs.ranges, d, ops)), within_reach(inputs, d, ops))
    active = ops.and_(proposal.active, first_in_corridor(inputs, d, ops), ahead, flank_clear)
    return new, Proposal(active, ops.ite(active, proposal.v, d.zero), ops.ite(active, proposal.omega, d.zero))


GOAL_FIRST = Behaviour("goal_first", init, step)
