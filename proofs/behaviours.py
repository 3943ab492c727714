"""Behaviour invariants: the shipped escape, avoid, move, door-transit and door-hold transitions over every state
and percept.

States are symbolic (every mode, every stored value), inputs free, sonar ranges anywhere in the sensor's
range. Thresholds in the hypotheses come from ``robot.toml``, not from the code's derived constants, so a
wrong threshold in the code is caught.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from fractions import Fraction
from typing import Any

import z3

from ark import doors
from ark.arbiter import arbiter, governor
from ark.behaviours import avoid, common, escape, move
from ark.verify.obligation import Obligation, Query, from_queries
from ark.verify.symbolic import Symbolic, enclose, executor_behaviours, executor_world, fresh


def escape_state(s: Symbolic, tag: str) -> tuple[Any, list[Any]]:
    """A symbolic escape state (any mode, any stored values) and its well-formedness constraints."""
    mode, x0, y0, t0, direction, duration = z3.Reals(f"{tag}_mode {tag}_x0 {tag}_y0 {tag}_t0 {tag}_dir {tag}_dur")
    ok = [z3.Or(*[mode == int(m) for m in escape.EscapeMode]), z3.Or(direction == 1, direction == -1),
          duration >= 0]
    return escape.EscapeState(mode, x0, y0, t0, direction, duration), ok


def avoid_state(tag: str) -> tuple[Any, list[Any]]:
    """A symbolic avoid state."""
    mode, direction = z3.Reals(f"{tag}_mode {tag}_dir")
    return avoid.AvoidState(mode, direction), [z3.Or(*[mode == int(m) for m in avoid.AvoidMode]),
                                               z3.Or(direction == 1, direction == -1)]


def move_state(tag: str) -> tuple[Any, list[Any]]:
    """A symbolic move state."""
    mode = z3.Real(f"{tag}_mode")
    return move.MoveState(mode), [z3.Or(*[mode == int(m) for m in move.MoveMode])]


def door_state(tag: str) -> tuple[Any, list[Any]]:
    """A symbolic door-transit (or door-hold: the same state) state (any mode, any stamp)."""
    mode, since = z3.Reals(f"{tag}_mode {tag}_since")
    return doors.DoorState(mode, since), [z3.Or(*[mode == int(m) for m in doors.DoorMode])]


def states_for(s: Symbolic, behaviours: Sequence[common.Behaviour], tag: str) -> tuple[tuple[Any, ...], list[Any]]:
    """Symbolic states (every mode, every stored value) for a priority list, by behaviour name."""
    makers = {"escape": lambda: escape_state(s, f"{tag}e"), "avoid": lambda: avoid_state(f"{tag}a"),
              "move": lambda: move_state(f"{tag}m"), "door_transit": lambda: door_state(f"{tag}d"),
              "door_hold": lambda: door_state(f"{tag}h"), "goal_first": lambda: move_state(f"{tag}g")}
    states, hyps = [], []
    for b in behaviours:
        st, ok = makers[b.name]()
        states.append(st)
        hyps += ok
    return tuple(states), hyps


def default_states(s: Symbolic, tag: str) -> tuple[tuple[Any, ...], list[Any]]:
    """Symbolic states for the default behaviours, in priority order (by name)."""
    return states_for(s, arbiter.DEFAULT_BEHAVIOURS, tag)


def _escape_queries() -> list[Query]:
    s = fresh("esc")
    p, d, ops = s.p, s.d, s.ops
    ranges = s.ranges()
    inputs = s.inputs(ranges)
    state, ok = escape_state(s, "esc")
    new_state, prop = escape.ESCAPE.step(state, inputs, d, ops)
    behind = common.free_distance(ranges, d.behind_terms, d, ops)
    needed = p.exact("behaviour.backup_distance") + p.exact("behaviour.rear_clearance")
    rear = [i for i, b in enumerate(p.sonar_bearings)
            if abs(math.remainder(b - math.pi, 2 * math.pi)) <= p.sonar_beam_width + 1e-9]
    front = [i for i, b in enumerate(p.sonar_bearings) if abs(b) <= p.front_half_angle + 1e-12]
    hyps = [*s.all_hyps(), *ok]
    threat = z3.Or(*[ranges[i] < p.exact("behaviour.escape_distance") for i in front])
    queries = [
        Query.valid("no room behind (free distance <= backup + clearance) => escape never reverses",
                    [*hyps, behind <= needed], prop.v >= 0),
        Query.valid(f"a rear sonar ({', '.join(map(str, rear))}) within the backup distance => escape never reverses",
                    [*hyps, z3.Or(*[ranges[i] <= p.exact("behaviour.backup_distance") for i in rear])], prop.v >= 0),
        Query.valid("idle and an obstacle directly in front within the escape distance => escape takes control",
                    [*hyps, state.mode == int(escape.EscapeMode.IDLE), threat], prop.active),
        Query.valid("idle, a front threat and room behind => BACKING at -max_reverse_speed, no turn",
                    [*hyps, state.mode == int(escape.EscapeMode.IDLE), threat, behind > needed],
                    z3.And(new_state.mode == int(escape.EscapeMode.BACKING),
                           prop.v == -p.exact("motion.max_reverse_speed"), prop.omega == 0)),
        Query.valid("escape never drives forward, and reverses no faster than max_reverse_speed", hyps,
                    z3.And(prop.v <= 0, prop.v >= -p.exact("motion.max_reverse_speed"))),
    ]
    # backing done (the backup distance travelled): a turn only while the corridor ahead is still short of the
    # avoid distance; with it free beyond (what was in front has moved away) escape lets go at once
    ahead = common.free_distance(ranges, d.ahead_terms, d, ops)
    done = [*hyps, state.mode == int(escape.EscapeMode.BACKING),
            (inputs.x - state.x0) ** 2 + (inputs.y - state.y0) ** 2 >= p.exact("behaviour.backup_distance") ** 2]
    avoid_d = p.exact("behaviour.avoid_distance")
    queries += [
        Query.valid("backing done and the corridor ahead free beyond the avoid distance => escape is IDLE and "
                    "inactive (no turn away from a doorway that has opened)", [*done, ahead >= avoid_d],
                    z3.And(new_state.mode == int(escape.EscapeMode.IDLE), z3.Not(prop.active))),
        Query.valid("backing done and the corridor ahead within the avoid distance => escape turns in place",
                    [*done, ahead < avoid_d],
                    z3.And(new_state.mode == int(escape.EscapeMode.TURNING), prop.active, prop.v == 0)),
    ]
    return queries


def _avoid_queries() -> list[Query]:
    s = fresh("avd")
    p, d, ops = s.p, s.d, s.ops
    ranges = s.ranges()
    inputs = s.inputs(ranges)
    listed = executor_behaviours()  # escape > door_hold > goal_first > avoid > door_transit > move (the executor)
    states, ok = states_for(s, listed, "avd")
    _, arb = arbiter.arbitrate(listed, states, inputs, d, ops)
    ahead = common.free_distance(ranges, d.ahead_terms, d, ops)
    near = ahead < p.exact("behaviour.avoid_distance")
    a_state, a_ok = avoid_state("avd1")
    _, a_prop = avoid.AVOID.step(a_state, inputs, d, ops)
    seen = avoid.threat(ranges, d, ops)
    p_state = avoid.AvoidState(z3.RealVal(int(avoid.AvoidMode.PASSING)), z3.RealVal(1), z3.Real("avd2_since"))
    _, p_prop = avoid.AVOID.step(p_state, inputs, d, ops)
    hyps = [*s.all_hyps(), *ok]
    # the goal first in the corridor (from robot.toml, not the code's constant): ahead, within the radius of the
    # heading line, no farther than the free distance
    r = p.exact("base.diameter") / 2
    first = z3.And(inputs.has_goal, inputs.goal_dx > 0, inputs.goal_dy * inputs.goal_dy <= r * r,
                   inputs.goal_dx <= ahead)
    short = [near, z3.Not(first)]  # an obstacle within the avoid distance, and the goal not before it (goal first)
    m_at = [b.name for b in listed].index("goal_first")
    return [
        Query.valid("avoid proposes forward speed only when it sees no threat", [*hyps, *a_ok, a_prop.v > 0],
                    z3.Not(seen)),
        Query.witness("PASSING with no threat proposes forward speed (what avoid may do)",
                      [*hyps, z3.Not(seen), inputs.stamp == p_state.since], p_prop.v > 0),
        Query.valid("avoid proposes forward speed only when the corridor ahead is free beyond the avoid distance",
                    [*hyps, *a_ok, a_prop.v > 0], z3.Not(near)),
        Query.valid("an obstacle within the avoid distance ahead => avoid takes control, with no forward speed",
                    [*hyps, *a_ok, near], z3.And(a_prop.active, a_prop.v <= 0)),
        Query.valid("an obstacle within the avoid distance ahead, the goal not before it => the command of the "
                    f"executor's priority list ({' > '.join(b.name for b in listed)}) has no forward speed",
                    [*hyps, *short], z3.And(arb.v <= 0, arb.governed.v <= 0)),
        # pinned to one percept (a wall 0.5 m ahead, the goal 0.2 m ahead, moving at 0.1 m/s) so z3 finds it fast
        Query.witness("an obstacle within the avoid distance beyond a goal that is first: goal first wins with "
                      "forward speed", [*hyps, near, first, ranges[0] == Fraction(1, 2),
                                *[x == p.exact("sonar.max_range") for x in ranges[1:]],
                                inputs.goal_dx == Fraction(1, 5), inputs.goal_dy == 0, inputs.v == Fraction(1, 10)],
                      z3.And(arb.winner == m_at, arb.governed.v > 0)),
        _side_rechosen_query(s, ranges, inputs, hyps),
        _goal_side_query(s, ranges, inputs, hyps),
    ]


def _goal_side_query(s: Symbolic, ranges: Any, inputs: Any, hyps: list[Any]) -> Query:
    """A fresh avoidance (from ``IDLE``) with the goal on the right turns right, unless the left has more room (BEH-6).

    The sectors come from ``robot.toml`` (forward within ``forward_half_angle``), not from the code's index sets;
    "more room" is the nearest forward-left range exceeding the nearest forward-right one by more than the radius.
    """
    p, d, ops = s.p, s.d, s.ops
    bearings = p.sonar_bearings
    left = [i for i, b in enumerate(bearings) if 1e-12 < b <= p.forward_half_angle + 1e-12]
    right = [i for i, b in enumerate(bearings) if -p.forward_half_angle - 1e-12 <= b < -1e-12]
    r = p.exact("base.diameter") / 2
    idle = avoid.AvoidState(z3.RealVal(int(avoid.AvoidMode.IDLE)), z3.Real("avd4_dir"), z3.Real("avd4_since"))
    new, prop = avoid.AVOID.step(idle, inputs, d, ops)
    roomier_left = z3.Or(*[z3.And(*[ranges[i] > ranges[j] + r for i in left]) for j in right])
    return Query.valid("a fresh avoidance with the goal on the right and no more room on the left turns right "
                       "(towards the goal's side, whichever side it turned the last time)",
                       [*hyps, z3.Or(idle.direction == 1, idle.direction == -1), avoid.threat(ranges, d, ops),
                        inputs.has_goal, inputs.goal_bearing < 0, z3.Not(roomier_left)],
                       z3.And(new.direction == -1, prop.active, prop.omega == -p.exact("motion.max_turn_rate")))


def _side_rechosen_query(s: Symbolic, ranges: Any, inputs: Any, hyps: list[Any]) -> Query:
    """Avoid turning right into something directly in front, with more room on the left, turns left (BEH-6).

    The sectors come from ``robot.toml`` here (front within ``front_half_angle``, forward within
    ``forward_half_angle``), not from the code's index sets; "more room" is the nearest forward-left range
    exceeding the nearest forward-right one by more than the radius.
    """
    p, d, ops = s.p, s.d, s.ops
    bearings = p.sonar_bearings
    front = [i for i, b in enumerate(bearings) if abs(b) <= p.front_half_angle + 1e-12]
    left = [i for i, b in enumerate(bearings) if 1e-12 < b <= p.forward_half_angle + 1e-12]
    right = [i for i, b in enumerate(bearings) if -p.forward_half_angle - 1e-12 <= b < -1e-12]
    r = p.exact("base.diameter") / 2
    turning = avoid.AvoidState(z3.RealVal(int(avoid.AvoidMode.TURNING)), z3.RealVal(-1), z3.Real("avd3_since"))
    new, prop = avoid.AVOID.step(turning, inputs, d, ops)
    close = z3.Or(*[ranges[i] < p.exact("behaviour.escape_distance") for i in front])
    roomier = z3.Or(*[z3.And(*[ranges[i] > ranges[j] + r for i in left]) for j in right])
    return Query.valid("avoid turning right with a front sonar within the escape distance and more room on the left "
                       "turns left (it chooses its side again, as escape turns to the most open side)",
                       [*hyps, close, roomier], z3.And(new.direction == 1, prop.active,
                                                        prop.omega == p.exact("motion.max_turn_rate")))


def _on_executor_list(tag: str) -> tuple[Symbolic, Any, Any, list[common.Behaviour], list[str], tuple[Any, ...],
                                        list[Any]]:
    """Fresh symbols, ranges and inputs, the executor's list with its names, and symbolic states for it."""
    s = fresh(tag)
    ranges = s.ranges()
    listed = list(executor_behaviours())
    states, ok = states_for(s, listed, tag)
    return s, ranges, s.inputs(ranges), listed, [b.name for b in listed], states, ok


