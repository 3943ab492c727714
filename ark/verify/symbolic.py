"""Shared building blocks for proofs: the robot's parameters, symbolic percepts and inputs, enclosures.

Everything here looks the shipped code up through its module at call time (``common.derive``,
``arbiter.arbitrate``, ...), so a mutant that patches a module attribute is what the next proof sees.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import z3

from ark import params as params_mod
from ark.behaviours import common

# imported here, not on first use: a module importing names at load time while a mutant is applied would keep
# the mutant's objects for good (ark.doors.controller binds DEFAULT_BEHAVIOURS when it is loaded)
from ark.doors import controller as executor_controller
from ark.params import RobotParams
from ark.verify.z3_ops import Z3Ops

__all__ = ["Symbolic", "enclose", "executor_behaviours", "executor_world", "fresh", "robot"]

_ROBOT: list[RobotParams] = []


def robot() -> RobotParams:
    """The bundled robot's parameters (loaded once)."""
    if not _ROBOT:
        _ROBOT.append(params_mod.load())
    return _ROBOT[0]


def executor_world() -> Any:
    """A 6 m x 4 m room split at x = 3 by a wall with one open 1 m door (from y = 1.5 to 2.5)."""
    from ark.world.model import Door, Wall, World

    walls = (Wall("south", (0.0, 0.0), (6.0, 0.0)), Wall("north", (0.0, 4.0), (6.0, 4.0)),
             Wall("west", (0.0, 0.0), (0.0, 4.0)), Wall("east", (6.0, 0.0), (6.0, 4.0)),
             Wall("mid_s", (3.0, 0.0), (3.0, 1.5)), Wall("mid_n", (3.0, 2.5), (3.0, 4.0)))
    return World("one_door", (0.0, 6.0), (0.0, 4.0), None, (), walls, (), (),
                  (Door("door", (3.0, 1.5), (3.0, 2.5), "open"),))


def executor_behaviours() -> tuple[common.Behaviour, ...]:
    """The priority list the executor runs for :func:`executor_world` (``controller_for``), highest first.

    Whatever the shipped ``controller_for`` builds (looked up at call time, so a mutant of it is what the proofs
    see): escape > door_hold > goal_first > avoid > door_transit > move.
    """
    return executor_controller.controller_for(executor_world(), robot()).config.behaviours


def enclose(value: float, width: float = 1e-12) -> tuple[Fraction, Fraction]:
    """A rational interval around a float result of ``math`` (e.g. a cosine): sound for errors below ``width``."""
    f = Fraction(value)
    w = Fraction(width)
    return f - w, f + w


@dataclass
class Symbolic:
    """One query's z3 interpretation, derived constants and hypotheses (``hyps`` grows as parts are made)."""

    ops: Z3Ops
    d: Any
    p: RobotParams
    hyps: list[Any]

    def ranges(self, prefix: str = "r") -> tuple[Any, ...]:
        """Twelve free sonar ranges within the sensor's [min, max] range."""
        rs = tuple(z3.Real(f"{prefix}{i}") for i in range(self.p.sonar_count))
        for r in rs:
            self.hyps += [r >= self.d.params.exact("sonar.min_range"), r <= self.d.max_range]
        return rs

    def real(self, name: str, lo: Any = None, hi: Any = None) -> Any:
        """A free real, optionally bounded (bounds are hypotheses)."""
        x = z3.Real(name)
        if lo is not None:
            self.hyps.append(x >= lo)
        if hi is not None:
            self.hyps.append(x <= hi)
        return x

    def boolean(self, name: str) -> Any:
        """A free boolean."""
        return z3.Bool(name)

    def inputs(self, ranges: tuple[Any, ...], prefix: str = "in_") -> Any:
        """A behaviour ``Inputs`` with every field free (the goal's bearing within [-pi, pi])."""
        pi_hi = enclose(math.pi)[1]
        return common.Inputs(
            ranges=ranges,
            x=self.real(prefix + "x"),
            y=self.real(prefix + "y"),
            v=self.real(prefix + "v"),
            stamp=self.real(prefix + "stamp", lo=0),
            goal_dx=self.real(prefix + "goal_dx"),
            goal_dy=self.real(prefix + "goal_dy"),
            goal_bearing=self.real(prefix + "goal_bearing", lo=-pi_hi, hi=pi_hi),
            goal_dtheta=self.real(prefix + "goal_dtheta", lo=-pi_hi, hi=pi_hi),
            has_goal=self.boolean(prefix + "has_goal"),
            align_goal=self.boolean(prefix + "align_goal"),
        )

    def all_hyps(self) -> list[Any]:
        """The hypotheses plus the interpretation's side conditions (square roots) recorded so far.

        Build every term of a query (goal included) before calling this: a square root taken afterwards
        would have an unconstrained variable.
        """
        return [*self.hyps, self.ops.assumptions()]


def fresh(prefix: str = "ark", p: RobotParams | None = None, ops: Z3Ops | None = None) -> Symbolic:
    """A fresh z3 interpretation (default :class:`Z3Ops`) with the shipped ``derive`` applied to the robot."""
    ops = ops if ops is not None else Z3Ops(prefix)
    rp = p or robot()
    return Symbolic(ops, common.derive(rp, ops), rp, [])
