"""Plain frozen value types shared by every layer (no logic beyond trivial conversions)."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

__all__ = ["Command", "Decision", "Percept", "Pose", "Status"]


@dataclass(frozen=True, slots=True)
class Pose:
    """A planar pose: position in metres, heading ``theta`` in radians, counter-clockwise from +x."""

    x: float
    y: float
    theta: float = 0.0

    @property
    def theta_deg(self) -> float:
        """The heading in degrees."""
        return math.degrees(self.theta)


@dataclass(frozen=True, slots=True)
class Command:
    """A velocity command: forward speed ``v`` (m/s, negative backs up) and turn rate ``omega`` (rad/s)."""

    v: float = 0.0
    omega: float = 0.0


STOP = Command(0.0, 0.0)


@dataclass(frozen=True, slots=True)
class Percept:
    """One reading of the robot's sensors.

    ``ranges[i]`` is sonar ``i``'s range in metres, measured from the robot's rim along the sensor's
    bearing ``bearings[i]`` (radians in the robot frame); "no echo" is reported as the sensor's maximum
    range. ``pose`` is the odometry pose, ``v`` and ``omega`` the current velocity, ``stamp`` the time
    (seconds) at which the sonar ring was read.
    """

    ranges: tuple[float, ...]
    bearings: tuple[float, ...]
    pose: Pose
    v: float = 0.0
    omega: float = 0.0
    stamp: float = 0.0


class Status(enum.Enum):
    """The reactive layer's answer to GETSTAT."""

    MOVING = "MOVING"
    GOAL = "GOAL"
    BLOCKED = "BLOCKED"


@dataclass(frozen=True, slots=True)
class Decision:
    """The arbiter's output with its provenance: which behaviour won and whether the governor clamped."""

    command: Command
    winner: str
    clamped: bool = False
    proposed: Command | None = None
