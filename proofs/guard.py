"""The guarded controller (GUARD-1): z3 over :func:`ark.arbiter.guard.guard_step`, for any proposal.

The proposal ``(v, omega)`` is free: any real numbers, as an untrusted controller may send. The theorem
is what SAFE-1 and SAFE-2 assume of a command: within the command limits, within the governor's bounds
ahead and behind, its stop distance within the free corridor distance, and (passive) within every
sonar's passive bound. So those theorems hold for any controller run under the guard.
"""

from __future__ import annotations

import z3

from ark.arbiter import governor, guard
from ark.behaviours import common
from ark.verify.obligation import Obligation, Query, from_queries
from ark.verify.symbolic import fresh


def _queries(passive: bool) -> list[Query]:
    s = fresh("guard_p" if passive else "guard_s")
    d, ops, p = s.d, s.ops, s.p
    ranges = s.ranges()
    v, omega = s.real("proposal_v"), s.real("proposal_omega")
    g = guard.guard_step(v, omega, ranges, d, ops, passive=passive)
    limits = z3.And(g.v <= p.exact("motion.max_speed"), g.v >= -p.exact("motion.max_reverse_speed"),
                    g.omega <= p.exact("motion.max_turn_rate"), g.omega >= -p.exact("motion.max_turn_rate"))
    kind = "passive" if passive else "static"
    # the square roots' side conditions are left out (s.hyps): fewer hypotheses, a stronger theorem, and linear
    # queries (as in ARB-3): the roots are the governor's own variables, their meaning is the root lemma below
    queries = [
        Query.valid(f"{kind}: the command is within the command limits", s.hyps, limits),
        Query.valid(f"{kind}: the command is within the governor's bounds", s.hyps,
                    z3.And(g.v <= g.v_ahead, g.v >= -g.v_behind)),
    ]
    if passive:
        for side, terms, sign in (("ahead", d.passive_ahead, 1), ("behind", d.passive_behind, -1)):
            for t in terms:
                queries.append(Query.valid(f"passive: travel {side} within sonar {t.index}'s passive_speed", s.hyps,
                                           sign * g.v <= governor.passive_speed(ranges, (t,), d, ops)))
        return queries
    for side, terms, sign in (("ahead", d.ahead_terms, 1), ("behind", d.behind_terms, -1)):
        free = common.free_distance(ranges, terms, d, ops)
        bound = governor.max_safe_speed(free, d, ops)  # the governor's own root (the same variable)
        queries.append(Query.valid(f"static: travel {side} is within max_safe_speed of the free distance {side}",
                                   [*s.hyps, sign * g.v > 0], sign * g.v <= bound))
    queries += [
        _root_lemma(),
        Query.valid("static: a proposal within the bounds passes unchanged", [*s.hyps,
                    v <= g.v_ahead, v >= -g.v_behind, omega <= d.max_turn_rate, omega >= -d.max_turn_rate],
                    z3.And(g.v == v, g.omega == omega, z3.Not(g.clamped))),
    ]
    return queries


def _root_lemma() -> Query:
    """For every free distance ``f`` in the sensor's range: a speed in ``(0, max_safe_speed(f)]`` stops within ``f``.

    With the query before it (travel within ``max_safe_speed`` of the free distance that way, the same root), this
    is the stop distance of the command fitting in the free distance ahead and behind: the lemma holds for every
    ``f`` and ``w``, so for the free distance and the command's speed. Split so, each query is small: the whole
    statement in one query (twelve ranges, both roots, the clamp) is non-linear and took z3 tens of seconds.
    """
    s = fresh("guard_root")
    free = s.real("guard_root_free", lo=0, hi=s.d.max_range)
    w = s.real("guard_root_w", lo=0)
    bound = governor.max_safe_speed(free, s.d, s.ops)
    stop = governor.stop_distance(w, s.d, s.ops)
    return Query.valid("static: a speed within max_safe_speed(f) (f any free distance) has its stop distance within f",
                       [*s.all_hyps(), w > 0, w <= bound], stop <= free)


def obligations() -> list[Obligation]:
    """GUARD-1."""
    return [
        from_queries("GUARD-1/dominance", ["GUARD-1"],
                     "whatever an untrusted controller proposes, the guard's command is within the command limits, "
                     "the governor's bounds and stop distances ahead and behind (travel within max_safe_speed of the "
                     "free distance, whose stop distance fits), and (passive) every sonar's passive bound; a "
                     "proposal within them passes unchanged",
                     "any real proposal (v, omega); any sonar ranges within the sensor's range; the corridor bound's "
                     "square roots left free except in the root lemma",
                     lambda: [*_queries(False), *_queries(True)]),
    ]
