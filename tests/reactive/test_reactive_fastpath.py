"""The traced fast path equals the float interpretation bit for bit, and falls back when it cannot trace."""

from __future__ import annotations

import math
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reactive_support import PARAMS, D, avoid_st, escape_st, inputs_st, move_st, percept, ranges_with

from ark import Behaviour, Proposal, ReactiveController
from ark.arbiter.arbiter import DEFAULT_BEHAVIOURS, arbitrate, initial_states
from ark.arbiter.controller import compile_arbitrate
from ark.arbiter.fastpath import TraceError, TraceOps, compile_transition
from ark.behaviours.common import Inputs
from ark.types import Pose
from ark.verify.ops import FLOAT

FAST = compile_arbitrate(DEFAULT_BEHAVIOURS, initial_states(DEFAULT_BEHAVIOURS, D, FLOAT), D, False)
FAST_PASSIVE = compile_arbitrate(DEFAULT_BEHAVIOURS, initial_states(DEFAULT_BEHAVIOURS, D, FLOAT), D, True)


@settings(max_examples=200, deadline=None)
@given(escape_st, avoid_st, move_st, inputs_st(), st.booleans())
def test_reactive_traced_arbitrate_is_bit_identical(es: Any, av: Any, mv: Any, inp: Inputs[float, bool],
                                                    passive: bool) -> None:
    """BEH-1, CTL-9: the traced arbitrate returns exactly what the float interpretation returns."""
    fast = FAST_PASSIVE if passive else FAST
    assert fast is not None
    states = (es, av, mv)
    expected = arbitrate(DEFAULT_BEHAVIOURS, states, inp, D, FLOAT, passive=passive)
    assert fast(states, inp) == expected


def test_reactive_controller_fast_and_interpreted_agree() -> None:
    """CTL-7, CTL-9: a controller on the traced path and one on the interpreted path give identical decisions."""
    runs = []
    for fast in (True, False):
        c = ReactiveController(fast=fast)
        assert (c.config.fast is not None) == fast
        c.setpos(Pose(0, 0))
        c.setgoal([Pose(2.0, 1.0), Pose(0.0, 2.0)])
        pose, t, out = Pose(0.0, 0.0), 0.0, []
        for k in range(400):
            ranges = ranges_with(s0=0.25, s1=0.5) if 150 <= k < 170 else ranges_with()
            cmd = c.step(percept(pose, t, ranges))
            out.append((c.last_decision, c.getstat(), c.goals))
            th = pose.theta + cmd.omega * PARAMS.control_period
            pose = Pose(pose.x + cmd.v * math.cos(pose.theta) * PARAMS.control_period,
                        pose.y + cmd.v * math.sin(pose.theta) * PARAMS.control_period, th)
            t += PARAMS.control_period
        runs.append(out)
    assert runs[0] == runs[1]


def _branchy(state: object, inputs: Inputs[float, bool], d: object, ops: object) -> tuple[object, Proposal[Any, Any]]:
    if inputs.ranges[0] < 1.0:  # a Python branch on a value: fine on floats, not traceable
        return state, Proposal(True, 0.0, 0.5)
    return state, Proposal(False, 0.0, 0.0)


def test_reactive_untraceable_behaviour_falls_back() -> None:
    """CTL-9: a behaviour that branches in Python cannot be traced: the controller keeps the interpreted path."""
    b = Behaviour("branchy", lambda d, ops: None, _branchy)  # type: ignore[arg-type]
    c = ReactiveController(behaviours=(*DEFAULT_BEHAVIOURS[:2], b, DEFAULT_BEHAVIOURS[2]))
    assert c.config.fast is None
    c.setgoal(Pose(5.0, 0.0))
    c.step(percept(Pose(0, 0), 0.0, ranges_with(s0=0.8)))
    assert c.last_decision is not None and c.last_decision.winner == "branchy"


def test_reactive_trace_refuses_python_branch() -> None:
    """BEH-2: a placeholder refuses bool() and ==, like a z3 term, so a hidden branch cannot be traced silently."""
    captured: list[Any] = []

    def branchy(x: Any, o: Any) -> Any:
        captured.append(o.lt(x, 1.0))
        return 1.0 if captured[-1] else 0.0

    assert compile_transition(branchy, (0.5,)) is None  # the branch raised TraceError inside the trace
    with pytest.raises(TraceError):
        bool(captured[-1])
    with pytest.raises(TraceError):
        _ = captured[-1] == captured[-1]
    fn = compile_transition(lambda x, o: o.ite(o.lt(x, 1.0), 1.0, 0.0), (0.5,))
    assert fn is not None and fn(0.5) == 1.0 and fn(2.0) == 0.0
    ops = TraceOps()
    assert ops.add(1.0, 2.0) == 3.0 and ops.lines == []  # constants fold, no code


def test_reactive_fast_path_covers_a_fourth_behaviour() -> None:
    """CTL-9, ARB-4: with door transit between avoid and move the traced path is built and agrees bit for bit."""
    import random

    from ark.arbiter.arbiter import with_behaviour
    from ark.doors.transit import door_transit
    from ark.types import Percept
    from ark.world.model import Door

    behaviours = with_behaviour(DEFAULT_BEHAVIOURS, door_transit([Door("d1", (1.0, -0.5), (1.0, 0.5), "open")],
                                                                 PARAMS), after="avoid")
    fast, slow = ReactiveController(PARAMS, behaviours), ReactiveController(PARAMS, behaviours, fast=False)
    assert fast.config.fast is not None and slow.config.fast is None
    rng = random.Random(3)
    winners = set()
    for c in (fast, slow):
        c.setpos(Pose(0, 0))
        c.setgoal([Pose(2, 0), Pose(2, 1)])
    for k in range(300):
        ranges = tuple(rng.uniform(0.2, 2.0) if rng.random() < 0.3 else PARAMS.sonar_max_range
                       for _ in range(PARAMS.sonar_count))
        q = Percept(ranges, PARAMS.sonar_bearings, Pose(0.005 * k, 0.001 * k, 0.001 * k), 0.2, 0.0, k / 30)
        fast.step(q)
        slow.step(q)
        assert (fast.last_decision, fast.state) == (slow.last_decision, slow.state)
        assert fast.last_decision is not None
        winners.add(fast.last_decision.winner)
    assert "door_transit" in winners
