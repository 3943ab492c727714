"""The drive model: the plant the simulator runs and the safety proofs reason about, written once over ``Ops``.

A synchro-drive base tracks its commanded velocity. The commanded speed and turn rate are first limited to
``robot.toml``'s command limits. Over a step of length ``t >= 0`` with the command held:

* **slowing down** (the command is below the current speed, in the direction of travel): the base brakes at
  ``b`` (``motion.max_brake``) down to the command, but not through zero: a command of the other sign brakes
  to a stop first and reverses only in a later step;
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


def speed_step(v: R, c: R, t: R, k: DriveConstants[R], ops: Ops[R, B]) -> tuple[R, R]:
    """Speed ``v`` under command ``c`` (already limited) for ``t``: the new speed and the signed distance."""
    bt, at = ops.mul(k.brake, t), ops.mul(k.accel, t)
    half_bt2, half_at2 = ops.div_const(ops.mul(bt, t), 2.0), ops.div_const(ops.mul(at, t), 2.0)
    # slowing forward: brake at b towards g = max(c, 0)
    g_f = ops.max(c, ops.const(0))
    fwd_v = ops.max(g_f, ops.sub(v, bt))
    fwd_x = ops.ite(ops.ge(ops.sub(v, bt), g_f), ops.sub(ops.mul(v, t), half_bt2),
                    ops.add(ops.mul(g_f, t), ops.div_const(ops.mul(ops.sub(v, g_f), ops.sub(v, g_f)), k.two_b)))
    # slowing backwards: brake at b towards g = min(c, 0)
    g_r = ops.min(c, ops.const(0))
    rev_v = ops.min(g_r, ops.add(v, bt))
    rev_x = ops.ite(ops.le(ops.add(v, bt), g_r), ops.add(ops.mul(v, t), half_bt2),
                    ops.sub(ops.mul(g_r, t), ops.div_const(ops.mul(ops.sub(v, g_r), ops.sub(v, g_r)), k.two_b)))
    # speeding up (or from rest): at most A towards c, then hold c
    gap = ops.sub(c, v)
    up = ops.ge(gap, ops.const(0))
    # the command itself once within reach (not v + (c - v), which may round past a limit the governor compares to)
    acc_v = ops.ite(ops.ge(ops.abs(gap), at), ops.add(v, ops.ite(up, at, ops.neg(at))), c)
    acc_x = ops.ite(ops.ge(ops.abs(gap), at), ops.add(ops.mul(v, t), ops.ite(up, half_at2, ops.neg(half_at2))),
                    ops.sub(ops.mul(c, t), ops.div_const(ops.mul(gap, ops.abs(gap)), k.two_a)))
    slowing_fwd = ops.and_(ops.gt(v, ops.const(0)), ops.lt(c, v))
    slowing_rev = ops.and_(ops.lt(v, ops.const(0)), ops.gt(c, v))
    new_v = ops.ite(slowing_fwd, fwd_v, ops.ite(slowing_rev, rev_v, acc_v))
    x = ops.ite(slowing_fwd, fwd_x, ops.ite(slowing_rev, rev_x, acc_x))
    return new_v, x


def step(state: DriveState[R], command_v: R, command_omega: R, t: R, k: DriveConstants[R],
         ops: Ops[R, B]) -> tuple[DriveState[R], R]:
    """One step of length ``t >= 0`` under a held command: the new state and the signed distance travelled."""
    c = _limit(command_v, ops.neg(k.max_reverse_speed), k.max_speed, ops)
    w = _limit(command_omega, ops.neg(k.max_turn_rate), k.max_turn_rate, ops)
    v, x = speed_step(state.v, c, t, k, ops)
    turn = ops.mul(k.turn_accel, t)
    omega = ops.add(state.omega, _limit(ops.sub(w, state.omega), ops.neg(turn), turn, ops))
    return DriveState(v, omega), x
