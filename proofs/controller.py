"""The controller's BLOCKED rule (CTL-LIVE): bounded model checking of the shipped ``progress.step``.

Environment: a goal is set and unchanged, stamps advance by at least the control period each cycle,
and no cycle makes progress (the distance to the goal stays above ``ref - progress_epsilon``); the
distances, escape events and room are otherwise free. From *any* window state, the rule's BLOCKED flag
holds after ``K = ceil(blocked_window / control_period)`` cycles (the unrolling is exactly K steps).
"""

from __future__ import annotations

import math
from typing import Any

import z3

from ark.arbiter import arbiter, progress
from ark.verify import modelcheck
from ark.verify.abstraction import Abstraction
from ark.verify.obligation import Obligation, Part, Query, from_check, from_queries
from ark.verify.symbolic import Symbolic, fresh, robot

#: the window used for model checking, in control periods (the z3 unrolling above covers the real one)
MC_WINDOW_CYCLES = 4
MC_LEVELS = 2


def model(levels: int = MC_LEVELS, window_cycles: int = MC_WINDOW_CYCLES) -> Abstraction:
    """The controller abstraction for the bundled robot with a ``window_cycles`` BLOCKED window.

    The window is set half a period short of ``window_cycles`` periods, so that stamps on whole periods are
    never on its boundary (it fires after exactly ``window_cycles`` periods).
    """
    p = robot()
    return Abstraction(p.replace(blocked_window=(window_cycles - 0.5) * p.control_period), levels=levels)


def _model_check() -> list[Part]:
    ab = model()
    graph = modelcheck.explore(ab.states(), ab.successors)
    parts = [Part("vacuity: states explored", graph.states > 0,
                  f"{graph.states} states, {graph.transitions} transitions", graph.seconds)]
    dead = modelcheck.deadlocks(graph)
    parts.append(Part("deadlock-free: every state has a successor", not dead,
                      "none" if not dead else " | ".join(modelcheck.path_to(graph, dead[0], AState_show))))
    idle = []
    none = len(arbiter.DEFAULT_BEHAVIOURS)
    for s in graph.edges:
        if ab.final(s):
            continue
        for (_, _, _, _, _, reached), (i, winner) in ab.behaviour_outcomes(s).items():
            if winner == none and not reached:
                idle.append((s, i))
                break
    parts.append(Part("no silent idling: with the goal not reached some behaviour always has control", not idle,
                      "none" if not idle else " | ".join([*modelcheck.path_to(graph, idle[0][0], AState_show),
                                                         f"then {idle[0][1].show()}: no behaviour active"])))
    bound = (ab.levels + 1) * (ab.k + 1)
    resp = modelcheck.bounded_response(graph, ab.final, bound, AState_show)
    parts.append(Part(f"from every state GOAL or BLOCKED within {bound} cycles", resp.ok,
                      f"worst case {resp.worst} cycles" if resp.ok else " | ".join(resp.counterexample[-12:])))
    return parts


def AState_show(s: object) -> str:
    """Counterexample step text."""
    show = getattr(s, "show", None)
    return str(show()) if callable(show) else repr(s)


def _window_state(tag: str) -> tuple[Any, list[Any]]:
    ref, start, escapes = z3.Reals(f"{tag}_ref {tag}_start {tag}_escapes")
    blocked = z3.Bool(f"{tag}_blocked")
    return progress.ProgressState(ref, start, escapes, blocked), [escapes >= 0, ref >= 0]


def _unroll(s: Symbolic, state: Any, steps: int, tag: str, *, escape_every: bool | None = None,
            room: bool | None = None) -> tuple[Any, list[Any], list[Any]]:
    """``steps`` cycles without progress; returns the final state, hypotheses, and the states on the way."""
    p = s.p
    dt = p.exact("timing.control_period")
    eps = p.exact("behaviour.progress_epsilon")
    hyps: list[Any] = []
    trail = [state]
    stamp_prev = z3.Real(f"{tag}_stamp0")
    hyps.append(stamp_prev >= state.start)
    for k in range(1, steps + 1):
        stamp = z3.Real(f"{tag}_stamp{k}")
        dist = z3.Real(f"{tag}_dist{k}")
        started = z3.Bool(f"{tag}_esc{k}") if escape_every is None else z3.BoolVal(escape_every)
        no_room = z3.Bool(f"{tag}_noroom{k}") if room is None else z3.BoolVal(not room)
        hyps += [stamp >= stamp_prev + dt, dist >= 0, dist > state.ref - eps]
        state = progress.step(state, dist=dist, stamp=stamp, has_goal=z3.BoolVal(True),
                              goal_changed=z3.BoolVal(False), escape_started=started, no_room=no_room, d=s.d, ops=s.ops)
        trail.append(state)
        stamp_prev = stamp
    return state, hyps, trail


