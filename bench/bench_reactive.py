"""Benchmark of the reactive layer: one controller cycle, and the cost of the arithmetic interface.

Run ``python -m bench.bench_reactive``. Prints

* the median (and 90th percentile) time of one ``ReactiveController.step`` (12 ranges in, command out)
  against the 30 us target, and its ratio to the paper's 1/15 s reaction budget; the controller runs
  the traced fast path by default, the interpreted one with ``fast=False`` (both printed);
* the arbitration core (escape, avoid, move, arbiter, governor) on the float interpretation
  (interpreted, and traced into straight-line Python) against the **baseline**: a plain-Python,
  hand-written version of the same rules defined below, used only here. All three are first checked
  to give identical states and commands on every sample, so the ratios compare the same work.
"""

from __future__ import annotations

import math
import random
import statistics
import time
from collections.abc import Callable
from typing import Any

from ark.arbiter.arbiter import DEFAULT_BEHAVIOURS, arbitrate, initial_states
from ark.arbiter.controller import ReactiveController, compile_arbitrate
from ark.behaviours.avoid import AvoidMode, AvoidState
from ark.behaviours.common import Derived, Inputs, Proposal, SonarTerm, derive
from ark.behaviours.escape import EscapeMode, EscapeState
from ark.behaviours.move import MoveMode, MoveState
from ark.params import load
from ark.types import Percept, Pose
from ark.verify.ops import FLOAT

TARGET_US = 30.0
CYCLES = 4000


# ---------------------------------------------------------------------------------------------
# Baseline: the same rules hand-written in plain Python (if/else on floats), for comparison only.
# ---------------------------------------------------------------------------------------------

def _twin_free(r: tuple[float, ...], terms: tuple[SonarTerm[float], ...], k: Derived[float]) -> float:
    best = k.max_range
    for t in terms:
        x = r[t.index]
        if x <= k.blanking:  # an echo within the blanking distance: no room at all
            return 0.0
        if t.cut is None or x <= t.cut:
            best = min(best, t.offset + t.gain * x)
    return best


def _twin_speed(free: float, k: Derived[float]) -> float:
    radicand = k.qb * k.qb + k.four_qa * (free - k.qc)
    root = math.sqrt(radicand) if radicand > 0.0 else 0.0
    return max(0.0, (root - k.qb) * k.max_brake)


def _twin_escape(s: EscapeState[float], i: Inputs[float, bool], k: Derived[float]) -> tuple[Any, Proposal[float, bool]]:
    r = i.ranges
    threat = min([r[j] for j in k.front]) < k.escape_distance
    room = _twin_free(r, k.behind_terms, k) > k.rear_needed
    mode, x0, y0, t0, direction, duration = s
    start_turn = False
    if mode == EscapeMode.IDLE:
        if threat and room:
            mode, x0, y0 = EscapeMode.BACKING, i.x, i.y
        elif threat:
            start_turn = True
    elif mode == EscapeMode.BACKING:
        dx, dy = i.x - x0, i.y - y0
        if dx * dx + dy * dy >= k.backup_sq or not room:
            start_turn = True
    elif i.stamp - t0 >= duration:
        mode = EscapeMode.IDLE
    if start_turn:
        values = [r[j] for j in k.turn_candidates]
        best = k.turn_bearings[max(range(len(values)), key=values.__getitem__)]
        mode, t0 = EscapeMode.TURNING, i.stamp
        direction, duration = (1.0 if best > 0.0 else -1.0), abs(best) * k.seconds_per_radian
    state = EscapeState(mode, x0, y0, t0, direction, duration)
    if mode == EscapeMode.BACKING:
        return state, Proposal(True, -k.max_reverse_speed, 0.0)
    if mode == EscapeMode.TURNING:
        return state, Proposal(True, 0.0, direction * k.max_turn_rate)
    return state, Proposal(False, 0.0, 0.0)


