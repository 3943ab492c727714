"""What every behaviour shares: its inputs, its proposal, the behaviour record, and derived constants.

A behaviour is a pure transition ``step(state, inputs, derived, ops) -> (state', proposal)`` written
only against :class:`ark.verify.ops.Ops`, so the same code runs on floats and yields z3 terms.

:class:`Inputs` is the behaviour's view of one percept: the sonar ranges, the controller's pose
estimate, the current speed, the stamp, and the current goal already expressed in the robot frame
(``goal_dx`` ahead, ``goal_dy`` to the left, ``goal_bearing`` = atan2(dy, dx), ``goal_dtheta`` the
wrapped heading error to the goal's theta). The trigonometry of the goal is done once per cycle by the
controller on floats; for proofs these are free reals.

:class:`Derived` holds the per-parameter constants (built once by :func:`derive` with the ops at hand:
exact rationals for z3, plain floats for execution), including the sonar geometry the governor and
escape use to turn twelve ranges into a free distance ahead of and behind the robot's swept corridor.

The per-cycle value types (:class:`Inputs`, :class:`Proposal`, the behaviour states) are named tuples:
immutable like frozen dataclasses, and several times cheaper to build, which matters at a dozen a cycle.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Generic, NamedTuple, TypeVar

from ark.params import RobotParams
from ark.verify.ops import Ops

__all__ = [
    "DRIVE_CONE",
    "Behaviour",
    "Derived",
    "Inputs",
    "PassiveTerm",
    "Proposal",
    "SonarTerm",
    "blanked",
    "clamp",
    "derive",
    "free_distance",
    "heading_spread",
    "idle_proposal",
    "min_of",
]

R = TypeVar("R")
B = TypeVar("B")

# move drives while the goal lies within this bearing (a steering gain, not a physical constant)
DRIVE_CONE = math.pi / 4.0


class Inputs(NamedTuple, Generic[R, B]):
    """One cycle's inputs to every behaviour (see the module docstring for the frame conventions)."""

    ranges: tuple[R, ...]
    x: R
    y: R
    v: R
    stamp: R
    goal_dx: R
    goal_dy: R
    goal_bearing: R
    goal_dtheta: R
    has_goal: B
    align_goal: B


class Proposal(NamedTuple, Generic[R, B]):
    """A behaviour's output: ``active`` says whether it wants control; ``v``/``omega`` its command."""

    active: B
    v: R
    omega: R


def idle_proposal(ops: Ops[R, B]) -> Proposal[R, B]:
    """The proposal of a behaviour that does not want control."""
    return Proposal(ops.false, ops.const(0), ops.const(0))


@dataclass(frozen=True, slots=True)
class SonarTerm(Generic[R]):
    """How one sonar bounds the free distance along the swept corridor (forward or backward).

    An echo at range ``r`` (from the rim) in a beam of half-width ``w/2`` about bearing ``b`` means no
    obstacle point of that beam is nearer than ``r``. Every such point lies at least
    ``offset + gain * r`` along the direction of travel beyond the robot's front (``offset =
    R cos b' - R``, ``gain = cos(|b'| + w/2)``, ``b'`` the bearing from the direction of travel), and
    beyond range ``cut`` the whole beam lies outside the corridor of half-width ``R`` (``cut =
    R (1 - sin|b'|) / sin(|b'| - w/2)``; ``None`` when the beam straddles the direction of travel).
    Constants are in the ops' number type.
    """

    index: int
    offset: R
    gain: R
    cut: R | None


def _corridor_cut(p: RobotParams, rel: float) -> float:
    """The range beyond which a beam at relative bearing ``rel`` lies wholly outside the swept corridor."""
    inner = rel - p.sonar_beam_width / 2.0
    return math.inf if inner <= 0.0 else p.radius * (1.0 - math.sin(rel)) / math.sin(inner)


def _sonar_terms(p: RobotParams, backwards: bool, ops: Ops[R, Any]) -> tuple[SonarTerm[R], ...]:
    radius, half = p.radius, p.sonar_beam_width / 2.0
    terms = []
    for i, bearing in enumerate(p.sonar_bearings):
        rel = abs(math.remainder(bearing - (math.pi if backwards else 0.0), 2.0 * math.pi))
        cut = _corridor_cut(p, rel)
        if rel >= math.pi / 2.0 or cut <= 0.0:
            continue  # this beam never sees into the corridor on this side
        gain = math.cos(min(rel + half, math.pi / 2.0))
        terms.append(SonarTerm(i, ops.const(radius * math.cos(rel) - radius), ops.const(gain),
                               None if math.isinf(cut) else ops.const(cut)))
    return tuple(terms)