def _live_queries() -> list[Query]:
    s = fresh("live")
    p = s.p
    k = math.ceil(p.exact("behaviour.blocked_window") / p.exact("timing.control_period"))
    state, ok = _window_state("live")
    final, hyps, _ = _unroll(s, state, k, "live")
    return [Query.valid(f"no progress for K = {k} cycles => BLOCKED", [*s.all_hyps(), *ok, *hyps], final.blocked)]


def _escape_queries() -> list[Query]:
    s = fresh("esc")
    p = s.p
    n = p.max_escapes
    state = progress.ProgressState(z3.Real("esc_ref"), z3.Real("esc_start"), z3.RealVal(0), z3.BoolVal(False))
    hyps0 = [z3.Real("esc_ref") >= 0]
    final, hyps, trail = _unroll(s, state, n, "esc", escape_every=True, room=True)
    quick = [z3.Real(f"esc_stamp{n}") - z3.Real("esc_start") < p.exact("behaviour.blocked_window")]
    before = trail[n - 1]
    return [
        Query.valid(f"{n} escapes in a window without progress => BLOCKED", [*s.all_hyps(), *hyps0, *hyps],
                    final.blocked),
        Query.valid(f"{n - 1} escapes, room around, inside the window => not yet BLOCKED",
                    [*s.all_hyps(), *hyps0, *hyps, *quick], z3.Not(before.blocked)),
    ]


def _latch_queries() -> list[Query]:
    s = fresh("latch")
    state, ok = _window_state("latch")
    dist, stamp = z3.Reals("latch_dist latch_stamp")
    started, no_room, changed = z3.Bools("latch_esc latch_noroom latch_changed")
    eps = s.p.exact("behaviour.progress_epsilon")
    after = progress.step(state, dist=dist, stamp=stamp, has_goal=z3.BoolVal(True), goal_changed=changed,
                          escape_started=started, no_room=no_room, d=s.d, ops=s.ops)
    return [
        Query.valid("BLOCKED latches until progress or new goals",
                    [*s.all_hyps(), *ok, state.blocked, z3.Not(changed), dist > state.ref - eps], after.blocked),
        Query.valid("new goals clear BLOCKED unless the robot is boxed in",
                    [*s.all_hyps(), *ok, changed, z3.Not(no_room)], z3.Not(after.blocked)),
    ]


