"""Safety of the governor (SAFE-1, SAFE-2, SAFE-3, SAFE-5): z3 over the reals, on the shipped functions.

The cycle model (Mitsch et al.'s static and passive safety, with epsilon = the reaction latency tau):
at the start of a cycle the sonars give ``free = free_distance(ranges)``, a lower bound on the true free
distance ``D`` along the swept corridor (SAFE-4 proves the bound from the beam geometry). If the current
speed passes the governor's test (``stop_distance(v) <= free``) the base may do anything with
acceleration at most ``A`` for up to ``tau``; otherwise the command is below the current speed (the
governor's speed is the largest that passes, proved in SAFE-1/root) and the base brakes at ``b``. The
plant is over-approximated by the solved bounds ``x <= v t + A t^2 / 2`` and ``v' <= v + A t``.

SAFE-2/omni (the governor's :func:`~ark.arbiter.governor.passive_speed`, one sonar at a time): the
sonar sits on the rim at bearing ``beta``; its reading ``r`` (above the minimum range) means the sensed
point obstacle ``P`` is at least ``cos(w/2) r`` from the rim (``P = R u(beta) + rho u(phi)`` with ``rho >= r``,
``|phi - beta| <= w/2``), and ``P``'s direction from the centre lies within the beam, so a straight-line
displacement ``x`` of the robot along its direction of travel brings it at most ``c x`` nearer, ``c =
max(0, cos(max(0, |beta - dir| - w/2)))``. ``P`` moves at most ``V`` in any direction. The robot's speed
``v0`` when the reading is taken is within the sonar's bound; for the latency tau it may accelerate at up
to ``A`` (``x <= v0 t + A t^2 / 2``, speed ``v1 <= v0 + A tau``), then it brakes at ``b`` until it stops at
``tau + v1 / b``. Theorem: at every instant before then, ``gap0 - c x - V t > 0``: contact is impossible
while the robot moves. The per-sonar bounds combine by the minimum (ARB-3/passive).
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any

import z3

from ark import plant
from ark.arbiter import governor
from ark.behaviours import common
from ark.verify.obligation import Obligation, Query, from_queries
from ark.verify.rounding import BinaryOps, RoundingOps
from ark.verify.symbolic import Symbolic, enclose, fresh, robot


def _consts(s: Symbolic) -> tuple[Fraction, Fraction, Fraction, Fraction, Fraction]:
    p = s.p
    return (p.exact("motion.max_accel"), p.exact("motion.max_brake"), p.exact("timing.reaction_latency"),
            p.exact("safety.governor_margin"), p.exact("safety.person_speed"))


def _mitsch(v: Any, a: Fraction, b: Fraction, tau: Fraction, big_v: Fraction = Fraction(0)) -> Any:
    """Mitsch et al.'s safety distance (big_v = 0: static; big_v = V: passive), the reference formula."""
    return v * v / (2 * b) + big_v * v / b + (a / b + 1) * (a * tau * tau / 2 + tau * (v + big_v))


def _rss_still_front(v: Any, a: Fraction, b: Fraction, rho: Fraction) -> Any:
    """RSS's longitudinal safe distance with response time rho and a front vehicle at rest."""
    return v * rho + a * rho * rho / 2 + (v + rho * a) * (v + rho * a) / (2 * b)


def _bound_queries() -> list[Query]:
    s = fresh("bound")
    a, b, tau, m, _ = _consts(s)
    v = s.real("v", lo=0)
    stop = governor.stop_distance(v, s.d, s.ops)
    return [
        Query.valid("stop_distance = Mitsch + margin", s.all_hyps(), stop == _mitsch(v, a, b, tau) + m),
        Query.valid("Mitsch = RSS (still front)", s.all_hyps(),
                    _mitsch(v, a, b, tau) == _rss_still_front(v, a, b, tau)),
    ]


