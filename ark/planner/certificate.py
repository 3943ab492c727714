"""Certificates and their independent checker (this module deliberately shares no code with the search).

A plan's certificate lists the labelled (settled) states with their distance labels and predecessors.
:func:`check` re-derives every edge of the lattice from the :class:`~ark.planner.lattice.LatticeSpec` arrays
(the move rules are re-implemented here on purpose, so a bug in the search cannot vouch for itself) and
verifies, touching the labelled states, their moves and the cells' heuristic only:

1. every labelled state is a free state, listed once; every start state is labelled 0, or unlabelled with
   its heuristic bound already ``>= d*`` (labels are then >= 0 and not NaN: a tight predecessor chain from a
   start with label 0 and costs >= 0 admits nothing else, and NaN fails ``d(u) < d(v)``);
2. every labelled non-start state has a predecessor that is labelled, a legal move away and tight
   (``d(v) = d(u) + c(u, v)``, with ``d(u) < d(v)``, so predecessor chains end at a start);
3. for every legal move u -> v out of a labelled state: ``d(v) <= d(u) + c`` when v is labelled, and
   ``d(u) + c + h(v) >= d*`` when it is not (``d*`` = the least label of a goal state);
4. the returned path starts at a start, ends at a goal state with label ``d*``, and every step is legal and tight.

The heuristic: the certificate carries a per-cell field ``h2``, checked here to be consistent (``h2 >= 0``,
``h2 = 0`` on goal cells, ``h2(u) <= c + h2(v)`` on every legal forward move; only moves with
``h2(u) > h2(v)`` need their legality looked up). The checker then derives the heading-aware bound itself:
``h(k, c) = 0`` on a goal cell, else ``min_j (e_j(c) + h2(c + v_j) + turn_cost * turns(k, j))`` over the
headings j whose forward move out of c is legal (``e_j`` its cost). ``h`` is consistent: a forward move along
k costs ``e_k(c) = h_k(c) - h2(c') >= h(k, c) - h(k, c')`` since ``h(k, c') >= h2(c')`` (every term is, by the
consistency of ``h2``), and a turn changes ``turns`` by one; so ``h`` never overestimates the cost to a goal.
With a single goal cell g it also takes the larger of that and ``h2(c) + turn_cost * T(k, g - c)``, where
``T(k, d)`` is the fewest turns a path starting at heading k makes when its forward moves add up to the offset
d: the headings a path faces form an arc of the heading cycle through k, its moves add up to a point of the
cone their vectors span, so the arc must reach the heading along d, or both headings around it (an arc of
more than half the cycle costs more turns than either). Every path from (k, c) drives at least ``h2(c)`` and
turns at least T times, so the sum is a lower bound; it is consistent: a turn changes T by at most one, and a
forward move along k changes ``h2`` by at most its cost and cannot raise T (an arc through k whose cone holds
d - v_k holds d). The larger of two consistent bounds is consistent.

Together these prove that no path reaches any goal state for less than ``d*`` (a path either stays in the
labelled set, where labels are lower bounds, or leaves it through an edge after which even the heuristic
bound to the goal brings it to ``>= d*``).

For "no path", the certificate is the reached set R: it contains every start state, is closed under legal
moves, and contains no goal state, so no sequence of moves reaches a goal. For a start or goal in collision
or outside the map, the certificate names the cell and the checker confirms that no allowed state is free
there (or that the cell is outside the grid).

The ``uncertainty`` metric's optimum is a bottleneck value ``B*`` followed by the least cost among paths whose
cells all have ``u <= B*``. Its certificate adds the set of states reachable through cells with ``u < B*``
only; checking that this set is closed (in the lattice restricted to ``u < B*``) and excludes every goal state
proves no path has a bottleneck below ``B*``; the label certificate, checked on the lattice restricted to
``u <= B*``, proves the path is the cheapest among those achieving ``B*``.

Labels, predecessors and state sets are stored compactly (one entry per labelled state); dense arrays over
the whole lattice (``inf`` / ``False`` where unlabelled) are accepted too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from ark.planner.lattice import LatticeSpec

__all__ = ["CONDITIONS", "Certificate", "Verdict", "check", "path_cost"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]
CodeArray = npt.NDArray[np.int8]
Int32Array = npt.NDArray[np.int32]
ByteArray = npt.NDArray[np.uint8]

# Every condition the checker enforces, by code (kernels return the code of the first that fails).
CONDITIONS = {
    1: "a labelled state is not free",
    2: "a start state is neither labelled 0 nor bounded away from the goal's cost",
    3: "a labelled state has no legal labelled predecessor",
    4: "a predecessor is not tight",
    5: "the triangle inequality fails on a move between labelled states",
    6: "a move leaves the labelled set for less than the goal's cost",
    8: "a reached state is not free",
    9: "the reached set is not closed under a legal move",
    10: "the reached set contains a goal state",
    11: "a state is listed twice or lies outside the lattice",
    12: "the heuristic is missing, misshapen, negative or not a number",
    13: "the heuristic is not 0 on a goal cell",
    14: "the heuristic is not consistent",
    15: "the path does not run from a start state to a goal state",
    16: "the path takes an illegal move",
    17: "the path is not tight",
    18: "the path's cost is not the least goal label",
    20: "the reached set does not contain every start state",
}


# Kernels take decoded (k, row, col) triples: 64-bit integer division costs more than the rest of a move check.


@numba.njit(cache=True, inline="always")
def _bit(free: ByteArray, fk: int, r: int, c: int) -> bool:  # pragma: no cover
    """The checker's reading of the packed free space: bit ``c & 7`` of byte ``c >> 3`` of row r, plane fk."""
    return bool((free[fk, r, c >> 3] >> (c & 7)) & 1)


