"""Hypothesis properties of the float interpretation: priority, totality, governor bound, sonar geometry."""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any

from hypothesis import assume, given, settings
from hypothesis import strategies as st
from reactive_support import PARAMS, D, N, avoid_st, escape_st, inputs_st, move_st, ranges_st

from ark.arbiter.arbiter import DEFAULT_BEHAVIOURS, arbitrate
from ark.arbiter.governor import govern, max_safe_speed, stop_distance
from ark.behaviours import avoid, escape
from ark.behaviours.avoid import AvoidState
from ark.behaviours.common import Inputs, free_distance
from ark.behaviours.escape import EscapeState
from ark.verify.ops import FLOAT

SETTINGS = settings(max_examples=150, deadline=None)
@SETTINGS
@given(escape_st, avoid_st, move_st, inputs_st())
def test_reactive_priority_and_totality(es: Any, av: Any, mv: Any, inp: Inputs[float, bool]) -> None:
    """ARB-1, ARB-2: the highest-priority active proposal is the one governed; none active means stop."""
    states = (es, av, mv)
    new_states, arb = arbitrate(DEFAULT_BEHAVIOURS, states, inp, D, FLOAT)
    again = arbitrate(DEFAULT_BEHAVIOURS, states, inp, D, FLOAT)
    assert (new_states, arb) == again  # determinism: a pure function of its arguments
    active = [i for i, p in enumerate(arb.proposals) if p.active]
    if active:
        first = arb.proposals[active[0]]
        assert arb.winner == active[0] and (arb.v, arb.omega) == (first.v, first.omega)
    else:
        assert arb.winner == len(DEFAULT_BEHAVIOURS) and (arb.v, arb.omega) == (0.0, 0.0)
        assert (arb.governed.v, arb.governed.omega) == (0.0, 0.0)


@SETTINGS
@given(st.floats(-5, 5), st.floats(-5, 5), ranges_st)
def test_reactive_governor_bound_holds_for_every_percept(v: float, omega: float, ranges: tuple[float, ...]) -> None:
    """ARB-3, SAFE-1, SAFE-6: whatever is proposed, the governed speed stops within the free distance."""
    g = govern(v, omega, ranges, D, FLOAT)
    ahead = free_distance(ranges, D.ahead_terms, D, FLOAT)
    behind = free_distance(ranges, D.behind_terms, D, FLOAT)
    assert -PARAMS.max_reverse_speed <= g.v <= PARAMS.max_speed
    assert abs(g.omega) <= PARAMS.max_turn_rate
    if g.v > 0:
        assert stop_distance(g.v, D, FLOAT) <= ahead + 1e-9
    if g.v < 0:
        assert stop_distance(-g.v, D, FLOAT) <= behind + 1e-9
    assert g.clamped == ((g.v, g.omega) != (v, omega))
    # the limit is the largest such speed, not just a safe one
    if 0 < g.v_ahead < PARAMS.max_speed:
        assert stop_distance(g.v_ahead + 1e-6, D, FLOAT) > ahead


@SETTINGS
@given(st.floats(0, 3))
def test_reactive_float_governor_no_less_conservative(free: float) -> None:
    """SAFE-5: the float speed limit exceeds the exact real one by at most 1e-12 m/s (rounding only)."""
    qa, qb, qc = (Fraction(x) for x in (D.qa, D.qb, D.qc))
    fr = Fraction(free)
    # exact: the speed is safe iff qa v^2 + qb v + qc <= free; check the float limit against it exactly
    v = Fraction(max_safe_speed(free, D, FLOAT))
    if v > 0:
        assert qa * v * v + qb * v + qc <= fr + Fraction(1, 10**12)
    else:
        assert qc >= fr - Fraction(1, 10**12)


def test_reactive_top_speed_within_escape_distance() -> None:
    """SAFE-3: max_speed stops inside the escape distance under the latency bound (no clamp in open space)."""
    assert stop_distance(PARAMS.max_speed, D, FLOAT) <= PARAMS.escape_distance
    assert max_safe_speed(PARAMS.escape_distance, D, FLOAT) >= PARAMS.max_speed


def _sonar_ranges(px: float, py: float) -> tuple[float, ...]:
    """What each sonar reads for a single obstacle point (sensors on the rim; beams of the configured width)."""
    out = []
    for b in PARAMS.sonar_bearings:
        sx, sy = PARAMS.radius * math.cos(b), PARAMS.radius * math.sin(b)
        rho = math.hypot(px - sx, py - sy)
        phi = math.atan2(py - sy, px - sx)
        inside = abs(math.remainder(phi - b, 2 * math.pi)) <= PARAMS.sonar_beam_width / 2
        out.append(min(rho, PARAMS.sonar_max_range) if inside else PARAMS.sonar_max_range)
    return tuple(out)