def _goal_first_queries() -> list[Query]:
    s, ranges, inputs, listed, names, states, ok = _on_executor_list("gf")
    p, d, ops = s.p, s.d, s.ops
    at, m_at = names.index("goal_first"), names.index("move")
    _, prop = listed[at].step(states[at], inputs, d, ops)
    _, moved = listed[m_at].step(states[at], inputs, d, ops)  # move's transition from goal first's own state
    hyps = [*s.all_hyps(), *ok]
    r, tol = p.exact("base.diameter") / 2, p.exact("behaviour.goal_tolerance")
    ahead = common.free_distance(ranges, d.ahead_terms, d, ops)
    first = z3.And(inputs.has_goal, inputs.goal_dx > 0, inputs.goal_dy * inputs.goal_dy <= r * r,
                   inputs.goal_dx <= ahead)
    reached = inputs.goal_dx * inputs.goal_dx + inputs.goal_dy * inputs.goal_dy <= tol * tol
    v_max, w_max = p.exact("motion.max_speed"), p.exact("motion.max_turn_rate")
    # the flank sonars (the +-60 degree ones) clear of avoid_distance cos(60 deg), from robot.toml
    avoid_d = p.exact("behaviour.avoid_distance")
    flank_clear = [ranges[i] >= avoid_d * enclose(math.cos(p.sonar_bearings[i]))[0] for i in d.flank]
    # within reach: the goal nearer than every reading lies beyond the minimum range (a straight drive to it
    # brings nothing into the blanking range)
    gap = p.exact("sonar.min_range")
    dist_sq = inputs.goal_dx * inputs.goal_dx + inputs.goal_dy * inputs.goal_dy
    flank_seen = z3.Or(*[z3.Not(c) for c in flank_clear])
    return [
        Query.valid("goal first active => the goal is first in the corridor, the corridor holds something within "
                    "the avoid distance, move is active (the goal not reached)", [*hyps, prop.active],
                    z3.And(first, ahead < p.exact("behaviour.avoid_distance"), moved.active)),
        *[Query.valid(f"goal first active with a flank sonar within avoid_distance cos(bearing) => the goal is "
                      f"nearer than reading {i} exceeds the minimum range", [*hyps, prop.active, flank_seen],
                      z3.And(ranges[i] > gap, dist_sq <= (ranges[i] - gap) * (ranges[i] - gap)))
          for i in range(len(ranges))],
        Query.witness("goal first may act on a flank echo within avoid_distance cos(bearing) when the goal is within "
                      "reach", [*hyps, prop.active, flank_seen], prop.v > 0),
        Query.valid("the goal within goal_tolerance and its theta not honoured => goal first is inactive",
                    [*hyps, reached, z3.Not(inputs.align_goal)], z3.Not(prop.active)),
        Query.valid("goal first active => its command is move's", [*hyps, prop.active],
                    z3.And(prop.v == moved.v, prop.omega == moved.omega)),
        Query.valid("goal first never reverses and stays within max_speed and max_turn_rate", hyps,
                    z3.And(prop.v >= 0, prop.v <= v_max, prop.omega <= w_max, prop.omega >= -w_max)),
        Query.witness("goal first may drive (active with forward speed, a wall within the avoid distance beyond the "
                      "goal)", [*hyps, prop.active, ahead < p.exact("behaviour.avoid_distance")], prop.v > 0),
    ]


