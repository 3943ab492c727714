"""The drive model against an independent, phase-by-phase statement of its rules (ark/plant.py's docstring),
on robot.toml and on a second robot whose limits differ (so that no rule holds by a coincidence of values)."""

from __future__ import annotations

import math
import random
import tomllib
from pathlib import Path

import pytest

from ark import plant
from ark.params import RobotParams, from_mapping, load
from ark.verify.ops import FLOAT

P = load()
_TOML = tomllib.loads(Path(P.source).read_text())
_TOML["motion"].update(max_accel=0.3, max_brake=0.8, max_turn_accel=1.5)
OTHER = from_mapping(_TOML, "other robot")


def _accelerate(v: float, c: float, t: float, a: float) -> tuple[float, float]:
    """Towards c at a, then hold c: (speed, distance)."""
    reach = abs(c - v) / a
    sign = 1.0 if c >= v else -1.0
    if t <= reach:
        return v + sign * a * t, v * t + sign * a * t * t / 2
    return c, v * reach + sign * a * reach * reach / 2 + c * (t - reach)


def _reference(p: RobotParams, v: float, c: float, t: float) -> tuple[float, float]:
    c = max(-p.max_reverse_speed, min(p.max_speed, c))
    a, b = p.max_accel, p.max_brake
    if (v > 0 and c < v) or (v < 0 and c > v):
        g = max(c, 0.0) if v > 0 else min(c, 0.0)
        sign = 1.0 if v > g else -1.0
        t_brake = abs(v - g) / b
        if t <= t_brake:
            return v - sign * b * t, v * t - sign * b * t * t / 2
        braked = v * t_brake - sign * b * t_brake * t_brake / 2
        then_v, then_x = _accelerate(g, c, t - t_brake, a)
        return then_v, braked + then_x
    return _accelerate(v, c, t, a)


@pytest.mark.parametrize("params", [P, OTHER], ids=["robot.toml", "other"])
def test_speed_and_distance_follow_the_stated_phases(params: RobotParams) -> None:
    """SAFE-7: brake at b to the command (or a stop when it reverses), then speed up at A and hold; the distance
    is the integral of that speed; the turn rate moves at max_turn_accel to its limited command."""
    k = plant.constants(params, FLOAT)
    rng = random.Random(5)
    for _ in range(1500):
        v = rng.uniform(-params.max_reverse_speed, params.max_speed)
        c = rng.choice([rng.uniform(-0.3, 0.6), 0.0, v + rng.uniform(-0.05, 0.05)])
        t = rng.choice([rng.uniform(0.0, 0.05), rng.uniform(0.0, 1.5)])
        w0, wc = rng.uniform(-1.0, 1.0), rng.uniform(-2.0, 2.0)
        state, x = plant.step(plant.DriveState(v, w0), c, wc, t, k, FLOAT)
        want_v, want_x = _reference(params, v, c, t)
        assert state.v == pytest.approx(want_v, abs=1e-12) and x == pytest.approx(want_x, abs=1e-12), (v, c, t)
        w = max(-params.max_turn_rate, min(params.max_turn_rate, wc))
        turn = params.max_turn_accel * t
        assert state.omega == pytest.approx(w0 + max(-turn, min(turn, w - w0)), abs=1e-12)
    assert k.two_a == 2 * params.max_accel and k.two_b == 2 * params.max_brake
    assert math.isclose(float(k.brake), params.max_brake) and math.isclose(float(k.accel), params.max_accel)
