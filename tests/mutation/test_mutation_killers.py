"""Tests that kill mutants the real mutation tool (``make mutate``) found alive in the proved code."""

from __future__ import annotations

import pytest

from ark import ReactiveController
from ark.arbiter.fastpath import TraceError, TraceOps, _Node


def test_getpos_before_any_percept_is_the_origin_facing_east() -> None:
    """CTL-2: with no percept and no SETPOS, GETPOS reports exactly the origin at heading 0."""
    pose = ReactiveController().getpos()
    assert (pose.x, pose.y, pose.theta) == (0.0, 0.0, 0.0)


def test_traced_value_refuses_python_branches_and_equality() -> None:
    """A placeholder raises TraceError, naming the ops to use, on bool() and ==, like a z3 term."""
    ops = TraceOps()
    node = ops.add(ops.const(1.0), _Node("a0"))
    assert ops.lines == ["t0 = (1.0 + a0)"]
    with pytest.raises(TraceError, match=r"^a traced value cannot drive a Python branch; use ops.ite / ops.select$"):
        bool(node)
    with pytest.raises(TraceError, match=r"^compare traced values with ops.eq$"):
        _ = node == node


def test_trace_max_n_folds_left_and_ite_bool_picks_or_emits() -> None:
    """The tracer's max_n is a left fold of max (constants folded); ite_bool is ite on booleans."""
    ops = TraceOps()
    assert ops.max_n([1.0, 3.0, 2.0]) == 3.0
    out = ops.max_n([_Node("a0"), 2.0, _Node("a1")])
    assert ops.lines == ["t0 = (a0 if a0 >= 2.0 else 2.0)", "t1 = (t0 if t0 >= a1 else a1)"]
    assert isinstance(out, _Node) and out.code == "t1"
    assert ops.ite_bool(True, _Node("a2"), False).code == "a2"
    assert ops.ite_bool(False, _Node("a2"), False) is False
    picked = ops.ite_bool(_Node("a3"), True, _Node("a4"))
    assert ops.lines[-1] == "t2 = (True if a3 else a4)" and picked.code == "t2"


def test_away_turns_to_the_roomier_forward_side() -> None:
    """avoid.away: +1 (left) when the nearest forward-left range is at least the nearest forward-right one."""
    from ark.behaviours.avoid import away
    from ark.behaviours.common import derive
    from ark.params import load
    from ark.verify.ops import FLOAT
    d = derive(load(), FLOAT)
    left, right = d.forward_left[0], d.forward_right[0]

    def ranges(near: dict[int, float]) -> tuple[float, ...]:
        return tuple(near.get(i, 5.0) for i in range(len(d.bearings)))
    assert away(ranges({right: 0.3}), d, FLOAT) == 1.0
    assert away(ranges({left: 0.3}), d, FLOAT) == -1.0
    assert away(ranges({left: 0.3, right: 0.3}), d, FLOAT) == 1.0


def test_idle_proposal_wants_no_control_and_commands_a_stop() -> None:
    """common.idle_proposal: inactive, v = omega = 0, in the interpretation's own types."""
    from ark.behaviours.common import Proposal, idle_proposal
    from ark.verify.ops import FLOAT
    p = idle_proposal(FLOAT)
    assert p == Proposal(False, 0.0, 0.0) and p.active is False
    assert type(p.v) is float and type(p.omega) is float


def test_progress_window_opens_at_the_stamp_with_nothing_counted() -> None:
    """progress.init: ref 0, start at the stamp, no escapes, not blocked (the controller resets it at once)."""
    from ark.arbiter.progress import ProgressState, init
    from ark.verify.ops import FLOAT
    assert init(3.5, FLOAT) == ProgressState(0.0, 3.5, 0.0, False)
    assert init(3.5, FLOAT).blocked is False


_BINARY = ["add", "sub", "mul", "lt", "le", "gt", "ge", "eq", "min", "max"]
_UNARY = ["neg", "abs", "not_", "sqrt"]