def _root_queries(passive: bool) -> list[Query]:
    s = fresh("root")
    free = s.real("free", lo=0, hi=s.d.max_range)
    w = s.real("w", lo=0)
    speed = governor.max_safe_speed(free, s.d, s.ops, passive=passive)
    stop_s = governor.stop_distance(speed, s.d, s.ops, passive=passive)
    stop_w = governor.stop_distance(w, s.d, s.ops, passive=passive)
    return [
        Query.valid("max_safe_speed >= 0", s.all_hyps(), speed >= 0),
        Query.valid("sound: stop_distance(max_safe_speed(free)) <= free when any speed fits",
                    [*s.all_hyps(), governor.stop_distance(0, s.d, s.ops, passive=passive) <= free], stop_s <= free),
        Query.valid("largest: every faster speed overshoots", [*s.all_hyps(), w > speed], stop_w > free),
    ]


def _govern_facts(s: Symbolic, u: Any, c: Any, free: Any, backwards: bool, passive: bool) -> list[Any]:
    """What the shipped governor guarantees about its command ``c`` at current speed ``u`` (proved on ``govern``
    itself by SAFE-1/brake and ARB-3/dominance), as hypotheses of the cycle proof.

    Along the direction of travel (``sign`` 1 ahead, -1 behind): a command with travel that way fits its stop
    distance in ``free``; a current speed that does not fit gets a command with no travel that way.
    """
    sign = -1 if backwards else 1
    p = s.p
    stop_c = governor.stop_distance(sign * c, s.d, s.ops, passive=passive)
    stop_u = governor.stop_distance(sign * u, s.d, s.ops, passive=passive)
    p = s.p
    slower = p.exact("motion.max_brake") * p.exact("timing.reaction_latency")
    return [z3.Implies(sign * c > 0, stop_c <= free),
            z3.Implies(z3.And(sign * u > 0, stop_u > free),
                       sign * c <= z3.If(sign * u - slower > 0, sign * u - slower, 0)),
            c <= p.exact("motion.max_speed"), c >= -p.exact("motion.max_reverse_speed")]


def _cycle(s: Symbolic, u: Any, c: Any, tau: Fraction) -> tuple[Any, Any, Any]:
    """The shipped plant (:func:`ark.plant.step`) for one cycle of ``0 <= t <= tau``: (t, speed after, distance)."""
    t = s.real(f"{s.ops.prefix}_t", lo=0, hi=tau)
    state, x = plant.step(plant.DriveState(u, s.ops.const(0)), c, s.ops.const(0), t, plant.constants(s.p, s.ops),
                          s.ops)
    return t, state.v, x


def _static_queries(backwards: bool) -> list[Query]:
    return [*_static_queries_for(backwards, binary=False), *_static_queries_for(backwards, binary=True)]


def _static_queries_for(backwards: bool, *, binary: bool) -> list[Query]:
    tag = ("rev" if backwards else "fwd") + ("b" if binary else "")
    s = fresh(tag, ops=BinaryOps(tag) if binary else None)
    _, b, tau, m, _ = _consts(s)
    ranges = s.ranges()
    terms = s.d.behind_terms if backwards else s.d.ahead_terms
    free = common.free_distance(ranges, terms, s.d, s.ops)
    sign = -1 if backwards else 1
    u = s.real("u")  # the base's signed speed (forward positive) at the cycle's start
    c = s.real("c")  # the governed command
    dist = s.real("D")  # the true free distance along the corridor

    def inv(d_: Any, along: Any) -> Any:
        return d_ >= z3.If(along > 0, along * along / (2 * b), 0) + m

    _, u2, x = _cycle(s, u, c, tau)
    hyps = [*s.all_hyps(), dist >= free, *_govern_facts(s, u, c, free, backwards, False)]
    side = ("behind" if backwards else "ahead") + (", binary64 constants" if binary else "")
    return [
        Query.valid(f"Init => Inv ({side})", [*hyps, u == 0, dist >= m], inv(dist, sign * u)),
        Query.valid(f"Inv and a cycle of the shipped plant => Inv' ({side})", [*hyps, inv(dist, sign * u)],
                    inv(dist - sign * x, sign * u2)),
        Query.valid(f"Inv => separation > 0 ({side})", [*hyps, inv(dist, sign * u)], dist > 0),
    ]


