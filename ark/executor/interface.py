"""The reactive layer's message interface (the paper's SETPOS / GETPOS / SETGOAL / GETSTAT), as a protocol.

Three things implement it: the in-process reactive loop (:class:`ark.executor.loop.ReactiveLoop`), the
remote client (:class:`ark.executor.client.RemoteReactive`) and, for the four messages alone, the bare
:class:`ark.arbiter.controller.ReactiveController`. The server serves any :class:`ReactiveInterface`; the
supervisor drives any :class:`ReactiveLink` (the interface plus a clock and a way to let time pass).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

from ark.types import Pose, Status

__all__ = ["ReactiveInterface", "ReactiveLink"]


@runtime_checkable
class ReactiveInterface(Protocol):
    """The four messages of the reactive layer."""

    def setpos(self, pose: Pose) -> None:
        """Set the reactive layer's idea of where the robot is; its goal becomes that pose."""
        ...

    def getpos(self) -> Pose:
        """The reactive layer's current pose estimate."""
        ...

    def setgoal(self, goals: Sequence[Pose]) -> None:
        """Replace the goal list; the layer keeps trying until given new goals."""
        ...

    def getstat(self) -> Status:
        """MOVING, GOAL (at the last goal) or BLOCKED (nowhere to go)."""
        ...


@runtime_checkable
class ReactiveLink(ReactiveInterface, Protocol):
    """A reactive interface the supervisor can drive: the four messages, the robot's clock, and waiting."""

    def now(self) -> float:
        """The robot's clock in seconds (the time base of the reactive layer's decisions)."""
        ...

    def wait(self, seconds: float) -> None:
        """Let ``seconds`` of robot time pass (in process: run the loop; remotely: sleep)."""
        ...
