"""Acquisition planning and the exact uncertainty metric against independent oracles (ACQ-3..ACQ-6)."""

from __future__ import annotations

import heapq
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from acquire_worlds import room_behind_walls

import ark
from ark.params import load as load_params
from ark.planner.acquire import acquire_goals, plan_acquire
from ark.planner.grid import Grid
from ark.planner.label_certificate import LabelCertificate, LabelProblem
from ark.planner.lattice import nearest_heading
from ark.planner.uncertainty import fix_states
from ark.world.model import Landmark, Place, Wall, World
from ark.world.visibility import Camera, sight

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "planner"))
import itertools

from planner_oracle import edges

CAMERA = Camera.from_params(load_params())


def test_acq_3_low_walls_acquired_over_tall_walls_cannot() -> None:
    """ACQ-3 ACQ-4: behind 1.2 m walls the dial is acquired from outside the room (over the wall) by a checked
    optimal plan; sealed by 2.5 m walls, the answer is "cannot" with a checked closed set holding no acquiring state."""
    low = plan_acquire(room_behind_walls(1.2), "Start", "dial", resolution=0.1)
    assert low.ok and low.plan.checked and low.plan.certificate.kind == "optimal"
    assert low.pose is not None and low.sight is not None and low.sight.visible
    assert not (6.0 <= low.pose.x <= 9.0 and 2.0 <= low.pose.y <= 4.0)  # outside the room: over its wall
    assert low.plan.length_m > 1.0  # the screen hides the dial from the start
    assert sight(room_behind_walls(1.2), (low.pose.x, low.pose.y, low.pose.theta), low.landmark, CAMERA).visible
    tall = plan_acquire(room_behind_walls(2.5), "Start", "dial", resolution=0.1)
    assert not tall.ok and tall.plan.reason == "unreachable" and tall.plan.checked
    assert tall.goal_states > 0  # the room's floor sees the dial: the set exists, it is out of reach


@pytest.mark.parametrize("metric", ["steps", "shortest", "clearance", "uncertainty-bound"])
def test_acq_3_optimal_over_the_goal_set(metric: str) -> None:
    """ACQ-3: the plan's cost is the least, over every acquiring state, of the cost an independent explicit-graph
    Dijkstra finds (8 headings, 0.25 m)."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    world = room_behind_walls(1.2)
    answer = plan_acquire(world, "Start", "dial", resolution=0.25, headings=8, metric=metric)
    assert answer.ok and answer.plan.checked
    lat = answer.plan.lattice
    assert lat is not None
    goal = acquire_goals(answer.plan.grid, answer.landmark, CAMERA)
    free = lat.is_free()
    if metric == "uncertainty-bound":
        assert answer.plan.bottleneck is not None
        free = free & (lat.bottleneck <= answer.plan.bottleneck)[None]  # type: ignore[operator]
    e = edges(free, lat.weight, lat.step_cost, lat.turn_cost)
    a, b, w = zip(*e, strict=True)
    n = lat.n_states
    g = csr_matrix((np.array(w, dtype=float), (np.array(a), np.array(b))), shape=(n, n))
    cert = answer.plan.certificate
    assert isinstance(cert, LabelCertificate)
    starts = [int(s) for s in answer.plan.states[:1]]
    d = dijkstra(g, indices=starts, min_only=True)
    best = float(d[goal.reshape(-1)].min())
    assert answer.plan.cost == pytest.approx(best, rel=1e-9)


def _exact_oracle(problem: LabelProblem, res: float, cost_limit: float | None) -> float:
    """Over the product graph (state, n1, n2) whose distance since the last fix, n1 * res + n2 * res * sqrt(2), is
    held exactly as counts of straight and diagonal moves: the least largest uncertainty (``cost_limit`` None) or
    the least cost among paths whose uncertainty stays <= ``cost_limit``."""
    lat = problem.lattice
    _K, H, W = lat.is_free().shape
    out: dict[int, list[tuple[int, float, int, int]]] = {}
    for u, v, w in edges(lat.is_free(), lat.weight, lat.step_cost, lat.turn_cost):
        (ru, cu), (rv, cv) = divmod(u % (H * W), W), divmod(v % (H * W), W)
        moved = (ru, cu) != (rv, cv)
        diag = moved and ru != rv and cu != cv
        out.setdefault(u, []).append((v, w, int(moved and not diag), int(diag)))
    fix = problem.fix.reshape(-1)
    goal = problem.goal.reshape(-1)
    heap: list[tuple[float, float, int, int, int]] = [(0.0, 0.0, int(s), 0, 0) for s in problem.starts]
    seen: set[tuple[int, int, int]] = set()
    while heap:
        key, _, s, n1, n2 = heapq.heappop(heap)
        if (s, n1, n2) in seen:
            continue
        seen.add((s, n1, n2))
        if goal[s]:
            return key
        for v, w, d1, d2 in out.get(s, []):
            arrive = (n1 + d1 + (n2 + d2) * math.sqrt(2)) * res
            if cost_limit is not None and arrive > cost_limit * (1 + 1e-9):
                continue
            m1, m2 = (0, 0) if fix[v] else (n1 + d1, n2 + d2)
            nk = key + w if cost_limit is not None else max(key, arrive)
            heapq.heappush(heap, (nk, arrive, v, m1, m2))
    return math.inf


def _largest_uncertainty(poses: tuple[ark.Pose, ...], grid: Grid, fix: np.ndarray) -> float:
    """Metres driven since the last fix, maximised along a plan's poses (one per lattice state)."""
    worst = x = 0.0
    for p, q in itertools.pairwise(poses):
        x += math.hypot(q.x - p.x, q.y - p.y)
        worst = max(worst, x)
        cell = grid.cell_of(q.x, q.y)
        assert cell is not None
        if fix[nearest_heading(q.theta, grid.headings), cell[0], cell[1]]:
            x = 0.0
    return worst


