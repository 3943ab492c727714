"""The seeded faults ``ark prove --mutants`` applies to the shipped code; each must fail an obligation.

Each mutant patches the attribute the shipped code looks up at run time (a module global, a priority
tuple, the derived constants) and names the obligations that should catch it.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, ExitStack, contextmanager
from dataclasses import replace
from fractions import Fraction
from typing import Any

from ark.arbiter import arbiter, controller, governor, guard, progress
from ark.behaviours import avoid, common, escape, move
from ark.verify import symbolic
from ark.verify.mutants import Mutant, swap


def _derived(change: Callable[[Any, Any, Any], dict[str, Any]]) -> Callable[[], AbstractContextManager[None]]:
    """A mutant of ``derive``: ``change(derived, params, ops)`` gives the fields to replace."""
    original = common.derive

    def derive(p: Any, ops: Any) -> Any:
        d = original(p, ops)
        return replace(d, **change(d, p, ops))

    return lambda: swap(common, "derive", derive)


def _margin(sign: int, latency: bool) -> Callable[[Any, Any, Any], dict[str, Any]]:
    """qb, qc recomputed with (A/b + sign) and, without ``latency``, tau = 0."""

    def change(d: Any, p: Any, ops: Any) -> dict[str, Any]:
        a, b = p.exact("motion.max_accel"), p.exact("motion.max_brake")
        tau = p.exact("timing.reaction_latency") if latency else 0
        ab = a / b + sign
        return {"qb": ops.const(ab * tau), "qc": ops.const(ab * a * tau * tau / 2 + p.exact("safety.governor_margin"))}

    return change


@contextmanager
def _priorities(order: tuple[Any, ...]) -> Iterator[None]:
    with ExitStack() as stack:
        stack.enter_context(swap(arbiter, "DEFAULT_BEHAVIOURS", order))
        stack.enter_context(swap(controller, "DEFAULT_BEHAVIOURS", order))
        yield


def _no_governor(v: Any, omega: Any, ranges: Any, d: Any, ops: Any, *, passive: bool = False,
                 speed: Any = None) -> Any:
    return governor.Governed(v, omega, ops.false, d.max_speed, d.max_reverse_speed)


def _never_blocked(original: Callable[..., Any]) -> Callable[..., Any]:
    def step(state: Any, **kw: Any) -> Any:
        out = original(state, **kw)
        return progress.ProgressState(out.ref, out.start, out.escapes, kw["ops"].false)

    return step


def _faster_robot() -> AbstractContextManager[None]:
    return swap(symbolic, "_ROBOT", [symbolic.robot().replace(max_speed=0.5)])


def _move_gives_up_turning() -> AbstractContextManager[None]:
    """Move turning in place proposes nothing (inactive): the robot idles with its goal behind it."""

    def step(state: Any, inputs: Any, d: Any, ops: Any) -> Any:
        new, prop = move.step(state, inputs, d, ops)
        turning = ops.eq(new.mode, move.MoveMode.TURNING)
        return new, common.Proposal(ops.and_(prop.active, ops.not_(turning)), prop.v, prop.omega)

    lazy = replace(move.MOVE, step=step)
    return _priorities((escape.ESCAPE, avoid.AVOID, lazy))


def _passive_without_v_tau(d: Any, p: Any, ops: Any) -> dict[str, Any]:
    """Every sonar's passive reach without the obstacle's approach during the latency, (A/b + 1) tau V."""
    a, b = p.exact("motion.max_accel"), p.exact("motion.max_brake")
    approach = (a / b + 1) * p.exact("timing.reaction_latency") * p.exact("safety.person_speed")
    cut = ops.const(approach / Fraction(math.cos(p.sonar_beam_width / 2.0)))
    return {name: tuple(common.PassiveTerm(t.index, ops.sub(t.reach, cut), t.scale) for t in getattr(d, name))
            for name in ("passive_ahead", "passive_behind")}


def _passive_fold_max() -> AbstractContextManager[None]:
    """passive_speed takes the largest of the sonars' bounds instead of the smallest."""
    original = governor.passive_speed

    def largest(ranges: Any, terms: Any, d: Any, ops: Any) -> Any:
        return functools.reduce(ops.max, [original(ranges, (t,), d, ops) for t in terms])

    return swap(governor, "passive_speed", largest)


def _skip_closure() -> AbstractContextManager[None]:
    from ark.planner import certificate

    return swap(certificate, "_check_closed", lambda *args: (0, -1))