def _twin_avoid(s: AvoidState[float], i: Inputs[float, bool], k: Derived[float]) -> tuple[Any, Proposal[float, bool]]:
    r = i.ranges
    ahead = _twin_free(r, k.ahead_terms, k)
    seen = ahead < k.avoid_distance or any(r[j] < limit for j, limit in zip(k.flank, k.flank_threshold, strict=True))
    direction, since = s.direction, s.since
    if s.mode == AvoidMode.IDLE and seen:
        left = min([r[j] for j in k.forward_left])
        right = min([r[j] for j in k.forward_right])
        kept, other = (left, right) if direction == 1.0 else (right, left)
        if other > kept + k.avoid_hysteresis:
            direction = -direction
    if seen or (s.mode == AvoidMode.TURNING and ahead < k.avoid_clear):
        return AvoidState(AvoidMode.TURNING, direction, since), Proposal(True, 0.0, direction * k.max_turn_rate)
    if s.mode == AvoidMode.TURNING:
        return AvoidState(AvoidMode.PASSING, direction, i.stamp), Proposal(True, k.max_speed, 0.0)
    if s.mode == AvoidMode.PASSING and i.stamp - since < k.avoid_pass_time:
        return AvoidState(AvoidMode.PASSING, direction, since), Proposal(True, k.max_speed, 0.0)
    return AvoidState(AvoidMode.IDLE, direction, since), Proposal(False, 0.0, 0.0)


def _twin_move(s: MoveState[float], i: Inputs[float, bool], k: Derived[float]) -> tuple[Any, Proposal[float, bool]]:
    dist_sq = i.goal_dx * i.goal_dx + i.goal_dy * i.goal_dy
    near = dist_sq <= k.goal_tol_sq
    done = i.has_goal and near and (not i.align_goal or abs(i.goal_dtheta) <= k.heading_tol)
    if not i.has_goal or done:
        return MoveState(MoveMode.IDLE), Proposal(False, 0.0, 0.0)
    w = k.max_turn_rate
    if near:
        return MoveState(MoveMode.ALIGNING), Proposal(True, 0.0, w if i.goal_dtheta >= 0.0 else -w)
    limit = k.heading_tol if s.mode == MoveMode.TURNING else k.drive_cone
    if abs(i.goal_bearing) > limit:
        return MoveState(MoveMode.TURNING), Proposal(True, 0.0, w if i.goal_bearing >= 0.0 else -w)
    fraction = i.goal_bearing / (math.pi / 4.0)
    speed = min(k.max_speed, k.approach_gain * math.sqrt(dist_sq)) * (1.0 - abs(fraction))
    return MoveState(MoveMode.DRIVING), Proposal(True, speed, w * fraction)


def _twin_arbitrate(states: tuple[Any, ...], i: Inputs[float, bool], k: Derived[float]) -> tuple[Any, ...]:
    stepped = (_twin_escape(states[0], i, k), _twin_avoid(states[1], i, k), _twin_move(states[2], i, k))
    v = omega = 0.0
    winner = 3
    for index, (_, p) in enumerate(stepped):
        if p.active:
            winner, v, omega = index, p.v, p.omega
            break
    v_ahead = min(k.max_speed, _twin_speed(_twin_free(i.ranges, k.ahead_terms, k), k))
    v_behind = min(k.max_reverse_speed, _twin_speed(_twin_free(i.ranges, k.behind_terms, k), k))
    v_out = max(-v_behind, min(v, v_ahead))
    omega_out = max(-k.max_turn_rate, min(omega, k.max_turn_rate))
    return tuple(s for s, _ in stepped), winner, v_out, omega_out


# ---------------------------------------------------------------------------------------------


def _samples(rng: random.Random, n: int) -> list[tuple[tuple[Any, ...], Inputs[float, bool]]]:
    """Random behaviour states and inputs that exercise every mode."""
    out = []
    for _ in range(n):
        ranges = tuple(10.7 if rng.random() < 0.3 else 0.15 if rng.random() < 0.03 else rng.uniform(0.15, 1.5)
                       for _ in range(12))
        gx, gy = rng.uniform(-4, 4), rng.uniform(-4, 4)
        states = (EscapeState(rng.choice(list(EscapeMode)), rng.uniform(-1, 1), rng.uniform(-1, 1), 0.0,
                              1.0, rng.uniform(0, 3)),
                  AvoidState(rng.choice(list(AvoidMode)), rng.choice((1.0, -1.0)), rng.uniform(0, 4)),
                  MoveState(rng.choice(list(MoveMode))))
        out.append((states, Inputs(ranges, rng.uniform(-1, 1), rng.uniform(-1, 1), 0.2, rng.uniform(0, 4), gx, gy,
                                   math.atan2(gy, gx), rng.uniform(-3, 3), True, rng.random() < 0.5)))
    return out