def test_trace_ops_fold_constants_and_generate_code_like_float() -> None:
    """Every tracer op on constants folds to FLOAT's result; on placeholders its generated line computes it."""
    import random

    from ark.arbiter.fastpath import compile_transition
    from ark.verify.ops import FLOAT
    rng = random.Random(2)
    values = [0.0, -0.0, 1.0, -2.5, 1e-300, *(rng.uniform(-3, 3) for _ in range(6))]
    for a in values:
        for b in [*values, a]:
            for name in _BINARY:
                assert getattr(TraceOps(), name)(a, b) == getattr(FLOAT, name)(a, b), (name, a, b)
                traced = compile_transition(lambda x, y, ops, n=name: getattr(ops, n)(x, y), (a, b))
                assert traced is not None and traced(a, b) == getattr(FLOAT, name)(a, b), (name, a, b)
        for name in _UNARY:
            arg = abs(a) if name == "sqrt" else a
            assert getattr(TraceOps(), name)(arg) == getattr(FLOAT, name)(arg), (name, arg)
            traced = compile_transition(lambda x, ops, n=name: getattr(ops, n)(x), (arg,))
            assert traced is not None and traced(arg) == getattr(FLOAT, name)(arg), (name, arg)
        assert TraceOps().div_const(a, 4.0) == FLOAT.div_const(a, 4.0)
        div = compile_transition(lambda x, ops: ops.div_const(x, 4.0), (a,))
        assert div is not None and div(a) == FLOAT.div_const(a, 4.0)
    assert TraceOps().sqrt(-1e-18) == 0.0 and TraceOps().sqrt(4.0) == 2.0
    assert compile_transition(lambda x, ops: ops.sqrt(x), (1.0,))(-1e-18) == 0.0  # type: ignore[misc]


def test_trace_results_may_hold_constants_and_none_but_nothing_else() -> None:
    """Results rebuild placeholders, numbers, bools and None; any other value refuses the trace, by name."""
    from ark.arbiter.fastpath import _rebuild, compile_transition
    both = compile_transition(lambda x, ops: (ops.add(x, 1.0), 2.0, True, None), (1.0,))
    assert both is not None and both(0.5) == (1.5, 2.0, True, None)
    assert compile_transition(lambda x, ops: "text", (1.0,)) is None
    with pytest.raises(TraceError, match=r"^cannot rebuild a str result$"):
        _rebuild("text", TraceOps())


def test_trace_select_picks_a_constant_branch_and_joins_traced_ones() -> None:
    """select: a constant condition runs one thunk; a traced one traces both and joins them leaf by leaf, and
    branches of different shapes (or pick_max's values and payloads of different lengths) refuse the trace."""
    from ark.arbiter.fastpath import compile_transition
    ops = TraceOps()
    assert ops.select(True, lambda: 1.0, lambda: 2.0) == 1.0 and ops.select(False, lambda: 1.0, lambda: 2.0) == 2.0
    joined = compile_transition(lambda x, ops: ops.select(ops.gt(x, 0.0), lambda: (1.0, x), lambda: (2.0, 3.0)),
                                (1.0,))
    assert joined is not None and joined(5.0) == (1.0, 5.0) and joined(-1.0) == (2.0, 3.0)
    ragged = compile_transition(lambda x, ops: ops.select(ops.gt(x, 0.0), lambda: (1.0, 2.0), lambda: (3.0,)),
                                (1.0,))
    assert ragged is None
    assert compile_transition(lambda x, ops: ops.pick_max([x, x, x], [1.0, 2.0]), (1.0,)) is None
    picked = compile_transition(lambda x, y, ops: ops.pick_max([x, y], [1.0, 2.0]), (1.0, 1.0))
    assert picked is not None and picked(1.0, 3.0) == 2.0 and picked(3.0, 3.0) == 1.0


def test_trace_and_or_not_fold_constants() -> None:
    """and_/or_/not_: constants fold (a false one decides and_, a true one or_), one traced operand is passed
    through, several are joined in one line."""
    a, b = _Node("a0"), _Node("a1")
    for name, unit, zero in (("and_", True, False), ("or_", False, True)):
        ops = TraceOps()
        op = getattr(ops, name)
        assert op(unit, unit) is unit and op(unit, zero) is zero and op(zero, a) is zero and op() is unit
        assert op(unit, a) is a and ops.lines == []
        joined = op(a, unit, b)
        word = name.rstrip("_")
        assert ops.lines == [f"t0 = (a0 {word} a1)"] and joined.code == "t0"
    ops = TraceOps()
    assert ops.not_(True) is False and ops.not_(False) is True and ops.not_(a).code == "t0"
    assert ops.lines == ["t0 = (not a0)"]


def test_trace_arguments_must_be_numbers_tuples_dataclasses_or_none() -> None:
    """Any other argument refuses the trace, naming its type."""
    from ark.arbiter.fastpath import _placeholders, compile_transition
    assert compile_transition(lambda s, ops: 1.0, ("text",)) is None
    with pytest.raises(TraceError, match=r"^cannot trace a str argument$"):
        _placeholders("text", "p0", TraceOps(), [], [0])