def _move_queries() -> list[Query]:
    s = fresh("mov")
    p, d, ops = s.p, s.d, s.ops
    inputs = s.inputs(s.ranges())
    state, ok = move_state("mov")
    _, prop = move.MOVE.step(state, inputs, d, ops)
    tol = p.exact("behaviour.goal_tolerance")
    within = inputs.goal_dx * inputs.goal_dx + inputs.goal_dy * inputs.goal_dy <= tol * tol
    hyps = [*s.all_hyps(), *ok]
    return [
        Query.valid("move never reverses and never exceeds max_speed", hyps,
                    z3.And(prop.v >= 0, prop.v <= p.exact("motion.max_speed"))),
        Query.valid("move's turn rate is within max_turn_rate", hyps,
                    z3.And(prop.omega <= p.exact("motion.max_turn_rate"),
                           prop.omega >= -p.exact("motion.max_turn_rate"))),
        Query.valid("no goal => move is idle", [*hyps, z3.Not(inputs.has_goal)], z3.Not(prop.active)),
        Query.valid("move drives only outside the goal tolerance", [*hyps, within], prop.v == 0),
        Query.valid("a goal is reached only within the goal tolerance, and the heading tolerance when aligning",
                    [*hyps, move.reached(inputs, d, ops)],
                    z3.And(within, z3.Implies(inputs.align_goal, z3.And(
                        inputs.goal_dtheta <= z3.RealVal(repr(p.heading_tolerance)),
                        inputs.goal_dtheta >= -z3.RealVal(repr(p.heading_tolerance)))))),
    ]