def _per_call_median_ns(fn: Callable[[Any, Any], object], samples: list[tuple[Any, Any]], rounds: int = 10) -> float:
    """The median over every sample and round of one call's time (robust to a busy machine)."""
    times = []
    for _ in range(rounds):
        for states, inputs in samples:
            t0 = time.perf_counter_ns()
            fn(states, inputs)
            times.append(time.perf_counter_ns() - t0)
    return statistics.median(times)


def _controller_cycle(params: Any, fast: bool) -> tuple[float, float]:
    """Median and 90th percentile of one full cycle (us) on a drive past random obstacles."""
    c = ReactiveController(params, fast=fast)
    c.setpos(Pose(0.0, 0.0, 0.0))
    c.setgoal([Pose(20.0, 0.0), Pose(20.0, 20.0)])
    rng = random.Random(7)
    pose, stamp, times = Pose(0.0, 0.0, 0.0), 0.0, []
    dt = params.control_period
    for k in range(CYCLES):
        near = k % 200 < 60  # stretches with obstacles around, so escape and avoid take turns
        ranges = tuple(rng.uniform(0.15, 1.2) if near and rng.random() < 0.4 else params.sonar_max_range
                       for _ in range(params.sonar_count))
        percept = Percept(ranges, params.sonar_bearings, pose, 0.0, 0.0, stamp)
        t0 = time.perf_counter_ns()
        cmd = c.step(percept)
        times.append(time.perf_counter_ns() - t0)
        pose = Pose(pose.x + cmd.v * math.cos(pose.theta) * dt, pose.y + cmd.v * math.sin(pose.theta) * dt,
                    pose.theta + cmd.omega * dt)
        stamp += dt
    times.sort()
    return statistics.median(times) / 1000.0, times[int(0.9 * len(times))] / 1000.0


def main() -> None:
    """Run both measurements and print the figures."""
    params = load()
    d = derive(params, FLOAT)
    median_us, p90_us = _controller_cycle(params, fast=True)
    slow_us, slow_p90_us = _controller_cycle(params, fast=False)
    budget_us = params.reaction_latency * 1e6
    print("reactive layer benchmark (CPython, one core)")
    print(f"  controller cycle (traced path, the default): median {median_us:.1f} us, p90 {p90_us:.1f} us "
          f"(target <= {TARGET_US:.0f} us: {'met' if median_us <= TARGET_US else 'NOT met'})")
    print(f"  controller cycle (interpreted, fast=False):   median {slow_us:.1f} us, p90 {slow_p90_us:.1f} us")
    print(f"  share of the 1/15 s reaction budget: {median_us / budget_us:.5f} "
          f"({budget_us / median_us:.0f} cycles fit in one budget)")

    samples = _samples(random.Random(11), 400)
    traced = compile_arbitrate(DEFAULT_BEHAVIOURS, initial_states(DEFAULT_BEHAVIOURS, d, FLOAT), d, False)
    assert traced is not None
    for states, inputs in samples:  # same rules, same answers: the comparison is fair
        new_states, arb = arbitrate(DEFAULT_BEHAVIOURS, states, inputs, d, FLOAT)
        twin = _twin_arbitrate(states, inputs, d)
        assert (new_states, arb.winner, arb.governed.v, arb.governed.omega) == twin, "baseline disagrees"
        assert traced(states, inputs) == (new_states, arb), "traced path disagrees"

    ops_ns = _per_call_median_ns(lambda st, i: arbitrate(DEFAULT_BEHAVIOURS, st, i, d, FLOAT), samples)
    traced_ns = _per_call_median_ns(traced, samples)
    twin_ns = _per_call_median_ns(lambda st, i: _twin_arbitrate(st, i, d), samples)
    print("  arbitration core (escape, avoid, move, arbiter, governor), median per cycle:")
    print(f"    float interpretation, interpreted (ark.verify.ops): {ops_ns / 1000:.1f} us")
    print(f"    float interpretation, traced (ark.arbiter.fastpath): {traced_ns / 1000:.1f} us")
    print(f"    baseline, hand-written plain Python:                 {twin_ns / 1000:.1f} us")
    print(f"    ratio interpreted / baseline: {ops_ns / twin_ns:.2f}x; traced / baseline: {traced_ns / twin_ns:.2f}x")


if __name__ == "__main__":
    main()