def _passive_queries() -> list[Query]:
    s = fresh("pas")
    a, b, tau, m, big_v = _consts(s)
    ranges = s.ranges()
    free = common.free_distance(ranges, s.d.ahead_terms, s.d, s.ops)
    u, c, dist = s.real("u"), s.real("c"), s.real("D")
    approach = s.real("approach", lo=0)  # how far the obstacle moves towards the robot in the cycle

    def inv(d_: Any, v_: Any) -> Any:
        return z3.Or(v_ <= 0, d_ >= v_ * v_ / (2 * b) + big_v * v_ / b + m)

    t, u2, x = _cycle(s, u, c, tau)
    hyps = [*s.all_hyps(), dist >= free, approach <= big_v * t, *_govern_facts(s, u, c, free, False, True)]
    stop = governor.stop_distance(u, s.d, s.ops, passive=True)
    return [
        Query.valid("passive stop_distance = Mitsch passive + margin", s.all_hyps(),
                    stop == _mitsch(u, a, b, tau, big_v) + m),
        Query.valid("Init => Inv", [*hyps, u == 0], inv(dist, u)),
        Query.valid("Inv and a cycle of the shipped plant (obstacle speed <= V) => Inv'", [*hyps, inv(dist, u)],
                    inv(dist - x - approach, u2)),
        Query.valid("Inv and contact => stopped or backing away", [*s.all_hyps(), inv(dist, u), dist <= 0], u <= 0),
    ]


def _brake_queries() -> list[Query]:
    """The link from the governor to braking at b, on the shipped ``govern`` and the shipped plant."""
    queries = []
    for passive in (False, True):
        for backwards in (False, True):
            tag = f"brk{'p' if passive else ''}{'b' if backwards else 'f'}"
            s = fresh(tag)
            ranges = s.ranges()
            sign = -1 if backwards else 1
            terms = s.d.behind_terms if backwards else s.d.ahead_terms
            free = common.free_distance(ranges, terms, s.d, s.ops)
            u, v, w = s.real(f"{tag}_u"), s.real(f"{tag}_v"), s.real(f"{tag}_w")
            g = governor.govern(v, w, ranges, s.d, s.ops, passive=passive, speed=u)
            # the corridor speed bound the governor computed (the same square root: Z3Ops names it once)
            limit = s.d.max_reverse_speed if backwards else s.d.max_speed
            corridor = s.ops.min(limit, governor.max_safe_speed(free, s.d, s.ops, passive=passive))
            stop_u = governor.stop_distance(sign * u, s.d, s.ops, passive=passive)
            side = ("behind" if backwards else "ahead") + (", passive" if passive else "")
            hyps = list(s.hyps)  # the roots' side conditions left out: a stronger statement, and linear
            slower = s.p.exact("motion.max_brake") * s.p.exact("timing.reaction_latency")
            queries += [
                Query.valid(f"govern ({side}): a current speed above the corridor bound gets a command at most "
                            "max(0, speed - b tau) that way (the base brakes at b all cycle)",
                            [*hyps, sign * u > corridor],
                            sign * g.v <= z3.If(sign * u - slower > 0, sign * u - slower, 0)),
                Query.valid(f"govern ({side}): a command with travel that way is within the corridor bound",
                            [*hyps, sign * g.v > 0], sign * g.v <= corridor),
                Query.valid(f"the corridor bound ({side}): a speed whose stop distance exceeds the free distance is "
                            "above it", [*s.all_hyps(), sign * u > 0, stop_u > free], sign * u > corridor),
            ]
    s = fresh("brkp")
    b = s.p.exact("motion.max_brake")
    u, c, t = s.real("bp_u", lo=0), s.real("bp_c"), s.real("bp_t", lo=0)
    k = plant.constants(s.p, s.ops)
    (u2, x) = plant.speed_step(u, c, t, k, s.ops)
    queries += [
        Query.valid("plant: a command below the current speed brakes at b (until the command or a stop)",
                    [*s.all_hyps(), u > 0, c < u, u - b * t >= z3.If(c > 0, c, 0)],
                    z3.And(u2 == u - b * t, x == u * t - b * t * t / 2)),
        Query.valid("plant: a command <= 0 at positive speed brakes at b until the stop, and the robot travels no "
                    "farther than its braking distance u^2 / 2b", [*s.all_hyps(), u > 0, c <= 0],
                    z3.And(x <= u * u / (2 * b), z3.Implies(b * t <= u, u2 == u - b * t))),
    ]
    return queries


