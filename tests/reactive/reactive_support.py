"""Shared helpers for the reactive-layer tests: parameters, percepts, random inputs and states."""

from __future__ import annotations

import math
import random
from typing import Any

from hypothesis import strategies as st

from ark.behaviours.avoid import AvoidMode, AvoidState
from ark.behaviours.common import Derived, Inputs, derive
from ark.behaviours.escape import EscapeMode, EscapeState
from ark.behaviours.move import MoveMode, MoveState
from ark.params import RobotParams, load
from ark.types import Percept, Pose
from ark.verify.ops import FLOAT

PARAMS: RobotParams = load()
D: Derived[float] = derive(PARAMS, FLOAT)
N = PARAMS.sonar_count
FAR = PARAMS.sonar_max_range


def ranges_with(**near: float) -> tuple[float, ...]:
    """All sonars at max range except the named ones, e.g. ``ranges_with(s0=0.2, s6=0.3)``."""
    out = [FAR] * N
    for key, value in near.items():
        out[int(key[1:])] = value
    return tuple(out)


def inputs(ranges: tuple[float, ...] | None = None, *, x: float = 0.0, y: float = 0.0, v: float = 0.0,
           stamp: float = 0.0, goal: tuple[float, float] = (5.0, 0.0), dtheta: float = 0.0,
           has_goal: bool = True, align: bool = False) -> Inputs[float, bool]:
    """Float inputs with the goal given in the robot frame."""
    gx, gy = goal
    return Inputs(ranges if ranges is not None else ranges_with(), x, y, v, stamp, gx, gy, math.atan2(gy, gx),
                  dtheta, has_goal, align)


def percept(pose: Pose, stamp: float, ranges: tuple[float, ...] | None = None, v: float = 0.0) -> Percept:
    """A percept at ``pose`` (odometry) and ``stamp``."""
    return Percept(ranges if ranges is not None else ranges_with(), PARAMS.sonar_bearings, pose, v, 0.0, stamp)


def random_ranges(rng: random.Random) -> tuple[float, ...]:
    """Ranges that often cross the behaviours' thresholds (0.15 .. 1.2 m) and sometimes read no echo."""
    return tuple(FAR if rng.random() < 0.2 else rng.uniform(PARAMS.sonar_min_range, 1.2) for _ in range(N))


def random_inputs(rng: random.Random) -> Inputs[float, bool]:
    """Random inputs with generic (non-round) floats, so no comparison lands exactly on a threshold."""
    gx, gy = (rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)) if rng.random() < 0.3 else \
        (rng.uniform(-5, 5), rng.uniform(-5, 5))
    return Inputs(random_ranges(rng), rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-0.15, 0.4),
                  rng.uniform(0, 20), gx, gy, math.atan2(gy, gx), rng.uniform(-math.pi, math.pi),
                  rng.random() < 0.9, rng.random() < 0.5)


def random_escape(rng: random.Random) -> EscapeState[float]:
    """A random escape state in any mode."""
    return EscapeState(rng.choice(list(EscapeMode)), rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(0, 20),
                       rng.choice((1.0, -1.0)), rng.uniform(0, math.pi))


def random_avoid(rng: random.Random) -> AvoidState[float]:
    """A random avoid state in any mode."""
    return AvoidState(rng.choice(list(AvoidMode)), rng.choice((1.0, -1.0)), rng.uniform(0, 20))


def random_move(rng: random.Random) -> MoveState[float]:
    """A random move state in any mode."""
    return MoveState(rng.choice(list(MoveMode)))


# Hypothesis strategies shared by the property tests
rng_range = st.floats(PARAMS.sonar_min_range, PARAMS.sonar_max_range)
ranges_st = st.lists(st.one_of(rng_range, st.floats(PARAMS.sonar_min_range, 1.0)), min_size=N, max_size=N).map(tuple)
coord = st.floats(-10, 10)


@st.composite
def inputs_st(draw: Any) -> Inputs[float, bool]:
    """Any float inputs."""
    gx, gy = draw(coord), draw(coord)
    return Inputs(draw(ranges_st), draw(coord), draw(coord), draw(st.floats(-0.2, 0.5)), draw(st.floats(0, 100)),
                  gx, gy, math.atan2(gy, gx), draw(st.floats(-math.pi, math.pi)), draw(st.booleans()),
                  draw(st.booleans()))


escape_st = st.builds(EscapeState, st.sampled_from(list(EscapeMode)), coord, coord, st.floats(0, 100),
                      st.sampled_from((1.0, -1.0)), st.floats(0, math.pi))
avoid_st = st.builds(AvoidState, st.sampled_from(list(AvoidMode)), st.sampled_from((1.0, -1.0)), st.floats(0, 100))
move_st = st.builds(MoveState, st.sampled_from(list(MoveMode)))
