"""An independent model of the lattice for the oracle tests: explicit graph, built from the rules as written.

Swept cells come from dense sampling of the centre's segment (closed cell squares), not from
``ark.planner.lattice.swept_offsets``; the graph goes to scipy.sparse.csgraph.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import breadth_first_order, dijkstra

VECTORS = {
    4: [(1, 0), (0, 1), (-1, 0), (0, -1)],
    8: [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)],
    16: [(1, 0), (2, 1), (1, 1), (1, 2), (0, 1), (-1, 2), (-1, 1), (-2, 1),
         (-1, 0), (-2, -1), (-1, -1), (-1, -2), (0, -1), (1, -2), (1, -1), (2, -1)],
}


def sampled_swept(dx: int, dy: int) -> set[tuple[int, int]]:
    """Cells (excluding the source) whose closed square some sampled point of the segment lies in."""
    cells: set[tuple[int, int]] = set()
    for t in np.linspace(0.0, 1.0, 801):
        x, y = t * dx, t * dy
        for i in range(math.floor(x) - 1, math.floor(x) + 2):
            for j in range(math.floor(y) - 1, math.floor(y) + 2):
                if abs(x - i) <= 0.5 + 1e-12 and abs(y - j) <= 0.5 + 1e-12:
                    cells.add((i, j))
    cells.discard((0, 0))
    return cells


def edges(free, weight, step_cost, turn_cost):  # type: ignore[no-untyped-def]
    """All (a, b, cost) moves of the lattice described by the arrays (``free`` (K, H, W), or (1, H, W) shared by
    every heading: K is the number of step costs)."""
    K = len(step_cost)
    free = np.broadcast_to(free, (K, *free.shape[1:]))
    _, H, W = free.shape
    vecs = VECTORS[K]
    swept = [sampled_swept(dx, dy) for dx, dy in vecs]
    out = []

    def sid(k: int, r: int, c: int) -> int:
        return (k * H + r) * W + c

    for k in range(K):
        dx, dy = vecs[k]
        for r in range(H):
            for c in range(W):
                if not free[k, r, c]:
                    continue
                for k2 in ((k + 1) % K, (k - 1) % K):
                    if free[k2, r, c]:
                        out.append((sid(k, r, c), sid(k2, r, c), turn_cost))
                ok = all(0 <= r + j < H and 0 <= c + i < W and free[k, r + j, c + i] for i, j in swept[k])
                if ok:
                    cost = step_cost[k] * (weight[r, c] + weight[r + dy, c + dx]) / 2
                    out.append((sid(k, r, c), sid(k, r + dy, c + dx), cost))
    return out


def graph(free, weight, step_cost, turn_cost) -> csr_matrix:  # type: ignore[no-untyped-def]
    """The CSR matrix of the lattice (costs are > 0 so no edge is lost as an explicit zero)."""
    n = free.size
    e = edges(free, weight, step_cost, turn_cost)
    if not e:
        return csr_matrix((n, n))
    a, b, w = zip(*e, strict=True)
    return csr_matrix((np.array(w, dtype=float), (np.array(a), np.array(b))), shape=(n, n))


def goal_states(shape3, goal_cell: int, goal_k: int) -> list[int]:  # type: ignore[no-untyped-def]
    K, H, W = shape3
    return [k * H * W + goal_cell for k in range(K) if goal_k < 0 or k == goal_k]


def best_cost(free, weight, step_cost, turn_cost, starts, goal_cell, goal_k) -> float:  # type: ignore[no-untyped-def]
    """Least cost from any start to any goal state (inf when unreachable)."""
    g = graph(free, weight, step_cost, turn_cost)
    d = dijkstra(g, indices=list(starts), min_only=True)
    return float(min(d[s] for s in goal_states(free.shape, goal_cell, goal_k)))


def reachable(free, starts) -> set[int]:  # type: ignore[no-untyped-def]
    g = graph(free, np.ones(free.shape[1:]), np.ones(free.shape[0]), 1.0)
    seen: set[int] = set()
    for s in starts:
        seen |= set(breadth_first_order(g, int(s), return_predecessors=False).tolist())
    return seen


def best_bottleneck(free, u, starts, goal_cell, goal_k) -> float:  # type: ignore[no-untyped-def]
    """The least T such that a goal is reachable using only cells with u <= T (inf when none)."""
    goals = set(goal_states(free.shape, goal_cell, goal_k))
    for T in sorted(set(u.ravel().tolist())):
        sub = free & (u <= T)[None]
        ok_starts = [s for s in starts if sub.reshape(-1)[s]]
        if ok_starts and reachable(sub, ok_starts) & goals:
            return float(T)
    return math.inf