def _relative(bearing: float, backwards: bool) -> float:
    """The unsigned angle between a sonar's bearing and the direction of travel."""
    return abs(math.remainder(bearing - (math.pi if backwards else 0.0), 2.0 * math.pi))


def _sensor_bound(s: Symbolic, ranges: tuple[Any, ...], index: int, backwards: bool, limit: Any,
                  moving: bool) -> Any:
    """The shipped per-sonar bound of one sonar alone (the direction's limit when the governor has no term for it)."""
    d = s.d
    pool = (d.passive_behind if backwards else d.passive_ahead) if moving else (
        d.static_behind if backwards else d.static_ahead)
    terms = tuple(t for t in pool if t.index == index)
    return governor.passive_speed(ranges, terms, s.d, s.ops) if terms else limit


def _spread(p: Any, backwards: bool) -> Fraction:
    """The heading change before the stop, from robot.toml (exact): max_turn_rate (tau + (u + A tau) / b)."""
    a, b, tau = p.exact("motion.max_accel"), p.exact("motion.max_brake"), p.exact("timing.reaction_latency")
    u = p.exact("motion.max_reverse_speed" if backwards else "motion.max_speed")
    return p.exact("motion.max_turn_rate") * (tau + (u + a * tau) / b)


def _omni_query(index: int, backwards: bool, binary: bool, moving: bool = True) -> Query:
    """One sonar's echo, an obstacle at it (closing at <= V, or still): no contact before the robot has stopped.

    The robot's path may turn at up to max_turn_rate: its displacement towards the echo is at most the path length
    times ``c``, the largest cosine between a direction within the heading spread and one within the beam.
    """
    tag = f"om{'' if moving else 's'}{'b' if backwards else 'f'}{'x' if binary else ''}{index}"
    s = fresh(tag, ops=BinaryOps(tag) if binary else None)
    p = s.p
    a, b, tau, _, big_v = _consts(s)
    big_v = big_v if moving else Fraction(0)
    limit = p.exact("motion.max_reverse_speed" if backwards else "motion.max_speed")
    half = p.sonar_beam_width / 2.0
    g_lo = enclose(math.cos(half))[0]  # rim-to-obstacle gap >= cos(w/2) r (the transducer sits on the rim)
    off = max(0.0, _relative(p.sonar_bearings[index], backwards) - half - float(_spread(p, backwards)))
    c_hi = enclose(math.cos(off))[1] if off < math.pi / 2.0 else Fraction(0)  # the path's share towards the echo
    ranges = s.ranges(f"{tag}_r")
    r = ranges[index]
    v0 = s.real(f"{tag}_v0", lo=0, hi=limit)
    bound = _sensor_bound(s, ranges, index, backwards, limit, moving)
    gap0 = s.real(f"{tag}_gap0")  # true initial gap between the rim and the obstacle
    t = s.real(f"{tag}_t", lo=0)  # any instant before the robot has stopped
    x1 = s.real(f"{tag}_x1", lo=0)  # path length during the latency
    v1 = s.real(f"{tag}_v1", lo=0)  # speed when braking starts
    x = s.real(f"{tag}_x", lo=0)  # path length at t
    q = z3.Real(f"{tag}_q")  # how far the obstacle has closed in by t
    model = [
        r > s.d.blanking, gap0 >= g_lo * r, v0 <= bound,
        x1 <= v0 * tau + a * tau * tau / 2, v1 <= v0 + a * tau,  # latency: acceleration up to A
        t <= tau + v1 / b,  # the robot has not stopped yet
        z3.If(t <= tau, x <= v0 * t + a * t * t / 2,  # then braking at b
              x <= x1 + v1 * (t - tau) - b * (t - tau) * (t - tau) / 2),
        q <= big_v * t,  # the obstacle: straight-line bound in speed
    ]
    side = ("behind" if backwards else "ahead") + (", binary64 constants" if binary else "")
    return Query.valid(f"sonar {index} ({math.degrees(p.sonar_bearings[index]):.0f} deg), "
                       f"{'moving' if moving else 'still'} obstacle, path {side} turning: gap > 0 until stopped",
                       [*s.all_hyps(), *model], gap0 - c_hi * x - q > 0)