def _checker_without_triangle() -> AbstractContextManager[None]:
    from ark.planner import certificate

    original = certificate.check
    return swap(certificate, "check", lambda cert, lat, **kw: original(cert, lat, without=frozenset({5})))
def _executor_order_wrong() -> AbstractContextManager[None]:
    """controller_for slots door transit in just below escape (escape > door_transit > door_hold > avoid > move)."""
    from ark.doors import controller as executor_controller

    original = executor_controller.with_behaviour
    return swap(executor_controller, "with_behaviour", lambda bs, new, after: original(bs, new, after="escape"))


def _avoid_in_open_space() -> AbstractContextManager[None]:
    """avoid also reacts to anything within twice its distance on a forward sonar (it acts in open space)."""
    original = avoid.threat

    def threat(ranges: Any, d: Any, ops: Any) -> Any:
        near = ops.lt(ops.min_n([ranges[i] for i in d.forward]), ops.mul(d.avoid_distance, 2))
        return ops.or_(original(ranges, d, ops), near)

    return swap(avoid, "threat", threat)


def _escape_turns_from_open_way() -> AbstractContextManager[None]:
    """escape turns after backing even when the way ahead has opened (it points away from an open doorway)."""
    return swap(escape, "reopened", lambda ranges, d, ops: ops.false)


def _side_fixed() -> AbstractContextManager[None]:
    """a fresh avoidance turns left whatever side the goal is on (the paper's fixed first side)."""
    return swap(avoid, "goal_side", lambda inputs, d, ops: d.one)


def _side_kept() -> AbstractContextManager[None]:
    """avoid chooses its side only when a threat appears (it turns on into what escape just turned from)."""
    def chooses_side(mode: Any, seen: Any, ranges: Any, d: Any, ops: Any) -> Any:
        return ops.and_(ops.eq(mode, avoid.AvoidMode.IDLE), seen)

    return swap(avoid, "chooses_side", chooses_side)


@contextmanager
def _blanking_ignored() -> Iterator[None]:
    """free_distance without the blanking rule (a reading at the minimum range counts as that range)."""

    def free_distance(ranges: Any, terms: Any, d: Any, ops: Any) -> Any:
        bounds = [d.max_range]
        for t in terms:
            bound = ops.add(t.offset, ops.mul(t.gain, ranges[t.index]))
            bounds.append(bound if t.cut is None else ops.ite(ops.le(ranges[t.index], t.cut), bound, d.max_range))
        return ops.min_n(bounds)

    with swap(common, "free_distance", free_distance), swap(governor, "free_distance", free_distance):
        yield


def _drives_while_waiting(builder: str, speed: Callable[[Any, Any], Any]) -> AbstractContextManager[None]:
    """``controller_for``'s ``builder`` (door_transit, door_hold) makes a behaviour that proposes ``speed(world
    doors, params)`` (a constant speed) while WAITING."""
    from ark.doors import DoorMode
    from ark.doors import controller as executor_controller

    original = getattr(executor_controller, builder)

    def build(world_doors: Any, params: Any, **kw: Any) -> Any:
        b = original(world_doors, params, **kw)
        v = speed(world_doors, params)

        def step(state: Any, inputs: Any, d: Any, ops: Any) -> Any:
            new, prop = b.step(state, inputs, d, ops)
            waiting = ops.eq(new.mode, DoorMode.WAITING)
            return new, common.Proposal(prop.active, ops.ite(waiting, ops.const(v), prop.v), prop.omega)

        return replace(b, step=step)

    return swap(executor_controller, builder, build)


def _door_speed(world_doors: Any, params: Any) -> float:
    from ark.doors import door_geometry

    return door_geometry(world_doors, params)[0].speed


def _doors_ignore_the_goal() -> AbstractContextManager[None]:
    """the door behaviours no longer ask whether the goal may lie beyond the door (they act for any goal)."""
    from ark.doors import transit

    return swap(transit, "_through", lambda normal, dist_sq, ops: ops.true)


def _door_hold_without_threat() -> AbstractContextManager[None]:
    """door hold no longer asks avoid's threat: it stops whoever is square on a door's approach."""
    from ark.doors import transit

    return swap(transit, "threat", lambda ranges, d, ops: ops.true)


def _goal_first_past_obstacles() -> AbstractContextManager[None]:
    """goal first's test forgets the free distance: it drives to a goal behind an obstacle."""
    from ark.behaviours import goal_first

    def first_in_corridor(inputs: Any, d: Any, ops: Any) -> Any:
        return ops.and_(inputs.has_goal, ops.gt(inputs.goal_dx, d.zero),
                        ops.le(ops.mul(inputs.goal_dy, inputs.goal_dy), d.corridor_sq))

    return swap(goal_first, "first_in_corridor", first_in_corridor)