def test_behaviours_start_idle_with_their_stated_initial_values() -> None:
    """Avoid starts IDLE turning left (+1) since 0; escape starts IDLE at the origin, turning left, no duration."""
    from ark.behaviours.avoid import AVOID, AvoidMode, AvoidState
    from ark.behaviours.common import derive
    from ark.behaviours.escape import ESCAPE, EscapeMode, EscapeState
    from ark.params import load
    from ark.verify.ops import FLOAT
    d = derive(load(), FLOAT)
    assert AVOID.init(d, FLOAT) == AvoidState(AvoidMode.IDLE, 1.0, 0.0)
    assert ESCAPE.init(d, FLOAT) == EscapeState(EscapeMode.IDLE, 0.0, 0.0, 0.0, 1.0, 0.0)


def test_progress_rule_unlatches_without_a_goal_and_never_fires_without_one() -> None:
    """progress.step: with no goal the window resets (a latched BLOCKED clears) and the rule does not fire,
    however long the window or however boxed in."""
    from ark.arbiter.progress import ProgressState, step
    from ark.behaviours.common import derive
    from ark.params import load
    from ark.verify.ops import FLOAT
    params = load()
    d = derive(params, FLOAT)
    latched = ProgressState(1.0, 0.0, 0.0, True)
    late = params.blocked_window + 1.0
    out = step(latched, dist=1.0, stamp=late, has_goal=False, goal_changed=False, escape_started=False,
               no_room=True, d=d, ops=FLOAT)
    assert out == ProgressState(1.0, late, 0.0, False)
    fired = step(ProgressState(1.0, 0.0, 0.0, False), dist=1.0, stamp=late, has_goal=True, goal_changed=False,
                 escape_started=False, no_room=False, d=d, ops=FLOAT)
    assert fired.blocked is True


def test_first_in_corridor_needs_a_goal() -> None:
    """goal_first.first_in_corridor is False without a goal, whatever the goal offsets hold."""
    from ark.behaviours.common import Inputs, derive
    from ark.behaviours.goal_first import first_in_corridor
    from ark.params import load
    from ark.verify.ops import FLOAT

    p = load()
    d = derive(p, FLOAT)
    ranges = (p.sonar_max_range,) * p.sonar_count
    with_goal = Inputs(ranges, 0.0, 0.0, 0.0, 1.0, 0.5, 0.0, 0.0, 0.0, True, False)
    assert first_in_corridor(with_goal, d, FLOAT)
    assert not first_in_corridor(with_goal._replace(has_goal=False), d, FLOAT)


@pytest.mark.parametrize("degrees", [(-20.0, 100.0, 220.0), (20.0, 140.0, 260.0)])
def test_avoid_on_a_ring_with_no_forward_sonar_on_one_side(degrees: tuple[float, float, float]) -> None:
    """A ring with no forward sonar on one side (a user's variant robot): avoid takes that side's room as the
    sonars' full range and steps without error, turning towards the open side."""
    import math

    from ark.behaviours import avoid
    from ark.behaviours.common import Inputs, derive
    from ark.params import load
    from ark.verify.ops import FLOAT

    p = load()
    p = p.replace(sonar_count=3, sonar_bearings=tuple(math.atan2(math.sin(math.radians(a)), math.cos(math.radians(a)))
                                                      for a in degrees))
    d = derive(p, FLOAT)
    assert (not d.forward_left) != (not d.forward_right)  # exactly one side has none
    near = p.avoid_distance / 2
    inputs = Inputs((near,) * 3, 0.0, 0.0, 0.0, 1.0, 2.0, 0.0, 0.0, 0.0, True, False)
    _, proposal = avoid.step(avoid.init(d, FLOAT), inputs, d, FLOAT)
    assert proposal.active and proposal.v == 0.0
    assert (proposal.omega > 0) == (not d.forward_left)  # the empty side reads max range: the open one


def test_arbitrate_refuses_states_not_matching_the_behaviours() -> None:
    """arbitrate pairs behaviours with their states strictly: one state too few is an error, not a silent drop."""
    from ark.arbiter.arbiter import DEFAULT_BEHAVIOURS, arbitrate, initial_states
    from ark.behaviours.common import Inputs, derive
    from ark.params import load
    from ark.verify.ops import FLOAT

    p = load()
    d = derive(p, FLOAT)
    states = initial_states(DEFAULT_BEHAVIOURS, d, FLOAT)
    inputs = Inputs((p.sonar_max_range,) * p.sonar_count, 0.0, 0.0, 0.0, 1.0, 2.0, 0.0, 0.0, 0.0, True, False)
    arbitrate(DEFAULT_BEHAVIOURS, states, inputs, d, FLOAT)
    with pytest.raises(ValueError, match="zip"):
        arbitrate(DEFAULT_BEHAVIOURS, states[:-1], inputs, d, FLOAT)


