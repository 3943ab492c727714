"""Peephole merging: segments cover exactly the original poses; subgoals are the segment ends."""

from __future__ import annotations

import math
from itertools import pairwise

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from planner_worlds import two_rooms

import ark
from ark.planner.lattice import move_vectors, state_index
from ark.planner.peephole import expand, segments_of, subgoals


@st.composite
def lattice_walks(draw: st.DrawFn) -> tuple[np.ndarray, int, tuple[int, int]]:
    """Random legal-looking move sequences (turns either way, forward steps) on a large empty grid."""
    K = draw(st.sampled_from([4, 8, 16]))
    shape = (60, 60)
    k, r, c = draw(st.integers(0, K - 1)), 30, 30
    states = [state_index(k, r, c, shape)]
    vecs = move_vectors(K)
    for move in draw(st.lists(st.sampled_from(["f", "f", "l", "r"]), min_size=1, max_size=12)):
        if move == "f":
            c, r = c + int(vecs[k, 0]), r + int(vecs[k, 1])
        else:
            k = (k + (1 if move == "l" else -1)) % K
        states.append(state_index(k, r, c, shape))
    return np.array(states, dtype=np.int64), K, shape


@settings(max_examples=80, deadline=None)
@given(lattice_walks())
def test_plan_13_segments_cover_exactly_the_original_poses(walk: tuple[np.ndarray, int, tuple[int, int]]) -> None:
    """PLAN-13: expanding the merged segments gives back every original state, in order (so every swept cell)."""
    states, K, shape = walk
    segs = segments_of(states, shape, K, (0.0, 0.0), 0.1)
    assert np.array_equal(expand(segs, shape, K), states)
    for a, b in pairwise(segs):  # maximal merging: neighbours differ in kind or heading
        assert a.kind != b.kind or (a.kind == "forward" and a.k_from != b.k_from) or a.direction != b.direction


def test_plan_13_subgoals_are_segment_ends() -> None:
    """PLAN-13: one subgoal per straight segment, at its end, facing the next heading; the last is the goal."""
    result = ark.plan(two_rooms(), (1.0, 1.0, 0.0), (7.0, 3.0, 90.0), resolution=0.1, headings=16)
    assert result.ok
    segs = list(result.segments)
    goals = result.subgoals()
    forward = [s for s in segs if s.kind == "forward"]
    assert len(goals) == len(forward) + (1 if segs[0].kind == "rotate" else 0)
    last = result.poses[-1]
    assert (goals[-1].x, goals[-1].y) == (last.x, last.y)
    assert math.isclose(goals[-1].theta, last.theta)
    positions = {(p.x, p.y) for p in result.poses}
    assert all((g.x, g.y) in positions for g in goals)
    assert subgoals(segs) == goals
    # every forward segment is a straight run along its heading
    for s in forward:
        direction = math.atan2(s.end.y - s.start.y, s.end.x - s.start.x) % (2 * math.pi)
        assert math.isclose(direction, s.start.theta % (2 * math.pi), abs_tol=1e-9)


def test_plan_13_smoothing_shortcuts_along_clear_lines() -> None:
    """PLAN-13: optional smoothing drops subgoals a clear line of sight makes unnecessary, keeps the goal,
    and every smoothed leg touches only free cells; off by default."""
    from ark.world.model import Wall, World

    world = World("open", (0.0, 8.0), (0.0, 4.0), obstacles=(Wall("stub", (4.0, 3.2), (4.0, 4.0)),))
    result = ark.plan(world, (0.5, 0.5, 0.0), (7.0, 2.0), resolution=0.1, headings=16)
    assert result.ok
    plain, smooth = result.subgoals(), result.subgoals(smooth=True)
    assert len(plain) >= 2 and len(smooth) == 1  # one straight drive in open space
    assert (smooth[-1].x, smooth[-1].y) == (plain[-1].x, plain[-1].y)
    legs = [result.poses[0], *smooth]
    assert all(result.grid.line_clear((a.x, a.y), (b.x, b.y)) for a, b in pairwise(legs))
    blocked = ark.plan(world, (3.0, 3.6), (5.0, 3.6), resolution=0.1, headings=16)
    assert blocked.ok
    legs = [blocked.poses[0], *blocked.subgoals(smooth=True)]
    assert len(legs) > 2  # the stub is in the way of the direct line
    assert not blocked.grid.line_clear((3.0, 3.6), (5.0, 3.6))
    assert all(blocked.grid.line_clear((a.x, a.y), (b.x, b.y)) for a, b in pairwise(legs))
