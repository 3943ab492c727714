"""The two interpretations agree on every transition, and a Python ``if`` on a symbolic value fails loudly."""

from __future__ import annotations

import math
import random
from collections.abc import Callable
from typing import Any

import pytest
import z3
from reactive_support import PARAMS, D, random_avoid, random_escape, random_inputs, random_move

from ark.arbiter import progress
from ark.arbiter.arbiter import DEFAULT_BEHAVIOURS, arbitrate
from ark.arbiter.governor import govern, max_safe_speed, stop_distance
from ark.behaviours import avoid, escape, move
from ark.behaviours.common import derive
from ark.verify.ops import FLOAT
from ark.verify.z3_ops import Z3Ops, bind, evaluate, evaluate_like, fresh_like

SAMPLES = 25
ZD = derive(PARAMS, Z3Ops())  # exact constants; they contain no sqrt, so any Z3Ops may reuse them


def _same(a: Any, b: Any, path: str = "out") -> None:
    """Structural equality: bools exactly, numbers (including modes) to 1e-9."""
    if isinstance(a, tuple):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _same(x, y, f"{path}[{i}]")
    elif hasattr(a, "__dataclass_fields__"):
        for name in a.__dataclass_fields__:
            _same(getattr(a, name), getattr(b, name), f"{path}.{name}")
    elif isinstance(a, bool) or isinstance(b, bool):
        assert a is b or a == b, f"{path}: float {a!r} != z3 {b!r}"
    else:
        assert math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-9), f"{path}: float {a!r} != z3 {b!r}"


def _check(transition: Callable[..., Any], args: tuple[Any, ...]) -> None:
    """Run ``transition(*args, derived, ops)`` on floats and on z3 (args bound by a model) and compare."""
    expected = transition(*args, D, FLOAT)
    ops = Z3Ops()
    symbolic_args = fresh_like(args, ops, "a")
    term = transition(*symbolic_args, ZD, ops)
    solver = z3.Solver()
    solver.add(ops.assumptions(), *bind(symbolic_args, args))
    assert solver.check() == z3.sat  # the inputs are consistent with every sqrt side condition
    _same(expected, evaluate_like(term, solver.model()))


def _progress(state: Any, dist: Any, stamp: Any, flags: Any, d: Any, ops: Any) -> Any:
    has_goal, changed, started, no_room = flags
    return progress.step(state, dist=dist, stamp=stamp, has_goal=has_goal, goal_changed=changed,
                         escape_started=started, no_room=no_room, d=d, ops=ops)


def _govern(v: Any, omega: Any, ranges: Any, d: Any, ops: Any) -> Any:
    return govern(v, omega, ranges, d, ops)


def _govern_passive(v: Any, omega: Any, ranges: Any, d: Any, ops: Any) -> Any:
    return govern(v, omega, ranges, d, ops, passive=True)


def _arbitrate(states: Any, inputs: Any, d: Any, ops: Any) -> Any:
    return arbitrate(DEFAULT_BEHAVIOURS, states, inputs, d, ops)


@pytest.mark.parametrize("name", ["escape", "avoid", "move", "arbiter", "governor", "passive", "progress"])
def test_reactive_interpretations_agree(name: str) -> None:
    """BEH-1: every transition gives the same result on floats and on z3 (simplified under a model)."""
    rng = random.Random(f"ops-{name}")
    for _ in range(SAMPLES):
        inp = random_inputs(rng)
        if name == "escape":
            _check(escape.step, (random_escape(rng), inp))
        elif name == "avoid":
            _check(avoid.step, (random_avoid(rng), inp))
        elif name == "move":
            _check(move.step, (random_move(rng), inp))
        elif name == "arbiter":
            _check(_arbitrate, ((random_escape(rng), random_avoid(rng), random_move(rng)), inp))
        elif name == "governor":
            _check(_govern, (rng.uniform(-0.5, 0.6), rng.uniform(-1.5, 1.5), inp.ranges))
        elif name == "passive":  # some readings in the blanking distance, so both branches are compared
            ranges = tuple(PARAMS.sonar_min_range if rng.random() < 0.1 else r for r in inp.ranges)
            _check(_govern_passive, (rng.uniform(-0.5, 0.6), rng.uniform(-1.5, 1.5), ranges))
        else:
            state = progress.ProgressState(rng.uniform(0, 5), rng.uniform(0, 15), float(rng.randrange(4)),
                                           rng.random() < 0.3)
            flags = tuple(rng.random() < p for p in (0.9, 0.2, 0.3, 0.1))
            _check(_progress, (state, rng.uniform(0, 5), rng.uniform(10, 30), flags))


def test_reactive_stop_distance_both_ways() -> None:
    """SAFE-1: the stop-distance polynomial and its inverse agree across interpretations."""
    rng = random.Random("stop")
    for _ in range(SAMPLES):
        v, free = rng.uniform(0, 0.5), rng.uniform(0, 2)
        _check(lambda a, b, d, ops: (stop_distance(a, d, ops), max_safe_speed(b, d, ops)), (v, free))


def test_reactive_python_if_on_symbolic_fails_loudly() -> None:
    """BEH-2: a transition that branches with a Python ``if`` on an ops value raises on the z3 interpretation."""
    ops = Z3Ops()
    r = ops.real("r")

    def bad_step(x: Any) -> Any:
        if ops.lt(x, 1):  # the mistake the interface is designed to catch
            return ops.const(0)
        return x

    assert FLOAT.lt(0.5, 1) and not FLOAT.lt(2.0, 1)  # on floats the same comparison is an ordinary bool
    with pytest.raises(z3.Z3Exception):
        bad_step(0.5)  # even a constant comparison is an unsimplified term: it refuses too
    with pytest.raises(z3.Z3Exception, match="cannot be cast to concrete Boolean"):
        bad_step(r)
    with pytest.raises(z3.Z3Exception):
        min(r, ops.real("s"))  # Python's min branches too


def test_reactive_sqrt_side_condition() -> None:
    """The z3 sqrt is a fresh non-negative variable whose square is the argument, recorded as a side condition."""
    ops = Z3Ops()
    x = ops.real("x")
    s = ops.sqrt(x)
    assert len(ops.side_conditions) == 1
    solver = z3.Solver()
    solver.add(ops.assumptions(), x == 2)
    assert solver.check() == z3.sat
    assert evaluate(s, solver.model()) == pytest.approx(math.sqrt(2))
    solver = z3.Solver()
    solver.add(ops.assumptions(), x == 4, s < 0)  # the negative root is excluded
    assert solver.check() == z3.unsat


def test_reactive_div_const_rejects_symbolic_divisor() -> None:
    """``div_const`` keeps terms polynomial: it refuses a symbolic or non-positive divisor."""
    ops = Z3Ops()
    with pytest.raises(ValueError):
        ops.div_const(ops.real("a"), ops.real("b"))
    with pytest.raises(ValueError):
        ops.div_const(ops.real("a"), 0.0)