def _spread_query(backwards: bool) -> Query:
    """Until the stop the heading turns at most the spread the proofs (and the governor's terms) allow for."""
    s = fresh("spr" + ("b" if backwards else "f"))
    p = s.p
    a, b, tau, _, _ = _consts(s)
    u = p.exact("motion.max_reverse_speed" if backwards else "motion.max_speed")
    v0, v1, t = s.real("spr_v0", lo=0, hi=u), s.real("spr_v1", lo=0), s.real("spr_t", lo=0)
    hyps = [*s.all_hyps(), v1 <= v0 + a * tau, t <= tau + v1 / b]
    return Query.valid(f"turning at most max_turn_rate until the stop, the heading changes at most "
                       f"{float(_spread(p, backwards)):.3f} rad ({'behind' if backwards else 'ahead'})", hyps,
                       p.exact("motion.max_turn_rate") * t <= _spread(p, backwards))


def _blanked_query(backwards: bool, moving: bool = True) -> Query:
    s = fresh("omz" + ("" if moving else "s") + ("b" if backwards else "f"))
    ranges = s.ranges(s.ops.prefix + "_r")
    d = s.d
    terms = (d.passive_behind if backwards else d.passive_ahead) if moving else (
        d.static_behind if backwards else d.static_ahead)
    speed = governor.passive_speed(ranges, terms, s.d, s.ops)
    blanked = z3.Or(*[ranges[t.index] <= s.d.blanking for t in terms])
    return Query.valid(f"a reading of a sonar with a term within the blanking distance stops travel "
                       f"{'behind' if backwards else 'ahead'} ({'moving' if moving else 'still'} obstacles)",
                       [*s.all_hyps(), blanked], speed == 0)


def _omni_queries(backwards: bool, moving: bool = True) -> list[Query]:
    sonars = range(robot().sonar_count)
    return [*(_omni_query(i, backwards, binary, moving) for binary in (False, True) for i in sonars),
            _blanked_query(backwards, moving), _spread_query(backwards)]


def _top_speed_queries() -> list[Query]:
    s = fresh("top")
    a, b, tau, m, _ = _consts(s)
    p = s.p
    room = p.exact("behaviour.escape_distance") - p.exact("sonar.min_range")
    v_max = governor.max_safe_speed(s.ops.const(room), s.d, s.ops)
    v = s.real("v", lo=0)
    delta = s.real("delta")
    worst_travel = v * tau + a * tau * tau / 2 + (v + a * tau) * (v + a * tau) / (2 * b)
    return [
        Query.valid("every speed up to v_max stops before the minimum range",
                    [*s.all_hyps(), v <= v_max], worst_travel + m <= room),
        Query.valid("the configured top speed is at most v_max", s.all_hyps(),
                    s.ops.const(p.exact("motion.max_speed")) <= v_max),
        Query.valid("any speed above v_max by delta > 0 overshoots",
                    [*s.all_hyps(), delta > 0, v == v_max + delta], worst_travel + m > room),
        Query.witness("counterexample at v_max + 1/100 (accelerate A for tau, then brake b)",
                      [*s.all_hyps(), delta == Fraction(1, 100), v == v_max + delta],
                      z3.And(worst_travel + m > room, z3.Real("travel") == worst_travel + m,
                             z3.Real("v_max") == v_max)),
    ]


_EPS_FREE = Fraction(1, 10**14)
_EPS_SPEED = Fraction(1, 10**12)