@numba.njit(cache=True, inline="always")
def _fwd(free: ByteArray, swept: IntArray, swept_n: IntArray, k: int, r: int, c: int) -> bool:  # pragma: no cover
    """The checker's own forward-move rule: the state and every cell the move sweeps are free for heading k
    (``free`` is (K, H, bytes) bits, or (1, H, bytes) when shared by every heading); off the grid is blocked
    (the bits past the last column are 0, so bounding columns by the bytes' width is exact)."""
    Kf, H, B = free.shape
    fk = k if Kf > 1 else 0
    if not _bit(free, fk, r, c):
        return False
    for j in range(swept_n[k]):
        rr = r + swept[k, j, 1]
        cc = c + swept[k, j, 0]
        if not (0 <= rr < H and 0 <= cc < 8 * B) or not _bit(free, fk, rr, cc):
            return False
    return True


@numba.njit(cache=True, inline="always")
def _step(  # pragma: no cover
    free: ByteArray,
    swept: IntArray,
    swept_n: IntArray,
    weight: FloatArray,
    step_cost: FloatArray,
    turn_cost: float,
    vectors: IntArray,
    k: int,
    r: int,
    c: int,
    i: int,
) -> tuple[int, int, int, float]:
    """Move i out of the free state (k, r, c): 0 turn to k + 1, 1 turn to k - 1, 2 forward.

    Returns the target state and the move's cost, or a cost of -1.0 when the move is not legal.
    """
    K = vectors.shape[0]
    Kf = free.shape[0]
    if i < 2:
        k2 = (k + 1 if k + 1 < K else 0) if i == 0 else (k - 1 if k > 0 else K - 1)
        return k2, r, c, (turn_cost if _bit(free, k2 if Kf > 1 else 0, r, c) else -1.0)
    r2 = r + vectors[k, 1]
    c2 = c + vectors[k, 0]
    if not _fwd(free, swept, swept_n, k, r, c):
        return k, r2, c2, -1.0
    cost: float = step_cost[k] * (weight[r, c] + weight[r2, c2]) * 0.5
    return k, r2, c2, cost


