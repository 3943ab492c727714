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
    ahead = common.free_distance(ranges, d.ahead_terms, d, ops)
    behind = common.free_distance(ranges, d.behind_terms, d, ops)
    stop_ahead = governor.stop_distance(g.v, d, ops)
    stop_behind = governor.stop_distance(-g.v, d, ops)
    limits = z3.And(g.v <= p.exact("motion.max_speed"), g.v >= -p.exact("motion.max_reverse_speed"),
                    g.omega <= p.exact("motion.max_turn_rate"), g.omega >= -p.exact("motion.max_turn_rate"))
    if passive:
        # the square roots' side conditions are left out (s.hyps): fewer hypotheses, a stronger theorem,
        # and the per-sonar bounds need none (as in ARB-3/passive)
        queries = [
            Query.valid("passive: the command is within the command limits", s.hyps, limits),
            Query.valid("passive: the command is within the governor's bounds", s.hyps,
                        z3.And(g.v <= g.v_ahead, g.v >= -g.v_behind)),
        ]
        for side, terms, sign in (("ahead", d.passive_ahead, 1), ("behind", d.passive_behind, -1)):
            for t in terms:
                queries.append(Query.valid(f"passive: travel {side} within sonar {t.index}'s passive_speed", s.hyps,
                                           sign * g.v <= governor.passive_speed(ranges, (t,), d, ops)))
        return queries
    queries = [
        Query.valid("static: the command is within the command limits", s.all_hyps(), limits),
        Query.valid("static: the command is within the governor's bounds", s.all_hyps(),
                    z3.And(g.v <= g.v_ahead, g.v >= -g.v_behind)),
        Query.valid("static: forward, the stop distance fits in the free distance ahead", [*s.all_hyps(), g.v > 0],
                    stop_ahead <= ahead),
        Query.valid("static: reverse, the stop distance fits in the free distance behind", [*s.all_hyps(), g.v < 0],
                    stop_behind <= behind),
        Query.valid("static: a proposal within the bounds passes unchanged", [*s.all_hyps(),
                    v <= g.v_ahead, v >= -g.v_behind, omega <= d.max_turn_rate, omega >= -d.max_turn_rate],
                    z3.And(g.v == v, g.omega == omega, z3.Not(g.clamped))),
    ]
    return queries


def obligations() -> list[Obligation]:
    """GUARD-1."""
    return [
        from_queries("GUARD-1/dominance", ["GUARD-1"],
                     "whatever an untrusted controller proposes, the guard's command is within the command limits, "
                     "the governor's bounds and stop distances ahead and behind, and (passive) every sonar's passive "
                     "bound; a proposal within them passes unchanged",
                     "any real proposal (v, omega); any sonar ranges within the sensor's range",
                     lambda: [*_queries(False), *_queries(True)]),
    ]
