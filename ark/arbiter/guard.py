"""A sandbox for controllers of your own: the proved governor applied to every command they issue.

:func:`guard_step` is the guard's transition, written once over the ops like the arbiter: any proposal
``(v, omega)``, the sonar ranges, the governor. GUARD-1 (``proofs/guard.py``) proves over this very
function that, whatever the proposal, the command is within the command limits and the governor's
stopping-distance bounds ahead and behind (and, passive, every sonar's passive bound): the hypotheses
SAFE-1 and SAFE-2 make of a command, so their theorems hold for the guarded controller. Like VeriPhy's
sandbox, the guarded controller is untrusted; only the guard is proved.

:func:`guard` wraps a controller object (``step``, ``setpos``, ``getpos``, ``setgoal``, ``getstat``);
:class:`GuardedFactory` wraps a factory ``params -> controller`` (picklable, for fuzzing workers). A
proposal that is not a finite number (a learned policy's NaN) is a stop before it reaches the guard.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

from ark.arbiter.governor import Governed, govern
from ark.behaviours.common import Derived, derive
from ark.params import RobotParams
from ark.params import load as load_params
from ark.types import Command, Decision, Percept, Pose, Status
from ark.verify.ops import FLOAT, Ops

__all__ = ["Guarded", "GuardedFactory", "guard", "guard_step"]

R = TypeVar("R")
B = TypeVar("B")


def guard_step(v: R, omega: R, ranges: tuple[R, ...], d: Derived[R], ops: Ops[R, B], *,
               passive: bool = True) -> Governed[R, B]:
    """Govern one proposal of an untrusted controller (the governor is looked up at call time)."""
    return govern(v, omega, ranges, d, ops, passive=passive)


class Guarded:
    """A controller whose every command passes :func:`guard_step` (``last_decision`` records the clamp)."""

    def __init__(self, inner: Any, params: RobotParams | None = None, *, passive: bool = True) -> None:
        self.inner = inner
        self.params = params if params is not None else load_params()
        self.passive = passive
        self._d = derive(self.params, FLOAT)
        self.last_decision: Decision | None = None

    def step(self, percept: Percept) -> Command:
        """The inner controller's command, governed."""
        proposed = self.inner.step(percept)
        v = proposed.v if math.isfinite(proposed.v) else 0.0
        omega = proposed.omega if math.isfinite(proposed.omega) else 0.0
        g = guard_step(v, omega, tuple(percept.ranges), self._d, FLOAT, passive=self.passive)
        command = Command(g.v, g.omega)
        self.last_decision = Decision(command, "guard", command != proposed, proposed)
        return command

    def setpos(self, pose: Pose) -> None:
        """SETPOS, to the inner controller."""
        self.inner.setpos(pose)

    def getpos(self) -> Pose:
        """GETPOS, from the inner controller."""
        pose: Pose = self.inner.getpos()
        return pose

    def setgoal(self, goals: Sequence[Pose]) -> None:
        """SETGOAL, to the inner controller."""
        self.inner.setgoal(goals)

    def getstat(self) -> Status:
        """GETSTAT, from the inner controller."""
        status: Status = self.inner.getstat()
        return status


def guard(controller: Any, params: RobotParams | None = None, *, passive: bool = True) -> Guarded:
    """Run ``controller`` (a learned policy, say) with the proved governor applied to every command.

    ``passive`` (the default) allows for obstacles moving at up to ``person_speed``; it is the more
    conservative bound, so the static guarantee holds too.
    """
    return Guarded(controller, params, passive=passive)


class GuardedFactory:
    """``factory(params)``, guarded: what ``--guard`` hands the simulator for ``--controller M:F``."""

    def __init__(self, factory: Callable[[RobotParams], Any], *, passive: bool = True) -> None:
        self.factory = factory
        self.passive = passive

    def __call__(self, params: RobotParams) -> Guarded:
        return Guarded(self.factory(params), params, passive=self.passive)