def _cycle_check() -> list[Part]:
    """``cycle`` (the glue the controller runs) against the proved ``arbitrate`` on a grid of percepts.

    Every percept of the grid goes through the shipped ``controller.cycle`` of a controller (the default one and
    the executor's for a world with a door), and, from the same state, through the interpreted ``arbitrate`` with
    the inputs ``cycle`` builds; the command must be bit-identical to the governed one, the winner the behaviour
    at the winning index, ``clamped`` and the proposal those of the arbitration.
    """
    from ark.arbiter import controller as ctl
    from ark.doors.controller import controller_for
    from ark.types import Percept, Pose
    from ark.verify.ops import FLOAT
    from ark.verify.symbolic import executor_world

    p = robot()
    n = p.sonar_count
    levels = (p.sonar_min_range, 0.2, 0.32, 0.5, 0.8, p.sonar_max_range)
    patterns = [tuple([x] * n) for x in levels]
    patterns += [tuple(x if j == i else p.sonar_max_range for j in range(n)) for i in range(n) for x in levels[:-1]]
    speeds = (-p.max_reverse_speed, 0.0, 0.2, p.max_speed)
    goals = (Pose(2.0, 0.0, 0.0), Pose(1.0, 1.0, 0.0), Pose(-1.0, 0.5, 0.0), Pose(0.05, 0.0, 0.0))
    checked = mismatches = clamped = 0
    winners: set[str] = set()
    first_bad = ""
    room = (Pose(1.0, 1.0, 0.0),)
    # the executor's also from a door's approach (0.6 m before the door of executor_world, square and centred):
    # with a threat and no escape there door hold wins
    makers = ((lambda: ctl.ReactiveController(p, fast=False), room),
              (lambda: ctl.ReactiveController(p, passive=True), room),
              (lambda: controller_for(executor_world(), p), (*room, Pose(2.4, 2.0, 0.0))))
    for make, starts in makers:
        proto = make()
        cfg = proto.config
        for start, goal in ((s, g) for s in starts for g in goals):
            c = make()
            c.setpos(start)
            c.setgoal(Pose(start.x + goal.x, start.y + goal.y, 0.0))
            base = c.state
            for ranges in patterns:
                for v in speeds:
                    percept = Percept(ranges, p.sonar_bearings, Pose(0.0, 0.0, 0.0), v, 0.0, 1.0)
                    _, decision, _ = ctl.cycle(cfg, base, percept)
                    anchor = base.anchor_odometry or percept.pose
                    est = ctl.estimate_pose(base.anchor, anchor, percept.pose)
                    target = base.goals[0] if base.goals else (base.hold or est)
                    inputs = ctl._inputs(est, target, percept, cfg.align_theta and len(base.goals) <= 1)
                    _, arb = arbiter.arbitrate(cfg.behaviours, base.behaviour_states, inputs, cfg.derived, FLOAT,
                                               passive=cfg.passive)
                    g = arb.governed
                    index = int(arb.winner)
                    name = cfg.behaviours[index].name if index < len(cfg.behaviours) else "none"
                    same = (decision.command.v == g.v and decision.command.omega == g.omega
                            and decision.winner == name and decision.clamped == bool(g.clamped))
                    checked += 1
                    clamped += bool(g.clamped)
                    winners.add(name)
                    if not same:
                        mismatches += 1
                        first_bad = first_bad or (f"ranges {ranges}, v {v}: cycle {decision.command} "
                                                  f"{decision.winner}, arbitrate ({g.v}, {g.omega}) {name}")
    return [
        Part("vacuity: clamped and unclamped cycles, several winners, door hold among them",
             0 < clamped < checked and len(winners) >= 3 and "door_hold" in winners,
             f"{checked} cycles, {clamped} clamped, winners {', '.join(sorted(winners))}"),
        Part("cycle's command, winner and clamped flag are the proved arbitration's", mismatches == 0,
             "all equal" if not mismatches else f"{mismatches} differ, e.g. {first_bad}"),
    ]


def obligations() -> list[Obligation]:
    """CTL-LIVE, CTL-1."""
    env = "a goal is set and unchanged; stamps advance >= control_period a cycle; no progress of progress_epsilon"
    return [
        from_queries("CTL-LIVE/window", ["CTL-LIVE"],
                     "without progress the BLOCKED rule fires within K = ceil(window / period) cycles, "
                     "from any window state (bounded model checking, K steps)", env, _live_queries),
        from_queries("CTL-LIVE/escapes", ["CTL-LIVE", "CTL-6"],
                     "max_escapes escapes without progress make the controller BLOCKED, and not one fewer",
                     env + "; escapes begin on consecutive cycles", _escape_queries),
        from_check("CTL-LIVE/model", ["CTL-LIVE"],
                   "explicit-state model check of the controller abstraction: deadlock-free, never idle short of the "
                   "goal, and from every state GOAL or BLOCKED within a bounded number of cycles",
                   f"sonar sectors clear/clearing/near/very near, goal bearing classes, every mode, timer and counter; "
                   f"window "
                   f"{MC_WINDOW_CYCLES} periods, {MC_LEVELS} progress levels; any environment", _model_check,
                   cost=6.0),
        from_check("CTL-1/cycle", ["CTL-1", "CTL-10"],
                   "ReactiveController.cycle's command, winner and clamped flag are bit-identical to the proved "
                   "arbitrate's (with the governor and the current speed) on a grid of percepts, for the default "
                   "and the executor's priority lists, static and passive",
                   "a grid: each sonar alone and all together at 6 range levels, 4 speeds, 4 goals; 3 controllers, the "
                   "executor's also on a door's approach",
                   _cycle_check),
        from_queries("CTL-LIVE/latch", ["CTL-LIVE", "CTL-6"],
                     "BLOCKED stays until progress or new goals; new goals clear it when there is room",
                     "any window state", _latch_queries),
    ]
