"""A run-time monitor of the safety model's assumptions, as ModelPlex derives one from a verified model.

The proofs (``proofs/safety.py``) hold for a robot whose base brakes at ``motion.max_brake`` when asked to
slow down, accelerates at most ``motion.max_accel``, runs a cycle every ``timing.control_period`` on
readings younger than the latency allows, and meets obstacles no faster than ``safety.person_speed``. The
monitor checks each of these against what the robot measures, cycle by cycle:

* ``braking``: after a command slower than the measured speed, the speed a cycle later is at most
  ``max(|command|, |v| - b dt)``: the base brakes at least at ``b`` (a cycle that brakes through zero
  may end at most ``b dt - |v|`` the other way, as the drive brakes at ``b`` on both sides of zero);
* ``accel``: the speed grows by at most ``A dt``;
* ``cycle``: the time between cycles is at most the control period, and the sensing age plus that time at
  most the reaction latency (TIME-1's budget);
* ``closing``: while the robot stands still (its beams do not move), the ring's nearest echo shrinks no
  faster than ``person_speed`` (over ``cos(beam/2)``, the beam's geometry, plus the sonar's accuracy). One
  beam's range is not judged alone: a person sliding into the edge of a beam shortens it faster than they
  walk. While the robot moves, an edge entering a moving beam shortens a range by any amount, so ranges
  are judged only at rest. A drop larger than ``new_object_drop`` is a different object coming into view,
  not one object closing, and is not judged: closing speeds above ``new_object_drop / dt`` are beyond what
  one sonar ring can tell from a new echo.

:func:`step` is pure (state and percept in, state and violations out), so it is tested on synthetic
percept sequences; :class:`ark.executor.loop.ReactiveLoop` runs it each cycle, logs each violation and
stops the robot for good (the proofs no longer describe it). Tolerances are absolute and small: they
cover float rounding and the sonar's stated accuracy, not a misbehaving plant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ark.params import RobotParams
from ark.types import Command, Percept

__all__ = ["MonitorConfig", "MonitorState", "Violation", "config_for", "initial", "step"]


@dataclass(frozen=True)
class MonitorConfig:
    """The model's constants (from robot.toml) and the monitor's tolerances."""

    max_brake: float
    max_accel: float
    control_period: float
    reaction_latency: float
    person_speed: float
    max_range: float
    min_range: float
    accuracy: float
    beam_width: float
    speed_tol: float = 2e-3  # m/s: odometry rounding
    time_tol: float = 1e-6  # s
    range_tol: float = 2e-3  # m, on top of the sonar's relative accuracy
    rest_speed: float = 1e-3  # m/s and rad/s: below this the robot is at rest and its ranges are judged
    new_object_drop: float = 0.25  # m: a larger drop in one cycle is a new echo, not a closing obstacle


def config_for(p: RobotParams) -> MonitorConfig:
    """The monitor for the robot ``p``."""
    return MonitorConfig(p.max_brake, p.max_accel, p.control_period, p.reaction_latency, p.person_speed,
                         p.sonar_max_range, p.sonar_min_range, p.sonar_accuracy, p.sonar_beam_width)


@dataclass(frozen=True)
class Violation:
    """One broken assumption: which, when, what was measured against which bound."""

    kind: str  # "braking", "accel", "cycle" or "closing"
    stamp: float
    measured: float
    bound: float
    detail: str

    def __str__(self) -> str:
        return f"monitor: {self.kind} at t={self.stamp:.3f} s: {self.detail} ({self.measured:.4g} > {self.bound:.4g})"


@dataclass(frozen=True)
class MonitorState:
    """The previous cycle's measurements (None before the first cycle) and the first violation seen."""

    now: float | None = None
    percept: Percept | None = None
    command: Command | None = None
    tripped: Violation | None = None


def initial() -> MonitorState:
    """The state before the first cycle."""
    return MonitorState()


