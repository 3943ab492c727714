"""The door-transit behaviour (the paper's Section 4): slow down, centre in the doorway, pass; wait if closed.

Build one for a world's doors with :func:`door_transit` and slot it between avoid and move::

    behaviours = with_behaviour(DEFAULT_BEHAVIOURS, door_transit(world.doors, params), after="avoid")
    controller = ReactiveController(params, behaviours)

Geometry (:mod:`ark.doors.geometry`), per door that is not modelled closed (a closed door is a wall to the
planner): ``m`` its midpoint, ``u`` the unit vector along it, ``n`` its normal, ``h`` half its width. The robot
(pose estimate ``x, y``) is in the door's *zone* when ``|(p - m).u| <= h`` (it is in front of the opening) and
``|(p - m).n| <= Z`` with ``Z = avoid_distance + stop(max_speed) + diameter``, ``stop`` the governor's stopping
distance: a robot that enters the zone at top speed can still stop before its front sonar reads
``avoid_distance`` of the door.

Modes (an explicit state machine), active only in a zone and with a goal not yet reached that is no nearer
than the door's line (``dist >= n``: it may lie beyond the door; a goal in the room beside it is not a crossing):

* ``IDLE``: outside every zone (or no goal): inactive, move drives.
* ``WAITING``: the nearest front-sonar range ``f`` (``|bearing| <= front_half_angle``) is below the wait
  distance ``W = avoid_distance + stop(v_door) + governor_margin``, the echo comes from the door's line
  (``f <= n / cos(front_half_angle) - radius + governor_margin``, ``n`` the centre's distance from that
  line: a jamb or wall seen obliquely is farther) and the goal lies ahead (its bearing within move's
  drive cone, pi/4): the door (or whatever fills the doorway) is closed: speed 0, turn 0. The robot
  stays put at a safe distance, outside avoid's threshold, so it neither turns away nor escapes; it
  resumes when the doorway clears. If it stays closed the controller's BLOCKED rule (no progress for
  ``blocked_window`` seconds) fires: that is the stated waiting time, after which the supervisor replans
  without the door.
* ``PASSING``: speed ``v_door = max_speed * min(1, c / avoid_distance)`` with ``c = (width - diameter) / 2``
  the side clearance in the doorway (time to reach a jamb stays what it is in open space at full speed),
  scaled by ``max(0, 1 - |bearing| / (2 heading_tolerance))`` so that the robot turns in place until aimed
  through the doorway; turn ``max_turn_rate * bearing / (pi/4)`` towards the goal plus, while both side
  sonars (bearings nearest +-90 degrees) read less than half the door's width (the robot is between the
  jambs), the centring term ``max_turn_rate * (left - right) / avoid_distance``, all clamped to
  ``max_turn_rate``.

The transition is pure and written only against ``ops``: it runs on floats and yields z3 terms.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from ark.behaviours.avoid import threat
from ark.behaviours.common import DRIVE_CONE, Behaviour, Derived, Inputs, Proposal, clamp, free_distance, min_of
from ark.doors.geometry import door_frame, door_geometry
from ark.errors import InvalidArgument
from ark.params import RobotParams
from ark.verify.ops import Ops
from ark.world.model import Door

__all__ = ["DoorMode", "DoorState", "door_hold", "door_transit"]

R = TypeVar("R")
B = TypeVar("B")


class DoorMode(enum.IntEnum):
    """Door transit's modes."""

    IDLE = 0
    PASSING = 1
    WAITING = 2


@dataclass(frozen=True, slots=True)
class DoorState(Generic[R]):
    """The mode and the stamp at which it was entered."""

    mode: R
    since: R


def _side_index(bearings: tuple[float, ...], target: float) -> int:
    return min(range(len(bearings)), key=lambda i: abs(math.remainder(bearings[i] - target, 2 * math.pi)))


def _through(normal: R, dist_sq: R, ops: Ops[R, B]) -> B:
    """Whether the goal may lie beyond the door: it is no nearer than the door's line (``dist >= normal``).

    A goal short of the line (one in a room beside the door, reached without crossing it) leaves the door
    behaviours idle, so that neither takes a wall ahead for a shut door nor holds the robot still there.
    """
    return ops.ge(dist_sq, ops.mul(normal, normal))


