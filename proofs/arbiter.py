"""The arbiter (ARB-1 priority, ARB-2 totality and determinism, ARB-3 governor dominance).

"Whatever every behaviour outputs": the shipped ``arbitrate`` runs over stand-in behaviours whose
proposals are free z3 variables (active flag, v, omega), so the theorems hold for any behaviour a user
adds; the default priority list is checked to be escape > avoid > move, and the executor's (``controller_for``
for a world with a door) escape > door_hold > goal_first > avoid > door_transit > move.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import z3

from ark.arbiter import arbiter, governor
from ark.behaviours import common
from ark.verify.obligation import Obligation, Query, from_queries
from ark.verify.symbolic import Symbolic, executor_behaviours, fresh

#: the priority list the executor runs in a world with a door (spec ARB-1), highest first
EXECUTOR_ORDER = ("escape", "door_hold", "goal_first", "avoid", "door_transit", "move")


def free_behaviours(n: int, tag: str) -> tuple[tuple[common.Behaviour, ...], list[tuple[Any, Any, Any]]]:
    """``n`` behaviours whose proposals are free variables, and those variables (active, v, omega)."""
    props = [(z3.Bool(f"{tag}_active{k}"), z3.Real(f"{tag}_v{k}"), z3.Real(f"{tag}_w{k}")) for k in range(n)]

    def make(k: int) -> common.Behaviour:
        def step(state: Any, inputs: Any, d: Any, ops: Any) -> tuple[Any, common.Proposal[Any, Any]]:
            a, v, w = props[k]
            return state, common.Proposal(a, v, w)

        return common.Behaviour(f"free{k}", lambda d, ops: 0, step)

    return tuple(make(k) for k in range(n)), props


def _arbitrate_free(n: int, tag: str) -> tuple[Symbolic, Any, list[tuple[Any, Any, Any]], tuple[Any, ...]]:
    """The shipped arbiter over ``n`` free behaviours: (query, arbitration, proposal variables, sonar ranges)."""
    s = fresh(tag)
    behaviours, props = free_behaviours(n, tag)
    ranges = s.ranges()
    _, arb = arbiter.arbitrate(behaviours, [0] * n, s.inputs(ranges), s.d, s.ops)
    return s, arb, props, ranges


def _priority_queries() -> list[Query]:
    queries = []
    for n in (3, 4):
        s, arb, props, _ = _arbitrate_free(n, f"pri{n}")
        for i in range(n):
            first = [*[z3.Not(props[j][0]) for j in range(i)], props[i][0]]
            queries.append(Query.valid(f"{n} behaviours: behaviour {i} active and all above idle => it wins",
                                       [*s.all_hyps(), *first],
                                       z3.And(arb.winner == i, arb.v == props[i][1], arb.omega == props[i][2])))
        queries.append(Query.valid(f"{n} behaviours: none active => stop, winner 'none'",
                                   [*s.all_hyps(), *[z3.Not(a) for a, _, _ in props]],
                                   z3.And(arb.winner == n, arb.v == 0, arb.omega == 0)))
    extra, _ = free_behaviours(1, "ins")
    inserted = arbiter.with_behaviour(arbiter.DEFAULT_BEHAVIOURS, replace(extra[0], name="door_transit"), after="avoid")
    order = tuple(b.name for b in inserted)
    queries.append(Query.valid(f"with_behaviour(..., after='avoid') gives {' > '.join(order)}", [],
                               z3.BoolVal(order == ("escape", "avoid", "door_transit", "move"))))
    executor = tuple(b.name for b in executor_behaviours())
    queries.append(Query.valid("the executor's list for a world with a door (controller_for) is escape > door_hold > "
                               f"goal_first > avoid > door_transit > move (it is {' > '.join(executor)})", [],
                               z3.BoolVal(executor == EXECUTOR_ORDER)))
    names = tuple(b.name for b in arbiter.DEFAULT_BEHAVIOURS)
    queries.append(Query.valid(f"the default priority list is escape > avoid > move (it is {' > '.join(names)})",
                               [], z3.BoolVal(names == ("escape", "avoid", "move"))))
    return queries


def _totality_queries() -> list[Query]:
    n = 4
    s, arb, props, _ = _arbitrate_free(n, "tot")
    one_of = z3.Or(*[z3.And(arb.winner == i, props[i][0], arb.v == props[i][1], arb.omega == props[i][2])
                     for i in range(n)], z3.And(arb.winner == n, arb.v == 0, arb.omega == 0))
    # determinism: two evaluations of the default arbiter on the same symbolic state and inputs agree
    s2 = fresh("det")
    inputs = s2.inputs(s2.ranges())
    states = arbiter.initial_states(arbiter.DEFAULT_BEHAVIOURS, s2.d, s2.ops)
    _, a1 = arbiter.arbitrate(arbiter.DEFAULT_BEHAVIOURS, states, inputs, s2.d, s2.ops)
    _, a2 = arbiter.arbitrate(arbiter.DEFAULT_BEHAVIOURS, states, inputs, s2.d, s2.ops)
    same = z3.And(a1.winner == a2.winner, a1.governed.v == a2.governed.v, a1.governed.omega == a2.governed.omega)
    return [
        Query.valid("exactly one outcome: a winner's proposal or the stop", s.all_hyps(), one_of),
        Query.valid("the winner index is in 0..n", s.all_hyps(), z3.And(arb.winner >= 0, arb.winner <= n)),
        Query.valid("two evaluations on equal inputs give equal commands", s2.all_hyps(), same),
    ]


def _dominance_queries() -> list[Query]:
    s, arb, _, ranges = _arbitrate_free(4, "dom")
    d, ops = s.d, s.ops
    g = arb.governed
    ahead = common.free_distance(ranges, d.ahead_terms, d, ops)
    behind = common.free_distance(ranges, d.behind_terms, d, ops)
    p = s.p
    limits = z3.And(g.v <= p.exact("motion.max_speed"), g.v >= -p.exact("motion.max_reverse_speed"),
                    g.omega <= p.exact("motion.max_turn_rate"), g.omega >= -p.exact("motion.max_turn_rate"))
    structural = s.hyps  # the roots' side conditions left out: these hold for any value of the roots (stronger)
    return [
        Query.valid("the command is within the governor's bounds", structural,
                    z3.And(g.v <= g.v_ahead, g.v >= -g.v_behind)),
        Query.valid("clamped is true exactly when the governed command differs from the proposal", structural,
                    g.clamped == z3.Or(g.v != arb.v, g.omega != arb.omega)),
        Query.valid("the command is within the command limits", structural, limits),
        # the governor's own corridor roots (the same variables); with SAFE-1/root (a speed within
        # max_safe_speed(free) has its stop distance within free) the command's stop distance fits
        Query.valid("forward: the command is within the corridor bound ahead, min(max_speed, max_safe_speed(ahead))",
                    [*structural, g.v > 0], g.v <= ops.min(d.max_speed, governor.max_safe_speed(ahead, d, ops))),
        Query.valid("reverse: the command is within the corridor bound behind",
                    [*structural, g.v < 0],
                    -g.v <= ops.min(d.max_reverse_speed, governor.max_safe_speed(behind, d, ops))),
    ]


def _passive_dominance_queries() -> list[Query]:
    """The command respects every sonar's bound (passive=True: moving obstacles; else still ones, for turning
    paths): one linear query per sonar.

    The square roots of the corridor bound stay unconstrained (their side conditions are left out of the
    hypotheses): fewer hypotheses make a stronger theorem, and the goal does not need them.
    """
    queries = []
    for passive in (True, False):
        tag = "pdom" if passive else "sdom"
        s = fresh(tag)
        behaviours, _ = free_behaviours(4, tag)
        ranges = s.ranges()
        _, arb = arbiter.arbitrate(behaviours, [0] * 4, s.inputs(ranges), s.d, s.ops, passive=passive)
        v = arb.governed.v
        kind = "passive" if passive else "still-obstacle"
        sides = (("ahead", s.d.passive_ahead, 1), ("behind", s.d.passive_behind, -1)) if passive else (
            ("ahead", s.d.static_ahead, 1), ("behind", s.d.static_behind, -1))
        for side, terms, sign in sides:
            if passive:
                covered = {t.index for t in terms}
                missing = [i for i in range(s.p.sonar_count) if i not in covered]
                queries.append(Query.valid(f"travel {side}: every sonar has a passive term "
                                           f"(missing: {missing or 'none'})", [], z3.BoolVal(not missing)))
            for t in terms:
                bound = governor.passive_speed(ranges, (t,), s.d, s.ops)
                queries.append(Query.valid(f"travel {side}: the command's speed <= sonar {t.index}'s {kind} bound",
                                           s.hyps, sign * v <= bound))
    return queries


def obligations() -> list[Obligation]:
    """ARB-1, ARB-2, ARB-3."""
    anything = "any behaviour outputs (free proposals); any sonar ranges within the sensor's range"
    return [
        from_queries("ARB-1/priority", ["ARB-1", "ARB-4"],
                     "the highest-priority active behaviour wins (3 or 4 behaviours); none active: stop; "
                     "the default order is escape > avoid > move, the executor's (controller_for, a world with a door) "
                     "escape > door_hold > goal_first > avoid > door_transit > move", anything, _priority_queries),
        from_queries("ARB-2/total", ["ARB-2"],
                     "arbitration is total and deterministic: exactly one outcome, a winner index in 0..n, "
                     "equal inputs give equal commands", anything, _totality_queries),
        from_queries("ARB-3/dominance", ["ARB-3"],
                     "whatever the behaviours output, the command never exceeds the governor's bound (ahead and "
                     "behind: the corridor bound, whose stop distance fits by SAFE-1/root) nor the command limits; "
                     "clamped says exactly when it changed",
                     anything, _dominance_queries),
        from_queries("ARB-3/passive", ["ARB-3", "SAFE-2", "SAFE-7"],
                     "whatever the behaviours output, the command's speed never exceeds any sonar's passive_speed "
                     "with passive=True (every sonar has a term), nor any sonar's still-obstacle bound without it "
                     "(so nor their minimum), ahead and behind",
                     anything + "; the corridor bound's square roots left free (a stronger statement)",
                     _passive_dominance_queries),
    ]
