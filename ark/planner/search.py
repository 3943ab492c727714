"""Optimal search over a :class:`~ark.planner.lattice.LatticeSpec` (A* / Dijkstra with an indexed binary heap).

:func:`shortest` settles states in order of cost from the start states (cost 0) plus a consistent per-cell
heuristic (A*: exact costs to the goal on the heading-free relaxation of the lattice, see
:func:`_cell_heuristic`) until a goal state is settled (or nothing is left). Its output is
what the certificate needs: the labels of the settled states (``inf`` elsewhere) and their predecessors.
:func:`bottleneck` runs the same search under the (max, <=) algebra: a state's label is the largest
``lattice.bottleneck`` value over every cell a path to it passes through, and the least such over all paths.

Both compile with numba (``cache=True``): one signature each, so the first call in a fresh cache pays for the
compile once and later runs load it from disk. The kernels release the GIL (``nogil=True``), so a replan in a
background thread does not stall the thread driving the robot.
"""

from __future__ import annotations

import numba
import numpy as np
import numpy.typing as npt

from ark.errors import InvalidArgument
from ark.planner.lattice import LatticeSpec, forward_legal, state_index, state_parts, swept_max

__all__ = ["SearchOutput", "bottleneck", "shortest", "uncertainty"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]
CodeArray = npt.NDArray[np.int8]
Int32Array = npt.NDArray[np.int32]

# How each settled state was reached (the certificate's predecessor, one byte per state).
FROM_START, FROM_LOWER, FROM_HIGHER, FROM_BEHIND = -1, 0, 1, 2


@numba.njit(cache=True, inline="always")
def _sift_up(hk: FloatArray, hs: Int32Array, pos: Int32Array, i: int) -> None:  # pragma: no cover
    key = hk[i]
    s = hs[i]
    while i > 0:
        parent = (i - 1) >> 1
        if hk[parent] <= key:
            break
        hk[i] = hk[parent]
        hs[i] = hs[parent]
        pos[hs[i]] = i
        i = parent
    hk[i] = key
    hs[i] = s
    pos[s] = i


@numba.njit(cache=True, inline="always")
def _sift_down(hk: FloatArray, hs: Int32Array, pos: Int32Array, i: int, n: int) -> None:  # pragma: no cover
    key = hk[i]
    s = hs[i]
    while True:
        child = 2 * i + 1
        if child >= n:
            break
        if child + 1 < n and hk[child + 1] < hk[child]:
            child += 1
        if hk[child] >= key:
            break
        hk[i] = hk[child]
        hs[i] = hs[child]
        pos[hs[i]] = i
        i = child
    hk[i] = key
    hs[i] = s
    pos[s] = i


@numba.njit(cache=True, nogil=True)
def _cell_heuristic(  # pragma: no cover
    forward: BoolArray,
    weight: FloatArray,
    step_cost: FloatArray,
    vectors: IntArray,
    goal_cell: int,
    start_cell: int,
    h: FloatArray,
) -> None:
    """Fill ``h`` (cells, inf on entry) with a consistent lower bound on the cost from each cell to the goal.

    Dijkstra backwards from the goal over the cells, where the cell graph has an edge u -> u + v_k whenever the
    forward move along k is legal from some state (k, u), at that move's cost: every lattice path projects onto
    a cell path of its forward moves (turns cost >= 0), so exact distances here never overestimate. The search
    stops once the start cell is settled; cells not settled by then get the last settled distance, which is
    still a lower bound (Dijkstra settles in order) and keeps h consistent.
    """
    K, H, W = forward.shape
    n_cells = H * W
    pos = np.full(n_cells, -1, dtype=np.int32)
    hk = np.empty(n_cells, dtype=np.float64)
    hs = np.empty(n_cells, dtype=np.int32)
    h[goal_cell] = 0.0
    hk[0] = 0.0
    hs[0] = goal_cell
    pos[goal_cell] = 0
    n = 1
    last = 0.0
    stopped = False
    while n > 0:
        v = hs[0]
        d = hk[0]
        n -= 1
        if n > 0:
            hk[0] = hk[n]
            hs[0] = hs[n]
            pos[hs[0]] = 0
            _sift_down(hk, hs, pos, 0, n)
        pos[v] = -2
        last = d
        if v == start_cell:
            stopped = True
            break
        r = v // W
        c = v - r * W
        for k in range(K):
            ur = r - vectors[k, 1]
            uc = c - vectors[k, 0]
            if ur < 0 or ur >= H or uc < 0 or uc >= W or not forward[k, ur, uc]:
                continue
            u = ur * W + uc
            p = pos[u]
            if p == -2:
                continue
            nd = d + step_cost[k] * (weight[ur, uc] + weight[r, c]) * 0.5
            if p == -1:
                h[u] = nd
                hk[n] = nd
                hs[n] = u
                pos[u] = n
                n += 1
                _sift_up(hk, hs, pos, n - 1)
            elif nd < h[u]:
                h[u] = nd
                hk[p] = nd
                _sift_up(hk, hs, pos, p)
    if stopped:
        for u in range(n_cells):
            if pos[u] != -2:
                h[u] = last