@dataclass(frozen=True, slots=True)
class PassiveTerm(Generic[R]):
    """How one sonar bounds the speed along a direction of travel when obstacles move (passive safety).

    An echo at range ``r`` on relative bearing ``b'`` (from the direction of travel) may be an obstacle
    closing at up to ``V``. Within ``tau + (v + A tau) / b`` the robot has stopped; by then the obstacle has
    come ``V v / b + (A/b + 1) tau V`` nearer and the robot has moved at most ``S(v) = v^2 / (2b) + (A/b + 1)(A
    tau^2 / 2 + tau v)`` along its path, of which at most ``c = max(0, cos(max(0, |b'| - w/2 - phi)))`` points
    towards the echo: the obstacle point's direction from the centre lies within the beam, and the path's
    direction within ``phi`` (:func:`heading_spread`) of the heading, since it turns at most ``max_turn_rate``
    until it stops; the displacement along a direction is at most the path length times the largest cosine, so
    no trigonometry of the path is needed. The gap from the rim to the echo is at least ``g r`` with ``g =
    cos(w/2)`` (the transducer sits on the rim). Below the speed limit ``u`` of that direction ``v^2 <= u v``,
    so ``S(v) <= (u / (2b) + (A/b + 1) tau) v + (A/b + 1) A tau^2 / 2``, and the quadratic need is bounded by a
    line: ``qb v + qc <= g r`` with ``qb = c (u / (2b) + (A/b + 1) tau) + V / b`` and ``qc = c (A/b + 1) A tau^2
    / 2 + (A/b + 1) tau V + margin``. Stored as ``reach = qc / g`` and ``scale = g / qb``: the speed bound is
    ``max(0, (r - reach) * scale)`` (linear, so no square root for the proofs).
    """

    index: int
    reach: R
    scale: R


def heading_spread(p: RobotParams, backwards: bool) -> float:
    """How far the heading can turn before the robot has stopped, at ``max_turn_rate`` throughout (radians).

    From a speed within the direction's limit ``u`` the robot stops within ``tau + (u + A tau) / b`` (the
    latency at up to ``A``, then braking at ``b``); turning at up to ``max_turn_rate`` meanwhile, every
    direction of its path lies within this angle of the heading it had when the reading was taken.
    """
    a, b, tau = p.max_accel, p.max_brake, p.reaction_latency
    limit = p.max_reverse_speed if backwards else p.max_speed
    return p.max_turn_rate * (tau + (limit + a * tau) / b)


def _passive_terms(p: RobotParams, backwards: bool, ops: Ops[R, Any], *,
                   moving: bool = True) -> tuple[PassiveTerm[R], ...]:
    """Per-sonar speed bounds along a direction of travel, for paths that turn (see :class:`PassiveTerm`).

    ``moving``: obstacles close at up to ``V`` (passive safety); else they stand still (static safety), and a
    sonar whose beam the path can never turn towards (``c = 0``) bounds nothing and gets no term.
    """
    a, b, tau = p.exact("motion.max_accel"), p.exact("motion.max_brake"), p.exact("timing.reaction_latency")
    big_v = p.exact("safety.person_speed") if moving else Fraction(0)
    margin = p.exact("safety.governor_margin")
    limit = p.exact("motion.max_reverse_speed" if backwards else "motion.max_speed")
    ab1 = a / b + 1
    half = p.sonar_beam_width / 2.0
    spread = heading_spread(p, backwards)
    g = Fraction(math.cos(half))
    terms = []
    for i, bearing in enumerate(p.sonar_bearings):
        rel = abs(math.remainder(bearing - (math.pi if backwards else 0.0), 2.0 * math.pi))
        off = max(0.0, rel - half - spread)  # the path's direction can come this near the beam's edge
        c = Fraction(math.cos(off)) if off < math.pi / 2.0 else Fraction(0)
        if c == 0 and not moving:
            continue
        qb = c * (limit / (2 * b) + ab1 * tau) + big_v / b
        qc = c * ab1 * a * tau * tau / 2 + ab1 * tau * big_v + margin
        terms.append(PassiveTerm(i, ops.const(qc / g), ops.const(g / qb)))
    return tuple(terms)