def test_move_reached_needs_a_goal() -> None:
    """move.reached is False without a goal, even with the goal offsets at zero."""
    from ark.behaviours import move
    from ark.behaviours.common import Inputs, derive
    from ark.params import load
    from ark.verify.ops import FLOAT

    p = load()
    d = derive(p, FLOAT)
    here = Inputs((p.sonar_max_range,) * p.sonar_count, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, True, False)
    assert move.reached(here, d, FLOAT)
    assert not move.reached(here._replace(has_goal=False), d, FLOAT)


def _robots() -> list[object]:
    """The bundled robot and a variant whose braking is not 1 m/s^2 (so / b and * b differ) and whose ring
    has a sonar 80 degrees off the heading (its beam's far edge past 90 degrees)."""
    import math

    from ark.params import load

    p = load()
    variant = p.replace(max_brake=1.6, max_accel=0.7).replace(
        sonar_count=3, sonar_bearings=(0.0, math.radians(80.0), math.radians(-160.0)))
    return [p, variant]


def _rel(bearing: float, backwards: bool) -> float:
    """|b'|: the bearing's angle from the direction of travel, in [0, pi]."""
    import math

    return math.acos(max(-1.0, min(1.0, math.cos(bearing - (math.pi if backwards else 0.0)))))


@pytest.mark.parametrize("robot", [0, 1])
@pytest.mark.parametrize("backwards", [False, True])
def test_corridor_terms_follow_the_sonar_term_formulas(backwards: bool, robot: int) -> None:
    """SonarTerm's docstring, recomputed here: every sonar less than 90 degrees off the travel, with offset
    R cos b' - R, gain cos(min(|b'| + w/2, 90 degrees)) and cut R (1 - sin|b'|) / sin(|b'| - w/2) (none when the
    beam straddles the travel)."""
    import math

    from ark.behaviours.common import _corridor_cut, derive
    from ark.verify.ops import FLOAT

    p = _robots()[robot]  # type: ignore[assignment]
    d = derive(p, FLOAT)
    radius, half = p.radius, p.sonar_beam_width / 2.0
    expected = []
    for i, bearing in enumerate(p.sonar_bearings):
        rel = _rel(bearing, backwards)
        if rel >= math.pi / 2.0 - 1e-12:
            continue
        cut = None if rel <= half else radius * (1.0 - math.sin(rel)) / math.sin(rel - half)
        expected.append((i, radius * math.cos(rel) - radius, math.cos(min(rel + half, math.pi / 2.0)), cut))
    terms = d.behind_terms if backwards else d.ahead_terms
    assert [t.index for t in terms] == [e[0] for e in expected]
    for t, (_, offset, gain, cut) in zip(terms, expected, strict=True):
        assert t.offset == pytest.approx(offset, abs=1e-12) and t.gain == pytest.approx(gain, abs=1e-12)
        assert (t.cut is None) == (cut is None) and (cut is None or t.cut == pytest.approx(cut, rel=1e-12))
    assert _corridor_cut(p, half) == math.inf  # a beam whose inner edge is the travel itself straddles it


@pytest.mark.parametrize("robot", [0, 1])
@pytest.mark.parametrize("backwards", [False, True])
def test_heading_spread_is_the_turn_until_stopped(backwards: bool, robot: int) -> None:
    """heading_spread = max_turn_rate (tau + (u + A tau) / b), u the top speed of that direction."""
    from ark.behaviours.common import heading_spread

    p = _robots()[robot]  # type: ignore[assignment]
    u = p.max_reverse_speed if backwards else p.max_speed
    want = p.max_turn_rate * (p.reaction_latency + (u + p.max_accel * p.reaction_latency) / p.max_brake)
    assert heading_spread(p, backwards) == pytest.approx(want, rel=1e-12)