def _speed_violations(c: MonitorConfig, v0: float, cmd: float, v1: float, dt: float, t: float) -> list[Violation]:
    out = []
    slowing = abs(cmd) < abs(v0) or cmd * v0 < 0
    if slowing:
        target = abs(cmd) if cmd * v0 > 0 else 0.0
        bound = max(target, abs(v0) - c.max_brake * dt) + c.speed_tol
        if v1 * v0 < 0:  # braked through zero: the drive's braking budget b dt covers both sides of it
            bound = max(0.0, c.max_brake * dt - abs(v0)) + c.speed_tol
        if abs(v1) > bound:
            out.append(Violation("braking", t, abs(v1), bound,
                                 f"speed {v0:.3f} -> {v1:.3f} m/s in {dt:.4f} s under command {cmd:.3f} m/s: "
                                 f"braking below {c.max_brake:g} m/s^2"))
    bound_up = abs(v0) + c.max_accel * dt + c.speed_tol
    if abs(v1) > bound_up:
        out.append(Violation("accel", t, abs(v1), bound_up,
                             f"speed {v0:.3f} -> {v1:.3f} m/s in {dt:.4f} s: acceleration above {c.max_accel:g} m/s^2"))
    return out


def _timing_violations(c: MonitorConfig, dt: float, age: float, t: float) -> list[Violation]:
    out = []
    if dt > c.control_period + c.time_tol:
        out.append(Violation("cycle", t, dt, c.control_period,
                             f"cycle of {dt * 1000:.1f} ms, above the control period {c.control_period * 1000:.1f} ms"))
    if age + dt > c.reaction_latency + c.time_tol:
        out.append(Violation("cycle", t, age + dt, c.reaction_latency,
                             f"sensing age {age * 1000:.1f} ms + cycle {dt * 1000:.1f} ms above the reaction latency "
                             f"{c.reaction_latency * 1000:.1f} ms"))
    return out


def _closing_violations(c: MonitorConfig, p0: Percept, p1: Percept, t: float) -> list[Violation]:
    dt = p1.stamp - p0.stamp
    moving = max(abs(p0.v), abs(p1.v), abs(p0.omega), abs(p1.omega)) > c.rest_speed
    turned = abs(math.remainder(p1.pose.theta - p0.pose.theta, 2.0 * math.pi)) > c.rest_speed * dt
    if dt <= 0 or moving or turned:
        return []
    # the ring's nearest echo: the beams cover the circle, so it tracks the nearest obstacle, whose distance
    # shrinks at most at its speed (one beam's range does not: a body sliding into a beam's edge)
    r0, r1 = min(p0.ranges), min(p1.ranges)
    if not (c.min_range <= r1 and r0 < c.max_range):
        return []  # blanked, or no echo at all: nothing to measure
    drop = r0 - r1
    if drop > c.new_object_drop:
        return []  # a different object entered the ring's view
    allowed = c.person_speed * dt / math.cos(c.beam_width / 2.0) + c.accuracy * (r0 + r1) + c.range_tol
    if drop <= allowed:
        return []
    i = p1.ranges.index(r1)
    return [Violation("closing", t, drop / dt, allowed / dt,
                      f"nearest echo (sonar {i}): {r0:.3f} -> {r1:.3f} m in {dt:.4f} s at rest, closing faster than "
                      f"person_speed {c.person_speed:g} m/s")]


def step(state: MonitorState, percept: Percept, now: float, command: Command,
         c: MonitorConfig) -> tuple[MonitorState, list[Violation]]:
    """One cycle: ``percept`` read at robot time ``now``, then ``command`` sent; the violations found.

    The assumptions about the plant are judged on the previous cycle's command and this cycle's
    measurement, so the first cycle judges only the sensing age.
    """
    found: list[Violation] = []
    age = max(0.0, now - percept.stamp)
    if state.now is not None and state.percept is not None and state.command is not None:
        dt = now - state.now
        found += _timing_violations(c, dt, age, now)
        if dt > 0:
            found += _speed_violations(c, state.percept.v, state.command.v, percept.v, dt, now)
        found += _closing_violations(c, state.percept, percept, now)
    elif age > c.reaction_latency + c.time_tol:
        found.append(Violation("cycle", now, age, c.reaction_latency,
                               f"sensing age {age * 1000:.1f} ms above the reaction latency"))
    tripped = state.tripped if state.tripped is not None else (found[0] if found else None)
    return replace(state, now=now, percept=percept, command=command, tripped=tripped), found
