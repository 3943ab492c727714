"""A finite abstraction of the reactive controller, for explicit-state model checking.

Abstract state (:class:`AState`): every behaviour's mode (escape, avoid, move), the BLOCKED rule's counters
(cycles since the window opened, capped at ``K = ceil(blocked_window / control_period)``; escapes begun,
capped at ``max_escapes``; the latched flag), the progress level ``ceil(ref / progress_epsilon)`` capped at
``levels``, and whether the goal was reached.

Abstract input (:class:`AInput`), one per cycle: the sector ahead discretised into clear / clearing (free
distance ahead within avoid's hysteresis band) / near (within the avoid distance) / very near (a front
sonar within the escape distance), the flank sonars into clear / near (within their avoid threshold),
whether there is room behind (escape's test), whether every sonar is very near (boxed in); the goal's
bearing class (within the heading tolerance, within the drive cone, outside it); whether escape's back-up
distance or turn time, and avoid's pass time, have elapsed; how many cycles of percept time passed (1..K);
by how many levels the distance to the goal dropped (0 = no progress); and whether the goal is reached.

:func:`successors` runs the *shipped* code on a representative concrete state and percept for each abstract
input (``arbitrate`` for the behaviours, ``progress.step`` for the BLOCKED rule, on floats) and abstracts the
result: the model is generated from the code, not written beside it. :func:`abstract_state` and
:func:`abstract_input` map concrete values to the abstraction; the soundness test checks that concrete runs
map onto paths of the model. Reached-goal and BLOCKED states are final (they loop on themselves).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache
from itertools import product
from typing import Any

from ark.arbiter import arbiter, progress
from ark.behaviours import avoid, common, escape, move
from ark.params import RobotParams
from ark.verify.ops import FLOAT

__all__ = ["AInput", "AState", "Abstraction", "abstract_input", "abstract_state"]

CLEAR, NEAR, VERY_NEAR, CLEARING = 0, 1, 2, 3
_Outcome = tuple[int, int, int, bool, bool, bool]  # escape, avoid, move modes; escape started; boxed; reached
AHEAD, CONE, OUTSIDE = 0, 1, 2


@dataclass(frozen=True, order=True)
class AState:
    """An abstract controller state."""

    esc: int
    avd: int
    mov: int
    n: int
    escapes: int
    blocked: bool
    level: int
    done: bool

    def show(self) -> str:
        """A compact description."""
        return (f"escape={escape.EscapeMode(self.esc).name} avoid={avoid.AvoidMode(self.avd).name} "
                f"move={move.MoveMode(self.mov).name} n={self.n} escapes={self.escapes} blocked={self.blocked} "
                f"level={self.level} done={self.done}")


@dataclass(frozen=True, order=True)
class AInput:
    """An abstract percept (one cycle's environment)."""

    front: int
    side: int
    room: bool
    boxed: bool
    bearing: int
    backed: bool
    turned: bool
    passed: bool
    dn: int
    drop: int
    reached: bool

    def show(self) -> str:
        """A compact description."""
        names = ("clear", "near", "very-near", "clearing")
        bearing = ("ahead", "in-cone", "outside-cone")[self.bearing]
        return (f"front={names[self.front]} flank={names[self.side]} room={self.room} boxed={self.boxed} "
                f"goal={bearing} backed={self.backed} turned={self.turned} passed={self.passed} dt={self.dn} "
                f"drop={self.drop} reached={self.reached}")


class Abstraction:
    """The abstraction for one robot (``levels`` progress levels; the window in cycles from the params)."""

    def __init__(self, p: RobotParams, levels: int = 3) -> None:
        self.p = p
        self.d = common.derive(p, FLOAT)
        self.levels = levels
        self.k = math.ceil(p.exact("behaviour.blocked_window") / p.exact("timing.control_period"))
        self.max_escapes = p.max_escapes
        self.dt = p.control_period
        self.eps = p.progress_epsilon
        self.flank = tuple(getattr(self.d, "flank", tuple(k for k in self.d.forward if k not in self.d.front)))
        # the sonars escape's room test reads (the corridor terms behind, or the rear sector when it has one)
        self.rear = tuple(sorted({t.index for t in self.d.behind_terms} | set(getattr(self.d, "rear", ()))))
        self._arb = lru_cache(maxsize=None)(self._arbitrate)
        self._outcomes: dict[tuple[int, int, int], dict[_Outcome, tuple[AInput, int]]] = {}
        self._prog = lru_cache(maxsize=None)(self._progress)

    # ---- the abstract state space -------------------------------------------------------------------------
    def states(self) -> list[AState]:
        """Every abstract state (all are initial: the check starts from each)."""
        return [AState(e, a, m, n, x, b, lv, False)
                for e, a, m, n, x, b, lv in product(range(len(escape.EscapeMode)), range(len(avoid.AvoidMode)),
                                                    range(len(move.MoveMode)), range(self.k + 1),
                                                    range(self.max_escapes + 1), (False, True), range(self.levels + 1))]

    def inputs(self, s: AState, *, timing: bool = True) -> list[AInput]:
        """Every abstract input possible in state ``s`` (``timing=False``: with dt = 1 and no drop only)."""
        out = []
        for front, side, room, boxed, bearing, backed, turned, passed, reached in product(
                (CLEAR, CLEARING, NEAR, VERY_NEAR), (CLEAR, NEAR), (True, False), (False, True),
                (AHEAD, CONE, OUTSIDE), (False, True), (False, True), (False, True), (False, True)):
            if boxed and (front != VERY_NEAR or side != NEAR or room):
                continue  # boxed in: every sonar reads below the escape distance
            for dn in range(1, self.k + 1) if timing else (1,):
                for drop in range(s.level + 1) if timing else (0,):
                    out.append(AInput(front, side, room, boxed, bearing, backed, turned, passed, dn, drop,
                                      reached))
        return out

    def final(self, s: AState) -> bool:
        """Reached the goal or reported BLOCKED."""
        return s.done or s.blocked

    # ---- representatives ----------------------------------------------------------------------------------
    def _ranges(self, i: AInput) -> tuple[float, ...]:
        p, d = self.p, self.d
        very_near = (p.sonar_min_range + p.escape_distance) / 2
        if i.boxed:
            return (very_near,) * p.sonar_count
        ranges = [p.sonar_max_range] * p.sonar_count
        # a front reading whose free distance ahead (gain cos(w/2)) falls in the class's band
        gain = math.cos(p.sonar_beam_width / 2)
        clear_at = float(getattr(d, "avoid_clear", p.avoid_distance))
        front = {CLEAR: p.sonar_max_range, CLEARING: (p.avoid_distance + clear_at) / 2 / gain,
                 NEAR: max(p.escape_distance, p.avoid_distance * gain * 0.8), VERY_NEAR: very_near}[i.front]
        for k in d.front:
            ranges[k] = front
        if i.side == NEAR:
            for k in self.flank:
                ranges[k] = very_near
        if not i.room:
            for k in self.rear:
                ranges[k] = very_near
        return tuple(ranges)

    def _arbitrate(self, esc: int, avd: int, mov: int, i: AInput) -> tuple[int, int, int, int]:
        d = self.d
        bearing = {AHEAD: 0.0, CONE: (self.p.heading_tolerance + math.pi / 4) / 2, OUTSIDE: 2.0}[i.bearing]
        dist = self.p.goal_tolerance / 2 if i.reached else 1.0
        stamp = 10.0
        pass_time = float(getattr(d, "avoid_pass_time", 1.0))
        inputs = common.Inputs(
            ranges=self._ranges(i), x=(self.p.backup_distance + 0.01) if i.backed else 0.0, y=0.0, v=0.0,
            stamp=stamp, goal_dx=dist * math.cos(bearing), goal_dy=dist * math.sin(bearing),
            goal_bearing=bearing, goal_dtheta=0.0, has_goal=True, align_goal=False)
        states: list[Any] = []
        for b in arbiter.DEFAULT_BEHAVIOURS:
            if b.name == "escape":
                t0 = stamp - (2.0 if i.turned else 0.0)
                states.append(escape.EscapeState(escape.EscapeMode(esc), 0.0, 0.0, t0, 1.0, 1.0))
            elif b.name == "avoid":
                since = stamp - (pass_time + 1.0 if i.passed else 0.0)
                states.append(avoid.AvoidState(avoid.AvoidMode(avd), 1.0, since))
            elif b.name == "move":
                states.append(move.MoveState(move.MoveMode(mov)))
            else:
                states.append(b.init(d, FLOAT))
        new, arb = arbiter.arbitrate(arbiter.DEFAULT_BEHAVIOURS, states, inputs, d, FLOAT)
        modes = {b.name: int(s.mode) for b, s in zip(arbiter.DEFAULT_BEHAVIOURS, new, strict=True)
                 if hasattr(s, "mode")}
        return modes.get("escape", 0), modes.get("avoid", 0), modes.get("move", 0), int(arb.winner)

    def _progress(self, n: int, escapes: int, blocked: bool, level: int, started: bool, boxed: bool, dn: int,
                  drop: int) -> tuple[int, int, bool, int]:
        eps, dt = self.eps, self.dt
        # representatives at the top of their bands (a level L holds refs in ((L-1) eps, L eps]): a drop of one
        # level from the top of a band to the top of the next is exactly progress_epsilon, the least progress
        # the rule counts, so every drop the concrete rule can make is one the model makes
        ref = level * eps
        state = progress.ProgressState(ref, 0.0, float(escapes), blocked)
        stamp = min(n + dn, self.k) * dt
        dist = (level - drop) * eps if drop else ref
        very_near = (self.p.sonar_min_range + self.p.escape_distance) / 2
        ranges = (very_near if boxed else self.p.sonar_max_range,) * self.p.sonar_count
        out = progress.step(state, dist=max(dist, 0.0), stamp=stamp, has_goal=True, goal_changed=False,
                            escape_started=started, no_room=progress.boxed_in(ranges, self.d, FLOAT),
                            d=self.d, ops=FLOAT)
        n2 = min(self.k, max(0, math.floor((stamp - out.start) / dt + 1e-9)))
        level2 = min(self.levels, max(0, math.ceil(out.ref / eps - 1e-9))) if out.start == stamp else level
        return n2, min(int(out.escapes), self.max_escapes), bool(out.blocked), level2

    # ---- the transition relation --------------------------------------------------------------------------
    def step(self, s: AState, i: AInput) -> tuple[AState, int]:
        """The successor of ``s`` under ``i`` and the arbiter's winner index (``len(behaviours)``: none)."""
        if self.final(s):
            return s, -1
        esc, avd, mov, winner = self._arb(s.esc, s.avd, s.mov, i)
        started = s.esc == escape.EscapeMode.IDLE and esc != escape.EscapeMode.IDLE
        n, escapes, blocked, level = self._prog(s.n, s.escapes, s.blocked, s.level, started, i.boxed, i.dn, i.drop)
        return AState(esc, avd, mov, n, escapes, blocked, level, i.reached), winner

    def behaviour_outcomes(self, s: AState) -> dict[_Outcome, tuple[AInput, int]]:
        """The distinct outcomes of the behaviours and the arbiter over every percept class (with a witness).

        They depend on the three modes only, so they are computed once per mode triple.
        """
        key = (s.esc, s.avd, s.mov)
        cached = self._outcomes.get(key)
        if cached is None:
            cached = self._outcomes[key] = self._behaviour_outcomes(s)
        return cached

    def _behaviour_outcomes(self, s: AState) -> dict[_Outcome, tuple[AInput, int]]:
        out: dict[_Outcome, tuple[AInput, int]] = {}
        for i in self.inputs(replace(s, level=0), timing=False):
            esc, avd, mov, winner = self._arb(s.esc, s.avd, s.mov, i)
            started = s.esc == escape.EscapeMode.IDLE and esc != escape.EscapeMode.IDLE
            out.setdefault((esc, avd, mov, started, i.boxed, i.reached), (i, winner))
        return out

    def successors(self, s: AState) -> list[tuple[str, AState]]:
        """Labelled successors (final states loop)."""
        if self.final(s):
            return [("final", s)]
        seen: dict[AState, str] = {}
        for (esc, avd, mov, started, boxed, reached), (i, _) in self.behaviour_outcomes(s).items():
            for dn in range(1, self.k + 1):
                for drop in range(s.level + 1):
                    n, escapes, blocked, level = self._prog(s.n, s.escapes, s.blocked, s.level, started, boxed,
                                                            dn, drop)
                    t = AState(esc, avd, mov, n, escapes, blocked, level, reached)
                    if t not in seen:
                        seen[t] = f"[{replace(i, dn=dn, drop=drop).show()}]"
        return [(label, t) for t, label in seen.items()]


def abstract_state(ab: Abstraction, modes: tuple[int, int, int], prog: Any, stamp: float, done: bool) -> AState:
    """The abstraction of a concrete controller state (behaviour modes, BLOCKED counters at ``stamp``)."""
    n = min(ab.k, max(0, math.floor((stamp - prog.start) / ab.dt + 1e-9)))
    level = min(ab.levels, max(0, math.ceil(prog.ref / ab.eps - 1e-9)))
    return AState(modes[0], modes[1], modes[2], n, min(int(prog.escapes), ab.max_escapes), bool(prog.blocked),
                  level, done)


def abstract_input(ab: Abstraction, esc_state: Any, avd_state: Any, inputs: Any, prev_stamp: float, ref: float,
                   dist: float, reached: bool) -> AInput:
    """The abstraction of one concrete cycle's inputs (``esc_state``/``avd_state``: the states before the cycle)."""
    p, d = ab.p, ab.d
    r = inputs.ranges
    ahead = common.free_distance(r, d.ahead_terms, d, FLOAT)
    clear_at = float(getattr(d, "avoid_clear", p.avoid_distance))
    if min(r[k] for k in d.front) < p.escape_distance:
        front = VERY_NEAR
    else:
        front = NEAR if ahead < p.avoid_distance else CLEARING if ahead < clear_at else CLEAR
    limits = getattr(d, "flank_threshold", ())
    side = NEAR if any(r[k] < lim for k, lim in zip(ab.flank, limits, strict=True)) else CLEAR
    if hasattr(d, "rear"):  # escape's room test: every rear sonar beyond the room it needs
        room = min(r[k] for k in d.rear) > d.rear_needed
    else:
        room = common.free_distance(r, d.behind_terms, d, FLOAT) > d.rear_needed
    boxed = bool(progress.boxed_in(r, d, FLOAT))
    b = abs(inputs.goal_bearing)
    bearing = AHEAD if b <= p.heading_tolerance else CONE if b <= math.pi / 4 else OUTSIDE
    dx, dy = inputs.x - esc_state.x0, inputs.y - esc_state.y0
    backed = dx * dx + dy * dy >= d.backup_sq
    turned = inputs.stamp - esc_state.t0 >= esc_state.duration
    passed = inputs.stamp - getattr(avd_state, "since", 0.0) >= float(getattr(d, "avoid_pass_time", 1.0))
    dn = max(1, min(ab.k, round((inputs.stamp - prev_stamp) / ab.dt)))
    level = min(ab.levels, max(0, math.ceil(ref / ab.eps - 1e-9)))
    progressed = dist <= ref - ab.eps
    drop = level - min(ab.levels, max(0, math.ceil(dist / ab.eps - 1e-9))) if progressed else 0
    return AInput(front, side, room, boxed, bearing, backed, turned, passed, dn, max(0, drop), reached)
