"""The guard uses the parameters it is given, is passive unless told otherwise, and records its clamp exactly."""

from __future__ import annotations

import tomllib
from pathlib import Path

from test_reactive_guard import Reckless, _percept

import ark
from ark.arbiter import governor
from ark.arbiter.guard import Guarded, GuardedFactory
from ark.behaviours.common import derive
from ark.params import RobotParams, from_mapping, load
from ark.types import Command, Decision, Percept, Pose, Status
from ark.verify.ops import FLOAT

P = load()
_TOML = tomllib.loads(Path(P.source).read_text())
_TOML["motion"]["max_speed"] = _TOML["motion"]["max_reverse_speed"] = 0.1
SLOW = from_mapping(_TOML, "slow robot")


class Recording(Reckless):
    """Proposes a fixed command, remembers the percepts it was given, reports a pose of its own."""

    def __init__(self, command: Command) -> None:
        super().__init__(command)
        self.seen: list[Percept] = []

    def step(self, percept: Percept) -> Command:
        self.seen.append(percept)
        return super().step(percept)

    def getpos(self) -> Pose:
        return Pose(1.0, 2.0, 3.0)


def _governed(params: RobotParams, front: float, passive: bool) -> Command:
    g = governor.govern(5.0, 3.0, _percept(front).ranges, derive(params, FLOAT), FLOAT, passive=passive)
    return Command(g.v, g.omega)


def test_guard_uses_the_given_parameters() -> None:
    """GUARD-1: with a lower max_speed in the parameters, open space gives that speed, not robot.toml's."""
    assert _governed(SLOW, 5.0, True) != _governed(P, 5.0, True)
    for wrapped in (ark.guard(Recording(Command(5.0, 3.0)), SLOW), Guarded(Recording(Command(5.0, 3.0)), SLOW),
                    GuardedFactory(lambda p: Recording(Command(5.0, 3.0)))(SLOW)):
        assert wrapped.params is SLOW
        assert wrapped.step(_percept(5.0)) == _governed(SLOW, 5.0, True)


def test_guard_is_passive_by_default() -> None:
    """GUARD-1: the default guard allows for moving obstacles (passive), which is slower near an echo."""
    front = 0.5
    assert _governed(P, front, True) != _governed(P, front, False)
    for wrapped in (ark.guard(Recording(Command(5.0, 3.0))), Guarded(Recording(Command(5.0, 3.0))),
                    GuardedFactory(lambda p: Recording(Command(5.0, 3.0)))(P)):
        assert wrapped.step(_percept(front)) == _governed(P, front, True)
    static = ark.guard(Recording(Command(5.0, 3.0)), passive=False)
    assert static.step(_percept(front)) == _governed(P, front, False)


def test_guard_passes_the_percept_and_records_the_decision() -> None:
    """The inner controller sees the very percept; last_decision is (command, "guard", clamped, proposal)."""
    inner = Recording(Command(5.0, 3.0))
    wrapped = ark.guard(inner)
    assert wrapped.last_decision is None
    percept = _percept(0.5)
    command = wrapped.step(percept)
    assert inner.seen == [percept] and inner.seen[0] is percept
    assert wrapped.last_decision == Decision(command, "guard", True, Command(5.0, 3.0))
    gentle = ark.guard(Recording(Command(0.0, 0.0)))
    assert gentle.step(percept) == Command(0.0, 0.0)
    assert gentle.last_decision == Decision(Command(0.0, 0.0), "guard", False, Command(0.0, 0.0))
    assert wrapped.getpos() == Pose(1.0, 2.0, 3.0) and wrapped.getstat() is Status.MOVING


def test_guard_forwards_setpos_and_setgoal() -> None:
    """SETPOS and SETGOAL go to the inner controller unchanged."""
    inner = ark.ReactiveController()
    wrapped = ark.guard(inner)
    wrapped.setpos(Pose(1.0, 2.0, 0.5))
    assert inner.getpos() == Pose(1.0, 2.0, 0.5) and wrapped.getpos() == Pose(1.0, 2.0, 0.5)
    wrapped.setgoal([Pose(3.0, 2.0)])
    assert inner.goals == (Pose(3.0, 2.0),) and wrapped.getstat() is inner.getstat() is Status.MOVING


def test_guarded_factory_builds_with_the_parameters_and_keeps_passive() -> None:
    """``--guard``'s factory hands the parameters to the user's factory and guards with the chosen passivity."""
    given: list[RobotParams] = []

    def factory(params: RobotParams) -> Recording:
        given.append(params)
        return Recording(Command(5.0, 3.0))

    static = GuardedFactory(factory, passive=False)(SLOW)
    assert given == [SLOW] and given[0] is SLOW and static.passive is False
    assert static.step(_percept(0.2)) == _governed(SLOW, 0.2, False) != _governed(SLOW, 0.2, True)
