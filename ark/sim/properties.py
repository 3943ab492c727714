"""The properties a simulated run must have, checked on its result (shared by the tests and ``ark fuzz``).

* ``sensed-contact``: no contact with a static obstacle that gave an echo at least the latency bound before it;
* ``moving-contact``: with people or moving doors, a contact happens only while the robot is stopped (not
  translating);
* ``governor``: every commanded forward speed lies within the governor's bound for the percept it came from
  (computed by :func:`ark.arbiter.governor.govern` itself, static or passive as the controller ran);
* ``liveness``: GETSTAT reaches GOAL or BLOCKED within :func:`time_bound` of the path length (the bound the
  BLOCKED rule implies: every window without progress ends in BLOCKED).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

from ark.arbiter.governor import govern
from ark.behaviours.common import derive
from ark.params import RobotParams
from ark.sim.runner import SimResult
from ark.verify.ops import FLOAT

__all__ = ["PROPERTIES", "Failure", "check", "governor_violations", "path_length", "time_bound"]

PROPERTIES = ("sensed-contact", "moving-contact", "governor", "liveness")
# the governor's bound is computed again from the same floats; allow for the last bit of rounding only
_ROUNDING = 1e-9


@dataclass(frozen=True, slots=True)
class Failure:
    """A property that did not hold, with a one-line reason."""

    prop: str
    reason: str

    def __str__(self) -> str:
        return f"{self.prop}: {self.reason}"


def path_length(result: SimResult) -> float:
    """Length of the planned path (the polyline from the start through every goal)."""
    pts = result.planned
    return sum(math.dist(a, b) for a, b in itertools.pairwise(pts))


def time_bound(length: float, goals: int, p: RobotParams) -> float:
    """Time by which GETSTAT must say GOAL or BLOCKED for a path of ``length`` through ``goals`` goals.

    Derived from the BLOCKED rule (:mod:`ark.arbiter.progress`): while a goal is current, each window of
    ``blocked_window`` (plus one cycle) ends in BLOCKED unless the distance reference dropped by
    ``progress_epsilon``; a goal's reference starts at most its leg of the path plus the goal tolerance
    away, so goal ``i`` takes at most ``(leg_i + tol) / eps + 2`` windows, and summing over the legs gives
    ``((length + goals * tol) / eps + 2 * goals) * (window + period)``.
    """
    windows = (length + goals * p.goal_tolerance) / p.progress_epsilon + 2 * goals
    return windows * (p.blocked_window + p.control_period)


def governor_violations(result: SimResult) -> list[int]:
    """Indices of trace rows whose command exceeds the governor's bound for that row's percept."""
    d = derive(result.params, FLOAT)
    bad = []
    for i, row in enumerate(result.trace.rows):
        g = govern(0.0, 0.0, row.ranges, d, FLOAT, passive=result.passive)
        if row.cmd_v > g.v_ahead + _ROUNDING or row.cmd_v < -g.v_behind - _ROUNDING:
            bad.append(i)
    return bad


def check(result: SimResult, props: tuple[str, ...] = PROPERTIES) -> list[Failure]:
    """Every failed property of ``result`` (empty: the run is fine)."""
    out: list[Failure] = []
    if "sensed-contact" in props:
        for c in result.contacts:
            if c.cls == "sensed":
                out.append(Failure("sensed-contact", f"touched {c.kind} {c.obstacle!r} at t={c.time:.3f} s, first "
                                                     f"sensed at {c.first_sensed:.3f} s, v={c.v:.3f} m/s"))
    if "moving-contact" in props:
        for c in result.contacts:
            if c.cls == "moving" and not c.stopped:
                out.append(Failure("moving-contact", f"touched {c.kind} {c.obstacle!r} at t={c.time:.3f} s while "
                                                     f"moving at {c.v:.3f} m/s ({c.closing:+.3f} m/s towards them)"))
    if "governor" in props:
        bad = governor_violations(result)
        if bad:
            row = result.trace.rows[bad[0]]
            out.append(Failure("governor", f"{len(bad)} commands above the governor's bound, first at "
                                           f"t={row.t:.3f} s: v={row.cmd_v:.3f} m/s"))
    if "liveness" in props:
        bound = time_bound(path_length(result), len(result.goals), result.params)
        # a run cut short before the bound says nothing either way
        if result.time > bound + result.params.control_period or (result.outcome == "timeout" and result.time >= bound):
            out.append(Failure("liveness", f"{result.outcome} after {result.time:.1f} s; the bound for "
                                           f"{path_length(result):.2f} m is {bound:.1f} s"))
    return out