def _passing(speed: R, width: R, inputs: Inputs[R, B], d: Derived[R], ops: Ops[R, B], params: RobotParams,
             left_i: int, right_i: int) -> tuple[R, R]:
    """The passing motion (docstring, ``PASSING``): door speed once aimed, turn to the goal, centre between jambs."""
    zero = ops.const(0)
    # drive only once aimed through the doorway (within twice the heading tolerance), so the robot turns in
    # place before it, rather than arcing into a jamb
    aim = ops.div_const(inputs.goal_bearing, 2.0 * params.heading_tolerance)
    v = ops.mul(speed, ops.max(zero, ops.sub(ops.const(1), ops.abs(aim))))
    left, right = inputs.ranges[left_i], inputs.ranges[right_i]
    half = ops.div_const(width, 2.0)
    between = ops.and_(ops.lt(left, half), ops.lt(right, half))
    centring = ops.ite(between, ops.div_const(ops.mul(d.max_turn_rate, ops.sub(left, right)),
                                              params.avoid_distance), zero)
    omega = clamp(ops.add(ops.mul(d.max_turn_rate, ops.div_const(inputs.goal_bearing, DRIVE_CONE)), centring),
                  ops.neg(d.max_turn_rate), d.max_turn_rate, ops)
    return v, omega


def door_transit(doors: Sequence[Door], params: RobotParams, *, name: str = "door_transit") -> Behaviour:
    """The door-transit behaviour for ``doors`` (a world's doors); see the module docstring."""
    geometry = door_geometry(doors, params)
    if not geometry:
        raise InvalidArgument("door_transit needs at least one door the robot fits through")
    left_i = _side_index(params.sonar_bearings, math.pi / 2)
    # an echo from the door's own line, seen by a robot at most front_half_angle off its normal, is no farther
    # than n / cos(front_half_angle) - radius (n: centre to door line), give or take the governor margin
    echo_gain = 1.0 / math.cos(params.front_half_angle)
    echo_offset = params.governor_margin - params.radius
    right_i = _side_index(params.sonar_bearings, -math.pi / 2)

    def init(d: Derived[R], ops: Ops[R, Any]) -> DoorState[R]:
        return DoorState(ops.const(DoorMode.IDLE), ops.const(0))

    def step(state: DoorState[R], inputs: Inputs[R, B], d: Derived[R],
             ops: Ops[R, B]) -> tuple[DoorState[R], Proposal[R, B]]:
        zero = ops.const(0)
        frames = [door_frame(g, inputs.x, inputs.y, ops) for g in geometry]
        dist_sq = ops.add(ops.mul(inputs.goal_dx, inputs.goal_dx), ops.mul(inputs.goal_dy, inputs.goal_dy))
        zoned = [ops.and_(ops.le(ops.abs(a), ops.const(g.half_width)), ops.le(n, ops.const(g.zone_depth)),
                          _through(n, dist_sq, ops))
                 for g, (a, n) in zip(geometry, frames, strict=True)]
        # the door whose zone the robot is in sets speed, wait distance, width and echo bound (first match wins)
        speed, wait, width, echo = zero, zero, zero, zero
        for g, (_, n), z in reversed(list(zip(geometry, frames, zoned, strict=True))):
            speed = ops.ite(z, ops.const(g.speed), speed)
            wait = ops.ite(z, ops.const(g.wait_distance), wait)
            width = ops.ite(z, ops.const(g.width), width)
            echo = ops.ite(z, ops.add(ops.mul(n, ops.const(echo_gain)), ops.const(echo_offset)), echo)
        inside = ops.or_(*zoned)
        wants = ops.and_(inside, inputs.has_goal, ops.gt(dist_sq, d.goal_tol_sq))
        front = min_of(tuple(inputs.ranges[i] for i in d.front), ops)
        cone_fraction = ops.div_const(inputs.goal_bearing, DRIVE_CONE)
        # closed: the doorway ahead is filled and the goal lies ahead, beyond it (not behind the robot)
        closed = ops.and_(ops.lt(front, wait), ops.le(front, echo), ops.le(ops.abs(cone_fraction), ops.const(1)))
        mode = ops.ite(wants, ops.ite(closed, DoorMode.WAITING, DoorMode.PASSING), DoorMode.IDLE)
        since = ops.ite(ops.eq(mode, state.mode), state.since, inputs.stamp)
        passing = ops.eq(mode, DoorMode.PASSING)

        v, omega = _passing(speed, width, inputs, d, ops, params, left_i, right_i)
        proposal = Proposal(active=wants, v=ops.ite(passing, v, zero), omega=ops.ite(passing, omega, zero))
        return DoorState(mode, since), proposal

    return Behaviour(name, init, step)