@dataclass(frozen=True)
class Derived(Generic[R]):
    """Per-parameter constants in the ops' number type, plus the index sets of the sonar sectors."""

    params: RobotParams
    front: tuple[int, ...]  # sonars "directly in front": |bearing| <= front_half_angle
    forward: tuple[int, ...]  # forward-facing sonars: |bearing| <= forward_half_angle
    forward_left: tuple[int, ...]
    forward_right: tuple[int, ...]
    avoid_distance: R  # avoid reacts to a free distance ahead below this
    avoid_clear: R  # ... and keeps turning until it is at least this (avoid_distance + radius: hysteresis)
    avoid_hysteresis: R  # avoid changes side only for this much more room on the other side (the radius)
    avoid_pass_time: R  # avoid's pass straight ahead after a turn lasts this long: avoid_distance / max_speed
    corridor_sq: R  # the swept corridor's half width squared (the radius squared): a goal within it lies ahead
    ahead_terms: tuple[SonarTerm[R], ...]
    # forward sonars whose beam leaves the swept corridor within the blanking distance (the +-60 degree ones):
    # what they see is beside the corridor, and avoid watches them for what is about to enter it
    flank: tuple[int, ...]
    flank_threshold: tuple[R, ...]  # per flank sonar: avoid_distance * cos(bearing)
    behind_terms: tuple[SonarTerm[R], ...]
    zero: R
    one: R
    minus_one: R
    turn_candidates: tuple[int, ...]  # sonars escape may turn towards: all but the front ones
    turn_bearings: tuple[R, ...]  # their bearings
    seconds_per_radian: R  # 1 / max_turn_rate
    turn_reversal: R  # 2 max_turn_rate / max_turn_accel: the time the base takes to reverse a full-rate turn
    tau: R
    max_speed: R
    max_reverse_speed: R
    max_turn_rate: R
    max_brake: R
    max_range: R
    escape_distance: R
    backup_sq: R
    rear_needed: R  # backup_distance + rear_clearance
    goal_tol_sq: R
    heading_tol: R
    drive_cone: R  # |goal bearing| beyond which move turns in place
    approach_gain: R  # move's speed per metre to the goal: max_accel / max_speed (1/s)
    progress_epsilon: R
    blocked_window: R
    max_escapes: R
    bearings: tuple[float, ...]
    # the governor's quadratic stop_distance(v) + margin = qa v^2 + qb v + qc (static; passive adds V terms)
    qa: R
    four_qa: R
    qb: R
    qc: R
    qb_passive: R
    qc_passive: R
    # a reading at or below this (the sonar's minimum range, as the sensor reports it) means "something within
    # the blanking distance, exact range unknown": it counts as range 0
    blanking: R
    passive_ahead: tuple[PassiveTerm[R], ...]  # per sonar, for forward travel (passive safety, every direction)
    passive_behind: tuple[PassiveTerm[R], ...]  # per sonar, for reverse travel
    # the same bounds with still obstacles (V = 0): they cover a path that turns out of the straight corridor
    static_ahead: tuple[PassiveTerm[R], ...]
    static_behind: tuple[PassiveTerm[R], ...]


