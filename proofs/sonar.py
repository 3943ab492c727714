"""Sonar coverage (SAFE-4): the free distance the governor uses is sound for the beam geometry.

Geometry (robot frame turned so the direction of travel is +x): sonar ``i`` sits on the rim at
``P = R (cos beta, sin beta)`` and its beam holds the points ``P + rho (c, s)`` with ``(c, s)`` a unit
vector within half the beam width of ``beta``. A point ``q`` can be hit by motion along +x iff it lies
in the *corridor ahead*: ``|q_y| < R`` and ``q_x > 0``; it is then hit after travelling
``q_x - sqrt(R^2 - q_y^2)``. A sensor's bearing is an exact rational point of the unit circle within
1e-12 rad of its nominal bearing; the beam's half-width enters through a rational lower bound of its
cosine (so the directions considered are a superset of the beam's).
The code's per-sonar constants (:class:`ark.behaviours.common.SonarTerm`) are checked under both
constant readings: the proofs' decimal one and the executed binary64 one.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any

import z3

from ark.arbiter import governor
from ark.behaviours import common
from ark.params import RobotParams
from ark.verify.obligation import Obligation, Query, from_queries
from ark.verify.rounding import BinaryOps
from ark.verify.symbolic import enclose, robot
from ark.verify.z3_ops import Z3Ops

_SLACK = Fraction(1, 10**9)  # corridor edge tolerance: a beam beyond its cut may graze the corridor by 1 nm


def _within(x: Any, value: float) -> Any:
    lo, hi = enclose(value)
    return z3.And(x >= lo, x <= hi)



def _unit_point(angle: float) -> tuple[Fraction, Fraction]:
    """An exact rational point of the unit circle within 1e-12 rad of ``angle`` (stereographic, t = tan(angle/2))."""
    t = Fraction(math.tan(angle / 2)).limit_denominator(10**7)
    return (1 - t * t) / (1 + t * t), 2 * t / (1 + t * t)


def _beam_point(p: RobotParams, rel: float, tag: str) -> tuple[list[Any], Any, Any, Any]:
    """Hypotheses and (q_x, q_y, rho) for a point of a beam at relative bearing ``rel``."""
    radius = p.exact("base.diameter") / 2
    cb, sb = _unit_point(rel)
    c, s = z3.Reals(f"{tag}_c {tag}_s")
    cw = enclose(math.cos(p.sonar_beam_width / 2))[0]  # a lower bound: the set of directions is a superset
    rho = z3.Real(f"{tag}_rho")
    hyps = [c * c + s * s == 1, c * cb + s * sb >= cw,
            rho >= p.exact("sonar.min_range"), rho <= p.exact("sonar.max_range")]
    return hyps, radius * cb + rho * c, radius * sb + rho * s, rho


def _geometry_queries(ops_name: str, backwards: bool) -> list[Query]:
    p = robot()
    ops: Z3Ops = BinaryOps("bin") if ops_name == "binary" else Z3Ops("dec")
    d = common.derive(p, ops)
    radius = p.exact("base.diameter") / 2
    terms = {t.index: t for t in (d.behind_terms if backwards else d.ahead_terms)}
    side = "behind" if backwards else "ahead"
    queries = []
    for i, bearing in enumerate(p.sonar_bearings):
        rel = math.remainder(bearing - (math.pi if backwards else 0.0), 2.0 * math.pi)
        tag = f"s{i}"
        hyps, qx, qy, rho = _beam_point(p, rel, tag)
        in_corridor = z3.And(qy < radius - _SLACK, qy > -(radius - _SLACK), qx > 0)
        t = terms.get(i)
        if t is None:
            queries.append(Query.valid(f"{side}: sonar {i}'s beam never enters the corridor", hyps,
                                       z3.Not(in_corridor)))
            continue
        if t.cut is not None and z3.is_true(z3.simplify(t.cut < p.exact("sonar.min_range"))):
            # every reading is beyond the cut: the term can never apply, the beam never sees into the corridor
            queries.append(Query.valid(f"{side}: sonar {i}'s cut is below the minimum range: beam outside the corridor",
                                       [*hyps, rho >= t.cut], z3.Not(in_corridor)))
            continue
        bound = ops.add(t.offset, ops.mul(t.gain, rho))
        near = [] if t.cut is None else [rho <= t.cut]
        # qx - sqrt(R^2 - qy^2) >= bound, with the root squared away (both sides non-negative)
        gap = qx - bound
        queries.append(Query.valid(f"{side}: sonar {i} at range rho: contact distance >= offset + gain * rho",
                                   [*hyps, *near, z3.And(qy <= radius, qy >= -radius, qx > 0)],
                                   z3.And(gap >= 0, gap * gap >= radius * radius - qy * qy)))
        queries.append(Query.valid(f"{side}: sonar {i} gain >= 0 (a farther echo never lowers the bound)", [],
                                   t.gain >= 0))
        if t.cut is not None:
            queries.append(Query.valid(f"{side}: sonar {i} beyond its cut lies outside the corridor",
                                       [*hyps, rho >= t.cut], z3.Not(in_corridor)))
    # free_distance is below every term it includes (so the code's min is the bound the lemmas justify)
    rs = tuple(z3.Real(f"r{i}") for i in range(p.sonar_count))
    rhyps = [z3.And(r >= p.exact("sonar.min_range"), r <= p.exact("sonar.max_range")) for r in rs]
    free = common.free_distance(rs, d.behind_terms if backwards else d.ahead_terms, d, ops)
    for t in terms.values():
        if t.cut is not None and z3.is_true(z3.simplify(t.cut < p.exact("sonar.min_range"))):
            continue
        cond = [] if t.cut is None else [rs[t.index] <= t.cut]
        queries.append(Query.valid(f"{side}: free_distance <= sonar {t.index}'s bound", [*rhyps, *cond],
                                   free <= ops.add(t.offset, ops.mul(t.gain, rs[t.index]))))
    return queries


def _coverage_queries() -> list[Query]:
    p = robot()
    n = p.sonar_count
    first = p.exact("sonar.first_bearing_deg")
    half = p.exact("sonar.beam_width_deg") / 2
    phi = z3.Real("phi")
    covered = z3.Or(*[z3.And(phi - (first + Fraction(360 * i, n) + 360 * k) <= half,
                             (first + Fraction(360 * i, n) + 360 * k) - phi <= half)
                      for i in range(n) for k in (-1, 0, 1)])
    radius = p.exact("base.diameter") / 2
    tan_lo, _ = enclose(math.tan(p.sonar_beam_width / 2))
    close = radius / tan_lo  # beyond this distance from the front sensor the front beam spans the corridor
    qx, qy, tw = z3.Reals("qx qy tw")
    dec = Z3Ops("cov")
    d_dec = common.derive(p, dec)
    in_front_beam = z3.And(qy <= (qx - radius) * tw, -qy <= (qx - radius) * tw)
    return [
        Query.valid("the beams cover every bearing around the robot", [phi >= 0, phi < 360], covered),
        Query.valid("the front beam spans the corridor beyond R / tan(w/2) from the front sensor",
                    [_within(tw, math.tan(p.sonar_beam_width / 2)), qy <= radius, qy >= -radius,
                     qx - radius >= close], in_front_beam),
        Query.valid("the blind wedges close before the avoid distance", [],
                    z3.RealVal(close) <= p.exact("behaviour.avoid_distance")),
        Query.valid("an obstacle first seen where the wedges close can still be stopped for from top speed",
                    [], governor.stop_distance(dec.const(p.exact("motion.max_speed")), d_dec, dec) <= close),
    ]


def obligations() -> list[Obligation]:
    """SAFE-4."""
    assume = "static point obstacles; a reading is the nearest echo in a beam of the configured width"
    out = [from_queries("SAFE-4/coverage", ["SAFE-4"],
                        "12 beams of the configured width cover every bearing; the blind wedges between beams "
                        "close at R/tan(w/2) (~0.50 m) ahead of the front sensor, below the avoid distance and "
                        "beyond the governor's stop distance (margin included) from top speed",
                        "beams are cones of the configured full width from sensors on the rim",
                        _coverage_queries)]
    for ops_name in ("decimal", "binary"):
        for backwards in (False, True):
            side = "behind" if backwards else "ahead"
            out.append(from_queries(
                f"SAFE-4/{side}-{ops_name}", ["SAFE-4"],
                f"every point of the swept corridor {side} seen by a sonar is at least free_distance away "
                f"({ops_name} constants)",
                assume, lambda o=ops_name, b=backwards: _geometry_queries(o, b)))
    return out
