"""A Hypothesis state machine driving the message interface (SETPOS, SETGOAL, GETPOS, GETSTAT, steps)."""

from __future__ import annotations

import math

from hypothesis import settings
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, precondition, rule
from reactive_support import PARAMS, D, N, percept

from ark import ReactiveController
from ark.arbiter.governor import stop_distance
from ark.behaviours.common import free_distance
from ark.types import Pose, Status
from ark.verify.ops import FLOAT

coord = st.floats(-5, 5, allow_nan=False)
poses = st.builds(Pose, coord, coord, st.floats(-math.pi, math.pi))
ranges_st = st.lists(st.floats(PARAMS.sonar_min_range, PARAMS.sonar_max_range), min_size=N, max_size=N).map(tuple)


class MessageInterface(RuleBasedStateMachine):
    """CTL-2..CTL-6, ARB-3: the messages keep their contracts in any order, interleaved with cycles."""

    @initialize()
    def start(self) -> None:
        self.c = ReactiveController()
        self.stamp = 0.0
        self.odometry = Pose(0.0, 0.0, 0.0)
        self.goals: tuple[Pose, ...] = ()
        self.last_ranges: tuple[float, ...] | None = None

    @rule(pose=poses)
    def setpos(self, pose: Pose) -> None:
        """CTL-2: SETPOS clears goals; GETPOS answers the pose; GETSTAT answers GOAL."""
        self.c.setpos(pose)
        self.goals = ()
        assert self.c.goals == () and self.c.getpos() == pose and self.c.getstat() is Status.GOAL

    @rule(goals=st.lists(poses, min_size=1, max_size=4))
    def setgoal(self, goals: list[Pose]) -> None:
        """CTL-4: SETGOAL replaces the goals."""
        self.c.setgoal(goals)
        self.goals = tuple(goals)
        assert self.c.goals == self.goals and self.c.getstat() is Status.MOVING

    @rule(ranges=ranges_st, dx=st.floats(-0.02, 0.02), dy=st.floats(-0.02, 0.02), dth=st.floats(-0.1, 0.1),
          dt=st.floats(0.01, PARAMS.control_period))
    def step(self, ranges: tuple[float, ...], dx: float, dy: float, dth: float, dt: float) -> None:
        """One cycle; goals only ever shrink from the front between SETGOALs."""
        o = self.odometry
        self.odometry = Pose(o.x + dx, o.y + dy, o.theta + dth)
        self.stamp += dt
        cmd = self.c.step(percept(self.odometry, self.stamp, ranges))
        self.last_ranges = ranges
        remaining = self.c.goals
        assert remaining == self.goals[len(self.goals) - len(remaining):]
        self.goals = remaining
        # ARB-3: whatever won, the command respects the governor's bound for this percept
        if cmd.v > 0:
            assert stop_distance(cmd.v, D, FLOAT) <= free_distance(ranges, D.ahead_terms, D, FLOAT) + 1e-9
        if cmd.v < 0:
            assert stop_distance(-cmd.v, D, FLOAT) <= free_distance(ranges, D.behind_terms, D, FLOAT) + 1e-9
        assert abs(cmd.omega) <= PARAMS.max_turn_rate

    @precondition(lambda self: self.c.state.estimate is not None)
    @invariant()
    def goal_only_within_tolerance(self) -> None:
        """CTL-5: GOAL means no goals remain and the estimate is within tolerance of the goal held."""
        s = self.c.state
        if self.c.getstat() is Status.GOAL:
            assert s.goals == ()
            assert s.hold is not None and s.estimate is not None
            assert math.hypot(s.hold.x - s.estimate.x, s.hold.y - s.estimate.y) <= PARAMS.goal_tolerance + 1e-12

    @invariant()
    def status_is_a_status(self) -> None:
        """GETSTAT always answers one of the three statuses, and GETPOS always a finite pose."""
        assert self.c.getstat() in (Status.MOVING, Status.GOAL, Status.BLOCKED)
        p = self.c.getpos()
        assert all(math.isfinite(v) for v in (p.x, p.y, p.theta))


MessageInterface.TestCase.settings = settings(max_examples=40, stateful_step_count=30, deadline=None)
test_reactive_message_interface = MessageInterface.TestCase