def _door_queries() -> list[Query]:
    s = fresh("door")
    p, d, ops = s.p, s.d, s.ops
    inputs = s.inputs(s.ranges())
    listed = executor_behaviours()
    door = next(b for b in listed if b.name == "door_transit")
    state, ok = door_state("door")
    new, prop = door.step(state, inputs, d, ops)
    hyps = [*s.all_hyps(), *ok]
    v_door = _door_speed(p)  # from robot.toml and the world's 1 m door, independently of the code's geometry
    geometry = doors.door_geometry(executor_world().doors, p)
    outside = z3.And(*[z3.Not(doors.in_zone(g, inputs.x, inputs.y, ops)) for g in geometry])
    w_max = p.exact("motion.max_turn_rate")
    return [
        Query.valid(f"door transit never reverses and drives at most the door speed ({float(v_door):.3f} m/s, "
                    "to 1e-12 m/s: the geometry is computed in floats)",
                    hyps, z3.And(prop.v >= 0, prop.v <= v_door + Fraction(1, 10**12))),
        Query.valid("door transit's turn rate is within max_turn_rate", hyps, z3.And(prop.omega <= w_max,
                                                                                      prop.omega >= -w_max)),
        Query.valid("no goal, or outside every door's zone => door transit is idle",
                    [*hyps, z3.Or(z3.Not(inputs.has_goal), outside)],
                    z3.And(z3.Not(prop.active), new.mode == int(doors.DoorMode.IDLE))),
        Query.valid("the goal nearer than every door's line (it lies short of them) => door transit is idle",
                    [*hyps, _short_of_doors(inputs)],
                    z3.And(z3.Not(prop.active), new.mode == int(doors.DoorMode.IDLE))),
        Query.valid("WAITING (the doorway ahead is filled) => door transit holds the robot still",
                    [*hyps, new.mode == int(doors.DoorMode.WAITING)],
                    z3.And(prop.active, prop.v == 0, prop.omega == 0)),
        Query.witness("door transit may pass (PASSING with forward speed)", hyps,
                      z3.And(new.mode == int(doors.DoorMode.PASSING), prop.v > 0)),
    ]