def _float_passive_queries() -> list[Query]:
    """passive_speed per sonar: float <= real + 1e-12 m/s.

    One query per sonar and direction (all twelve in one query time out): the full bound is the
    ``max(0, min)`` of these terms under one blanking test on the same readings, and ``min``, ``max`` and
    the test are exact and monotone on floats, so the per-sonar bound carries over to the fold.
    """
    p = robot()
    lo, hi = p.exact("sonar.min_range"), p.exact("sonar.max_range")
    queries = []
    for side in ("ahead", "behind"):
        for i in range(p.sonar_count):
            real, flt = BinaryOps(f"rp_{side}{i}"), RoundingOps(f"fp_{side}{i}")
            d_r, d_f = common.derive(p, real), common.derive(p, flt)
            rs = tuple(z3.Real(f"pr{k}") for k in range(p.sonar_count))
            terms_r = tuple(t for t in (d_r.passive_ahead if side == "ahead" else d_r.passive_behind) if t.index == i)
            terms_f = tuple(t for t in (d_f.passive_ahead if side == "ahead" else d_f.passive_behind) if t.index == i)
            if not terms_r or not terms_f:
                queries.append(Query.valid(f"sonar {i} has a passive term {side}", [], z3.BoolVal(False)))
                continue
            speed_r = governor.passive_speed(rs, terms_r, d_r, real)
            speed_f = governor.passive_speed(rs, terms_f, d_f, flt)
            hyps = [rs[i] >= lo, rs[i] <= hi, real.assumptions(), flt.assumptions()]
            queries.append(Query.valid(f"float passive_speed {side}, sonar {i}, <= real + 1e-12 m/s", hyps,
                                       speed_f <= speed_r + _EPS_SPEED))
    return queries


def _float_queries() -> list[Query]:
    p = robot()
    real, flt = BinaryOps("re"), RoundingOps("fl")
    d_r, d_f = common.derive(p, real), common.derive(p, flt)
    lo, hi = p.exact("sonar.min_range"), p.exact("sonar.max_range")
    queries = []
    for side, terms_r, terms_f in (("ahead", d_r.ahead_terms, d_f.ahead_terms),
                                   ("behind", d_r.behind_terms, d_f.behind_terms)):
        rs = tuple(z3.Real(f"r{i}") for i in range(p.sonar_count))
        hyps = [z3.And(r >= lo, r <= hi) for r in rs]
        free_r = common.free_distance(rs, terms_r, d_r, real)
        free_f = common.free_distance(rs, terms_f, d_f, flt)
        queries.append(Query.valid(f"float free distance {side} <= real + 1e-14 m",
                                   [*hyps, real.assumptions(), flt.assumptions()], free_f <= free_r + _EPS_FREE))
    queries += _float_passive_queries()
    f_f, f_r = z3.Reals("free_f free_r")
    for limit_r, limit_f, name in ((d_r.max_speed, d_f.max_speed, "forward"),
                                   (d_r.max_reverse_speed, d_f.max_reverse_speed, "reverse")):
        real2, flt2 = BinaryOps(f"re_{name}"), RoundingOps(f"fl_{name}")
        dr2, df2 = common.derive(p, real2), common.derive(p, flt2)
        v_r = real2.min(limit_r, governor.max_safe_speed(f_r, dr2, real2))
        v_f = flt2.min(limit_f, governor.max_safe_speed(f_f, df2, flt2))
        hyps = [f_f >= -1, f_r <= hi, f_f <= f_r + _EPS_FREE, real2.assumptions(), flt2.assumptions()]
        queries.append(Query.valid(f"float {name} speed bound <= real + 1e-12 m/s (free distances within 1e-14 m)",
                                   hyps, v_f <= v_r + _EPS_SPEED))
    return queries


