"""The safety governor: applied last, whatever behaviour won.

The stopping-distance bound for forward speed ``v`` under the latency bound ``tau``, acceleration up
to ``A`` during the latency and braking ``b`` (Mitsch et al., static safety)::

    stop_distance(v) = v^2 / (2b) + (A/b + 1) * (A tau^2 / 2 + tau v)

which is the reaction distance ``v tau`` plus the braking distance ``v^2 / (2b)`` plus the
acceleration margin ``(A/b) tau v + (A/b + 1) A tau^2 / 2``. With moving obstacles no faster than
``V`` (passive safety) the bound grows by ``V v / b + (A/b + 1) tau V``. The governor clamps the
forward speed to the largest ``v >= 0`` with ``stop_distance(v) + margin <= d_ahead`` and the reverse
speed likewise with ``d_behind``, where ``d_ahead`` / ``d_behind`` are the free corridor distances of
:func:`ark.behaviours.common.free_distance`; it also limits ``v`` and ``omega`` to the command limits.

The robot need not stay in the straight corridor (it turns at up to ``max_turn_rate`` while it moves and
while it brakes), and a moving obstacle need not come from the corridor: the governor also bounds the speed
by every sonar, whatever its bearing (:func:`passive_speed`): the robot must be able to stop before an
obstacle at that echo (standing still, or with ``passive`` closing at ``V``) reaches it, counting its own
displacement towards the echo along a path that turns.
A reading at or below the sonar's minimum range counts as range 0 in both bounds.

Given the base's current ``speed``, a speed the corridor bound no longer allows (the obstacle came nearer than the
robot can stop from that speed) lowers the bound of that direction to at most ``speed - b tau`` (and at
least 0): the command is then so far below the current speed that the drive (:mod:`ark.plant`) brakes at
``b`` for the whole cycle (a command holds for at most ``tau``, TIME-1), which is exactly the braking branch
of the safety proofs. Without it the base could brake down to a slightly smaller command within the cycle
and then hold that speed, a plant the stopping-distance argument does not cover.
"""

from __future__ import annotations

from typing import Any, Generic, NamedTuple, TypeVar

from ark.behaviours.common import Derived, PassiveTerm, blanked, clamp, free_distance
from ark.verify.ops import Ops

__all__ = ["Governed", "govern", "max_safe_speed", "passive_speed", "stop_distance"]

R = TypeVar("R")
B = TypeVar("B")


def stop_distance(v: R, d: Derived[R], ops: Ops[R, Any], *, passive: bool = False) -> R:
    """The distance needed to stop from speed ``v >= 0`` after the latency, plus the governor margin."""
    qb, qc = (d.qb_passive, d.qc_passive) if passive else (d.qb, d.qc)
    return ops.add(ops.add(ops.mul(d.qa, ops.mul(v, v)), ops.mul(qb, v)), qc)


def max_safe_speed(free: R, d: Derived[R], ops: Ops[R, Any], *, passive: bool = False) -> R:
    """The largest ``v >= 0`` with ``stop_distance(v) <= free`` (0 when even ``v = 0`` does not fit).

    The positive root of ``qa v^2 + qb v + qc - free``: ``(sqrt(qb^2 + 4 qa (free - qc)) - qb) / (2 qa)``
    where ``1 / (2 qa) = b``; the radicand is floored at 0 (then the root is below ``qb`` and the speed 0).
    """
    qb, qc = (d.qb_passive, d.qc_passive) if passive else (d.qb, d.qc)
    radicand = ops.add(ops.mul(qb, qb), ops.mul(d.four_qa, ops.sub(free, qc)))
    root = ops.sqrt(ops.max(d.zero, radicand))
    return ops.max(d.zero, ops.mul(ops.sub(root, qb), d.max_brake))


def passive_speed(ranges: tuple[R, ...], terms: tuple[PassiveTerm[R], ...], d: Derived[R], ops: Ops[R, Any]) -> R:
    """The largest speed every sonar allows with obstacles closing at ``V`` (see :class:`PassiveTerm`).

    The minimum over sonars of ``max(0, (r - reach) * scale)``, ``r`` the sensed range (0 in the blanking
    distance); 0 when even standing still does not fit. Valid up to the direction's speed limit, which
    :func:`govern` applies as well.
    """
    # one max and one blanking test for the lot, not one per sonar: the same value, a much smaller formula
    speed = ops.max(d.zero, ops.min_n([ops.mul(ops.sub(ranges[t.index], t.reach), t.scale) for t in terms]))
    return ops.ite(ops.or_(*[blanked(ranges[t.index], d, ops) for t in terms]), d.zero, speed)


class Governed(NamedTuple, Generic[R, B]):
    """The governor's output: the command, whether it differs from the proposal, and the speed limits used."""

    v: R
    omega: R
    clamped: B
    v_ahead: R
    v_behind: R


def govern(v: R, omega: R, ranges: tuple[R, ...], d: Derived[R], ops: Ops[R, B], *,
           passive: bool = False, speed: R | None = None) -> Governed[R, B]:
    """Clamp a proposed ``(v, omega)`` to the command limits and to the stopping-distance bound.

    The bounds are also limited by :func:`passive_speed` over every sonar (still obstacles; with ``passive``
    obstacles closing at ``V``). With the base's
    current ``speed``, a direction whose bound that speed exceeds gets the bound 0 (brake; see the module
    docstring).
    """
    v_ahead = ops.min(d.max_speed, max_safe_speed(free_distance(ranges, d.ahead_terms, d, ops), d, ops,
                                                  passive=passive))
    v_behind = ops.min(d.max_reverse_speed, max_safe_speed(free_distance(ranges, d.behind_terms, d, ops), d, ops,
                                                           passive=passive))
    if speed is not None:  # brake a speed the corridor bound no longer allows at b all cycle (module docstring)
        slower = ops.mul(d.max_brake, d.tau)
        v_ahead = ops.ite(ops.gt(speed, v_ahead), ops.max(d.zero, ops.min(v_ahead, ops.sub(speed, slower))), v_ahead)
        v_behind = ops.ite(ops.gt(ops.neg(speed), v_behind),
                           ops.max(d.zero, ops.min(v_behind, ops.sub(ops.neg(speed), slower))), v_behind)
    # a path that turns leaves the straight corridor: every sonar bounds the speed too (still or moving obstacles)
    v_ahead = ops.min(v_ahead, passive_speed(ranges, d.passive_ahead if passive else d.static_ahead, d, ops))
    v_behind = ops.min(v_behind, passive_speed(ranges, d.passive_behind if passive else d.static_behind, d, ops))
    v_out = clamp(v, ops.neg(v_behind), v_ahead, ops)
    omega_out = clamp(omega, ops.neg(d.max_turn_rate), d.max_turn_rate, ops)
    clamped = ops.or_(ops.not_(ops.eq(v_out, v)), ops.not_(ops.eq(omega_out, omega)))
    return Governed(v_out, omega_out, clamped, v_ahead, v_behind)
