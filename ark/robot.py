"""The robot seam: the one place a user plugs in hardware.

A :class:`Robot` reads its sonar ring and its odometry, each with the time it was taken, accepts a velocity
command, stops, and lets time pass. The simulator implements it; a user's driver (a serial base, a ROS 2
bridge) is a class of their own with these five methods. The reactive loop (:mod:`ark.executor.loop`) runs
the same code over either.

Contract (what the loop relies on):

* ``read_sonar()`` returns the latest complete ring: ``ranges[i]`` in metres from the robot's rim along
  ``bearings[i]`` (radians in the robot frame, 0 ahead, counter-clockwise), "no echo" as the sensor's
  maximum range, and ``stamp``, the time in seconds the ring was read, on the same clock as odometry.
* ``read_odometry()`` returns the odometry pose, current forward speed and turn rate, and its ``stamp``.
* ``send(command)`` asks the base for ``command`` from now on; the base applies its own acceleration limits.
* ``stop()`` brings the base to a halt as fast as it safely can; it must be safe to call at any time, twice.
* ``wait(seconds)`` lets ``seconds`` of robot time pass: hardware sleeps, a simulator steps its physics.
  It is the only way the loop lets time advance, which keeps simulated runs reproducible.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from ark.types import Command, Percept, Pose

__all__ = ["Odometry", "Robot", "SonarReading", "read_percept"]


@dataclass(frozen=True, slots=True)
class SonarReading:
    """One reading of the sonar ring: ranges (m), bearings (rad, robot frame) and the time it was taken (s)."""

    ranges: tuple[float, ...]
    bearings: tuple[float, ...]
    stamp: float


@dataclass(frozen=True, slots=True)
class Odometry:
    """The odometry estimate: pose, forward speed (m/s), turn rate (rad/s) and the time it was taken (s)."""

    pose: Pose
    v: float
    omega: float
    stamp: float


@runtime_checkable
class Robot(Protocol):
    """A mobile base with a sonar ring and odometry (see the module docstring for the full contract)."""

    def read_sonar(self) -> SonarReading:
        """The latest complete sonar ring, with its timestamp."""
        ...

    def read_odometry(self) -> Odometry:
        """The latest odometry estimate, with its timestamp."""
        ...

    def send(self, command: Command) -> None:
        """Ask the base to drive at ``command`` from now on (within its own acceleration limits)."""
        ...

    def stop(self) -> None:
        """Halt the base as fast as it safely can; safe to call at any time, repeatedly."""
        ...

    def wait(self, seconds: float) -> None:
        """Let ``seconds`` of robot time pass (hardware sleeps; a simulator steps its physics)."""
        ...


def read_percept(robot: Robot) -> Percept:
    """Read the sonar ring and odometry of ``robot`` into one :class:`~ark.types.Percept`.

    The percept's ``stamp`` is the sonar ring's time: the reactive layer's latency bound is about the age of
    what it senses, so the older of the two readings is not hidden behind a fresher odometry stamp.
    """
    sonar = robot.read_sonar()
    odo = robot.read_odometry()
    return Percept(
        ranges=sonar.ranges, bearings=sonar.bearings, pose=odo.pose, v=odo.v, omega=odo.omega, stamp=sonar.stamp
    )