def _crossing(inputs: Any, p: Any, slack: Fraction) -> Any:
    """The robot on a door's crossing in :func:`executor_world` (EXEC-22), from the world's doors and robot.toml:
    ``|along| <= h - R`` and ``|normal| <= width + R + margin + avoid_distance``, widened by ``slack``."""
    r = p.exact("base.diameter") / 2
    margin, avoid_d = p.exact("safety.governor_margin"), p.exact("behaviour.avoid_distance")
    on = []
    for door in executor_world().doors:
        (ax, ay), (bx, by) = (tuple(map(Fraction, door.start)), tuple(map(Fraction, door.end)))
        width = Fraction(math.dist(door.start, door.end))
        ux, uy = (bx - ax) / width, (by - ay) / width  # exact for the world's axis-aligned door
        rx, ry = inputs.x - (ax + bx) / 2, inputs.y - (ay + by) / 2
        along, normal = ux * rx + uy * ry, ux * ry - uy * rx
        on.append(z3.And(along <= width / 2 - r + slack, -along <= width / 2 - r + slack,
                         normal <= width + r + margin + avoid_d + slack,
                         -normal <= width + r + margin + avoid_d + slack))
    return z3.Or(*on)


def _short_of_doors(inputs: Any) -> Any:
    """The goal nearer than the line of every door of :func:`executor_world` (it cannot lie beyond one)."""
    short = []
    for door in executor_world().doors:
        (ax, ay), (bx, by) = (tuple(map(Fraction, door.start)), tuple(map(Fraction, door.end)))
        width = Fraction(math.dist(door.start, door.end))
        ux, uy = (bx - ax) / width, (by - ay) / width
        normal = ux * (inputs.y - (ay + by) / 2) - uy * (inputs.x - (ax + bx) / 2)
        # a hair inside, as the code's door frame is computed in floats
        short.append(inputs.goal_dx * inputs.goal_dx + inputs.goal_dy * inputs.goal_dy
                     < normal * normal - Fraction(1, 10**9))
    return z3.And(*short)


