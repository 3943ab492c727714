"""The drive model (ark/plant.py): one definition, run on floats by the simulator and on z3 by the proofs."""

from __future__ import annotations

import math
import random

import pytest
import z3

from ark import plant
from ark.params import load
from ark.verify.ops import FLOAT
from ark.verify.z3_ops import Z3Ops, evaluate

P = load()
K = plant.constants(P, FLOAT)


def run(v: float, c: float, t: float) -> tuple[float, float]:
    state, x = plant.step(plant.DriveState(v, 0.0), c, 0.0, t, K, FLOAT)
    return state.v, x


def test_braking_at_b_to_a_stop() -> None:
    """SAFE-7: a command below the speed brakes at b; a stop command ends after v^2 / 2b, then the base stays."""
    b = P.max_brake
    v, x = run(0.4, 0.0, 0.1)
    assert v == pytest.approx(0.4 - b * 0.1) and x == pytest.approx(0.4 * 0.1 - b * 0.01 / 2)
    v, x = run(0.4, 0.0, 5.0)
    assert v == 0.0 and x == pytest.approx(0.4**2 / (2 * b))
    v, x = run(0.4, 0.2, 5.0)  # down to the command, then held
    assert v == 0.2 and x == pytest.approx((0.4**2 - 0.2**2) / (2 * b) + 0.2 * (5.0 - 0.2 / b))


def test_speeding_up_and_reversing() -> None:
    """SAFE-7: speeding up at most A to the command (exactly the command once reached); a reversing command
    brakes to a stop at b, then speeds up backwards at A."""
    a, b = P.max_accel, P.max_brake
    assert run(0.0, 0.4, 0.1) == pytest.approx((a * 0.1, a * 0.01 / 2))
    assert run(0.0, 0.4, 5.0)[0] == 0.4  # the command itself, not 0.4 + rounding
    v, x = run(0.1, -0.15, 0.1 / b + 0.1)
    assert v == pytest.approx(-a * 0.1) and x == pytest.approx(0.1**2 / (2 * b) - a * 0.01 / 2)
    v, x = run(-0.1, 0.0, 1.0)
    assert v == 0.0 and x == pytest.approx(-(0.1**2) / (2 * b))
    assert run(1.0, 5.0, 1.0)[0] <= 1.0 + a  # the command is limited first (max_speed)
    assert plant.step(plant.DriveState(0.0, 0.0), 0.0, 9.0, 10.0, K, FLOAT)[0].omega == P.max_turn_rate


def test_distance_is_the_integral_of_the_speed() -> None:
    """The step's distance is the exact integral: a fine Riemann sum of the step's own speeds agrees."""
    rng = random.Random(3)
    for _ in range(200):
        v, c, t = rng.uniform(-0.15, 0.4), rng.uniform(-0.15, 0.4), rng.uniform(0.0, 1.0)
        n = 2000
        total = sum(run(v, c, t * (k + 0.5) / n)[0] for k in range(n)) * t / n
        assert run(v, c, t)[1] == pytest.approx(total, abs=1e-6)


def test_float_and_z3_interpretations_agree() -> None:
    """BEH-1: the z3 terms of the plant evaluate to the float results on the same inputs."""
    rng = random.Random(5)
    ops = Z3Ops("pl")
    k = plant.constants(P, ops)
    v, c, t = z3.Reals("pl_v pl_c pl_t")
    state, x = plant.step(plant.DriveState(v, z3.RealVal(0)), c, z3.RealVal(0), t, k, ops)
    for _ in range(50):
        vals = (rng.uniform(-0.15, 0.4), rng.uniform(-0.3, 0.6), rng.uniform(0.0, 1.0))
        s = z3.Solver()
        s.add(v == vals[0], c == vals[1], t == vals[2])
        assert s.check() == z3.sat
        m = s.model()
        fv, fx = run(*vals)
        assert math.isclose(float(evaluate(state.v, m)), fv, abs_tol=1e-9)
        assert math.isclose(float(evaluate(x, m)), fx, abs_tol=1e-9)