def door_hold(doors: Sequence[Door], params: RobotParams, *, name: str = "door_hold") -> Behaviour:
    """Pass or wait, rather than swerve, at a door: a behaviour placed between escape and avoid.

    It is active while the robot, with a goal not yet reached lying ahead (within move's drive cone) and
    heading within twice the heading tolerance of that goal's theta (the door's normal, for the centre-line
    waypoints of :mod:`ark.doors.approach`: square to the door), is on a door's crossing: centred on the opening
    (``|(p - m).u| <= h - radius``, so the jambs lie beside its corridor), at most
    ``width + radius + governor_margin + avoid_distance`` from the door's line on either side (a hinged
    panel's reach plus the approach to the standoff beyond it, :func:`ark.doors.geometry.standoffs`), or in the
    opening itself, and avoid sees a threat. There avoid would turn at the jambs (its flank sonars read them
    within ``avoid_distance * cos(bearing)``) and carry the robot off the centre line into them. Instead:

    * ``WAITING``, while something lies in the swept corridor within ``avoid_distance`` (a panel still
      swinging, a person stepping through): speed 0, turning in place towards the goal. The passive governor
      keeps a stopped robot blameless; if the doorway stays filled the controller's BLOCKED rule hands over to
      the supervisor, whose evidence then closes the door or marks the obstacle;
    * ``PASSING``, while the corridor is clear and only the jambs beside it are near: door transit's passing
      motion (the module docstring), at the door's speed, centring between the jambs.

    Escape keeps priority over it, and the governor bounds whatever it proposes.
    """
    geometry = door_geometry(doors, params)
    if not geometry:
        raise InvalidArgument("door_hold needs at least one door the robot fits through")
    left_i = _side_index(params.sonar_bearings, math.pi / 2)
    right_i = _side_index(params.sonar_bearings, -math.pi / 2)

    def init(d: Derived[R], ops: Ops[R, Any]) -> DoorState[R]:
        return DoorState(ops.const(DoorMode.IDLE), ops.const(0))

    def step(state: DoorState[R], inputs: Inputs[R, B], d: Derived[R],
             ops: Ops[R, B]) -> tuple[DoorState[R], Proposal[R, B]]:
        zero = ops.const(0)
        crossing = []
        speed, width = zero, zero
        dist_sq = ops.add(ops.mul(inputs.goal_dx, inputs.goal_dx), ops.mul(inputs.goal_dy, inputs.goal_dy))
        for g in reversed(geometry):  # the first door whose crossing the robot is on sets speed and width
            along, normal = door_frame(g, inputs.x, inputs.y, ops)
            reach = g.width + params.radius + params.governor_margin + params.avoid_distance
            on = ops.and_(ops.le(ops.abs(along), ops.const(max(0.0, g.half_width - params.radius))),
                          ops.le(normal, ops.const(reach)), _through(normal, dist_sq, ops))
            crossing.append(on)
            speed, width = ops.ite(on, ops.const(g.speed), speed), ops.ite(on, ops.const(g.width), width)
        ahead = ops.and_(ops.le(ops.abs(inputs.goal_bearing), ops.const(DRIVE_CONE)),
                         ops.le(ops.abs(inputs.goal_dtheta), ops.const(2.0 * params.heading_tolerance)))
        active = ops.and_(ops.or_(*crossing), inputs.has_goal, ops.gt(dist_sq, d.goal_tol_sq), ahead,
                          threat(inputs.ranges, d, ops))
        filled = ops.lt(free_distance(inputs.ranges, d.ahead_terms, d, ops), d.avoid_distance)
        mode = ops.ite(active, ops.ite(filled, DoorMode.WAITING, DoorMode.PASSING), DoorMode.IDLE)
        since = ops.ite(ops.eq(mode, state.mode), state.since, inputs.stamp)
        v, omega = _passing(speed, width, inputs, d, ops, params, left_i, right_i)
        turn = clamp(ops.mul(d.max_turn_rate, ops.div_const(inputs.goal_bearing, DRIVE_CONE)),
                     ops.neg(d.max_turn_rate), d.max_turn_rate, ops)
        proposal = Proposal(active, ops.ite(ops.and_(active, ops.not_(filled)), v, zero),
                            ops.ite(active, ops.ite(filled, turn, omega), zero))
        return DoorState(mode, since), proposal

    return Behaviour(name, init, step)
