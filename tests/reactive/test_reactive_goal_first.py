"""Goal first (BEH-11): the executor's list drives to a goal that lies before what avoid would turn from."""

from __future__ import annotations

from reactive_support import PARAMS, D, inputs, ranges_with

from ark.arbiter import arbiter
from ark.behaviours import goal_first
from ark.behaviours.common import Behaviour, free_distance
from ark.doors.controller import controller_for
from ark.verify.ops import FLOAT
from ark.world.model import World

WALL_AHEAD = ranges_with(s0=0.45)  # a wall 0.45 m ahead: avoid's corridor threat
EXECUTOR = controller_for(World("open", (0.0, 10.0), (0.0, 10.0)), PARAMS).config.behaviours


def _winner(behaviours: tuple[Behaviour, ...], ranges: tuple[float, ...],
            goal: tuple[float, float]) -> tuple[str, float]:
    states = arbiter.initial_states(behaviours, D, FLOAT)
    _, arb = arbiter.arbitrate(behaviours, states, inputs(ranges, goal=goal), D, FLOAT)
    names = [b.name for b in behaviours]
    winner = int(arb.winner)
    return (names[winner] if winner < len(names) else "none"), arb.governed.v


def test_the_executor_lists_goal_first_just_above_avoid() -> None:
    """controller_for slots goal first between escape and avoid, also for a world without doors."""
    assert [b.name for b in EXECUTOR] == ["escape", "goal_first", "avoid", "move"]


def test_a_goal_before_a_wall_is_driven_to() -> None:
    """BEH-11: with the goal 0.2 m ahead and the wall 0.45 m ahead the executor drives on; the paper's list turns."""
    assert free_distance(WALL_AHEAD, D.ahead_terms, D, FLOAT) < PARAMS.avoid_distance
    name, v = _winner(EXECUTOR, WALL_AHEAD, (0.2, 0.0))
    assert name == "goal_first" and v > 0.0
    name, v = _winner(arbiter.DEFAULT_BEHAVIOURS, WALL_AHEAD, (0.2, 0.0))
    assert name == "avoid" and v == 0.0


def test_an_obstacle_before_the_goal_is_avoided() -> None:
    """BEH-11: with the wall short of the goal, or the goal off the corridor, avoid acts as in the paper."""
    assert _winner(EXECUTOR, WALL_AHEAD, (1.0, 0.0))[0] == "avoid"
    assert _winner(EXECUTOR, WALL_AHEAD, (0.2, 0.3))[0] == "avoid"  # 0.3 m to the side: outside the corridor
    assert _winner(EXECUTOR, WALL_AHEAD, (-0.2, 0.0))[0] == "avoid"  # behind


def test_a_flank_echo_keeps_avoid_in_charge() -> None:
    """BEH-11: a flank sonar within avoid_distance cos(60 deg) is beside the robot already: avoid keeps it off."""
    flank = ranges_with(s0=0.45, s2=0.25)
    assert not goal_first.step(goal_first.init(D, FLOAT), inputs(flank, goal=(0.2, 0.0)), D, FLOAT)[1].active
    assert _winner(EXECUTOR, flank, (0.2, 0.0))[0] == "avoid"


def test_open_space_and_a_reached_goal_leave_it_idle() -> None:
    """BEH-11: no threat (open space), no goal, or the goal within tolerance: goal first is inactive."""
    state = goal_first.init(D, FLOAT)
    assert not goal_first.step(state, inputs(goal=(0.2, 0.0)), D, FLOAT)[1].active
    assert not goal_first.step(state, inputs(WALL_AHEAD, goal=(0.05, 0.0)), D, FLOAT)[1].active
    assert not goal_first.step(state, inputs(WALL_AHEAD, goal=(0.2, 0.0), has_goal=False), D, FLOAT)[1].active


def test_a_flank_echo_gives_way_to_a_goal_within_reach() -> None:
    """BEH-11: a goal nearer than every reading exceeds the minimum range is driven to beside a flank echo (a goal
    0.4 m from two walls); one farther is not, and a blanked reading leaves nothing within reach."""
    flank = ranges_with(s0=0.45, s2=0.28)  # the nearest echo 0.13 m beyond the minimum range (0.15 m)
    assert goal_first.within_reach(inputs(flank, goal=(0.12, 0.0)), D, FLOAT)
    name, v = _winner(EXECUTOR, flank, (0.12, 0.0))
    assert name == "goal_first" and v > 0.0
    assert not goal_first.within_reach(inputs(flank, goal=(0.14, 0.0)), D, FLOAT)
    assert _winner(EXECUTOR, flank, (0.14, 0.0))[0] == "avoid"
    blanked = ranges_with(s0=0.45, s2=0.28, s6=PARAMS.sonar_min_range)
    assert not goal_first.within_reach(inputs(blanked, goal=(0.01, 0.0)), D, FLOAT)


def test_a_goal_first_but_beyond_reach_is_driven_to_without_a_flank_echo() -> None:
    """BEH-11: the goal 0.32 m ahead of a robot facing a wall 0.45 m ahead is first in the corridor but not within
    reach (0.45 - 0.15 m); with no flank echo goal first still drives to it: within reach matters only beside a
    flank echo."""
    inp = inputs(WALL_AHEAD, goal=(0.32, 0.0))
    assert goal_first.first_in_corridor(inp, D, FLOAT) and not goal_first.within_reach(inp, D, FLOAT)
    assert goal_first.step(goal_first.init(D, FLOAT), inp, D, FLOAT)[1].active
    name, v = _winner(EXECUTOR, WALL_AHEAD, (0.32, 0.0))
    assert name == "goal_first" and v > 0.0
