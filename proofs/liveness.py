"""Progress in open space (LIVE-1, LIVE-2): z3 over the shipped behaviours, arbiter, governor, plant and BLOCKED rule.

*Open space*: every sonar reads beyond ``avoid_distance + R`` (avoid's clearing distance; so beyond
``escape_distance`` too), the robot is in
no door's zone, escape and avoid are idle. *A subgoal ahead*: at least ``D0`` away, its bearing within
``heading_tolerance`` of the heading. *Cruising*: the base's speed is between ``V_LIVE`` and ``max_speed``.
Under the executor's priority list (``controller_for``, escape > door_hold > goal_first > avoid > door_transit > move):

* LIVE-1: door hold is inactive (it needs avoid's threat, which open space never shows), move wins, the
  governor leaves its command unchanged (no clamp), the command is at least ``V_LIVE``, and one control period
  of the shipped plant brings the robot ``DELTA`` nearer the subgoal.
  The geometric step allows turning at up to ``max_turn_rate`` during the period: the path's direction stays
  within ``heading_tolerance + max_turn_rate * T`` of the subgoal's, the displacement is at most the path
  length (sound polynomial bounds, no trigonometry in z3).
* LIVE-2: the BLOCKED rule cannot fire in open space: no sonar is within the escape distance (``boxed_in``
  is false), an idle escape stays idle (no escape is counted), and with the distance falling by ``DELTA``
  a cycle the window always resets before ``blocked_window`` (an inductive invariant of ``progress.step``).
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any

import z3

from ark import doors, plant
from ark.arbiter import arbiter, governor, progress
from ark.behaviours import common, escape
from ark.verify import registry
from ark.verify.obligation import Obligation, Query, from_queries
from ark.verify.symbolic import Symbolic, enclose, executor_behaviours, executor_world, fresh

#: the stated cruising speed: the governor never clamps move below it in open space (m/s)
V_LIVE = Fraction(3, 10)
#: the stated progress per control period towards a subgoal ahead (m)
DELTA = Fraction(9, 1000)
#: in open space the free distance ahead is at least this (m): the front sonar's term cos(w/2) * (avoid + R)
OPEN_FREE = Fraction(7, 10)
#: a subgoal is "ahead" from this distance on (m)
D0 = Fraction(1, 2)


def _states(s: Symbolic, behaviours: Any, tag: str) -> tuple[tuple[Any, ...], list[Any]]:
    module = registry.load_module(registry.PROOFS_DIR / "behaviours.py")
    found: tuple[tuple[Any, ...], list[Any]] = module.states_for(s, behaviours, tag)
    return found


def open_range(s: Symbolic) -> Fraction:
    """Open space: every sonar reads beyond avoid's clearing distance, avoid_distance + R (from robot.toml).

    Beyond ``avoid_distance`` alone is not enough: the front sonar's corridor term is ``cos(w/2) r``, so a
    reading just above ``avoid_distance`` is a free distance below it and avoid reacts.
    """
    return s.p.exact("behaviour.avoid_distance") + s.p.exact("base.diameter") / 2


def _open(s: Symbolic, ranges: tuple[Any, ...]) -> list[Any]:
    return [r > open_range(s) for r in ranges]


def _live1_queries() -> list[Query]:
    """Three lemmas on the shipped code, chained: the arbitration (move wins, its proposal), the governor (passes
    that proposal unchanged in open space at a cruising speed), the plant (one period's distance)."""
    s = fresh("lv1")
    p, d, ops = s.p, s.d, s.ops
    ranges = s.ranges()
    inputs = s.inputs(ranges, "lv1_")
    listed = executor_behaviours()
    names = [b.name for b in listed]
    states, ok = _states(s, listed, "lv1")
    beta0 = enclose(p.heading_tolerance)[0]
    tan0 = enclose(math.tan(p.heading_tolerance))[0]
    idle = [states[names.index("escape")].mode == int(escape.EscapeMode.IDLE),
            states[names.index("avoid")].mode == 0]
    outside = [z3.Not(doors.in_zone(g, inputs.x, inputs.y, ops))
               for g in doors.door_geometry(executor_world().doors, p)]
    dx, dy = inputs.goal_dx, inputs.goal_dy
    v_max, w_max = p.exact("motion.max_speed"), p.exact("motion.max_turn_rate")
    cruising = [inputs.v >= V_LIVE, inputs.v <= v_max]
    ahead = [inputs.has_goal, dx > 0, dx * dx + dy * dy >= D0 * D0, dy <= tan0 * dx, -dy <= tan0 * dx,
             inputs.goal_bearing <= beta0, inputs.goal_bearing >= -beta0, *cruising]
    _, arb = arbiter.arbitrate(listed, states, inputs, d, ops)
    dist = ops.sqrt(dx * dx + dy * dy)  # move's own root of the squared distance (the same variable)
    # only move's root is needed: the governor's roots are left free, which makes the statement stronger
    hyps = [*s.hyps, dist >= 0, dist * dist == dx * dx + dy * dy, *ok, *_open(s, ranges), *idle, *outside, *ahead]
    at = names.index("door_hold")
    _, hold = listed[at].step(states[at], inputs, d, ops)
    queries = [
        Query.valid("open space => door hold is inactive (avoid sees no threat), whatever the door approach",
                    [*s.hyps, *ok, *_open(s, ranges)], z3.Not(hold.active)),
        Query.valid(f"open space, subgoal ahead: move wins ({' > '.join(names)}) and proposes between "
                    f"{float(V_LIVE)} m/s and max_speed, turning within max_turn_rate", hyps,
                    z3.And(arb.winner == names.index("move"), arb.v >= V_LIVE, arb.v <= v_max,
                           arb.omega <= w_max, arb.omega >= -w_max)),
    ]
    g_s = fresh("lv1g")
    g_ranges = g_s.ranges()
    v, w, u = g_s.real("lv1g_v", lo=V_LIVE, hi=v_max), g_s.real("lv1g_w", lo=-w_max, hi=w_max), \
        g_s.real("lv1g_u", lo=V_LIVE, hi=v_max)
    g = governor.govern(v, w, g_ranges, g_s.d, g_s.ops, speed=u)
    free = common.free_distance(g_ranges, g_s.d.ahead_terms, g_s.d, g_s.ops)
    corridor = governor.max_safe_speed(free, g_s.d, g_s.ops)  # the governor's own root (the same variable)
    f_s = fresh("lv1f")
    f0 = f_s.real("lv1f_free", lo=OPEN_FREE, hi=p.exact("sonar.max_range"))
    f_speed = governor.max_safe_speed(f0, f_s.d, f_s.ops)
    queries += [
        Query.valid(f"open space: the free distance ahead is at least {float(OPEN_FREE)} m",
                    [*g_s.hyps, *_open(g_s, g_ranges)], free >= OPEN_FREE),
        Query.valid(f"a free distance of {float(OPEN_FREE)} m or more allows max_speed", f_s.all_hyps(),
                    f_speed >= v_max),
        Query.valid("open space, cruising, corridor bound >= max_speed: the governor passes such a proposal "
                    "unchanged (no clamp)", [*g_s.hyps, *_open(g_s, g_ranges), corridor >= v_max],
                    z3.And(g.v == v, g.omega == w, z3.Not(g.clamped))),
    ]
    period = p.exact("timing.control_period")
    k_s = fresh("lv1k")
    u0, c = k_s.real("lv1k_u", lo=V_LIVE, hi=v_max), k_s.real("lv1k_c", lo=V_LIVE, hi=v_max)
    after, x = plant.step(plant.DriveState(u0, k_s.real("lv1k_w0")), c, k_s.real("lv1k_cw"),
                          k_s.ops.const(period), plant.constants(p, k_s.ops), k_s.ops)
    queries += [
        Query.valid("one control period of the shipped plant from a cruising speed under such a command travels "
                    "between V_LIVE T and max_speed T", k_s.all_hyps(),
                    z3.And(x >= V_LIVE * period, x <= v_max * period, after.v >= V_LIVE)),
        _progress_query(s, period),
    ]
    return queries


def _progress_query(s: Symbolic, period: Fraction) -> Query:
    """Travelling ``x`` in [V_LIVE T, max_speed T] along a path within phi of the subgoal's direction: DELTA nearer."""
    p = s.p
    phi = p.heading_tolerance + p.max_turn_rate * float(period)
    c = enclose(math.cos(phi))[0]
    d, x, px, py = z3.Reals("lv1p_d lv1p_x lv1p_px lv1p_py")  # distance, path length, displacement (goal frame)
    hyps = [d >= D0, x >= V_LIVE * period, x <= p.exact("motion.max_speed") * period,
            px >= c * x, px * px + py * py <= x * x]
    new_sq = (d - px) * (d - px) + py * py
    return Query.valid(f"a path of that length within {math.degrees(phi):.1f} deg of the subgoal's direction ends at "
                       f"least DELTA = {float(DELTA)} m nearer", hyps, z3.And(new_sq <= (d - DELTA) * (d - DELTA),
                                                                            d - DELTA >= 0))


def _live2_queries() -> list[Query]:
    s = fresh("lv2")
    p, d, ops = s.p, s.d, s.ops
    ranges = s.ranges()
    inputs = s.inputs(ranges, "lv2_")
    module = registry.load_module(registry.PROOFS_DIR / "behaviours.py")
    e_state, e_ok = module.escape_state(s, "lv2e")
    e_new, _ = escape.ESCAPE.step(e_state, inputs, d, ops)
    hyps = [*s.all_hyps(), *_open(s, ranges)]
    queries = [
        Query.valid("open space => not boxed in (the no-room clause of the BLOCKED rule is false)", hyps,
                    z3.Not(progress.boxed_in(ranges, d, ops))),
        Query.valid("open space and escape idle => escape stays idle (no escape is counted)",
                    [*hyps, *e_ok, e_state.mode == int(escape.EscapeMode.IDLE)],
                    e_new.mode == int(escape.EscapeMode.IDLE)),
    ]
    # the inductive invariant J of the BLOCKED rule under progress DELTA a cycle
    period = p.exact("timing.control_period")
    ref, start, escapes, stamp, dist, dist2 = z3.Reals("lv2_ref lv2_start lv2_escapes lv2_stamp lv2_dist lv2_dist2")
    blocked = z3.Bool("lv2_blocked")
    state = progress.ProgressState(ref, start, escapes, blocked)

    def inv(st: Any, now: Any, dist_now: Any) -> Any:
        age = now - st.start
        return z3.And(z3.Not(st.blocked), st.escapes == 0, age >= 0, (st.ref - dist_now) * period >= DELTA * age)

    after = progress.step(state, dist=dist2, stamp=stamp + period, has_goal=z3.BoolVal(True),
                          goal_changed=z3.BoolVal(False), escape_started=z3.BoolVal(False),
                          no_room=z3.BoolVal(False), d=d, ops=ops)
    opened = progress.step(state, dist=dist, stamp=stamp, has_goal=z3.BoolVal(True), goal_changed=z3.BoolVal(True),
                           escape_started=z3.BoolVal(False), no_room=z3.BoolVal(False), d=d, ops=ops)
    base = [*s.all_hyps(), dist >= 0]
    queries += [
        Query.valid("a window opened on a new goal in open space satisfies J", base, inv(opened, stamp, dist)),
        Query.valid(f"J and a cycle bringing the robot DELTA = {float(DELTA)} m nearer => J (never BLOCKED)",
                    [*base, inv(state, stamp, dist), dist2 <= dist - DELTA, dist2 >= 0],
                    inv(after, stamp + period, dist2)),
    ]
    return queries


def obligations() -> list[Obligation]:
    """LIVE-1, LIVE-2."""
    env = (f"open space (every sonar beyond avoid_distance + R), outside every door zone, escape and avoid idle; a "
           f"subgoal at least {float(D0)} m away within heading_tolerance of the heading; base speed in "
           f"[{float(V_LIVE)}, max_speed]; one control period; turning at most max_turn_rate")
    return [
        from_queries("LIVE-1/progress", ["LIVE-1"],
                     "in open space with a subgoal ahead, door hold is inactive and move wins, the governor does not "
                     f"clamp (command >= {float(V_LIVE)} m/s), and the distance to the subgoal falls by >= "
                     f"{float(DELTA)} m a cycle under the shipped plant", env, _live1_queries),
        from_queries("LIVE-2/no-blocked", ["LIVE-2"],
                     "the BLOCKED rule cannot fire in open space: not boxed in, no escape counted, and with progress "
                     f">= {float(DELTA)} m a cycle the window resets before blocked_window (inductive)",
                     "open space; stamps one control period apart; the distance falls by DELTA a cycle (LIVE-1)",
                     _live2_queries),
    ]