@settings(max_examples=300, deadline=None)
@given(st.floats(0.0, 3.0), st.floats(-1.0, 1.0), st.booleans())
def test_reactive_free_distance_is_a_lower_bound(along: float, lateral: float, backwards: bool) -> None:
    """SAFE-4: a sensed obstacle point in the swept corridor is never nearer than the free distance."""
    radius = PARAMS.radius
    y = lateral * radius
    x = radius + along if not backwards else -(radius + along)
    assume(math.hypot(x, y) > radius)  # outside the robot
    ranges = _sonar_ranges(x, y)
    assume(any(r < PARAMS.sonar_max_range for r in ranges))  # sensed (blind wedges are SAFE-4's stated gap)
    assume(all(r >= PARAMS.sonar_min_range or r == PARAMS.sonar_max_range for r in ranges))
    ranges = tuple(max(r, PARAMS.sonar_min_range) for r in ranges)
    terms = D.behind_terms if backwards else D.ahead_terms
    travel = abs(x) - math.sqrt(radius * radius - y * y)  # how far the disc moves before touching the point
    assert free_distance(ranges, terms, D, FLOAT) <= travel + 1e-9


@SETTINGS
@given(escape_st, inputs_st())
def test_reactive_escape_never_backs_into_rear_obstacle(state: EscapeState[float], inp: Inputs[float, bool]) -> None:
    """BEH-4: escape proposes reverse speed only while the free distance behind exceeds backup + clearance."""
    _, p = escape.step(state, inp, D, FLOAT)
    if p.active and p.v < 0:
        assert free_distance(inp.ranges, D.behind_terms, D, FLOAT) > PARAMS.backup_distance + PARAMS.rear_clearance
        # so no sonar looking backwards (within a beam width of straight behind) reads within the back-up distance
        behind = [i for i in range(N) if abs(math.remainder(PARAMS.sonar_bearings[i] - math.pi, 2 * math.pi))
                  <= PARAMS.sonar_beam_width + 1e-9]
        assert min(inp.ranges[i] for i in behind) > PARAMS.backup_distance


@SETTINGS
@given(avoid_st, inputs_st())
def test_reactive_avoid_never_moves_forward(state: AvoidState[float], inp: Inputs[float, bool]) -> None:
    """BEH-6: avoid proposes forward speed only in PASSING and never while it sees a threat; it turns exactly
    when it sees a threat or, already turning, the corridor is not yet free beyond the hysteresis distance."""
    new, p = avoid.step(state, inp, D, FLOAT)
    ahead = free_distance(inp.ranges, D.ahead_terms, D, FLOAT)
    flank = any(inp.ranges[i] < PARAMS.avoid_distance * math.cos(PARAMS.sonar_bearings[i]) for i in (2, 10))
    seen = ahead < PARAMS.avoid_distance or flank
    assert avoid.threat(inp.ranges, D, FLOAT) == seen
    turning = seen or (state.mode == avoid.AvoidMode.TURNING and ahead < PARAMS.avoid_distance + PARAMS.radius)
    assert (new.mode == avoid.AvoidMode.TURNING) == turning
    if turning:
        assert p.active and p.v == 0.0 and abs(p.omega) == PARAMS.max_turn_rate
    if p.v != 0.0:
        assert not seen and new.mode == avoid.AvoidMode.PASSING and p.v == PARAMS.max_speed and p.omega == 0.0


@SETTINGS
@given(st.floats(-5, 5), ranges_st)
def test_reactive_passive_governor_allows_for_moving_obstacles(v: float, ranges: tuple[float, ...]) -> None:
    """SAFE-2: the passive bound adds V v / b + (A/b + 1) tau V, and its limit never exceeds the static one."""
    g = govern(v, 0.0, ranges, D, FLOAT, passive=True)
    static = govern(v, 0.0, ranges, D, FLOAT)
    ahead = free_distance(ranges, D.ahead_terms, D, FLOAT)
    p = PARAMS
    if g.v > 0:
        ab1 = p.max_accel / p.max_brake + 1
        by_hand = (g.v**2 / (2 * p.max_brake) + ab1 * (p.max_accel * p.reaction_latency**2 / 2
                   + p.reaction_latency * g.v) + p.person_speed * g.v / p.max_brake
                   + ab1 * p.reaction_latency * p.person_speed + p.governor_margin)
        assert by_hand <= ahead + 1e-9
        assert by_hand == stop_distance(g.v, D, FLOAT, passive=True) or \
            math.isclose(by_hand, stop_distance(g.v, D, FLOAT, passive=True), rel_tol=1e-12)
    assert g.v_ahead <= static.v_ahead and g.v_behind <= static.v_behind