def _door_speed(p: Any) -> Fraction:
    """The door speed of :func:`executor_world`'s 1 m door, from robot.toml (independently of the code)."""
    clearance = (Fraction(1) - p.exact("base.diameter")) / 2
    return p.exact("motion.max_speed") * min(Fraction(1), clearance / p.exact("behaviour.avoid_distance"))


def _door_hold_queries() -> list[Query]:
    s, ranges, inputs, listed, names, states, ok = _on_executor_list("hold")
    p, d, ops = s.p, s.d, s.ops
    at = names.index("door_hold")
    new, prop = listed[at].step(states[at], inputs, d, ops)
    _, arb = arbiter.arbitrate(listed, states, inputs, d, ops)
    hyps = [*s.all_hyps(), *ok]
    waiting, idle = new.mode == int(doors.DoorMode.WAITING), new.mode == int(doors.DoorMode.IDLE)
    passing = new.mode == int(doors.DoorMode.PASSING)
    inactive = z3.And(z3.Not(prop.active), idle)
    tol = p.exact("behaviour.goal_tolerance")
    reached = inputs.goal_dx * inputs.goal_dx + inputs.goal_dy * inputs.goal_dy <= tol * tol
    # beyond move's drive cone (pi/4), or the goal's theta more than twice the heading tolerance off (floats: +1e-12)
    cone, square = enclose(math.pi / 4)[1], enclose(2 * p.heading_tolerance)[1]
    not_ahead = z3.Or(inputs.goal_bearing > cone, inputs.goal_bearing < -cone, inputs.goal_dtheta > square,
                      inputs.goal_dtheta < -square)
    slack = Fraction(1, 10**9)  # the code's geometry is in floats
    escape_i = names.index("escape")
    # the swept corridor ahead holds something within avoid_distance (the governor's own free distance)
    filled = common.free_distance(ranges, d.ahead_terms, d, ops) < p.exact("behaviour.avoid_distance")
    v_door, w_max = _door_speed(p), p.exact("motion.max_turn_rate")
    return [
        Query.valid("door hold active and the corridor ahead filled within avoid_distance => speed 0, mode WAITING",
                    [*hyps, prop.active, filled], z3.And(prop.v == 0, waiting)),
        Query.valid("door hold active and the corridor clear => mode PASSING", [*hyps, prop.active, z3.Not(filled)],
                    passing),
        Query.valid(f"door hold never reverses, drives at most the door speed ({float(v_door):.3f} m/s, to 1e-12 "
                    "m/s) and turns within max_turn_rate", hyps,
                    z3.And(prop.v >= 0, prop.v <= v_door + Fraction(1, 10**12), prop.omega <= w_max,
                           prop.omega >= -w_max)),
        Query.valid("door hold inactive => mode IDLE", [*hyps, z3.Not(prop.active)], idle),
        Query.valid("avoid sees no threat => door hold is inactive", [*hyps, z3.Not(avoid.threat(ranges, d, ops))],
                    inactive),
        Query.valid("no goal, or the goal within goal_tolerance => door hold is inactive",
                    [*hyps, z3.Or(z3.Not(inputs.has_goal), reached)], inactive),
        Query.valid("the goal not ahead (bearing beyond pi/4, or its theta beyond twice heading_tolerance) => door "
                    "hold is inactive", [*hyps, not_ahead], inactive),
        Query.valid("off every door's crossing (to 1e-9 m) => door hold is inactive",
                    [*hyps, z3.Not(_crossing(inputs, p, slack))], inactive),
        Query.valid("the goal nearer than every door's line (it lies short of them) => door hold is inactive",
                    [*hyps, _short_of_doors(inputs)], inactive),
        Query.witness("door hold may wait (active, corridor filled)", hyps, z3.And(prop.active, filled)),
        Query.witness("door hold may pass (PASSING with forward speed beside the jambs)", hyps,
                      z3.And(prop.active, passing, prop.v > 0)),
        Query.valid(f"door hold active => the executor's list ({' > '.join(names)}) gives escape's command or door "
                    "hold's (it wins over avoid)", [*s.hyps, *ok, prop.active],
                    z3.Or(arb.winner == escape_i, arb.winner == at)),
        Query.valid("door hold waiting and winning => the executor's arbitrated command has no forward speed",
                    [*s.hyps, *ok, prop.active, filled, arb.winner == at], arb.v == 0),
        # with the one above, by congruence (equals replaced by equals): the governed command has none either.
        # Proved on the governed term with the arbitrated speed replaced by 0, not on the whole list at once,
        # which takes z3 some 15 s
        Query.valid("... and so the governed command has none: the executor's governed speed with the arbitrated "
                    "speed replaced by 0 is 0", [*s.hyps, *ok], z3.substitute(arb.governed.v, (arb.v, z3.RealVal(0)))
                    == 0),
    ]


