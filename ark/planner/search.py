"""Optimal search over a :class:`~ark.planner.lattice.LatticeSpec` (A* / Dijkstra with a binary heap).

:func:`shortest` settles states in order of cost from the start states (cost 0) plus a consistent heuristic
until a goal state is settled (or nothing is left). Its output is what the certificate needs: the settled
states, their labels and their predecessors. :func:`bottleneck` runs the same search under the (max, <=)
algebra: a state's label is the largest ``lattice.bottleneck`` value over every cell a path to it passes
through, and the least such over all paths.

Goals are any set of states (an array of state numbers). The heuristic has two layers:

* ``h2(c)``, per cell: exact costs to the nearest goal cell on the heading-free relaxation of the lattice (a
  backward A* over cells towards the start cell, run a few turn costs past it and resumed whenever the 3-D
  search's key reaches where it stopped; cells it did not settle get a consistent lower bound from its stop
  key, see :func:`_cell_heuristic`);
* ``h(k, c) = max(min_j (e_j(c) + h2(c + v_j) + turn_cost * turns(k, j)), h2(c) + turn_cost * T(k, g - c))``
  (0 on a goal cell): the cost of turning to face some legal first move (e_j its cost), then the 2-D bound;
  or the 2-D bound plus the fewest turns a path from heading k makes when its moves add up to the offset to
  the single goal cell g (:func:`turns_to_cover`; left out for several goal cells). Each is consistent
  whenever ``h2`` is (a forward move along k costs ``e_k(c)`` and ``h(k, c') >= h2(c')``, and cannot raise
  T; a turn changes ``turns`` and T by at most one), so is their maximum, and A* skips the near-tie states
  that face away from the goal or still owe turns ``h2`` cannot see. The bottleneck search uses no heuristic.

Memory grows with the states touched, not the lattice: a cell gets a slot (its K labels, heuristics,
predecessors and flags) when the search first reaches it; an untouched cell costs its slot number (int32),
the 2-D bound (float64) and its state (int8), and a goal state is one bit per cell. Forward-move
legality is read from the free space on the fly (the swept cells), so no (K, rows, cols) array is built.

Both compile with numba (``cache=True``) and release the GIL (``nogil=True``), so a replan in a background
thread does not stall the thread driving the robot.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numba
import numpy as np
import numpy.typing as npt

from ark.errors import InvalidArgument
from ark.planner.lattice import LatticeSpec, heading_angles

__all__ = ["BYTES_PER_TOUCHED_STATE", "SearchOutput", "bottleneck", "goal_states", "shortest", "uncertainty"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]
CodeArray = npt.NDArray[np.int8]
Int32Array = npt.NDArray[np.int32]
ByteArray = npt.NDArray[np.uint8]

# How each settled state was reached (the certificate's predecessor, one byte per state).
FROM_START, FROM_LOWER, FROM_HIGHER, FROM_BEHIND = -1, 0, 1, 2

# Per touched state: label (8), heuristic (8), predecessor and flag (1 + 1), heap entries (about 2 pushes of
# key 8 + state 8); per cell: its slot number (4) and the 2-D bound's state (1; its value is counted with the
# grid's). A search that floods the whole lattice needs this much.
BYTES_PER_TOUCHED_STATE = 8 + 8 + 1 + 1 + 2 * 16
BYTES_PER_CELL = 4 + 1

QUEUED, SETTLED = 1, 2
NEED_ROOM = -3  # the 3-D search stopped for more table room (see _search)
# Tables and heaps grow by GROWTH / 2 when full: 1.5 x keeps the unused room and the copy's peak small.
GROWTH = 3

# A 3-D heap entry holds the state number in its low STATE_BITS bits and a tie-break rank (the heuristic,
# quantised to TIE_LEVELS levels) above them; the rank only orders entries of equal key.
STATE_BITS = 40
STATE_MASK = (1 << STATE_BITS) - 1
TIE_LEVELS = 1 << 22

# The 2-D bound settles cells up to HEURISTIC_TURNS turns past the start cell's key, and is extended (by
# twice as much each time) whenever the 3-D search's key reaches the key F where it stopped: the lattice
# optimum exceeds the start's bound by its turns, and below F the 3-D search never expands a state in a cell
# the 2-D bound left unsettled (their bound makes every key there at least F).
HEURISTIC_TURNS = 4
NEED_H2 = -4  # the 3-D search reached the 2-D bound's stop key (see _search)
# The 2-D bound's state per cell: tentative, final but not expanded (goal cells), settled.
H2_OPEN, H2_FINAL, H2_DONE = 0, 1, 2


@numba.njit(cache=True, inline="always")
def _is_free(free: ByteArray, fk: int, r: int, c: int) -> bool:  # pragma: no cover
    """Bit c of row r of plane fk of the packed free space (see :func:`~ark.planner.lattice.pack_mask`)."""
    return bool((free[fk, r, c >> 3] >> (c & 7)) & 1)


@numba.njit(cache=True, inline="always")
def _legal(  # pragma: no cover
    free: ByteArray, kf: int, swept: IntArray, swept_n: IntArray, k: int, r: int, c: int
) -> bool:
    """The forward move out of (k, r, c) is legal: the state and every swept cell free for heading k (the bits
    past the last column are 0, so bounding columns by the bytes' width is exact)."""
    _, H, B = free.shape
    fk = k * kf
    if not _is_free(free, fk, r, c):
        return False
    for j in range(swept_n[k]):
        r2 = r + swept[k, j, 1]
        c2 = c + swept[k, j, 0]
        if r2 < 0 or r2 >= H or c2 < 0 or c2 >= 8 * B or not _is_free(free, fk, r2, c2):
            return False
    return True


@numba.njit(cache=True, inline="always")
def _goal_heads(mask: ByteArray, cells: IntArray, heads: Int32Array, v: int) -> int:  # pragma: no cover
    """The goal headings of cell v as bits (0 for most cells: one bit of ``mask`` says so)."""
    if not (mask[v >> 3] >> (v & 7)) & 1:
        return 0
    lo, hi = 0, len(cells) - 1  # v is one of the sorted cells: find it
    while lo < hi:
        mid = (lo + hi) >> 1
        if cells[mid] < v:
            lo = mid + 1
        else:
            hi = mid
    return int(heads[lo])


@numba.njit(cache=True)
def _grown(a: Any, size: int) -> Any:  # pragma: no cover (one numba specialisation per array type)
    """A copy of ``a`` with room for ``size`` entries (the rest uninitialised)."""
    out = np.empty(size, dtype=a.dtype)
    out[: len(a)] = a
    return out


@numba.njit(cache=True, inline="always")
def _push(hk: FloatArray, hs: IntArray, n: int, key: float, s: int) -> None:  # pragma: no cover
    """Add (key, s) to the heap of ``n`` entries (the caller makes room). Entries are ordered by key, then by
    ``s`` (the 3-D search packs a tie-break rank into its high bits)."""
    i = n
    while i > 0:
        parent = (i - 1) >> 1
        pk = hk[parent]
        if pk < key or (pk == key and hs[parent] <= s):
            break
        hk[i] = hk[parent]
        hs[i] = hs[parent]
        i = parent
    hk[i] = key
    hs[i] = s


@numba.njit(cache=True, inline="always")
def _pop(hk: FloatArray, hs: IntArray, n: int) -> tuple[float, int]:  # pragma: no cover
    """Remove the least entry of the heap of ``n`` entries; returns (key, state)."""
    top_k = hk[0]
    top_s = hs[0]
    n -= 1
    if n > 0:
        key = hk[n]
        s = hs[n]
        i = 0
        while True:
            child = 2 * i + 1
            if child >= n:
                break
            if child + 1 < n and (hk[child + 1] < hk[child] or (hk[child + 1] == hk[child]
                                                                and hs[child + 1] < hs[child])):
                child += 1
            ck = hk[child]
            if ck > key or (ck == key and hs[child] >= s):
                break
            hk[i] = hk[child]
            hs[i] = hs[child]
            i = child
        hk[i] = key
        hs[i] = s
    return top_k, top_s


@numba.njit(cache=True)
def _least_cost_per_cell(weight: FloatArray, step_cost: FloatArray, vectors: IntArray) -> float:  # pragma: no cover
    """The least cost of any forward move per cell of length it spans (the 2-D bound's straight-line factor)."""
    lam = np.inf
    wmin = weight.min()
    for k in range(vectors.shape[0]):
        lam = min(lam, step_cost[k] * wmin / math.sqrt(vectors[k, 0] ** 2 + vectors[k, 1] ** 2))
    return lam


@numba.njit(cache=True, inline="always")
def _h2(h: FloatArray, hstate: CodeArray, floor: float, lam: float, sr: int, sc: int, W: int,
        v: int) -> float:  # pragma: no cover
    """The 2-D bound at cell v: exact where the backward search settled it (or a goal cell), else
    ``max(0, F - lam * |v - start|)`` with F the key where that search stopped (see :func:`_cell_heuristic`)."""
    if hstate[v] != H2_OPEN:
        exact: float = h[v]
        return exact
    r = v // W
    return max(0.0, floor - lam * math.sqrt((r - sr) ** 2 + (v - r * W - sc) ** 2))


@numba.njit(cache=True, nogil=True)
def _cell_heuristic(  # pragma: no cover
    free: ByteArray,
    swept: IntArray,
    swept_n: IntArray,
    weight: FloatArray,
    step_cost: FloatArray,
    vectors: IntArray,
    goal_cells: IntArray,
    start_cell: int,
    lam: float,
    slack: float,
    h: FloatArray,
    hstate: CodeArray,
    hk: FloatArray,
    hs: IntArray,
    ctr: IntArray,
    bound_at: FloatArray,
) -> int:
    """Settle cells of the 2-D bound ``h2``: exact costs to the nearest goal cell on the heading-free relaxation.

    A* backwards from the goal cells towards the start cell over the cells, where the cell graph has an edge
    u -> u + v_k whenever the forward move along k is legal from (k, u), at that move's cost: every lattice
    path projects onto a cell path of its forward moves (turns cost >= 0), so exact distances here never
    overestimate. Its heuristic is ``lam`` times the straight-line distance (in cells) to the start cell,
    ``lam`` the least cost per cell of length of any move, so it settles only cells that can lie on a path
    to the start no dearer than the start's own distance. It stops at the first key F above ``bound_at[1]``
    (set to the start cell's key plus ``slack`` once the start cell is settled, unless the caller set it),
    keeping that entry queued so that a later call with a larger ``bound_at[1]`` resumes; ``bound_at[0]``
    gets F (inf when the queue ran dry: the cells left are unreachable). A cell it did not settle has bound
    ``max(0, F - lam * |c - start|)`` (see :func:`_h2`): every such cell has true distance at least that (A*
    settles in order of key), and the bound stays consistent with its settled neighbours (their keys are at
    most F, and a move costs at least ``lam`` per cell it spans). Goal cells keep 0.

    Resumable: returns NEED_ROOM when the heap (``hk``, ``hs``, room for every goal cell) cannot take one
    more expansion, 0 when stopped; ``ctr`` (heap entries, goals seeded) carries the state between runs.
    """
    K = vectors.shape[0]
    kf = 1 if free.shape[0] > 1 else 0
    H, W = weight.shape
    sr = start_cell // W
    sc = start_cell - sr * W
    n = ctr[0]
    if ctr[1] == 0:
        for v in goal_cells:
            h[v] = 0.0
            hstate[v] = H2_FINAL
            r = v // W
            _push(hk, hs, n, lam * math.sqrt((r - sr) ** 2 + (v - r * W - sc) ** 2), v)
            n += 1
        ctr[1] = 1
    bound = bound_at[1]
    floor = np.inf
    while n > 0:
        if n + K > len(hk):
            ctr[0] = n
            bound_at[1] = bound
            return NEED_ROOM
        key, v = _pop(hk, hs, n)
        n -= 1
        if hstate[v] == H2_DONE:
            continue
        if key > bound:
            _push(hk, hs, n, key, v)  # kept for a later, larger bound
            n += 1
            floor = key
            break
        hstate[v] = H2_DONE
        if v == start_cell and bound == np.inf:
            bound = key + slack
        d = h[v]
        r = v // W
        c = v - r * W
        for k in range(K):
            ur = r - vectors[k, 1]
            uc = c - vectors[k, 0]
            if ur < 0 or ur >= H or uc < 0 or uc >= W:
                continue
            u = ur * W + uc
            if hstate[u] == H2_DONE:
                continue
            nd = d + step_cost[k] * (weight[ur, uc] + weight[r, c]) * 0.5
            if (hstate[u] == H2_OPEN and nd < h[u]) and _legal(free, kf, swept, swept_n, k, ur, uc):
                h[u] = nd
                _push(hk, hs, n, nd + lam * math.sqrt((ur - sr) ** 2 + (uc - sc) ** 2), u)
                n += 1
    ctr[0] = n
    bound_at[0] = floor
    bound_at[1] = bound
    return 0


@numba.njit(cache=True)
def _h2_at(h: FloatArray, hstate: CodeArray, floor: float, lam: float, start_cell: int,
           W: int) -> float:  # pragma: no cover
    """The 2-D bound at the start cell (for the tie-break scale)."""
    return _h2(h, hstate, floor, lam, start_cell // W, start_cell % W, W, start_cell)


@numba.njit(cache=True, nogil=True)
def _fill_h2(h: FloatArray, hstate: CodeArray, floor: float, lam: float, start_cell: int,
             W: int) -> None:  # pragma: no cover
    """Write the bound of every cell the 2-D search left unsettled into ``h`` (the certificate's dense field)."""
    sr = start_cell // W
    sc = start_cell - sr * W
    for v in range(len(h)):
        if hstate[v] == H2_OPEN:
            h[v] = _h2(h, hstate, floor, lam, sr, sc, W, v)


@numba.njit(cache=True, inline="always")
def _sector(vectors: IntArray, angles: FloatArray, dx: int, dy: int) -> int:  # pragma: no cover
    """Where the offset (dx, dy) points: 2 j along v_j, 2 j + 1 strictly between v_j and v_(j+1), -1 for (0, 0).
    The angle picks a candidate; integer cross products settle it exactly."""
    K = vectors.shape[0]
    if dx == 0 and dy == 0:
        return -1
    phi = math.atan2(dy, dx)
    if phi < 0.0:
        phi += 2.0 * math.pi
    j = K - 1
    for i in range(1, K):
        if phi < angles[i]:
            j = i - 1
            break
    for _ in range(K):
        j2 = j + 1 if j + 1 < K else 0
        a: int = vectors[j, 0] * dy - vectors[j, 1] * dx
        if a < 0:
            j = j - 1 if j > 0 else K - 1
        elif vectors[j2, 0] * dy - vectors[j2, 1] * dx >= 0:
            j = j2
        else:
            sector: int = 2 * j if a == 0 else 2 * j + 1
            return sector
    return -1


@numba.njit(cache=True)
def _turn_bound(  # pragma: no cover
    free: ByteArray,
    kf: int,
    swept: IntArray,
    swept_n: IntArray,
    weight: FloatArray,
    step_cost: FloatArray,
    turn_cost: float,
    vectors: IntArray,
    h: FloatArray,
    hstate: CodeArray,
    floor: float,
    lam: float,
    start_cell: int,
    goal_cell: int,
    angles: FloatArray,
    turns: IntArray,
    r: int,
    c: int,
    out: FloatArray,
) -> bool:
    """``out[k] = max(min_j (e_j + h2(c + v_j) + turn_cost * turns(k, j)), h2(c) + turn_cost * T(k, goal - c))``
    at cell (r, c) (see the module docstring; ``turns[k, sector]`` is T, and ``goal_cell`` -1 leaves it out).
    Returns whether every ``h2`` it read was exact (settled), so that ``out`` never changes with F."""
    K = vectors.shape[0]
    W = weight.shape[1]
    sr = start_cell // W
    sc = start_cell - sr * W
    exact: bool = hstate[r * W + c] != H2_OPEN
    for j in range(K):
        if _legal(free, kf, swept, swept_n, j, r, c):
            r2 = r + vectors[j, 1]
            c2 = c + vectors[j, 0]
            v = r2 * W + c2
            exact = exact and hstate[v] != H2_OPEN
            out[j] = step_cost[j] * (weight[r, c] + weight[r2, c2]) * 0.5 + _h2(h, hstate, floor, lam, sr, sc, W, v)
        else:
            out[j] = np.inf
    for _ in range(2):  # min-plus distance around the heading cycle, both ways
        for i in range(1, K + 1):
            a = out[i % K]
            b = out[i - 1] + turn_cost
            if b < a:
                out[i % K] = b
        for i in range(K - 1, -2, -1):
            a = out[i % K]
            b = out[(i + 1) % K] + turn_cost
            if b < a:
                out[i % K] = b
    if goal_cell >= 0:
        gr = goal_cell // W
        sector = _sector(vectors, angles, goal_cell - gr * W - c, gr - r)
        if sector >= 0:
            here = _h2(h, hstate, floor, lam, sr, sc, W, r * W + c)
            for k in range(K):
                b = here + turn_cost * turns[k, sector]
                if b > out[k]:
                    out[k] = b
    return exact


@functools.cache
def _turn_table(headings: int) -> IntArray:
    return turns_to_cover(headings)


def turns_to_cover(headings: int) -> IntArray:
    """``T[k, sector]``: the fewest turns a path starting at heading k makes when its forward moves add up to an
    offset in ``sector`` (2 j: along v_j; 2 j + 1: strictly between v_j and v_(j+1); see :func:`_sector`).

    The headings a path faces form an arc of the heading cycle through k, and its forward moves add up to a
    point of the cone their vectors span: along v_j needs j in the arc, strictly between needs j and j + 1
    (an arc spanning more than half the cycle spans every direction, but costs more turns than either). An arc
    reaching a steps one way and b the other costs at least a + b + min(a, b) turns. Found by trying every arc.
    """
    K = headings
    out = np.zeros((K, 2 * K), dtype=np.int64)
    for k in range(K):
        for sector in range(2 * K):
            j = sector // 2
            need = {j} if sector % 2 == 0 else {j, (j + 1) % K}
            best = K * K
            for a in range(K):
                for b in range(K - a):
                    if need <= {(k + i) % K for i in range(-a, b + 1)}:
                        best = min(best, a + b + min(a, b))
            out[k, sector] = best
    return out


@numba.njit(cache=True, nogil=True)
def _search(  # pragma: no cover
    free: ByteArray,
    swept: IntArray,
    swept_n: IntArray,
    weight: FloatArray,
    cellval: FloatArray,
    step_cost: FloatArray,
    turn_cost: float,
    vectors: IntArray,
    starts: IntArray,
    gmask: ByteArray,
    gcells: IntArray,
    gheads: Int32Array,
    mode: int,
    hcell: FloatArray,
    hstate: CodeArray,
    hf: FloatArray,
    hi: IntArray,
    angles: FloatArray,
    turns: IntArray,
    cellslot: Int32Array,
    tie_scale: float,
    scell: IntArray,
    sgen: Int32Array,
    sdist: FloatArray,
    sh: FloatArray,
    spred: CodeArray,
    sflag: CodeArray,
    hk: FloatArray,
    hs: IntArray,
    ctr: IntArray,
) -> int:
    """Settle states until a goal is settled.

    Returns the goal state, -1 when none is reachable, NEED_ROOM when the slot tables (``scell``: slot ->
    cell, ``sgen``: the 2-D bound's generation its bounds were computed from, -1 when they were exact; labels
    ``sdist``, bounds ``sh``, predecessors ``spred``, flags ``sflag``, flat over ``slot * K + k``) or the heap
    (``hk``, ``hs``) could not take one more expansion, or NEED_H2 when the next key reached the 2-D bound's
    stop key F: the caller grows the tables or extends the 2-D bound and calls again, and the search resumes
    where it stopped (``ctr``: heap entries, slots used, states settled, starts offered, generation). The
    tables are arguments, never reassigned here, so the compiled loop keeps no reference counting of its own.

    mode 0: additive costs, ordered by g + h (A*; ``hcell``, ``hstate``, ``hf`` = (F, lam, the key that
    reached F) and ``hi`` =
    (start cell, goal cell or -1) give the 2-D bound, turned heading-aware per touched cell by
    :func:`_turn_bound`); mode 1: bottleneck labels (the max of ``cellval`` over every visited cell), no
    heuristic. Lazy deletion: an improved label pushes a new heap entry and stale entries are skipped when
    popped. Extending the 2-D bound only raises it (settled cells get their exact value, the others a larger
    F), and the raised bound is consistent too; a popped state whose cell's bounds are older than the
    generation is re-bounded and, if its key rose, pushed again, so every state is settled in order of its
    current key, with its exact label. Among equal keys the state of least heuristic (the deepest) comes
    first: its rank ``h * tie_scale`` sits in the heap entry's bits above ``STATE_BITS``, so on a plateau of
    ties (``steps``, unit costs) the search runs down to the goal instead of settling the plateau.
    """
    K = vectors.shape[0]
    kf = 1 if free.shape[0] > 1 else 0
    H, W = weight.shape
    HW = H * W
    n = ctr[0]
    used = ctr[1]
    count = ctr[2]
    si = ctr[3]
    gen = ctr[4]
    floor = hf[0]
    lam = hf[1]
    start_cell = hi[0]
    goal_cell = hi[1]
    n_starts = len(starts)
    k = 0
    r = 0
    c = 0
    d = 0.0
    # The start states are offered first (one "move" each, code FROM_START), then settled states are expanded
    # (turn down, turn up, forward): one relaxation below serves both.
    while si < n_starts or n > 0:
        if used + 3 > len(scell) or n + 4 > len(hk):
            ctr[0], ctr[1], ctr[2], ctr[3] = n, used, count, si
            return NEED_ROOM
        if si < n_starts:
            moves = 1
        else:
            key, s = _pop(hk, hs, n)
            n -= 1
            st = s & STATE_MASK
            k = st // HW
            cell = st - k * HW
            slot = cellslot[cell]
            idx = slot * K + k
            if sflag[idx] == SETTLED:
                continue
            if mode == 0:
                if key >= floor and floor < np.inf:  # the 2-D bound is weak from here on: extend it first
                    _push(hk, hs, n, key, s)
                    n += 1
                    hf[2] = key
                    ctr[0], ctr[1], ctr[2], ctr[3] = n, used, count, si
                    return NEED_H2
                if sgen[slot] >= 0 and sgen[slot] < gen and not _goal_heads(gmask, gcells, gheads, cell):
                    base = slot * K
                    exact = _turn_bound(free, kf, swept, swept_n, weight, step_cost, turn_cost, vectors, hcell,
                                        hstate, floor, lam, start_cell, goal_cell, angles, turns, cell // W,
                                        cell % W, sh[base : base + K])
                    sgen[slot] = -1 if exact else gen
                fresh = sdist[idx] + sh[idx]
                if fresh > key:
                    _push(hk, hs, n, fresh, (min(int(sh[idx] * tie_scale), TIE_LEVELS - 1) << STATE_BITS) | st)
                    n += 1
                    continue
            sflag[idx] = SETTLED
            count += 1
            if (_goal_heads(gmask, gcells, gheads, cell) >> k) & 1:
                ctr[0], ctr[1], ctr[2], ctr[3] = n, used, count, si
                return st
            d = sdist[idx]
            r = cell // W
            c = cell - r * W
            moves = 3
        for m in range(moves):
            if moves == 1:
                t = starts[si]
                si += 1
                k2 = t // HW
                cell2 = t - k2 * HW
                nd = cellval[cell2 // W, cell2 % W] if mode == 1 else 0.0
                code = FROM_START
            elif m < 2:  # rotations: m 0 turns to k - 1 (reached "from k + 1", code 1), m 1 to k + 1 (code 0)
                k2 = (k - 1 if k > 0 else K - 1) if m == 0 else (k + 1 if k + 1 < K else 0)
                if not _is_free(free, k2 * kf, r, c):
                    continue
                cell2 = r * W + c
                code = 1 - m
                nd = d + turn_cost if mode == 0 else d
            else:  # forward
                if not _legal(free, kf, swept, swept_n, k, r, c):
                    continue
                k2 = k
                r2 = r + vectors[k, 1]
                c2 = c + vectors[k, 0]
                cell2 = r2 * W + c2
                code = FROM_BEHIND
                if mode == 0:
                    nd = d + step_cost[k] * (weight[r, c] + weight[r2, c2]) * 0.5
                else:
                    nd = d
                    for j in range(swept_n[k]):
                        v = cellval[r + swept[k, j, 1], c + swept[k, j, 0]]
                        if v > nd:
                            nd = v
            # relax: give the cell a slot when first reached, then offer the label
            slot = cellslot[cell2]
            if slot < 0:
                slot = used
                used += 1
                cellslot[cell2] = slot
                scell[slot] = cell2
                base = slot * K
                for j in range(K):
                    sdist[base + j] = np.inf
                    sflag[base + j] = 0
                    spred[base + j] = FROM_START
                sgen[slot] = -1
                if mode == 0 and not _goal_heads(gmask, gcells, gheads, cell2):
                    exact = _turn_bound(free, kf, swept, swept_n, weight, step_cost, turn_cost, vectors, hcell,
                                        hstate, floor, lam, start_cell, goal_cell, angles, turns, cell2 // W,
                                        cell2 % W, sh[base : base + K])
                    if not exact:
                        sgen[slot] = gen
                else:
                    for j in range(K):
                        sh[base + j] = 0.0
            idx2 = slot * K + k2
            if sflag[idx2] == SETTLED or not nd < sdist[idx2]:
                continue
            sdist[idx2] = nd
            spred[idx2] = code
            sflag[idx2] = QUEUED
            hv = sh[idx2]
            _push(hk, hs, n, nd + hv, (min(int(hv * tie_scale), TIE_LEVELS - 1) << STATE_BITS) | (k2 * HW + cell2))
            n += 1
    ctr[0], ctr[1], ctr[2], ctr[3] = n, used, count, si
    return -1


class SearchOutput:
    """What a search leaves behind: the settled states with labels and predecessor moves, the goal reached.

    ``states``, ``labels`` and ``pred`` are aligned (one entry per settled state); ``pred[i]`` says how
    ``states[i]`` was reached: -1 a start, 0 by turning from heading k - 1, 1 from k + 1, 2 by a forward move
    from the cell one vector behind. ``heuristic`` is the per-cell bound ``h2`` (rows, cols).
    """

    __slots__ = ("_flat", "_flat_pred", "_slot", "goal", "heuristic", "labels", "lattice", "n_settled", "pred",
                 "states")

    def __init__(
        self,
        lattice: LatticeSpec,
        goal: int,
        n_settled: int,
        used: int,
        scell: IntArray,
        sdist: FloatArray,
        spred: CodeArray,
        sflag: CodeArray,
        cellslot: Int32Array,
        heuristic: FloatArray,
    ) -> None:
        K = lattice.headings
        HW = lattice.shape[0] * lattice.shape[1]
        idx = np.flatnonzero(sflag[: used * K] == SETTLED)
        self.states: IntArray = (idx % K) * HW + scell[idx // K]
        self.labels: FloatArray = sdist[idx]
        self.pred: CodeArray = spred[idx]
        self._slot = cellslot
        self._flat = sdist
        self._flat_pred = spred
        self.heuristic = heuristic
        self.lattice = lattice
        self.goal = goal
        self.n_settled = n_settled

    @property
    def settled(self) -> BoolArray:
        """The settled set as a mask over all states (allocates the whole lattice: for small lattices)."""
        mask = np.zeros(self.lattice.n_states, dtype=bool)
        mask[self.states] = True
        return mask

    def dense_labels(self) -> FloatArray:
        """Labels over all states, ``inf`` where not settled (allocates the whole lattice: for small lattices)."""
        out = np.full(self.lattice.n_states, np.inf)
        out[self.states] = self.labels
        return out

    def dense_pred(self) -> CodeArray:
        """Predecessor codes over all states (-1 where not settled)."""
        out = np.full(self.lattice.n_states, FROM_START, dtype=np.int8)
        out[self.states] = self.pred
        return out

    def label(self, state: int) -> float:
        """The label of a settled state."""
        return float(self._flat[self._index(state)])

    def _index(self, state: int) -> int:
        HW = self.lattice.shape[0] * self.lattice.shape[1]
        return int(self._slot[state % HW]) * self.lattice.headings + state // HW

    def path(self) -> IntArray:
        """The states from a start to the goal (empty when no goal was reached)."""
        if self.goal < 0:
            return np.zeros(0, dtype=np.int64)
        K = self.lattice.headings
        H, W = self.lattice.shape
        out = [self.goal]
        while (code := int(self._flat_pred[self._index(out[-1])])) >= 0:
            k, cell = divmod(out[-1], H * W)
            r, c = divmod(cell, W)
            if code == FROM_LOWER:
                k = (k - 1) % K
            elif code == FROM_HIGHER:
                k = (k + 1) % K
            else:
                c, r = c - int(self.lattice.vectors[k, 0]), r - int(self.lattice.vectors[k, 1])
            out.append((k * H + r) * W + c)
        return np.array(out[::-1], dtype=np.int64)


def goal_states(lattice: LatticeSpec, goal_cell: int, goal_k: int = -1) -> IntArray:
    """The goal states of one cell: every heading (``goal_k`` -1) or one."""
    hw = lattice.shape[0] * lattice.shape[1]
    heads = range(lattice.headings) if goal_k < 0 else (goal_k,)
    return np.array([k * hw + goal_cell for k in heads], dtype=np.int64)


def _goal_mask(lattice: LatticeSpec, goals: IntArray) -> tuple[ByteArray, IntArray, Int32Array]:
    """The goal states as a bit per cell (``mask``), the goal cells in order and each one's headings as bits."""
    hw = lattice.shape[0] * lattice.shape[1]
    goals = np.asarray(goals, dtype=np.int64)
    cells, where = np.unique(goals % hw, return_inverse=True)
    heads = np.zeros(len(cells), dtype=np.int32)
    np.bitwise_or.at(heads, where, (np.int32(1) << (goals // hw)).astype(np.int32))
    mask = np.zeros((hw + 7) // 8, dtype=np.uint8)
    np.bitwise_or.at(mask, cells >> 3, (np.uint8(1) << (cells & 7)).astype(np.uint8))
    return mask, cells, heads


def _run(lattice: LatticeSpec, starts: IntArray, goals: IntArray, mode: int) -> SearchOutput:
    H, W = lattice.shape
    K = lattice.headings
    if K > 31:
        raise InvalidArgument("the search packs a cell's goal headings in 32 bits: at most 31 headings")
    if lattice.n_states > STATE_MASK:
        raise InvalidArgument(f"{lattice.n_states} states is more than the search's {STATE_BITS}-bit state numbers")
    gmask, gcells, gheads = _goal_mask(lattice, goals)
    cellval = lattice.bottleneck if mode == 1 and lattice.bottleneck is not None else lattice.weight
    starts = np.asarray(starts, dtype=np.int64)
    heuristic = mode == 0 and len(starts) > 0
    # the 2-D bound: values, state per cell, heap and counters (see _cell_heuristic)
    hcell = np.full(H * W if heuristic else 1, np.inf if heuristic else 0.0)
    hstate = np.full(H * W if heuristic else 1, H2_DONE, dtype=np.int8)
    size = max(1024, 2 * len(gcells) + 2 * K)
    h2k, h2s = np.empty(size), np.empty(size, dtype=np.int64)
    h2ctr, bound_at = np.zeros(2, dtype=np.int64), np.array([np.inf, np.inf])
    lam = _least_cost_per_cell(lattice.weight, lattice.step_cost, lattice.vectors)
    slack = HEURISTIC_TURNS * float(lattice.turn_cost)
    start_cell = int(starts[0]) % (H * W) if len(starts) else 0

    def extend_h2() -> None:
        nonlocal h2k, h2s
        while _cell_heuristic(lattice.free_bits, lattice.swept, lattice.swept_n, lattice.weight, lattice.step_cost,
                              lattice.vectors, gcells, start_cell, lam, slack, hcell, hstate, h2k, h2s, h2ctr,
                              bound_at) == NEED_ROOM:
            h2k, h2s = _grown(h2k, GROWTH * len(h2k) // 2), _grown(h2s, GROWTH * len(h2s) // 2)

    if heuristic:
        hstate[:] = H2_OPEN
        extend_h2()
    hf = np.array([bound_at[0], lam, 0.0])
    hi = np.array([start_cell, int(gcells[0]) if len(gcells) == 1 else -1], dtype=np.int64)
    angles, turns = heading_angles(K), _turn_table(K)
    cellslot = np.full(H * W, -1, dtype=np.int32)
    top = _h2_at(hcell, hstate, float(hf[0]), lam, start_cell, W) if heuristic else 0.0
    top += K * float(lattice.turn_cost) + 2 * slack
    tie_scale = (TIE_LEVELS - 1) / top if math.isfinite(top) and top > 0 else 0.0
    scell, sgen = np.empty(1024, dtype=np.int64), np.empty(1024, dtype=np.int32)
    sdist, sh = np.empty(1024 * K), np.empty(1024 * K)
    spred, sflag = np.empty(1024 * K, dtype=np.int8), np.empty(1024 * K, dtype=np.int8)
    hk, hs = np.empty(1024), np.empty(1024, dtype=np.int64)
    ctr = np.zeros(5, dtype=np.int64)
    while True:
        goal = _search(
            lattice.free_bits, lattice.swept, lattice.swept_n, lattice.weight, cellval, lattice.step_cost,
            float(lattice.turn_cost), lattice.vectors, starts, gmask, gcells, gheads, mode, hcell, hstate, hf, hi,
            angles, turns, cellslot, tie_scale, scell, sgen, sdist, sh, spred, sflag, hk, hs, ctr,
        )
        if goal == NEED_H2:  # raise the 2-D bound's stop key past the search's key, by twice the last step
            slack *= 2
            bound_at[1] = max(bound_at[0], hf[2]) + slack
            extend_h2()
            hf[0] = bound_at[0]
            ctr[4] += 1
            continue
        if goal != NEED_ROOM:
            break
        if ctr[1] + 3 > len(scell):  # grow the slot tables
            room = GROWTH * len(scell) // 2
            scell, sgen = _grown(scell, room), _grown(sgen, room)
            sdist, sh = _grown(sdist, room * K), _grown(sh, room * K)
            spred, sflag = _grown(spred, room * K), _grown(sflag, room * K)
        if ctr[0] + 4 > len(hk):
            hk, hs = _grown(hk, GROWTH * len(hk) // 2), _grown(hs, GROWTH * len(hs) // 2)
    if heuristic:
        _fill_h2(hcell, hstate, float(hf[0]), lam, start_cell, W)
    else:
        hcell = np.zeros(H * W)
    count, used = int(ctr[2]), int(ctr[1])
    return SearchOutput(lattice, int(goal), int(count), int(used), scell, sdist, spred, sflag, cellslot,
                        hcell.reshape(H, W))


def shortest(lattice: LatticeSpec, starts: IntArray, goal_cell: int, goal_k: int = -1, *,
             goals: IntArray | None = None) -> SearchOutput:
    """Least-cost search from ``starts`` (all at cost 0) to the cell ``goal_cell`` (heading ``goal_k``, -1 any),
    or to any of the states ``goals`` when given."""
    return _run(lattice, starts, goal_states(lattice, goal_cell, goal_k) if goals is None else goals, 0)


def bottleneck(lattice: LatticeSpec, starts: IntArray, goal_cell: int, goal_k: int = -1, *,
               goals: IntArray | None = None) -> SearchOutput:
    """Minimax search: the least possible maximum of ``lattice.bottleneck`` over the cells of a path."""
    if lattice.bottleneck is None:
        raise ValueError("bottleneck search needs lattice.bottleneck")
    return _run(lattice, starts, goal_states(lattice, goal_cell, goal_k) if goals is None else goals, 1)


def uncertainty(
    lattice: LatticeSpec, starts: IntArray, goal_cell: int, goal_k: int = -1
) -> tuple[SearchOutput, float | None, IntArray | None]:
    """The ``uncertainty`` metric's two phases: the least bottleneck ``B*``, then the cheapest path within it.

    Returns ``(output, B*, below)``: ``below`` is the set of states (state numbers) reachable through cells
    with value < B* (the lower-bound half of the certificate). When no goal is reachable, ``output`` is the
    bottleneck search's (its settled set is the reached set) and ``B*`` and ``below`` are None.
    """
    first = bottleneck(lattice, starts, goal_cell, goal_k)
    if first.goal < 0:
        return first, None, None
    limit = first.label(first.goal)
    # Dijkstra settles every state whose label is below the goal's before the goal itself.
    below = first.states[first.labels < limit]
    return shortest(lattice.restricted(limit, strict=False), starts, goal_cell, goal_k), limit, below