@numba.njit(cache=True)
def _move_cost(  # pragma: no cover
    free: ByteArray,
    swept: IntArray,
    swept_n: IntArray,
    weight: FloatArray,
    step_cost: FloatArray,
    turn_cost: float,
    vectors: IntArray,
    a: int,
    b: int,
) -> float:
    """The cost of the move from state a to state b, or -1.0 when it is not a legal move."""
    K = vectors.shape[0]
    Kf = free.shape[0]
    H, W = weight.shape
    HW = H * W
    if not (0 <= a < K * HW and 0 <= b < K * HW):
        return -1.0
    ka, ra, ca = a // HW, (a % HW) // W, a % W
    if not _bit(free, ka if Kf > 1 else 0, ra, ca):
        return -1.0
    for i in range(3):
        k2, r2, c2, cost = _step(free, swept, swept_n, weight, step_cost, turn_cost, vectors, ka, ra, ca, i)
        if (k2 * H + r2) * W + c2 == b and 0 <= r2 < H and 0 <= c2 < W:
            return cost
    return -1.0


@numba.njit(cache=True, nogil=True)
def _path_costs(  # pragma: no cover
    free: ByteArray,
    swept: IntArray,
    swept_n: IntArray,
    weight: FloatArray,
    step_cost: FloatArray,
    turn_cost: float,
    vectors: IntArray,
    path: IntArray,
) -> FloatArray:
    """The cost of each step of ``path`` (state numbers); -1.0 marks an illegal step."""
    out = np.empty(max(len(path) - 1, 0))
    for i in range(len(path) - 1):
        out[i] = _move_cost(free, swept, swept_n, weight, step_cost, turn_cost, vectors, path[i], path[i + 1])
    return out


@numba.njit(cache=True, nogil=True)
def _inconsistent(  # pragma: no cover
    free: ByteArray, swept: IntArray, swept_n: IntArray, weight: FloatArray, step_cost: FloatArray,
    vectors: IntArray, h: FloatArray, tol: float,
) -> int:
    """The first state whose legal forward move breaks h(u) <= c + h(v), or -1. Moves with h(u) <= h(v) hold
    whatever their cost (costs are >= 0), so only the others have their legality looked up."""
    K = vectors.shape[0]
    H, W = weight.shape
    for r in range(H):
        for c in range(W):
            hu = h[r, c]
            for k in range(K):
                r2 = r + vectors[k, 1]
                c2 = c + vectors[k, 0]
                if not (0 <= r2 < H and 0 <= c2 < W) or hu <= h[r2, c2] + tol:
                    continue
                cost = step_cost[k] * (weight[r, c] + weight[r2, c2]) * 0.5
                if hu > cost + h[r2, c2] + tol and _fwd(free, swept, swept_n, k, r, c):
                    state: int = (k * H + r) * W + c
                    return state
    return -1


@numba.njit(cache=True, nogil=True)
def _index(  # pragma: no cover
    states: IntArray, K: int, HW: int, cellslot: Int32Array, on: BoolArray
) -> tuple[int, IntArray]:
    """Give every cell holding a listed state a slot; returns (code, position of each state in the slot table,
    ``slot * K + k``): code 11 when a state is out of range, or listed twice (while condition 11 is on)."""
    pos = np.empty(len(states), dtype=np.int64)
    used = 0
    for i in range(len(states)):
        s = states[i]
        if not 0 <= s < K * HW:
            return 11, pos
        cell = s % HW
        if cellslot[cell] < 0:
            cellslot[cell] = used
            used += 1
        pos[i] = cellslot[cell] * K + s // HW
    seen = np.zeros(used * K, dtype=np.bool_)
    for i in range(len(states)):
        if seen[pos[i]] and on[11]:
            return 11, pos
        seen[pos[i]] = True
    return 0, pos


@numba.njit(cache=True, inline="always")
def _cover_turns(vectors: IntArray, k: int, dx: int, dy: int) -> int:  # pragma: no cover
    """T(k, (dx, dy)) of the module docstring: the fewest turns from heading k to face headings whose forward
    vectors can add up to (dx, dy). The offset lies on v_j (the headings faced must include j) or strictly
    between v_j and v_(j+1) (they must include both); the headings faced form an arc through k."""
    K = vectors.shape[0]
    if dx == 0 and dy == 0:
        return 0
    for j in range(K):
        j2 = (j + 1) % K
        on_j = vectors[j, 0] * dy - vectors[j, 1] * dx
        if on_j < 0 or vectors[j2, 0] * dy - vectors[j2, 1] * dx >= 0:
            continue  # not in [v_j, v_(j+1))
        up = (j - k) % K  # turns up from k to j
        if on_j == 0:
            along: int = min(up, K - up)
            return along
        if k in (j, j2):
            return 1
        around: int = min(up + 1, K - up)  # up to j then j + 1, or down to j + 1 then j
        return around
    return 0