def _front_half(bearings: Sequence[float], backwards: bool) -> list[int]:
    """The sonars whose transducer faces the direction of travel (less than 90 degrees off it), derived here
    from the ring alone: each such beam starts on the rim inside the swept corridor's band, so a reading at or
    below the minimum range may be an obstacle in the corridor."""
    travel = math.pi if backwards else 0.0
    return [i for i, b in enumerate(bearings) if math.cos(b - travel) > 1e-12]


def _blanking_queries() -> list[Query]:
    """A reading at or below the minimum range counts as no room in every corridor bound."""
    queries = []
    for backwards in (False, True):
        s = fresh("blk" + ("b" if backwards else "f"))
        d, ops = s.d, s.ops
        ranges = s.ranges()
        terms = d.behind_terms if backwards else d.ahead_terms
        side = "behind" if backwards else "ahead"
        free = common.free_distance(ranges, terms, d, ops)
        v, w, u = s.real("blk_v"), s.real("blk_w"), s.real("blk_u")
        # the sonars that count are derived here, not taken from the code's own corridor terms
        facing = _front_half(s.p.sonar_bearings, backwards)
        blanked = z3.Or(*[ranges[i] <= d.blanking for i in facing])
        queries.append(Query.valid(
            f"a sonar facing the travel ({side}: {', '.join(map(str, facing))}) at or below the minimum range "
            f"=> free distance {side} 0", [*s.hyps, blanked], free == 0))
        limit = d.max_reverse_speed if backwards else d.max_speed
        for passive in (False, True):
            tag = " (passive)" if passive else ""
            g = governor.govern(v, w, ranges, d, ops, passive=passive, speed=u)
            corridor = ops.min(limit, governor.max_safe_speed(free, d, ops, passive=passive))  # govern's own root
            travel = -g.v if backwards else g.v
            z = fresh(f"blz{'b' if backwards else 'f'}{'p' if passive else ''}")
            at_zero = governor.max_safe_speed(z.ops.const(0), z.d, z.ops, passive=passive)
            queries += [
                Query.valid(f"no free distance allows no speed{tag}", z.all_hyps(), at_zero == 0),
                Query.valid(f"a corridor bound of 0 {side} => no travel {side}{tag}", [*s.hyps, corridor == 0],
                            travel <= 0),
            ]
        pterms = d.passive_behind if backwards else d.passive_ahead
        speed = governor.passive_speed(ranges, pterms, d, ops)
        queries.append(Query.valid(f"any sonar at or below the minimum range => passive speed {side} 0",
                                   [*s.hyps, z3.Or(*[r <= d.blanking for r in ranges])], speed == 0))
    return queries


