"""The heading-aware heuristic: its turn count, its admissibility against exact costs-to-go, and the 2-D bound
extended on demand (PLAN-9)."""

from __future__ import annotations

import numpy as np
import planner_oracle as oracle
import pytest
from planner_worlds import two_rooms
from scipy.sparse.csgraph import dijkstra

import ark
from ark.planner import certificate, search
from ark.planner.lattice import LatticeSpec, heading_angles, move_vectors, swept_offsets
from ark.world.parser import load_world

YORK = "maps/york-lab.ark"


@pytest.mark.parametrize("K", [4, 8, 16])
def test_plan_9_turn_table_matches_the_checkers_own_count(K: int) -> None:
    """PLAN-9: the search's turn table (every arc tried) and the checker's closed form agree on every offset."""
    vectors, angles, table = move_vectors(K), heading_angles(K), search.turns_to_cover(K)
    seen = set()
    for dx in range(-7, 8):
        for dy in range(-7, 8):
            sector = search._sector(vectors, angles, dx, dy)
            for k in range(K):
                expected = certificate._cover_turns(vectors, k, dx, dy)
                assert (table[k, sector] if sector >= 0 else 0) == expected, (k, dx, dy)
                seen.add(expected)
    assert max(seen) == K // 2  # vacuity: the count ranges up to half the cycle


def _open_lattice(K: int, H: int, W: int, seed: int) -> LatticeSpec:
    rng = np.random.default_rng(seed)
    free = (rng.random((H, W)) < 0.85)[None]
    vecs = move_vectors(K)
    swept, swept_n = swept_offsets(K)
    step = np.hypot(vecs[:, 0], vecs[:, 1]) * 0.05
    return LatticeSpec.from_free(np.ascontiguousarray(free), np.ones((H, W)), step, 0.04, vecs, swept, swept_n)


@pytest.mark.parametrize(("K", "seed"), [(16, 1), (16, 2), (8, 3)])
def test_plan_9_heading_aware_bound_never_exceeds_the_exact_cost_to_go(K: int, seed: int) -> None:
    """PLAN-9: the checker's bound (first move, then the turn count to the goal) is at most the exact cost to the
    goal from every state (backward Dijkstra on the oracle's explicit lattice), and the turn count raises it."""
    lat = _open_lattice(K, 9, 11, seed)
    H, W = lat.shape
    free_cells = np.flatnonzero(lat.free[0].reshape(-1))
    goal_cell = int(free_cells[len(free_cells) // 2])
    starts = np.array([int(free_cells[0])], dtype=np.int64)
    out = search.shortest(lat, starts, goal_cell)
    h2 = np.ascontiguousarray(out.heuristic)
    graph = oracle.graph(lat.is_free(), lat.weight, lat.step_cost, lat.turn_cost)
    to_goal = dijkstra(graph.T.tocsr(), indices=oracle.goal_states(lat.is_free().shape, goal_cell, -1), min_only=True)
    goals = search.goal_states(lat, goal_cell)
    mask = certificate._goal_mask(lat, goals)
    args = certificate._args(lat)
    raised = 0
    for cell in range(H * W):
        if not lat.free[0].reshape(-1)[cell]:
            continue
        with_turns, first_move = np.empty(K), np.empty(K)
        certificate._bound(*args, h2, mask, goal_cell, cell // W, cell % W, with_turns)
        certificate._bound(*args, h2, mask, -1, cell // W, cell % W, first_move)
        exact = to_goal[np.arange(K) * H * W + cell]
        assert (with_turns <= exact + 1e-9).all(), cell
        raised += int((with_turns > first_move + 1e-12).sum())
    assert raised > 0  # vacuity: the turn count tightens the bound somewhere


@pytest.mark.parametrize("turns", [0.25, 4.0, 1e6])
def test_plan_9_the_2d_bound_extended_on_demand_gives_the_same_certified_optimum(
    monkeypatch: pytest.MonkeyPatch, turns: float
) -> None:
    """PLAN-9: however little the 2-D bound settles before the search starts (a quarter turn: many extensions),
    the plan and its cost are the same and the certificate checks."""
    world = load_world(YORK)
    grid = ark.Grid.from_world(world, resolution=0.2)
    expected = {m: ark.plan(grid, "RoboticsLab", "Jenkin", metric=m) for m in ("shortest", "steps")}
    monkeypatch.setattr(search, "HEURISTIC_TURNS", turns)
    for metric, before in expected.items():
        result = ark.plan(grid, "RoboticsLab", "Jenkin", metric=metric)
        assert result.ok and result.checked
        assert result.cost == pytest.approx(before.cost, rel=1e-12)
    closed = ark.plan(two_rooms("closed"), "West", "East", resolution=0.1, headings=8)
    assert closed.reason == "unreachable" and closed.checked
