"""The simulated robot: a driven circle in a :class:`~ark.sim.world.SimWorld`, implementing the Robot seam.

A synchro-drive base: it translates along its heading and turns at ``omega``; each physics step runs the drive
model :func:`ark.plant.step` (the plant the safety proofs reason about) on floats, and the body moves along
its heading by exactly the plant's distance for the step. Odometry integrates the same distance and turn
rate, scaled by a configurable drift (default none); contact with an obstacle does not stop the wheels (slip).

The sonar ring fires at the end of every control period; what :meth:`SimRobot.read_sonar` returns is the
ring fired one period earlier (``sonar_delay`` periods, default 1), so the controller always acts on a
reading whose age is exactly the worst case the latency bound allows for.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk

from ark import plant
from ark.params import RobotParams
from ark.robot import Odometry, SonarReading
from ark.sim.sonar import ConeReading, SonarRing
from ark.sim.world import SimWorld
from ark.types import STOP, Command, Pose
from ark.verify.ops import FLOAT

__all__ = ["Ring", "SimRobot"]


class Ring:
    """One firing of the sonar ring: the true cone reading, the measured ranges and the time."""

    __slots__ = ("measured", "stamp", "true")

    def __init__(self, true: ConeReading, measured: tuple[float, ...], stamp: float) -> None:
        self.true = true
        self.measured = measured
        self.stamp = stamp


class SimRobot:
    """A simulated base implementing :class:`ark.robot.Robot` over a :class:`SimWorld`."""

    def __init__(
        self,
        sim: SimWorld,
        params: RobotParams,
        start: Pose,
        *,
        seed: int = 0,
        noise: float = 1.0,
        specular_deg: float | None = None,
        odometry_drift: tuple[float, float] = (0.0, 0.0),
        substeps: int = 1,
        sonar_delay: int = 1,
    ) -> None:
        self.sim = sim
        self.params = params
        self.sonar = SonarRing(params, noise=noise, specular_deg=specular_deg)
        self.rng = np.random.default_rng(seed)
        self.body = pymunk.Body(10.0, math.inf)
        self.body.position = (start.x, start.y)
        self.body.angle = start.theta
        self.shape = pymunk.Circle(self.body, params.radius)
        sim.add_robot(self.shape)
        self.command = STOP
        self._drive_k = plant.constants(params, FLOAT)
        self.v = 0.0
        self.omega = 0.0
        # the drive state when the current command arrived, how long it has been held, and the distance since
        self._hold: plant.DriveState[float] = plant.DriveState(0.0, 0.0)
        self._held = 0.0
        self._held_x = 0.0
        self.odo = start
        self.drift = odometry_drift
        self.substeps = substeps
        self.distance = 0.0
        self.first_sensed: dict[int, float] = {}
        # per obstacle, the (first, last) times of each unbroken run of rings in which it gave an echo
        self.streaks: dict[int, list[tuple[float, float]]] = {}
        self._last_fire = -1.0
        # (time, obstacle id, base speed, commanded speed, true pose) whenever a contact begins
        self.contact_log: list[tuple[float, int, float, float, Pose]] = []
        self._delay = sonar_delay
        self._rings: list[Ring] = []
        self._fire()

    # --- the Robot protocol -------------------------------------------------------------------------
    def read_sonar(self) -> SonarReading:
        """The published ring (fired ``sonar_delay`` periods ago, or the first one at the start)."""
        ring = self.published
        return SonarReading(ring.measured, self.params.sonar_bearings, ring.stamp)

    def read_odometry(self) -> Odometry:
        """The odometry pose and the wheels' velocity, stamped now."""
        return Odometry(self.odo, self.v, self.omega, self.sim.time)

    def send(self, command: Command) -> None:
        """Drive at ``command`` from now on (the base's own limits apply)."""
        self.command = command
        self._hold, self._held, self._held_x = plant.DriveState(self.v, self.omega), 0.0, 0.0

    def stop(self) -> None:
        """Command a halt (the base brakes at its braking limit)."""
        self.send(STOP)

    def wait(self, seconds: float) -> None:
        """Step the physics for ``seconds`` (in ``substeps`` steps per control period), then fire the ring."""
        p = self.params
        steps = max(1, round(seconds / p.control_period * self.substeps))
        dt = seconds / steps
        for _ in range(steps):
            self._drive(dt)
        self._fire()

    # --- the rest ----------------------------------------------------------------------------------
    @property
    def published(self) -> Ring:
        """The ring the controller sees now."""
        return self._rings[0]

    @property
    def latest(self) -> Ring:
        """The ring fired most recently (not yet seen by the controller when the delay is one period)."""
        return self._rings[-1]

    @property
    def pose(self) -> Pose:
        """The true pose."""
        return Pose(self.body.position.x, self.body.position.y, self.body.angle)

    @property
    def speed(self) -> float:
        """The true forward speed (the body's velocity along its heading)."""
        vel = self.body.velocity
        return float(vel.x * math.cos(self.body.angle) + vel.y * math.sin(self.body.angle))

    def _drive(self, dt: float) -> None:
        # one plant step over the whole time the command has been held, so physics substeps change nothing
        self._held += dt
        state, held_x = plant.step(self._hold, self.command.v, self.command.omega, self._held, self._drive_k, FLOAT)
        x, self._held_x = held_x - self._held_x, held_x
        self.v, self.omega = state.v, state.omega
        heading = self.body.angle
        mean = x / dt  # the step's mean speed: the body travels exactly the plant's distance
        self.body.velocity = (mean * math.cos(heading), mean * math.sin(heading))
        self.body.angular_velocity = self.omega
        before = self.body.position
        seen = len(self.sim.touches)
        self.sim.step(dt)
        for t, ident in self.sim.touches[seen:]:
            self.contact_log.append((t, ident, self.v, self.command.v, self.pose))
        self.distance += float((self.body.position - before).length)
        o = self.odo
        w_odo = self.omega * (1.0 + self.drift[1])
        # the same explicit step the physics takes, so odometry without drift tracks the true pose in free space
        step = x * (1.0 + self.drift[0])
        self.odo = Pose(o.x + step * math.cos(o.theta), o.y + step * math.sin(o.theta), o.theta + w_odo * dt)

    def sensed_throughout(self, ident: int, start: float, end: float) -> bool:
        """Whether obstacle ``ident`` gave a faithful echo in every ring fired from ``start`` to ``end``."""
        slack = 0.5 * self.params.control_period
        return any(a <= max(start, 0.0) + slack and b >= end - slack for a, b in self.streaks.get(ident, ()))

    def _fire(self) -> None:
        x, y = self.body.position
        now = self.sim.time
        true = self.sonar.true_ranges(x, y, self.body.angle, *self.sim.sonar_arrays())
        faithful = true.faithful if true.faithful is not None else true.obstacle >= 0
        for ident in set(true.obstacle[faithful].tolist()):
            self.first_sensed.setdefault(ident, now)
            runs = self.streaks.setdefault(ident, [])
            if runs and runs[-1][1] == self._last_fire:
                runs[-1] = (runs[-1][0], now)  # the streak of rings echoing this obstacle goes on
            else:
                runs.append((now, now))
        self._last_fire = now
        self._rings.append(Ring(true, self.sonar.measure(true, self.rng), self.sim.time))
        if len(self._rings) > self._delay + 1:
            self._rings.pop(0)
