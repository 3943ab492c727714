"""The guard (GUARD-1): any controller's commands pass the proved governor; the mutant is caught."""

from __future__ import annotations

import math

import ark
from ark.arbiter import governor
from ark.behaviours.common import derive
from ark.params import load
from ark.types import Command, Percept, Pose, Status
from ark.verify import mutants
from ark.verify.ops import FLOAT

P = load()


class Reckless:
    """Always full ahead, or whatever it is told; NaN when asked."""

    def __init__(self, command: Command) -> None:
        self.command = command

    def step(self, percept: Percept) -> Command:
        return self.command

    def setpos(self, pose: Pose) -> None: ...

    def getpos(self) -> Pose:
        return Pose(0.0, 0.0, 0.0)

    def setgoal(self, goals: object) -> None: ...

    def getstat(self) -> Status:
        return Status.MOVING


def _percept(front: float) -> Percept:
    ranges = tuple(front if i == 0 else 5.0 for i in range(P.sonar_count))
    return Percept(ranges, P.sonar_bearings, Pose(0.0, 0.0, 0.0), 0.3, 0.0, 0.0)


def test_guarded_commands_are_the_governors_clamp() -> None:
    """GUARD-1: the guard sends exactly what the governor allows for the proposal, near and far."""
    d = derive(P, FLOAT)
    for front in (0.2, 0.5, 1.0, 4.0):
        g = ark.guard(Reckless(Command(5.0, 3.0)), P)
        out = g.step(_percept(front))
        want = governor.govern(5.0, 3.0, _percept(front).ranges, d, FLOAT, passive=True)
        assert (out.v, out.omega) == (want.v, want.omega)
        assert out.v <= P.max_speed and abs(out.omega) <= P.max_turn_rate
        assert g.last_decision is not None and g.last_decision.clamped


def test_non_finite_proposals_stop() -> None:
    """GUARD-1: a NaN or infinite proposal (a learned policy gone wrong) becomes a stop."""
    g = ark.guard(Reckless(Command(math.nan, math.inf)), P)
    assert g.step(_percept(4.0)) == Command(0.0, 0.0)


def test_the_guard_mutant_is_killed_by_guard_1() -> None:
    """GUARD-1: the guard passing proposals through ungoverned fails the obligation."""
    [result] = mutants.run_catalogue(["guard-passes-through"])
    assert result.killed and result.killed_by == ["GUARD-1/dominance"]