def _goal_first_beside_anything() -> AbstractContextManager[None]:
    """goal first takes every goal for within reach: it drives on beside a flank echo however far the goal."""
    from ark.behaviours import goal_first

    return swap(goal_first, "within_reach", lambda inputs, d, ops: ops.true)


def _period_equals_tau() -> AbstractContextManager[None]:
    """control_period = reaction_latency (what passed unnoticed before TIME-1); built without load's check."""
    p = symbolic.robot()
    tau = p.exact("timing.reaction_latency")
    exact = dict(p._exact, **{"timing.control_period": tau})
    bad = replace(p, control_period=float(tau), _exact=exact)
    return swap(symbolic, "_ROBOT", [bad])


def _governor_ignores_speed() -> AbstractContextManager[None]:
    """the governor no longer brakes a current speed its bound does not allow (the plant would hold it)."""
    original = governor.govern
    return swap(governor, "govern", lambda v, w, r, d, ops, *, passive=False, speed=None:
                original(v, w, r, d, ops, passive=passive))


def _plant_brakes_softly() -> AbstractContextManager[None]:
    """the drive brakes at b / 2 instead of b."""
    from ark import plant

    original = plant.constants

    def constants(p: Any, ops: Any) -> Any:
        k = original(p, ops)
        return k._replace(brake=ops.mul(k.brake, 0.5), two_b=k.two_b / 2)

    return swap(plant, "constants", constants)


def _cycle_ungoverned() -> AbstractContextManager[None]:
    """the controller's cycle sends the winning proposal, not the governed command."""
    original = controller.cycle

    def cycle(config: Any, state: Any, percept: Any) -> Any:
        new, decision, arb = original(config, state, percept)
        return new, replace(decision, command=decision.proposed or decision.command), arb

    return swap(controller, "cycle", cycle)