@numba.njit(cache=True)
def _bound(  # pragma: no cover
    free: ByteArray, swept: IntArray, swept_n: IntArray, weight: FloatArray, step_cost: FloatArray,
    turn_cost: float, vectors: IntArray, h: FloatArray, goal_mask: ByteArray, goal_cell: int, r: int, c: int,
    out: FloatArray,
) -> None:
    """The heading-aware bound h(., c) of the module docstring, for every heading at cell (r, c) (``goal_cell``
    the single goal cell, or -1 when there are several: then the turn count T is left out)."""
    K = vectors.shape[0]
    W = weight.shape[1]
    v = r * W + c
    if (goal_mask[v >> 3] >> (v & 7)) & 1:  # a goal cell
        out[:] = 0.0
        return
    for j in range(K):
        out[j] = np.inf
        if _fwd(free, swept, swept_n, j, r, c):
            r2 = r + vectors[j, 1]
            c2 = c + vectors[j, 0]
            out[j] = step_cost[j] * (weight[r, c] + weight[r2, c2]) * 0.5 + h[r2, c2]
    for _ in range(K):  # relax around the heading cycle until every entry is the min-plus distance
        changed = False
        for j in range(K):
            b = min(out[j - 1], out[(j + 1) % K]) + turn_cost
            if b < out[j]:
                out[j] = b
                changed = True
        if not changed:
            break
    if goal_cell >= 0:
        gr = goal_cell // W
        for k in range(K):
            out[k] = max(out[k], h[r, c] + turn_cost * _cover_turns(vectors, k, goal_cell - gr * W - c, gr - r))


