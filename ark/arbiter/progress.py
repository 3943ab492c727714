"""The BLOCKED rule: a pure transition over counters, so a prover can bound when it fires.

State: ``ref`` (the distance to the goal when the current window opened), ``start`` (the stamp at which
it opened), ``escapes`` (escapes begun in this window) and the latched ``blocked`` flag.

Each cycle, with ``dist`` the distance to the current goal at the percept's ``stamp``:

* the window *resets* (``ref := dist``, ``start := stamp``, ``escapes := 0``) when there is no goal,
  the goal changed (new goals, SETPOS, or a goal reached and popped), or ``dist <= ref -
  progress_epsilon`` (progress);
* then ``escapes`` grows by one when escape left ``IDLE`` this cycle (so an escape that begins in the
  cycle of a reset counts in the new window);
* the rule *fires* when there is a goal and (``escapes >= max_escapes``, or ``stamp - start >=
  blocked_window``, or every sonar reads below the escape distance: no direction has room);
* ``blocked := fires or (blocked and not reset)``: BLOCKED latches until progress or new goals.

So with stamps advancing by at least ``dt > 0`` a cycle and no progress, BLOCKED holds after at most
``ceil(blocked_window / dt) + 1`` cycles.
"""

from __future__ import annotations

from typing import Generic, NamedTuple, TypeVar

from ark.behaviours.common import Derived
from ark.verify.ops import Ops

__all__ = ["ProgressState", "boxed_in", "init", "step"]

R = TypeVar("R")
B = TypeVar("B")


class ProgressState(NamedTuple, Generic[R, B]):
    """The BLOCKED rule's counters (see the module docstring)."""

    ref: R
    start: R
    escapes: R
    blocked: B


def init(stamp: R, ops: Ops[R, B]) -> ProgressState[R, B]:
    """A fresh window opening at ``stamp``, not blocked."""
    return ProgressState(ops.const(0), stamp, ops.const(0), ops.false)


def boxed_in(ranges: tuple[R, ...], d: Derived[R], ops: Ops[R, B]) -> B:
    """No direction has room: every sonar reads below the escape distance."""
    return ops.lt(ops.max_n(ranges), d.escape_distance)  # all below it iff the largest is


def step(state: ProgressState[R, B], *, dist: R, stamp: R, has_goal: B, goal_changed: B, escape_started: B,
         no_room: B, d: Derived[R], ops: Ops[R, B]) -> ProgressState[R, B]:
    """One cycle of the BLOCKED rule."""
    progress = ops.le(dist, ops.sub(state.ref, d.progress_epsilon))
    reset = ops.or_(ops.not_(has_goal), goal_changed, progress)
    ref = ops.ite(reset, dist, state.ref)
    start = ops.ite(reset, stamp, state.start)
    escapes = ops.add(ops.ite(reset, d.zero, state.escapes), ops.ite(escape_started, d.one, d.zero))
    fires = ops.and_(has_goal, ops.or_(ops.ge(escapes, d.max_escapes),
                                       ops.ge(ops.sub(stamp, start), d.blocked_window), no_room))
    blocked = ops.or_(fires, ops.and_(state.blocked, ops.not_(reset)))
    return ProgressState(ref, start, escapes, blocked)
