"""The drive model: the plant the simulator runs and the safety proofs reason about, written once over ``Ops``.

A synchro-drive base tracks its commanded velocity. The commanded speed and turn rate are first limited to
``robot.toml``'s command limits. Over a step of length ``t >= 0`` with the command held:

* **slowing down** (the command is below the current speed, in the direction of travel): the base brakes at
  ``b`` (``motion.max_brake``) down to the command, or to a stop when the command has the other sign, and
  from the stop speeds up backwards as below;
* **speeding up** otherwise (including from rest): it accelerates at ``A`` (``motion.max_accel``) towards the
  command and then holds it;
* the turn rate moves towards its command at ``motion.max_turn_accel`` either way.

:func:`step` returns the new :class:`DriveState` and the exact signed path length ``x`` travelled along the
heading in the step (the integral of the piecewise-linear speed). The simulator evaluates one step over the
whole time a command has been held (its physics substeps take differences of it), so the body travels
exactly the plant's distance, and the proofs (SAFE-1/brake, SAFE-1/forward, ...) reason about the same step.
"""

from __future__ import annotations

from typing import Any, Generic, NamedTuple, TypeVar

from ark.params import RobotParams
from ark.verify.ops import Ops

__all__ = ["DriveConstants", "DriveState", "constants", "speed_step", "step"]

R = TypeVar("R")
B = TypeVar("B")


class DriveState(NamedTuple, Generic[R]):
    """The base's actual forward speed (m/s, negative backwards) and turn rate (rad/s)."""

    v: R
    omega: R


class DriveConstants(NamedTuple, Generic[R]):
    """The drive's limits in the ops' number type; ``two_a``/``two_b`` are Python floats for ``div_const``."""

    max_speed: R
    max_reverse_speed: R
    max_turn_rate: R
    accel: R
    brake: R
    turn_accel: R
    two_a: float
    two_b: float


def constants(p: RobotParams, ops: Ops[R, Any]) -> DriveConstants[R]:
    """The drive's limits from ``robot.toml`` (exact rationals on z3)."""

    def ex(key: str) -> R:
        return ops.const(p.exact(key))

    return DriveConstants(ex("motion.max_speed"), ex("motion.max_reverse_speed"), ex("motion.max_turn_rate"),
                          ex("motion.max_accel"), ex("motion.max_brake"), ex("motion.max_turn_accel"),
                          2.0 * p.max_accel, 2.0 * p.max_brake)


def _limit(x: R, lo: R, hi: R, ops: Ops[R, Any]) -> R:
    return ops.max(lo, ops.min(x, hi))


def _speed_up(v: R, c: R, t: R, k: DriveConstants[R], ops: Ops[R, B]) -> tuple[R, R]:
    """From ``v``, accelerate at most ``A`` towards ``c`` for ``t``, then hold ``c``: (speed, distance)."""
    at = ops.mul(k.accel, t)
    half_at2 = ops.div_const(ops.mul(at, t), 2.0)
    gap = ops.sub(c, v)
    up = ops.ge(gap, ops.const(0))
    far = ops.ge(ops.abs(gap), at)
    # the command itself once within reach (not v + (c - v), which may round past a limit the governor compares to)
    new_v = ops.ite(far, ops.add(v, ops.ite(up, at, ops.neg(at))), c)
    x = ops.ite(far, ops.add(ops.mul(v, t), ops.ite(up, half_at2, ops.neg(half_at2))),
                ops.sub(ops.mul(c, t), ops.div_const(ops.mul(gap, ops.abs(gap)), k.two_a)))
    return new_v, x


def _slow_down(v: R, c: R, g: R, t: R, k: DriveConstants[R], ops: Ops[R, B]) -> tuple[R, R]:
    """From ``v``, brake at ``b`` to ``g`` (the command, or 0 when the command reverses), then speed up towards ``c``.

    ``sign`` of travel is that of ``v - g``; the braking phase lasts ``|v - g| / b``.
    """
    span = ops.abs(ops.sub(v, g))
    t_brake = ops.div_const(span, float(k.two_b) / 2.0)
    bt = ops.mul(k.brake, t)
    half_bt2 = ops.div_const(ops.mul(bt, t), 2.0)
    forward = ops.gt(v, g)
    braking = ops.le(t, t_brake)
    brake_v = ops.ite(forward, ops.sub(v, bt), ops.add(v, bt))
    brake_x = ops.ite(forward, ops.sub(ops.mul(v, t), half_bt2), ops.add(ops.mul(v, t), half_bt2))
    then_v, then_x = _speed_up(g, c, ops.sub(t, t_brake), k, ops)
    braked = ops.div_const(ops.mul(ops.sub(v, g), ops.add(v, g)), k.two_b)  # (v^2 - g^2) / 2b
    stopping_x = ops.ite(forward, braked, ops.neg(braked))  # signed like the travel
    return ops.ite(braking, brake_v, then_v), ops.ite(braking, brake_x, ops.add(stopping_x, then_x))


def speed_step(v: R, c: R, t: R, k: DriveConstants[R], ops: Ops[R, B]) -> tuple[R, R]:
    """Speed ``v`` under command ``c`` (already limited) for ``t``: the new speed and the signed distance."""
    zero = ops.const(0)
    slowing_fwd = ops.and_(ops.gt(v, zero), ops.lt(c, v))
    slowing_rev = ops.and_(ops.lt(v, zero), ops.gt(c, v))
    # braking ends at the command, or at a stop when the command reverses the direction of travel
    g = ops.ite(slowing_fwd, ops.max(c, zero), ops.min(c, zero))
    return ops.select(ops.or_(slowing_fwd, slowing_rev), lambda: _slow_down(v, c, g, t, k, ops),
                      lambda: _speed_up(v, c, t, k, ops))


def step(state: DriveState[R], command_v: R, command_omega: R, t: R, k: DriveConstants[R],
         ops: Ops[R, B]) -> tuple[DriveState[R], R]:
    """One step of length ``t >= 0`` under a held command: the new state and the signed distance travelled."""
    c = _limit(command_v, ops.neg(k.max_reverse_speed), k.max_speed, ops)
    w = _limit(command_omega, ops.neg(k.max_turn_rate), k.max_turn_rate, ops)
    v, x = speed_step(state.v, c, t, k, ops)
    turn = ops.mul(k.turn_accel, t)
    omega = ops.add(state.omega, _limit(ops.sub(w, state.omega), ops.neg(turn), turn, ops))
    return DriveState(v, omega), x
