"""The explicit-state model checker, and the soundness of the controller abstraction (CTL-LIVE)."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from ark.arbiter import arbiter, progress
from ark.behaviours import common, move
from ark.verify import modelcheck, registry
from ark.verify.abstraction import abstract_input, abstract_state
from ark.verify.ops import FLOAT

controller_proofs = registry.load_module(registry.PROOFS_DIR / "controller.py")


def test_bounded_response_on_a_dag() -> None:
    """The worst case is the longest path to the target."""
    edges = {0: [1, 2], 1: [3], 2: [1], 3: []}
    g = modelcheck.explore([0], lambda s: [(f"{s}->{t}", t) for t in edges[s]])
    assert g.states == 4 and g.transitions == 4
    r = modelcheck.bounded_response(g, lambda s: s == 3, 3)
    assert r.ok and r.worst == 3
    tight = modelcheck.bounded_response(g, lambda s: s == 3, 2)
    assert not tight.ok and tight.counterexample[-1] == "(3 steps > bound 2)"


def test_cycle_avoiding_the_target_is_a_counterexample() -> None:
    """A loop that never reaches the target fails with a lasso: the path to it, then the loop."""
    edges = {0: [1], 1: [2, 3], 2: [1], 3: [3]}
    g = modelcheck.explore([0], lambda s: [(f"go{t}", t) for t in edges[s]])
    r = modelcheck.bounded_response(g, lambda s: s == 3, 100)
    assert not r.ok and r.worst is None
    assert "loop:" in r.counterexample


def test_deadlock_found_with_path() -> None:
    """A state without successors is a deadlock; the counterexample is the path to it."""
    edges = {0: [1], 1: [2], 2: []}
    g = modelcheck.explore([0], lambda s: [(f"step{t}", t) for t in edges[s]])
    dead = modelcheck.deadlocks(g)
    assert dead == [2]
    assert modelcheck.path_to(g, 2) == ["initial -> 0", "step1 -> 1", "step2 -> 2"]


AB = controller_proofs.model()
P, D = AB.p, AB.d
RANGE_VALUES = [0.16, 0.22, 0.28, 0.33, 0.45, 0.55, 0.7, 1.5, P.sonar_max_range]


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_abstraction_is_sound(data: st.DataObject) -> None:
    """CTL-LIVE: concrete runs of the shipped behaviours, arbiter and BLOCKED rule map onto paths of the model."""
    behaviours = arbiter.DEFAULT_BEHAVIOURS
    states = arbiter.initial_states(behaviours, D, FLOAT)
    ref = data.draw(st.floats(0.0, AB.levels * AB.eps), label="ref")
    tick = 0
    prog = progress.ProgressState(ref, 0.0, 0.0, False)
    x = y = 0.0
    for _ in range(data.draw(st.integers(1, 12), label="cycles")):
        modes = tuple(int(s.mode) for s in states)
        before = abstract_state(AB, modes, prog, tick * AB.dt, False)  # type: ignore[arg-type]
        previous = tick * AB.dt
        tick += data.draw(st.integers(1, AB.k), label="dn")
        stamp = tick * AB.dt
        ranges = tuple(data.draw(st.sampled_from(RANGE_VALUES)) for _ in range(P.sonar_count))
        x += data.draw(st.floats(-0.3, 0.3), label="dx")
        y += data.draw(st.floats(-0.3, 0.3), label="dy")
        dist = data.draw(st.floats(0.0, AB.levels * AB.eps + 0.1), label="dist")
        bearing = data.draw(st.floats(-math.pi, math.pi), label="bearing")
        inputs = common.Inputs(ranges, x, y, 0.0, stamp, dist * math.cos(bearing), dist * math.sin(bearing),
                               bearing, 0.0, True, False)
        reached = bool(move.reached(inputs, D, FLOAT))
        ainput = abstract_input(AB, states[0], states[1], inputs, previous, prog.ref,
                                math.hypot(inputs.goal_dx, inputs.goal_dy), reached)
        new_states, _ = arbiter.arbitrate(behaviours, states, inputs, D, FLOAT)
        started = int(states[0].mode) == 0 and int(new_states[0].mode) != 0
        prog = progress.step(prog, dist=math.hypot(inputs.goal_dx, inputs.goal_dy), stamp=stamp, has_goal=True,
                             goal_changed=False, escape_started=started,
                             no_room=progress.boxed_in(ranges, D, FLOAT), d=D, ops=FLOAT)
        states = new_states
        after = abstract_state(AB, tuple(int(s.mode) for s in states), prog, stamp, reached)  # type: ignore[arg-type]
        if AB.final(before):
            break
        predicted, _ = AB.step(before, ainput)
        assert predicted == after, (before.show(), ainput.show(), after.show(), predicted.show())
        if AB.final(after):
            break