@numba.njit(cache=True, nogil=True)
def _check_labels(  # pragma: no cover
    free: ByteArray,
    swept: IntArray,
    swept_n: IntArray,
    weight: FloatArray,
    step_cost: FloatArray,
    turn_cost: float,
    vectors: IntArray,
    states: IntArray,
    labels: FloatArray,
    pred: CodeArray,
    starts: IntArray,
    goal_mask: ByteArray,
    goal_cell: int,
    h: FloatArray,
    dstar: float,
    tol: float,
    on: BoolArray,
) -> tuple[int, int]:
    """Conditions 1-3 of the module docstring in one pass over the labelled states (``on[code]``: whether
    the condition of that code is enforced; all are, except when a test switches one off).

    A state's predecessor claim is verified from the predecessor's side: the move i out of s is the claimed
    one for t exactly when ``pred[t] == i`` (0: t turned from k - 1, 1: from k + 1, 2: forward). Each claim
    names one source, so counting the verified claims against the labelled non-start states proves every
    such state has a labelled, legal, tight predecessor.
    """
    K = vectors.shape[0]
    Kf = free.shape[0]
    H, W = weight.shape
    HW = H * W
    cellslot = np.full(HW, -1, dtype=np.int32)
    code, pos = _index(states, K, HW, cellslot, on)
    if code:
        return code, -1
    n_slots = 0
    for i in range(len(states)):
        n_slots = max(n_slots, pos[i] // K + 1)
    lab = np.full(n_slots * K, np.inf)
    prd = np.full(n_slots * K, -1, dtype=np.int8)
    start_flag = np.zeros(n_slots * K, dtype=np.bool_)
    for i in range(len(states)):
        lab[pos[i]] = labels[i]
        prd[pos[i]] = pred[i]
    # heading-aware bounds of unlabelled neighbours, computed once per cell
    bslot = np.full(HW, -1, dtype=np.int32)
    bounds = np.empty(1024 * K)
    b_used = 0
    for s in starts:
        cell = s % HW
        slot = cellslot[cell]
        if slot >= 0 and lab[slot * K + s // HW] != np.inf:
            start_flag[slot * K + s // HW] = True
            if lab[slot * K + s // HW] != 0.0 and on[2]:
                return 2, s
            continue
        if bslot[cell] < 0:
            if b_used * K == len(bounds):
                grown = np.empty(2 * len(bounds))
                grown[: len(bounds)] = bounds
                bounds = grown
            bslot[cell] = b_used
            _bound(free, swept, swept_n, weight, step_cost, turn_cost, vectors, h, goal_mask, goal_cell,
                   cell // W, cell % W, bounds[b_used * K : b_used * K + K])
            b_used += 1
        if bounds[bslot[cell] * K + s // HW] < dstar - tol and on[2]:
            return 2, s
    needed = 0
    verified = 0
    for i in range(len(states)):
        s = states[i]
        d = labels[i]
        k = s // HW
        cell = s - k * HW
        r = cell // W
        c = cell - r * W
        if not _bit(free, k if Kf > 1 else 0, r, c) and on[1]:
            return 1, s
        if not start_flag[pos[i]]:
            needed += 1
        for m in range(3):
            # move m as in _step, written out: the inlined call costs more than the move check itself here
            if m < 2:
                k2 = (k + 1 if k + 1 < K else 0) if m == 0 else (k - 1 if k > 0 else K - 1)
                r2 = r
                c2 = c
                if not _bit(free, k2 if Kf > 1 else 0, r, c):
                    continue
                cost = turn_cost
            else:
                k2 = k
                r2 = r + vectors[k, 1]
                c2 = c + vectors[k, 0]
                if not _fwd(free, swept, swept_n, k, r, c):
                    continue
                cost = step_cost[k] * (weight[r, c] + weight[r2, c2]) * 0.5
            cell2 = r2 * W + c2
            t = k2 * HW + cell2
            slot = cellslot[cell2]
            dt = lab[slot * K + k2] if slot >= 0 else np.inf
            if dt != np.inf:
                if dt > d + cost + tol and on[5]:
                    return 5, t
                if prd[slot * K + k2] == m and not start_flag[slot * K + k2]:
                    if (abs(d + cost - dt) > tol or not d < dt) and on[4]:
                        return 4, t
                    verified += 1
            else:
                if bslot[cell2] < 0:
                    if b_used * K == len(bounds):
                        grown = np.empty(2 * len(bounds))
                        grown[: len(bounds)] = bounds
                        bounds = grown
                    bslot[cell2] = b_used
                    _bound(free, swept, swept_n, weight, step_cost, turn_cost, vectors, h, goal_mask, goal_cell,
                           r2, c2, bounds[b_used * K : b_used * K + K])
                    b_used += 1
                if d + cost + bounds[bslot[cell2] * K + k2] < dstar - tol and on[6]:
                    return 6, s
    if verified != needed and on[3]:
        return 3, -1
    return 0, -1


@numba.njit(cache=True, nogil=True)
def _check_closed(  # pragma: no cover
    free: ByteArray,
    swept: IntArray,
    swept_n: IntArray,
    weight: FloatArray,
    step_cost: FloatArray,
    turn_cost: float,
    vectors: IntArray,
    reached: IntArray,
    starts: IntArray,
    goals: IntArray,
    goal_mask: ByteArray,
    on: BoolArray,
) -> tuple[int, int]:
    """Conditions 8-10 and 20 over the reached set (``on`` as for :func:`_check_labels`; ``goals`` sorted, and
    ``goal_mask`` a bit per cell holding one)."""
    K = vectors.shape[0]
    Kf = free.shape[0]
    H, W = weight.shape
    HW = H * W
    cellslot = np.full(HW, -1, dtype=np.int32)
    code, pos = _index(reached, K, HW, cellslot, on)
    if code:
        return code, -1
    n_slots = 0
    for i in range(len(reached)):
        n_slots = max(n_slots, pos[i] // K + 1)
    inside = np.zeros(n_slots * K, dtype=np.bool_)
    for i in range(len(reached)):
        inside[pos[i]] = True
    for s in starts:
        slot = cellslot[s % HW]
        if (slot < 0 or not inside[slot * K + s // HW]) and on[20]:
            return 20, s
    for s in reached:
        k = s // HW
        cell = s - k * HW
        r = cell // W
        c = cell - r * W
        if not _bit(free, k if Kf > 1 else 0, r, c) and on[8]:
            return 8, s
        if (goal_mask[cell >> 3] >> (cell & 7)) & 1 and on[10]:
            i = np.searchsorted(goals, s)
            if i < len(goals) and goals[i] == s:
                return 10, s
        for m in range(3):
            k2, r2, c2, cost = _step(free, swept, swept_n, weight, step_cost, turn_cost, vectors, k, r, c, m)
            if cost < 0.0:
                continue
            slot = cellslot[r2 * W + c2]
            if (slot < 0 or not inside[slot * K + k2]) and on[9]:
                return 9, s
    return 0, -1


@dataclass(frozen=True, eq=False)
class Certificate:
    """Evidence for a planning answer; ``kind`` is ``optimal``, ``unreachable`` or ``endpoint``.

    States are numbered ``(k * rows + row) * cols + col``. ``labelled`` lists the labelled states, ``labels``
    their labels and ``pred`` the move that reached each (0 a turn from heading k - 1, 1 from k + 1, 2 a
    forward move; -1 a start); with ``labelled`` None, ``labels`` and ``pred`` are dense over every state
    (``inf`` = unlabelled). They certify an optimal ``path``; ``reached`` (state numbers, or a boolean mask over
    every state) certifies unreachability; ``below`` (uncertainty metric, likewise) is the set reached through
    cells with ``u < bottleneck``; ``heuristic`` (rows, cols) is the per-cell bound ``h2`` (None: zero). The
    goal states are ``goals`` when given, else heading ``goal_k`` (-1: any) at ``goal_cell``. For
    ``endpoint``, ``which`` is ``start`` or ``goal`` and ``cell`` the (row, col) that is blocked or outside the
    grid.
    """

    kind: str
    starts: IntArray
    goal_cell: int
    goal_k: int
    cost: float = float("nan")
    labels: FloatArray | None = None
    pred: CodeArray | None = None
    path: IntArray | None = None
    reached: BoolArray | IntArray | None = None
    bottleneck: float | None = None
    below: BoolArray | IntArray | None = None
    heuristic: FloatArray | None = None
    which: str = ""
    cell: tuple[int, int] = (-1, -1)
    labelled: IntArray | None = None
    goals: IntArray | None = None

    @property
    def labelled_states(self) -> int:
        """How many states carry a label (or are in the reached set)."""
        if self.labels is not None:
            if self.labelled is not None:
                return len(self.labelled)
            return int(np.count_nonzero(np.isfinite(self.labels)))
        if self.reached is not None:
            return len(_as_states(self.reached))
        return 0


@dataclass(frozen=True)
class Verdict:
    """The checker's answer: ``ok``, and when not, what failed and at which state (-1 if none)."""

    ok: bool
    message: str = "certificate checks"
    state: int = -1
    condition: int = 0

    def __bool__(self) -> bool:
        return self.ok


def _as_states(states: BoolArray | IntArray) -> IntArray:
    """State numbers from a list of them or from a boolean mask over every state."""
    arr = np.asarray(states)
    if arr.dtype == np.bool_:
        return np.flatnonzero(arr).astype(np.int64)
    return np.ascontiguousarray(arr, dtype=np.int64)


def _args(lat: LatticeSpec) -> tuple[ByteArray, IntArray, IntArray, FloatArray, FloatArray, float, IntArray]:
    free = np.ascontiguousarray(lat.free_bits)
    return free, lat.swept, lat.swept_n, lat.weight, lat.step_cost, float(lat.turn_cost), lat.vectors


def _fail(code: int, state: int = -1, prefix: str = "") -> Verdict:
    return Verdict(False, prefix + CONDITIONS[code], int(state), code)


def _goal_states(lat: LatticeSpec, cert: Certificate) -> IntArray | None:
    """The goal states (None when some lies outside the lattice)."""
    hw = lat.shape[0] * lat.shape[1]
    if cert.goals is not None:
        goals = np.asarray(cert.goals, dtype=np.int64)
    else:
        heads = range(lat.headings) if cert.goal_k < 0 else (cert.goal_k,)
        goals = np.array([k * hw + cert.goal_cell for k in heads], dtype=np.int64)
    if len(goals) == 0 or goals.min() < 0 or goals.max() >= lat.n_states or lat.headings > 31:
        return None
    return goals


def _goal_mask(lat: LatticeSpec, goals: IntArray) -> ByteArray:
    """One bit per cell (little-endian within each byte): the cell holds a goal state."""
    cells = np.unique(goals % (lat.shape[0] * lat.shape[1]))
    mask = np.zeros((lat.shape[0] * lat.shape[1] + 7) // 8, dtype=np.uint8)
    np.bitwise_or.at(mask, cells // 8, np.left_shift(1, cells % 8).astype(np.uint8))
    return mask


def _check_reached(lat: LatticeSpec, reached: BoolArray | IntArray | None, cert: Certificate,
                   goals: IntArray, on: BoolArray, prefix: str = "") -> Verdict:
    if reached is None:
        return Verdict(False, prefix + "the reached set is missing")
    states = _as_states(reached)
    code, state = _check_closed(*_args(lat), states, np.asarray(cert.starts, dtype=np.int64), np.unique(goals),
                                _goal_mask(lat, goals), on)
    return _fail(code, state, prefix) if code else Verdict(True)


def _check_heuristic(lat: LatticeSpec, h: FloatArray, goals: IntArray, tol: float, on: BoolArray) -> Verdict:
    """h2 is consistent on the lattice: >= 0, 0 on the goal cells, h2(u) <= c(u, v) + h2(v) on every legal
    forward move (turns do not change the cell); hence it never overestimates the cost to a goal."""
    if h.shape != lat.shape:
        return _fail(12)
    if on[12] and (np.isnan(h).any() or (h < 0).any()):
        return _fail(12)
    if on[13] and (h.reshape(-1)[goals % (lat.shape[0] * lat.shape[1])] != 0.0).any():
        return _fail(13)
    if not on[14]:
        return Verdict(True)
    free, swept, swept_n, weight, step_cost, _, vectors = _args(lat)
    state = _inconsistent(free, swept, swept_n, weight, step_cost, vectors, np.ascontiguousarray(h, np.float64), tol)
    return _fail(14, state) if state >= 0 else Verdict(True)


def _labelled(lat: LatticeSpec, cert: Certificate) -> tuple[IntArray, FloatArray, CodeArray] | None:
    """(states, labels, pred) in compact form, or None when missing or inconsistent in size."""
    labels, pred = cert.labels, cert.pred
    if labels is None or pred is None:
        return None
    if cert.labelled is None:
        if labels.shape != (lat.n_states,) or pred.shape != (lat.n_states,):
            return None
        states = np.flatnonzero(labels != np.inf).astype(np.int64)
        return states, np.asarray(labels[states], np.float64), np.asarray(pred[states], np.int8)
    states = np.ascontiguousarray(cert.labelled, dtype=np.int64)
    if labels.shape != states.shape or pred.shape != states.shape:
        return None
    return states, np.ascontiguousarray(labels, np.float64), np.ascontiguousarray(pred, np.int8)


def _check_optimal(lat: LatticeSpec, cert: Certificate, goals: IntArray, on: BoolArray) -> Verdict:
    compact = _labelled(lat, cert)
    path = cert.path
    if compact is None or path is None:
        return Verdict(False, "labels, predecessors or path missing or of the wrong size")
    states, labels, pred = compact
    if len(path) == 0:
        return Verdict(False, "the path is empty")
    if len(states) and (states.min() < 0 or states.max() >= lat.n_states):
        return _fail(11)
    # The path first (it is short): it must end at a labelled goal state, so d* below is finite.
    path_list = [int(p) for p in path]
    wanted = np.isin(states, np.concatenate([goals, np.asarray(path, dtype=np.int64)]))
    label_of = dict(zip(states[wanted].tolist(), labels[wanted].tolist(), strict=True))
    ends_ok = path_list[0] in set(np.asarray(cert.starts).tolist()) and path_list[-1] in set(goals.tolist())
    if on[15] and not ends_ok:
        return _fail(15)
    if path_list[-1] not in label_of or not np.isfinite(label_of[path_list[-1]]):
        return _fail(17, path_list[-1])
    dstar = float(min(label_of[g] for g in goals.tolist() if g in label_of))
    tol = 1e-9 * max(1.0, abs(dstar))
    costs = _path_costs(*_args(lat), np.asarray(path, dtype=np.int64))
    for i, c in enumerate(costs.tolist()):
        if c < 0:
            if on[16]:
                return _fail(16, path_list[i + 1])
            continue
        a, b = label_of.get(path_list[i]), label_of.get(path_list[i + 1])
        if on[17] and (a is None or b is None or abs(a + c - b) > tol):
            return _fail(17, path_list[i + 1])
    if on[18] and (abs(label_of[path_list[-1]] - dstar) > tol or abs(cert.cost - dstar) > tol):
        return _fail(18)
    h = cert.heuristic if cert.heuristic is not None else np.zeros(lat.shape)
    verdict = _check_heuristic(lat, h, goals, tol, on)
    if not verdict:
        return verdict
    cells = np.unique(goals % (lat.shape[0] * lat.shape[1]))
    code, state = _check_labels(*_args(lat), states, labels, pred, np.asarray(cert.starts, dtype=np.int64),
                                _goal_mask(lat, goals), int(cells[0]) if len(cells) == 1 else -1,
                                np.ascontiguousarray(h, dtype=np.float64), dstar, tol, on)
    return _fail(code, state) if code else Verdict(True)


def path_cost(lattice: LatticeSpec, path: IntArray) -> float | None:
    """The cost of a path (state numbers) on ``lattice``, or None when some step is not a legal move."""
    costs = _path_costs(*_args(lattice), np.asarray(path, dtype=np.int64))
    return None if (costs < 0).any() else float(costs.sum())


def check(cert: Certificate, lattice: LatticeSpec, *, without: frozenset[int] = frozenset()) -> Verdict:
    """Verify ``cert`` against ``lattice`` independently of the search (see the module docstring).

    ``without`` names conditions (codes of :data:`CONDITIONS`) not to enforce: only for showing that each
    condition is needed (a certificate it alone rejects passes without it); never pass it to trust a plan.
    """
    on = np.ones(max(CONDITIONS) + 1, dtype=bool)
    on[list(without)] = False
    n = lattice.n_states
    hw = lattice.shape[0] * lattice.shape[1]
    if cert.kind == "endpoint":
        free = lattice.is_free()
        r, c = cert.cell
        rows, cols = lattice.shape
        if not (0 <= r < rows and 0 <= c < cols):
            return Verdict(True, "the endpoint lies outside the grid")
        heads = range(lattice.headings)
        if cert.which == "goal" and cert.goal_k >= 0:
            heads = range(cert.goal_k, cert.goal_k + 1)
        elif cert.which == "start":
            heads = range(0)  # the allowed start states are the certificate's, each must be blocked
            if any(int(s) % hw != r * cols + c for s in cert.starts):
                return Verdict(False, "a start state lies elsewhere than the named cell")
            if any(free[int(s) // hw, r, c] for s in cert.starts):
                return Verdict(False, "a start state is free")
        if any(free[k, r, c] for k in heads):
            return Verdict(False, "the endpoint has a free state")
        return Verdict(True, "every allowed state of the endpoint is in collision")
    if len(cert.starts) == 0 or any(not 0 <= int(s) < n for s in cert.starts):
        return Verdict(False, "no start state, or one out of range")
    goals = _goal_states(lattice, cert)
    if goals is None:
        return Verdict(False, "no goal state, or one out of range")
    if cert.kind == "unreachable":
        return _check_reached(lattice, cert.reached, cert, goals, on)
    if cert.kind != "optimal":
        return Verdict(False, f"unknown certificate kind {cert.kind!r}")
    if cert.bottleneck is None:
        return _check_optimal(lattice, cert, goals, on)
    if lattice.bottleneck is None:
        return Verdict(False, "a bottleneck certificate needs a lattice with a bottleneck field")
    limit = float(cert.bottleneck)
    u = lattice.bottleneck
    start_cell = int(cert.starts[0]) % hw
    if u.reshape(-1)[start_cell] < limit:  # otherwise every path already reaches the limit at its start
        verdict = _check_reached(lattice.restricted(limit, strict=True), cert.below, cert, goals, on,
                                 "bottleneck lower bound: ")
        if not verdict:
            return verdict
    return _check_optimal(lattice.restricted(limit, strict=False), cert, goals, on)