def obligations() -> list[Obligation]:
    """Behaviour invariants (BEH)."""
    anything = "every behaviour state; any inputs; sonar ranges within the sensor's range"
    return [
        from_queries("BEH/escape", ["BEH-3", "BEH-4", "BEH-5"],
                     "escape never backs up when the rear sonars show no room (within its back-up distance), "
                     "takes control when an obstacle is directly in front within the escape distance, and turns "
                     "after backing only while the corridor ahead is still short of the avoid distance",
                     anything, _escape_queries),
        from_queries("BEH/avoid", ["BEH-6"],
                     "avoid proposes forward speed only when it sees no threat (a PASSING witness shows it may), so "
                     "never while an obstacle is within the avoid distance in the swept corridor; then it takes "
                     "control and, unless the goal lies before the obstacle, the arbitrated command has no forward "
                     "speed", anything, _avoid_queries),
        from_queries("BEH/goal-first", ["BEH-11"],
                     "goal first (in the executor's list) proposes move's command, only while the goal lies in the "
                     "swept corridor ahead no farther than the free distance, the corridor holds something within the "
                     "avoid distance, the flanks are clear (or the goal is nearer than every reading exceeds the "
                     "minimum range) and the goal is not reached; it never reverses or exceeds max_speed and "
                     "max_turn_rate", anything,
                     _goal_first_queries),
        from_queries("BEH/door", ["BEH-9"],
                     "door transit (as the executor builds it for a world with a door) never reverses, drives at "
                     "most the door speed, turns within max_turn_rate, is idle without a goal or outside every "
                     "door's zone, and holds the robot still while WAITING", anything, _door_queries),
        from_queries("BEH/door-hold", ["BEH-10", "EXEC-22"],
                     "door hold (as the executor builds it for a world with a door) waits (speed 0, WAITING) while "
                     "the corridor ahead is filled and passes (PASSING, at most the door speed, never reversing) "
                     "while it is clear; it is inactive (IDLE) when avoid sees no threat, without a goal or with it "
                     "reached, with the goal not ahead, or off every door's crossing; active, it wins over avoid "
                     "unless escape acts", anything,
                     _door_hold_queries),
        from_queries("SAFE-4/blanking", ["SAFE-4", "SAFE-8"],
                     "a reading at or below the minimum range counts as no room in every bound: the free distance "
                     "ahead and behind is 0 and the governed command has no travel that way (static and passive), "
                     "and the passive speed ahead and behind is 0",
                     anything + "; any proposal and current speed",
                     _blanking_queries),
        from_queries("BEH/move", ["BEH-7", "BEH-8"],
                     "move's command is within the limits, idle without a goal, stops within the goal tolerance, and "
                     "reports a goal reached only within the goal (and heading) tolerance",
                     anything, _move_queries),
    ]