def derive(p: RobotParams, ops: Ops[R, B]) -> Derived[R]:
    """The constants of ``p`` in ``ops``' number type (exact rationals where ``robot.toml`` gives them)."""

    def ex(key: str) -> R:
        return ops.const(p.exact(key))

    bearings = p.sonar_bearings
    front = tuple(i for i, b in enumerate(bearings) if abs(b) <= p.front_half_angle + 1e-12)
    forward = tuple(i for i, b in enumerate(bearings) if abs(b) <= p.forward_half_angle + 1e-12)
    flank = tuple(i for i in forward if _corridor_cut(p, abs(bearings[i])) <= p.sonar_min_range)
    backup = ex("behaviour.backup_distance")
    tol = ex("behaviour.goal_tolerance")
    a, b, tau = p.exact("motion.max_accel"), p.exact("motion.max_brake"), p.exact("timing.reaction_latency")
    big_v, margin = p.exact("safety.person_speed"), p.exact("safety.governor_margin")
    ab1 = a / b + 1
    qb, qc = ab1 * tau, ab1 * a * tau * tau / 2 + margin
    return Derived(
        params=p,
        front=front,
        forward=forward,
        forward_left=tuple(i for i in forward if bearings[i] > 1e-12),
        forward_right=tuple(i for i in forward if bearings[i] < -1e-12),
        avoid_distance=ex("behaviour.avoid_distance"),
        avoid_clear=ops.const(p.exact("behaviour.avoid_distance") + p.exact("base.diameter") / 2),
        avoid_hysteresis=ops.const(p.exact("base.diameter") / 2),
        avoid_pass_time=ops.const(p.exact("behaviour.avoid_distance") / p.exact("motion.max_speed")),
        corridor_sq=ops.const((p.exact("base.diameter") / 2) ** 2),
        ahead_terms=_sonar_terms(p, False, ops),
        flank=flank,
        flank_threshold=tuple(ops.const(p.avoid_distance * math.cos(bearings[i])) for i in flank),
        behind_terms=_sonar_terms(p, True, ops),
        zero=ops.const(0),
        one=ops.const(1),
        minus_one=ops.const(-1),
        turn_candidates=tuple(i for i in range(len(bearings)) if i not in front),
        turn_bearings=tuple(ops.const(b) for i, b in enumerate(bearings) if i not in front),
        seconds_per_radian=ops.const(1 / p.exact("motion.max_turn_rate")),
        turn_reversal=ops.const(2 * p.exact("motion.max_turn_rate") / p.exact("motion.max_turn_accel")),
        tau=ex("timing.reaction_latency"),
        max_speed=ex("motion.max_speed"),
        max_reverse_speed=ex("motion.max_reverse_speed"),
        max_turn_rate=ex("motion.max_turn_rate"),
        max_brake=ex("motion.max_brake"),
        max_range=ex("sonar.max_range"),
        escape_distance=ex("behaviour.escape_distance"),
        backup_sq=ops.mul(backup, backup),
        rear_needed=ops.add(backup, ex("behaviour.rear_clearance")),
        goal_tol_sq=ops.mul(tol, tol),
        heading_tol=ops.const(p.heading_tolerance),
        drive_cone=ops.const(DRIVE_CONE),
        approach_gain=ops.const(p.exact("motion.max_accel") / p.exact("motion.max_speed")),
        progress_epsilon=ex("behaviour.progress_epsilon"),
        blocked_window=ex("behaviour.blocked_window"),
        max_escapes=ops.const(p.max_escapes),
        bearings=bearings,
        qa=ops.const(1 / (2 * b)),
        four_qa=ops.const(2 / b),
        qb=ops.const(qb),
        qc=ops.const(qc),
        qb_passive=ops.const(qb + big_v / b),
        qc_passive=ops.const(qc + ab1 * tau * big_v),
        # the binary64 number just above the minimum range: exact in every interpretation, and at least both the
        # decimal minimum range (the proofs' readings) and its binary64 rounding (what the sensor clamps to)
        blanking=ops.const(Fraction(math.nextafter(p.sonar_min_range, math.inf))),
        passive_ahead=_passive_terms(p, False, ops),
        passive_behind=_passive_terms(p, True, ops),
        static_ahead=_passive_terms(p, False, ops, moving=False),
        static_behind=_passive_terms(p, True, ops, moving=False),
    )


def min_of(values: tuple[R, ...], ops: Ops[R, Any]) -> R:
    """The minimum of a non-empty tuple (``ops.min_n``: a left fold, the first on ties)."""
    return ops.min_n(values)


def blanked(r: R, d: Derived[R], ops: Ops[R, B]) -> B:
    """Whether a reading is at or below the minimum range: something within the blanking distance, range unknown."""
    return ops.le(r, d.blanking)


def free_distance(ranges: tuple[R, ...], terms: tuple[SonarTerm[R], ...], d: Derived[R], ops: Ops[R, B]) -> R:
    """A lower bound on how far the robot's swept corridor is free of sensed obstacles (see :class:`SonarTerm`).

    The minimum of the sonar's maximum range (nothing sensed) and, for each sonar that can see into the
    corridor, ``offset + gain * r`` when its range ``r`` is within its ``cut`` (else ``max_range``), and 0
    when ``r`` is at or below the minimum range: the obstacle may then be anywhere in the blanking
    distance, the corridor included.
    """
    bounds = [d.max_range]
    for t in terms:
        r = ranges[t.index]
        bound = ops.add(t.offset, ops.mul(t.gain, r))
        if t.cut is not None:
            bound = ops.ite(ops.le(r, t.cut), bound, d.max_range)
        bounds.append(ops.ite(blanked(r, d, ops), d.zero, bound))
    return ops.min_n(bounds)


def clamp(x: R, lo: R, hi: R, ops: Ops[R, Any]) -> R:
    """``x`` limited to ``[lo, hi]``."""
    return ops.max(lo, ops.min(x, hi))


@dataclass(frozen=True, slots=True)
class Behaviour:
    """A named behaviour: ``init(derived, ops)`` gives its initial state, ``step`` its transition.

    ``step(state, inputs, derived, ops) -> (state', Proposal)`` must be pure and written only against
    ``ops`` (no Python ``if`` on an ops value: on z3 that raises).
    """

    name: str
    init: Callable[[Derived[Any], Ops[Any, Any]], Any]
    step: Callable[[Any, Inputs[Any, Any], Derived[Any], Ops[Any, Any]], tuple[Any, Proposal[Any, Any]]]