@pytest.mark.parametrize("robot", [0, 1])
@pytest.mark.parametrize("backwards", [False, True])
def test_passive_terms_follow_the_passive_term_formulas(backwards: bool, robot: int) -> None:
    """PassiveTerm's docstring, recomputed here: reach = qc / g and scale = g / qb per sonar, with
    c = cos(max(0, |b'| - w/2 - phi)) (0 from 90 degrees on), g = cos(w/2), qb = c (u / 2b + (A/b + 1) tau) + V/b,
    qc = c (A/b + 1) A tau^2 / 2 + (A/b + 1) tau V + margin."""
    import math

    from ark.behaviours.common import derive, heading_spread
    from ark.verify.ops import FLOAT

    p = _robots()[robot]  # type: ignore[assignment]
    d = derive(p, FLOAT)
    a, b, tau, v_max = p.max_accel, p.max_brake, p.reaction_latency, p.person_speed
    u = p.max_reverse_speed if backwards else p.max_speed
    ab1, half, phi = a / b + 1.0, p.sonar_beam_width / 2.0, heading_spread(p, backwards)
    g = math.cos(half)
    for moving, terms in ((True, d.passive_behind if backwards else d.passive_ahead),
                          (False, d.static_behind if backwards else d.static_ahead)):
        v = v_max if moving else 0.0  # still obstacles: V = 0, and a sonar the path never turns towards bounds nothing
        expected = []
        for i, bearing in enumerate(p.sonar_bearings):
            off = max(0.0, _rel(bearing, backwards) - half - phi)
            c = math.cos(off) if off < math.pi / 2.0 else 0.0
            if c == 0.0 and not moving:
                continue
            qb = c * (u / (2 * b) + ab1 * tau) + v / b
            qc = c * ab1 * a * tau * tau / 2 + ab1 * tau * v + p.governor_margin
            expected.append((i, qc / g, g / qb))
        assert [t.index for t in terms] == [e[0] for e in expected]
        for t, (_, reach, scale) in zip(terms, expected, strict=True):
            assert t.reach == pytest.approx(reach, rel=1e-9) and t.scale == pytest.approx(scale, rel=1e-9)


@pytest.mark.parametrize("robot", [0, 1])
def test_derive_sectors_and_stop_distance_coefficients(robot: int) -> None:
    """derive's sonar sectors are the sonars within the half angles (a sonar at a half angle, to rounding,
    counts as inside), and the governor's stop-distance coefficients are qb = (A/b + 1) tau and
    qc = (A/b + 1) A tau^2 / 2 + margin, plus V / b and (A/b + 1) tau V when obstacles move. The variant robot
    has 24 sonars, so that sonars sit exactly at the 15 and 75 degree half angles, and braking that is not 1."""
    import math

    from ark.behaviours.common import derive
    from ark.params import load
    from ark.verify.ops import FLOAT

    p = load()
    if robot:
        p = p.replace(max_brake=1.6, max_accel=0.7, max_turn_rate=0.8, max_turn_accel=1.5, person_speed=0.8).replace(
            sonar_count=24, sonar_bearings=tuple(math.remainder(2 * math.pi * i / 24, 2 * math.pi) for i in range(24)))
    d = derive(p, FLOAT)

    def within(angle: float) -> tuple[int, ...]:
        return tuple(i for i, b in enumerate(p.sonar_bearings) if abs(b) <= angle + 1e-9)

    assert d.front == within(p.front_half_angle) and d.forward == within(p.forward_half_angle)
    if robot:
        assert {1, 23} <= set(d.front) and {5, 19} <= set(d.forward)  # the sonars at +-15 and +-75 degrees
    assert d.forward_left == tuple(i for i in d.forward if p.sonar_bearings[i] > 0)
    assert d.forward_right == tuple(i for i in d.forward if p.sonar_bearings[i] < 0)
    a, b, tau, v_max = p.max_accel, p.max_brake, p.reaction_latency, p.person_speed
    ab1 = a / b + 1.0
    assert d.qa == pytest.approx(1 / (2 * b), rel=1e-12)
    assert d.qb == pytest.approx(ab1 * tau, rel=1e-12)
    assert d.qc == pytest.approx(ab1 * a * tau * tau / 2 + p.governor_margin, rel=1e-12)
    assert d.qb_passive == pytest.approx(ab1 * tau + v_max / b, rel=1e-12)
    assert d.qc_passive == pytest.approx(ab1 * a * tau * tau / 2 + p.governor_margin + ab1 * tau * v_max, rel=1e-12)
    # avoid keeps turning until the corridor is clear past avoid_distance + R, and changes side only for more
    # than R of extra room (avoid's module docstring)
    assert d.avoid_clear == pytest.approx(p.avoid_distance + p.radius, rel=1e-12)
    assert d.avoid_hysteresis == pytest.approx(p.radius, rel=1e-12)
    assert d.avoid_pass_time == pytest.approx(p.avoid_distance / p.max_speed, rel=1e-12)
    assert d.corridor_sq == pytest.approx(p.radius**2, rel=1e-12)  # the swept corridor's half-width, squared
    assert d.seconds_per_radian == pytest.approx(1 / p.max_turn_rate, rel=1e-12)
    assert d.turn_reversal == pytest.approx(2 * p.max_turn_rate / p.max_turn_accel, rel=1e-12)
    assert d.four_qa == pytest.approx(2 / b, rel=1e-12)