def mutants() -> list[Mutant]:
    """The catalogue."""
    return [
        Mutant("checker-triangle-dropped", "the certificate checker stops checking the triangle inequality",
               _checker_without_triangle, ("PLAN-CERT/conformance",)),
        Mutant("priority-swapped", "move > avoid > escape instead of escape > avoid > move",
               lambda: _priorities((move.MOVE, avoid.AVOID, escape.ESCAPE)), ("ARB-1/priority", "BEH/avoid")),
        Mutant("latency-dropped", "the governor's latency terms dropped (tau = 0 in the stop distance)",
               _derived(_margin(1, latency=False)), ("SAFE-1/bound", "SAFE-1/forward")),
        Mutant("accel-margin-sign", "wrong sign in the acceleration margin: (A/b - 1) for (A/b + 1)",
               _derived(_margin(-1, latency=True)), ("SAFE-1/bound", "SAFE-1/forward")),
        Mutant("governor-disabled", "the arbiter passes the winning proposal through ungoverned",
               lambda: swap(arbiter, "govern", _no_governor), ("ARB-3/dominance",)),
        Mutant("guard-passes-through", "the guard hands an untrusted controller's proposal on ungoverned",
               lambda: swap(guard, "govern", _no_governor), ("GUARD-1/dominance",)),
        Mutant("passive-V-dropped", "passive safety without the obstacle-speed terms",
               _derived(lambda d, p, ops: {"qb_passive": d.qb, "qc_passive": d.qc}), ("SAFE-2/passive",)),
        Mutant("passive-ignores-side-sonars", "passive_speed ahead reads only the forward-facing sonars",
               _derived(lambda d, p, ops: {"passive_ahead": tuple(t for t in d.passive_ahead if t.index in d.forward)}),
               ("SAFE-2/omni",)),
        Mutant("passive-no-V-tau", "passive bound without the obstacle's approach during the latency (V tau term)",
               _derived(_passive_without_v_tau), ("SAFE-2/omni",)),
        Mutant("passive-fold-max", "passive_speed folds the sonars' bounds with max instead of min",
               _passive_fold_max, ("ARB-3/passive",)),
        Mutant("escape-ignores-rear", "escape backs up without checking the rear sonars",
               _derived(lambda d, p, ops: {"rear_needed": ops.const(0)}), ("BEH/escape",)),
        Mutant("avoid-threshold-wrong", "avoid reacts at the escape distance instead of the avoid distance",
               _derived(lambda d, p, ops: {"avoid_distance": d.escape_distance}), ("BEH/avoid",)),
        Mutant("move-tolerance-halved", "move compares against half the goal tolerance",
               _derived(lambda d, p, ops: {"goal_tol_sq": ops.mul(d.goal_tol_sq, 0.25)}), ("BEH/move",)),
        Mutant("blocked-never-fires", "the BLOCKED rule never fires",
               lambda: swap(progress, "step", _never_blocked(progress.step)), ("CTL-LIVE/window",)),
        Mutant("escapes-off-by-one", "off by one: BLOCKED after max_escapes + 1 escapes",
               _derived(lambda d, p, ops: {"max_escapes": ops.add(d.max_escapes, 1)}), ("CTL-LIVE/escapes",)),
        Mutant("corridor-swapped", "the governor reads the rear sonars for the corridor ahead and vice versa",
               _derived(lambda d, p, ops: {"ahead_terms": d.behind_terms, "behind_terms": d.ahead_terms}),
               ("SAFE-4/ahead-decimal",)),
        Mutant("move-gives-up-turning", "move goes inactive while turning towards a goal behind it",
               _move_gives_up_turning, ("CTL-LIVE/model",)),
        Mutant("certificate-skips-closure", "the certificate checker skips the closure test of a reached set",
               _skip_closure, ("PLAN-CERT/checker",)),
        Mutant("top-speed-too-high", "a top speed (0.5 m/s) above what the latency allows",
               _faster_robot, ("SAFE-3/top-speed",)),
        Mutant("executor-order-wrong", "controller_for builds escape > door_transit > door_hold > avoid > move",
               _executor_order_wrong, ("ARB-1/priority", "BEH/avoid")),
        Mutant("avoid-in-open-space", "avoid reacts to anything within twice its distance (it acts in open space)",
               _avoid_in_open_space, ("LIVE-1/progress",)),
        Mutant("escape-turns-from-open-way", "escape turns after backing though the corridor ahead has opened",
               _escape_turns_from_open_way, ("BEH/escape",)),
        Mutant("avoid-side-kept", "avoid keeps its side while turning into something directly in front",
               _side_kept, ("BEH/avoid",)),
        Mutant("avoid-side-fixed", "a fresh avoidance turns left whatever side the goal is on",
               _side_fixed, ("BEH/avoid",)),
        Mutant("blanking-ignored-in-corridor", "the corridor bound reads a blanked sonar as its minimum range",
               _blanking_ignored, ("SAFE-4/blanking",)),
        Mutant("door-drives-while-waiting", "door transit proposes speed while waiting at a filled doorway",
               lambda: _drives_while_waiting("door_transit", lambda doors, p: p.max_speed), ("BEH/door",)),
        Mutant("door-hold-drives", "door hold proposes the door speed while WAITING (it creeps into the doorway)",
               lambda: _drives_while_waiting("door_hold", _door_speed), ("BEH/door-hold",)),
        Mutant("door-hold-without-threat", "door hold stops the robot on a door's approach without any threat",
               _door_hold_without_threat, ("BEH/door-hold", "LIVE-1/progress")),
        Mutant("doors-ignore-the-goal", "door transit and door hold act for a goal short of the door's line",
               _doors_ignore_the_goal, ("BEH/door", "BEH/door-hold")),
        Mutant("goal-first-past-obstacles", "goal first drives to a goal ahead even with an obstacle before it",
               _goal_first_past_obstacles, ("BEH/goal-first", "BEH/avoid")),
        Mutant("goal-first-beside-anything", "goal first drives on beside a flank echo to a goal however far",
               _goal_first_beside_anything, ("BEH/goal-first",)),
        Mutant("period-equals-tau", "control_period = reaction_latency: no time left for the reading's age",
               _period_equals_tau, ("TIME-1/chain",)),
        Mutant("governor-ignores-speed", "the governor does not brake a current speed its bound no longer allows",
               _governor_ignores_speed, ("SAFE-1/brake",)),
        Mutant("plant-brakes-softly", "the drive brakes at b/2 instead of b", _plant_brakes_softly,
               ("SAFE-1/brake", "SAFE-1/forward")),
        Mutant("cycle-ungoverned", "the controller's cycle sends the proposal instead of the governed command",
               _cycle_ungoverned, ("CTL-1/cycle",)),
        Mutant("blocked-window-short", "a BLOCKED window of one control period (fires while progressing)",
               _derived(lambda d, p, ops: {"blocked_window": ops.const(p.exact("timing.control_period"))}),
               ("LIVE-2/no-blocked",)),
    ]