def _corridor() -> World:
    """A corridor with a dial half-way (fix states near it only) and a detour past a second dial."""
    return World(
        "corridor", (0.0, 6.0), (0.0, 3.0), elevation=(0.0, 2.0),
        places=(Place("A", 0.5, 0.5), Place("B", 5.5, 0.5)),
        obstacles=(Wall("island", (1.5, 1.25), (4.5, 1.25)),),
        landmarks=(Landmark("north", "dial", (3.0, 2.9), (1.0, 1.1)),),
    )


def test_acq_5_exact_uncertainty_matches_a_product_graph_oracle() -> None:
    """ACQ-5: the exact metric's largest uncertainty and then cost equal those of an oracle that holds the distance
    since the last fix exactly as counts of straight and diagonal moves (8 headings, 0.5 m); the lower bound of
    ``uncertainty-bound`` never exceeds it."""
    world = _corridor()
    result = ark.plan(world, "A", "B", resolution=0.5, headings=8, metric="uncertainty")
    assert result.ok and result.checked
    lat = result.lattice
    assert lat is not None
    grid = result.grid
    goal = np.zeros(lat.is_free().shape, dtype=bool)
    cell = grid.cell_of(5.5, 0.5)
    assert cell is not None
    goal[:, cell[0], cell[1]] = True
    cell_a = grid.cell_of(0.5, 0.5)
    assert cell_a is not None
    starts = np.array([(k * grid.shape[0] + cell_a[0]) * grid.shape[1] + cell_a[1] for k in range(8)
                       if lat.is_free()[k, cell_a[0], cell_a[1]]])
    problem = LabelProblem(lat, starts, goal & lat.is_free(), fix_states(grid), np.zeros(8))
    oracle_b = _exact_oracle(problem, grid.resolution, None)
    assert result.bottleneck == pytest.approx(oracle_b, rel=1e-9)
    oracle_cost = _exact_oracle(problem, grid.resolution, oracle_b)
    assert result.cost == pytest.approx(oracle_cost, rel=1e-9)
    bound = ark.plan(world, "A", "B", resolution=0.5, headings=8, metric="uncertainty-bound")
    assert bound.ok and bound.checked and bound.bottleneck is not None
    assert bound.bottleneck <= oracle_b + 1e-9  # a lower bound
    shortest = ark.plan(world, "A", "B", resolution=0.5, headings=8, metric="shortest")
    assert max(p.y for p in shortest.poses) < 1.25  # the short way is the blind one, south of the island
    assert max(p.y for p in result.poses) > 1.25  # the exact metric goes round past the dial
    assert oracle_b < _largest_uncertainty(shortest.poses, grid, problem.fix)
    assert oracle_b == pytest.approx(_largest_uncertainty(result.poses, grid, problem.fix))