def obligations() -> list[Obligation]:
    """SAFE-1, SAFE-2, SAFE-3, SAFE-5."""
    static = ("obstacles stationary; sensed obstacles only (free <= true corridor distance, SAFE-4); straight-line "
              "travel; the command holds for one cycle of length <= tau from the sensing (TIME-1)")
    return [
        from_queries("SAFE-1/bound", ["SAFE-1"],
                     "the governor's stop distance is Mitsch's v^2/(2b) + (A/b+1)(A tau^2/2 + tau v) plus the margin, "
                     "and equals RSS's safe distance with a still front",
                     "v >= 0; A, b, tau, margin from robot.toml (exact)", _bound_queries),
        from_queries("SAFE-1/root", ["SAFE-1"],
                     "max_safe_speed(free) is the largest speed whose stop distance fits in free",
                     "0 <= free <= sonar max range", lambda: _root_queries(False)),
        from_queries("SAFE-1/brake", ["SAFE-1", "SAFE-7"],
                     "the governor's command at a speed it no longer allows is below it by b tau (no reversal), a "
                     "command with travel is within the corridor bound (whose stop distance fits, SAFE-1/root), and "
                     "the shipped plant then brakes at b all cycle (ahead, behind, static and passive)",
                     "any sonar ranges within the sensor's range; any proposal; any current speed", _brake_queries),
        from_queries("SAFE-1/forward", ["SAFE-1", "SAFE-7"],
                     "static safety ahead over the shipped plant: Init => Inv, Inv and one cycle of ark.plant under "
                     "the governed command => Inv', Inv => separation > 0 (decimal and binary64 constants)",
                     static + "; the command's properties are SAFE-1/brake's", lambda: _static_queries(False),
                     cost=4.0),
        from_queries("SAFE-1/reverse", ["SAFE-1", "SAFE-6", "SAFE-7"],
                     "static safety behind (reverse, rear sonars) over the shipped plant: the same inductive invariant",
                     static + "; the command's properties are SAFE-1/brake's", lambda: _static_queries(True)),
        from_queries("SAFE-2/root", ["SAFE-2"],
                     "the passive max_safe_speed is the largest speed whose passive stop distance fits",
                     "0 <= free <= sonar max range", lambda: _root_queries(True)),
        from_queries("SAFE-2/passive", ["SAFE-2"],
                     "passive safety with obstacles of speed <= V: if contact happens the robot is stopped",
                     "obstacles move at most V = person_speed towards the robot; sensed obstacles only; straight-line "
                     "travel; one cycle of the shipped plant of length <= tau (TIME-1)",
                     _passive_queries),
        from_queries("SAFE-2/omni", ["SAFE-2", "SAFE-7"],
                     "passive safety from every bearing along turning paths: at a speed within a sonar's "
                     "passive_speed, an obstacle it senses closing at <= V cannot reach the robot before it has "
                     "stopped (each of the 12 sonars, travel ahead and behind, decimal and binary64 constants); a "
                     "blanked reading gives speed 0",
                     "speed when sensed within the bound; latency tau with acceleration <= A, then braking b; the "
                     "path turns at most max_turn_rate until the stop; a point obstacle moving at <= V = "
                     "person_speed in any direction; its rim gap >= cos(w/2) r and its direction from the centre "
                     "within the beam; reading above min range",
                     lambda: [*_omni_queries(False), *_omni_queries(True)]),
        from_queries("SAFE-7/arc", ["SAFE-7"],
                     "static safety along turning paths: at a speed within a sonar's still-obstacle bound, the robot "
                     "turning at up to max_turn_rate while it moves and brakes cannot reach an obstacle that sonar "
                     "senses before it has stopped (each sonar with a term, ahead and behind, decimal and binary64); "
                     "the heading spread covers the stop; a blanked reading gives speed 0",
                     "speed when sensed within the bound; latency tau with acceleration <= A, then braking b; "
                     "|omega| <= max_turn_rate throughout; still point obstacles; rim gap >= cos(w/2) r, direction "
                     "within the beam; reading above min range",
                     lambda: [*_omni_queries(False, False), *_omni_queries(True, False)]),
        from_queries("SAFE-3/top-speed", ["SAFE-3"],
                     "latency sets a top speed: v_max = max_safe_speed(escape - min range) stops before the sonar's "
                     "minimum range, max_speed <= v_max, and every speed above v_max has a counterexample",
                     "obstacle first sensed at the escape distance; tau = 1/15 s; accel A during tau, then brake b",
                     _top_speed_queries),
        from_queries("SAFE-5/float", ["SAFE-5"],
                     "the float governor is at most 1e-14 m (free distance) and 1e-12 m/s (corridor speed bound, "
                     "passive_speed) less conservative than the real one, far inside the governor margin",
                     "IEEE-754 binary64 round-to-nearest, standard error model (|e| <= 2^-53); no overflow",
                     _float_queries, cost=5.0),
    ]