@numba.njit(cache=True, nogil=True)
def _dijkstra(  # pragma: no cover
    free: BoolArray,
    forward: BoolArray,
    weight: FloatArray,
    cellval: FloatArray,
    fwdval: FloatArray,
    step_cost: FloatArray,
    turn_cost: float,
    vectors: IntArray,
    starts: IntArray,
    goal_cell: int,
    goal_k: int,
    mode: int,
    hcell: FloatArray,
    dist: FloatArray,
    pred: CodeArray,
    settled: BoolArray,
) -> tuple[int, int]:
    """Settle states until a goal is settled; returns (goal state or -1, number settled).

    ``forward[k, r, c]`` says whether the forward move out of (k, r, c) is legal. mode 0: additive costs,
    ordered by g + h (A*) with the consistent per-cell heuristic ``hcell``; mode 1: bottleneck labels (max of
    ``cellval`` over every visited cell; ``fwdval[k, r, c]`` is its max over the move's swept cells), with
    ``hcell`` all zero.
    """
    K, H, W = free.shape
    HW = H * W
    n_states = K * HW
    # heap slot of a queued state (-1 never queued, -2 settled); int32 halves the memory traffic
    pos = np.full(n_states, -1, dtype=np.int32)
    hk = np.empty(n_states, dtype=np.float64)
    hs = np.empty(n_states, dtype=np.int32)
    n = 0
    for s in starts:
        key = cellval[(s % HW) // W, s % W] if mode == 1 else 0.0
        if pos[s] == -1:
            dist[s] = key
            pred[s] = FROM_START
            hk[n] = key
            hs[n] = s
            pos[s] = n
            n += 1
            _sift_up(hk, hs, pos, n - 1)
    count = 0
    while n > 0:
        s = hs[0]
        d = dist[s]
        n -= 1
        if n > 0:
            hk[0] = hk[n]
            hs[0] = hs[n]
            pos[hs[0]] = 0
            _sift_down(hk, hs, pos, 0, n)
        pos[s] = -2
        settled[s] = True
        count += 1
        k = s // HW
        cell = s - k * HW
        r = cell // W
        c = cell - r * W
        if cell == goal_cell and (goal_k < 0 or k == goal_k):
            for i in range(n):  # queued but unsettled labels are not certified: clear them
                dist[hs[i]] = np.inf
            return s, count
        for m in range(3):
            if m < 2:  # rotations: m 0 turns to k - 1 (reached "from k + 1", code 1), m 1 to k + 1 (code 0)
                k2 = (k - 1 if k > 0 else K - 1) if m == 0 else (k + 1 if k + 1 < K else 0)
                if not free[k2, r, c]:
                    continue
                r2 = r
                c2 = c
                code = 1 - m
                nd = d + turn_cost if mode == 0 else d
            else:  # forward
                if not forward[k, r, c]:
                    continue
                k2 = k
                r2 = r + vectors[k, 1]
                c2 = c + vectors[k, 0]
                code = 2
                nd = d + step_cost[k] * (weight[r, c] + weight[r2, c2]) * 0.5 if mode == 0 else max(d, fwdval[k, r, c])
            t = (k2 * H + r2) * W + c2
            p = pos[t]
            if p == -2:
                continue
            if p == -1:
                dist[t] = nd
                pred[t] = code
                hk[n] = nd + hcell[r2, c2]
                hs[n] = t
                pos[t] = n
                n += 1
                _sift_up(hk, hs, pos, n - 1)
            elif nd < dist[t]:
                hk[p] -= dist[t] - nd  # same h: lower the key by the improvement
                dist[t] = nd
                pred[t] = code
                _sift_up(hk, hs, pos, p)
    return -1, count


class SearchOutput:
    """What a search leaves behind: labels (``inf`` where not settled), predecessor moves, the goal reached.

    ``pred[s]`` says how s was reached: -1 a start, 0 by turning from heading k - 1, 1 from k + 1,
    2 by a forward move from the cell one vector behind.
    """

    __slots__ = ("goal", "heuristic", "labels", "lattice", "n_settled", "pred", "settled")

    def __init__(
        self,
        lattice: LatticeSpec,
        labels: FloatArray,
        pred: CodeArray,
        settled: BoolArray,
        goal: int,
        n_settled: int,
        heuristic: FloatArray,
    ) -> None:
        self.heuristic = heuristic
        self.lattice = lattice
        self.labels = labels
        self.pred = pred
        self.settled = settled
        self.goal = goal
        self.n_settled = n_settled

    def path(self) -> IntArray:
        """The states from a start to the goal (empty when no goal was reached)."""
        if self.goal < 0:
            return np.zeros(0, dtype=np.int64)
        K = self.lattice.headings
        shape = self.lattice.shape
        out = [self.goal]
        while self.pred[out[-1]] >= 0:
            code = int(self.pred[out[-1]])
            k, r, c = state_parts(out[-1], shape)
            if code == FROM_LOWER:
                k = (k - 1) % K
            elif code == FROM_HIGHER:
                k = (k + 1) % K
            else:
                c, r = c - int(self.lattice.vectors[k, 0]), r - int(self.lattice.vectors[k, 1])
            out.append(state_index(k, r, c, shape))
        return np.array(out[::-1], dtype=np.int64)


def _run(lattice: LatticeSpec, starts: IntArray, goal_cell: int, goal_k: int, mode: int) -> SearchOutput:
    n = lattice.n_states
    if n >= 2**31:
        raise InvalidArgument(f"{n} states is more than the search's 32-bit heap can index: use a coarser grid")
    dist = np.full(n, np.inf)
    pred = np.full(n, FROM_START, dtype=np.int8)
    settled = np.zeros(n, dtype=bool)
    if mode == 1 and lattice.bottleneck is not None:
        cellval = lattice.bottleneck
        fwdval = swept_max(cellval, lattice.swept, lattice.swept_n)
    else:
        cellval, fwdval = lattice.weight, np.zeros((1, 1, 1))
    forward = forward_legal(lattice.free, lattice.swept, lattice.swept_n)
    hcell = np.zeros(lattice.shape)
    if mode == 0 and len(starts):
        hcell = np.full(lattice.shape, np.inf)
        start_cell = int(starts[0]) % (lattice.shape[0] * lattice.shape[1])
        _cell_heuristic(
            forward, lattice.weight, lattice.step_cost, lattice.vectors, int(goal_cell), start_cell, hcell.reshape(-1)
        )
    goal, count = _dijkstra(
        lattice.free,
        forward,
        lattice.weight,
        cellval,
        fwdval,
        lattice.step_cost,
        float(lattice.turn_cost),
        lattice.vectors,
        np.asarray(starts, dtype=np.int64),
        int(goal_cell),
        int(goal_k),
        mode,
        hcell,
        dist,
        pred,
        settled,
    )
    return SearchOutput(lattice, dist, pred, settled, int(goal), int(count), hcell)


def shortest(lattice: LatticeSpec, starts: IntArray, goal_cell: int, goal_k: int = -1) -> SearchOutput:
    """Least-cost search from ``starts`` (all at cost 0) to the cell ``goal_cell`` (heading ``goal_k``, -1 any)."""
    return _run(lattice, starts, goal_cell, goal_k, 0)


def bottleneck(lattice: LatticeSpec, starts: IntArray, goal_cell: int, goal_k: int = -1) -> SearchOutput:
    """Minimax search: the least possible maximum of ``lattice.bottleneck`` over the cells of a path."""
    if lattice.bottleneck is None:
        raise ValueError("bottleneck search needs lattice.bottleneck")
    return _run(lattice, starts, goal_cell, goal_k, 1)


def uncertainty(
    lattice: LatticeSpec, starts: IntArray, goal_cell: int, goal_k: int = -1
) -> tuple[SearchOutput, float | None, BoolArray | None]:
    """The ``uncertainty`` metric's two phases: the least bottleneck ``B*``, then the cheapest path within it.

    Returns ``(output, B*, below)``: ``below`` is the set of states reachable through cells with value < B*
    (the lower-bound half of the certificate). When no goal is reachable, ``output`` is the bottleneck
    search's (its settled set is the reached set) and ``B*`` and ``below`` are None.
    """
    first = bottleneck(lattice, starts, goal_cell, goal_k)
    if first.goal < 0:
        return first, None, None
    limit = float(first.labels[first.goal])
    # Dijkstra settles every state whose label is below the goal's before the goal itself.
    below = first.settled & (first.labels < limit)
    return shortest(lattice.restricted(limit, strict=False), starts, goal_cell, goal_k), limit, below
