"""Certificates and their independent checker (this module deliberately shares no code with the search).

A plan's certificate holds distance labels over the labelled (settled) states and their predecessors.
:func:`check` re-derives every edge of the lattice from the :class:`~ark.planner.lattice.LatticeSpec` arrays
(the move rules are re-implemented here on purpose, so a bug in the search cannot vouch for itself) and
verifies in O(V + E):

1. every start state has label 0 and every labelled state is a free state;
2. every labelled non-start state has a predecessor that is labelled, a legal move away and tight
   (``d(v) = d(u) + c(u, v)``, with ``d(u) < d(v)``, so predecessor chains end at a start);
3. for every legal move u -> v out of a labelled state: ``d(v) <= d(u) + c`` when v is labelled, and
   ``d(u) + c + h(v) >= d*`` when it is not (``d*`` = the least label of a goal state; ``h`` is the search's
   per-cell heuristic, carried in the certificate and checked here to be consistent: ``h >= 0``, ``h = 0`` at
   the goal cell and ``h(u) <= c + h(v)`` on every legal forward move, turns leaving it unchanged, hence a
   lower bound on the cost from any state to the goal);
4. the returned path starts at a start, ends at a goal state with label ``d*``, and every step is legal and tight.

Together these prove that no path reaches any goal state for less than ``d*`` (a path either stays in the
labelled set, where labels are lower bounds, or leaves it through an edge after which even the straight-line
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
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from ark.planner.lattice import LatticeSpec

__all__ = ["Certificate", "Verdict", "check", "path_cost"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]
CodeArray = npt.NDArray[np.int8]

_MESSAGES = {
    1: "a labelled state is not free",
    2: "a start state's label is not 0",
    3: "a labelled state has no legal labelled predecessor",
    4: "a predecessor is not tight",
    5: "the triangle inequality fails on a move between labelled states",
    6: "a move leaves the labelled set for less than the goal's cost",
    7: "a label is negative or not a number",
    8: "a reached state is not free",
    9: "the reached set is not closed under a legal move",
    10: "the reached set contains a goal state",
}


# Kernels take decoded (k, row, col) triples: 64-bit integer division costs more than the rest of a move check.


def _forward_ok(lat: LatticeSpec) -> BoolArray:
    """The checker's own derivation of forward-move legality: pad the free space with blocked cells (off the
    grid) and AND the free space at every swept offset."""
    K, H, W = lat.free.shape
    reach = int(np.abs(lat.swept).max()) if lat.swept.size else 0
    padded = np.zeros((K, H + 2 * reach, W + 2 * reach), dtype=bool)
    padded[:, reach : reach + H, reach : reach + W] = lat.free
    ok = lat.free.copy()
    for k in range(K):
        for j in range(int(lat.swept_n[k])):
            dx, dy = int(lat.swept[k, j, 0]), int(lat.swept[k, j, 1])
            ok[k] &= padded[k, reach + dy : reach + dy + H, reach + dx : reach + dx + W]
    return ok


@numba.njit(cache=True, inline="always")
def _step(  # pragma: no cover
    free: BoolArray,
    fwd: BoolArray,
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
    K = free.shape[0]
    if i < 2:
        k2 = (k + 1 if k + 1 < K else 0) if i == 0 else (k - 1 if k > 0 else K - 1)
        return k2, r, c, (turn_cost if free[k2, r, c] else -1.0)
    r2 = r + vectors[k, 1]
    c2 = c + vectors[k, 0]
    if not fwd[k, r, c]:
        return k, r2, c2, -1.0
    cost: float = step_cost[k] * (weight[r, c] + weight[r2, c2]) * 0.5
    return k, r2, c2, cost


@numba.njit(cache=True)
def _move_cost(  # pragma: no cover
    free: BoolArray,
    fwd: BoolArray,
    weight: FloatArray,
    step_cost: FloatArray,
    turn_cost: float,
    vectors: IntArray,
    ka: int,
    ra: int,
    ca: int,
    kb: int,
    rb: int,
    cb: int,
) -> float:
    """The cost of the move from state (ka, ra, ca) to (kb, rb, cb), or -1.0 when it is not a legal move."""
    K, H, W = free.shape
    if not (0 <= ka < K and 0 <= ra < H and 0 <= ca < W) or not free[ka, ra, ca]:
        return -1.0
    for i in range(3):
        k2, r2, c2, cost = _step(free, fwd, weight, step_cost, turn_cost, vectors, ka, ra, ca, i)
        if k2 == kb and r2 == rb and c2 == cb:
            return cost
    return -1.0


@numba.njit(cache=True, nogil=True)
def _path_costs(  # pragma: no cover
    free: BoolArray,
    fwd: BoolArray,
    weight: FloatArray,
    step_cost: FloatArray,
    turn_cost: float,
    vectors: IntArray,
    path: IntArray,
) -> FloatArray:
    """The cost of each step of ``path`` (state numbers); -1.0 marks an illegal step."""
    K, H, W = free.shape
    HW = H * W
    out = np.empty(max(len(path) - 1, 0))
    for i in range(len(path) - 1):
        a, b = path[i], path[i + 1]
        if not (0 <= a < K * HW and 0 <= b < K * HW):
            out[i] = -1.0
            continue
        out[i] = _move_cost(
            free, fwd, weight, step_cost, turn_cost, vectors,
            a // HW, (a % HW) // W, a % W, b // HW, (b % HW) // W, b % W,
        )
    return out


@numba.njit(cache=True, nogil=True)
def _inconsistent(  # pragma: no cover
    fwd: BoolArray, weight: FloatArray, step_cost: FloatArray, vectors: IntArray, h: FloatArray, tol: float
) -> int:
    """The first state whose legal forward move breaks h(u) <= c + h(v), or -1."""
    K, H, W = fwd.shape
    for k in range(K):
        for r in range(H):
            for c in range(W):
                if fwd[k, r, c]:
                    r2 = r + vectors[k, 1]
                    c2 = c + vectors[k, 0]
                    if h[r, c] > step_cost[k] * (weight[r, c] + weight[r2, c2]) * 0.5 + h[r2, c2] + tol:
                        state: int = (k * H + r) * W + c
                        return state
    return -1


@numba.njit(cache=True, nogil=True)
def _check_labels(  # pragma: no cover
    free: BoolArray,
    fwd: BoolArray,
    weight: FloatArray,
    step_cost: FloatArray,
    turn_cost: float,
    vectors: IntArray,
    is_start: BoolArray,
    labels: FloatArray,
    pred: CodeArray,
    dstar: float,
    tol: float,
    hcell: FloatArray,
) -> tuple[int, int]:
    """Conditions 1-3 of the module docstring in one pass over the labelled states.

    A state's predecessor claim is verified from the predecessor's side: the move i out of s is the claimed
    one for t exactly when ``pred[t] == i`` (0: t turned from k - 1, 1: from k + 1, 2: forward). Each claim
    names one source, so counting the verified claims against the labelled non-start states proves every
    such state has a labelled, legal, tight predecessor.
    """
    K, H, W = free.shape
    needed = 0
    verified = 0
    for k in range(K):
        for r in range(H):
            for c in range(W):
                s = (k * H + r) * W + c
                d = labels[s]
                if d == np.inf:
                    continue
                if not (d >= 0.0):
                    return 7, s
                if not free[k, r, c]:
                    return 1, s
                if is_start[s]:
                    if d != 0.0:
                        return 2, s
                else:
                    needed += 1
                for i in range(3):
                    k2, r2, c2, cost = _step(free, fwd, weight, step_cost, turn_cost, vectors, k, r, c, i)
                    if cost < 0.0:
                        continue
                    t = (k2 * H + r2) * W + c2
                    dt = labels[t]
                    if dt != np.inf:
                        if dt > d + cost + tol:
                            return 5, t
                        if pred[t] == i and not is_start[t]:
                            if abs(d + cost - dt) > tol or not d < dt:
                                return 4, t
                            verified += 1
                    elif d + cost + hcell[r2, c2] < dstar - tol:
                        return 6, s
    if verified != needed:
        return 3, -1
    return 0, -1


@numba.njit(cache=True, nogil=True)
def _check_closed(  # pragma: no cover
    free: BoolArray,
    fwd: BoolArray,
    weight: FloatArray,
    step_cost: FloatArray,
    turn_cost: float,
    vectors: IntArray,
    reached: BoolArray,
    goal_cell: int,
    goal_k: int,
) -> tuple[int, int]:
    K, H, W = free.shape
    for k in range(K):
        for r in range(H):
            for c in range(W):
                s = (k * H + r) * W + c
                if not reached[s]:
                    continue
                if not free[k, r, c]:
                    return 8, s
                if r * W + c == goal_cell and (goal_k < 0 or k == goal_k):
                    return 10, s
                for i in range(3):
                    k2, r2, c2, cost = _step(free, fwd, weight, step_cost, turn_cost, vectors, k, r, c, i)
                    if cost >= 0.0 and not reached[(k2 * H + r2) * W + c2]:
                        return 9, s
    return 0, -1


@dataclass(frozen=True, eq=False)
class Certificate:
    """Evidence for a planning answer; ``kind`` is ``optimal``, ``unreachable`` or ``endpoint``.

    States are numbered ``(k * rows + row) * cols + col``. ``labels`` (``inf`` = unlabelled) and ``pred`` (the
    move that reached each labelled state: 0 a turn from heading k - 1, 1 from k + 1, 2 a forward move; -1 a
    start) certify an optimal ``path``; ``reached`` certifies unreachability; ``below`` (uncertainty metric) is the set
    reached through cells with ``u < bottleneck``; ``heuristic`` (rows, cols) is the per-cell lower bound
    used by the frontier condition (None: zero). For ``endpoint``, ``which`` is ``start`` or ``goal`` and
    ``cell`` the (row, col) that is blocked or outside the grid.
    """

    kind: str
    starts: IntArray
    goal_cell: int
    goal_k: int
    cost: float = float("nan")
    labels: FloatArray | None = None
    pred: CodeArray | None = None
    path: IntArray | None = None
    reached: BoolArray | None = None
    bottleneck: float | None = None
    below: BoolArray | None = None
    heuristic: FloatArray | None = None
    which: str = ""
    cell: tuple[int, int] = (-1, -1)

    @property
    def labelled_states(self) -> int:
        """How many states carry a label (or are in the reached set)."""
        if self.labels is not None:
            return int(np.count_nonzero(np.isfinite(self.labels)))
        if self.reached is not None:
            return int(np.count_nonzero(self.reached))
        return 0


@dataclass(frozen=True)
class Verdict:
    """The checker's answer: ``ok``, and when not, what failed and at which state (-1 if none)."""

    ok: bool
    message: str = "certificate checks"
    state: int = -1

    def __bool__(self) -> bool:
        return self.ok


def _args(lat: LatticeSpec) -> tuple[BoolArray, BoolArray, FloatArray, FloatArray, float, IntArray]:
    return lat.free, _forward_ok(lat), lat.weight, lat.step_cost, float(lat.turn_cost), lat.vectors


def _fail(code: int, state: int) -> Verdict:
    return Verdict(False, _MESSAGES[code], int(state))


def _is_goal(state: int, cert: Certificate, hw: int) -> bool:
    return state % hw == cert.goal_cell and (cert.goal_k < 0 or state // hw == cert.goal_k)


def _check_reached(lat: LatticeSpec, reached: BoolArray | None, cert: Certificate) -> Verdict:
    if reached is None or reached.shape != (lat.n_states,):
        return Verdict(False, "the reached set is missing or has the wrong size")
    if not all(reached[int(s)] for s in cert.starts):
        return Verdict(False, "the reached set does not contain every start state")
    code, state = _check_closed(*_args(lat), reached, int(cert.goal_cell), int(cert.goal_k))
    return _fail(code, state) if code else Verdict(True)


def _check_heuristic(lat: LatticeSpec, fwd: BoolArray, h: FloatArray, goal_cell: int, tol: float) -> Verdict:
    """h is consistent on the lattice: >= 0, 0 at the goal cell, h(u) <= c(u, v) + h(v) on every legal forward
    move (turns do not change the cell, so they cost >= 0 = h(u) - h(v)); hence h never overestimates."""
    H, W = lat.shape
    if h.shape != (H, W) or np.isnan(h).any() or (h < 0).any():
        return Verdict(False, "the heuristic is missing, misshapen, negative or not a number")
    if h.reshape(-1)[goal_cell] != 0.0:
        return Verdict(False, "the heuristic is not 0 at the goal")
    state = _inconsistent(fwd, lat.weight, lat.step_cost, lat.vectors, np.ascontiguousarray(h, dtype=np.float64), tol)
    if state >= 0:
        return Verdict(False, "the heuristic is not consistent", state)
    return Verdict(True)


def _check_optimal(lat: LatticeSpec, cert: Certificate) -> Verdict:
    labels, pred, path = cert.labels, cert.pred, cert.path
    n = lat.n_states
    if labels is None or pred is None or path is None or labels.shape != (n,) or pred.shape != (n,):
        return Verdict(False, "labels, predecessors or path missing or of the wrong size")
    if len(path) == 0:
        return Verdict(False, "the path is empty")
    hw = lat.shape[0] * lat.shape[1]
    goal_labels = [
        labels[(k * hw) + cert.goal_cell] for k in range(lat.headings) if cert.goal_k < 0 or k == cert.goal_k
    ]
    dstar = float(min(goal_labels))
    if not np.isfinite(dstar):
        return Verdict(False, "no goal state is labelled")
    tol = 1e-9 * max(1.0, dstar)
    is_start = np.zeros(n, dtype=bool)
    is_start[cert.starts] = True
    args = _args(lat)
    h = cert.heuristic if cert.heuristic is not None else np.zeros(lat.shape)
    verdict = _check_heuristic(lat, args[1], h, int(cert.goal_cell), tol)
    if not verdict:
        return verdict
    code, state = _check_labels(*args, is_start, labels, pred, dstar, tol, np.ascontiguousarray(h, dtype=np.float64))
    if code:
        return _fail(code, state)
    if not is_start[int(path[0])] or not _is_goal(int(path[-1]), cert, hw):
        return Verdict(False, "the path does not run from a start state to a goal state")
    costs = _path_costs(*args, np.asarray(path, dtype=np.int64))
    for i, c in enumerate(costs.tolist()):
        if c < 0:
            return Verdict(False, "the path takes an illegal move", int(path[i + 1]))
        if abs(labels[int(path[i])] + c - labels[int(path[i + 1])]) > tol:
            return Verdict(False, "the path is not tight", int(path[i + 1]))
    if abs(labels[int(path[-1])] - dstar) > tol or abs(cert.cost - dstar) > tol:
        return Verdict(False, "the path's cost is not the least goal label")
    return Verdict(True)


def path_cost(lattice: LatticeSpec, path: IntArray) -> float | None:
    """The cost of a path (state numbers) on ``lattice``, or None when some step is not a legal move."""
    costs = _path_costs(*_args(lattice), np.asarray(path, dtype=np.int64))
    return None if (costs < 0).any() else float(costs.sum())


def check(cert: Certificate, lattice: LatticeSpec) -> Verdict:
    """Verify ``cert`` against ``lattice`` independently of the search (see the module docstring)."""
    n = lattice.n_states
    hw = lattice.shape[0] * lattice.shape[1]
    if cert.kind == "endpoint":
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
            if any(lattice.free.reshape(-1)[int(s)] for s in cert.starts):
                return Verdict(False, "a start state is free")
        if any(lattice.free[k, r, c] for k in heads):
            return Verdict(False, "the endpoint has a free state")
        return Verdict(True, "every allowed state of the endpoint is in collision")
    if len(cert.starts) == 0 or any(not 0 <= int(s) < n for s in cert.starts):
        return Verdict(False, "no start state, or one out of range")
    if cert.kind == "unreachable":
        return _check_reached(lattice, cert.reached, cert)
    if cert.kind != "optimal":
        return Verdict(False, f"unknown certificate kind {cert.kind!r}")
    if cert.bottleneck is None:
        return _check_optimal(lattice, cert)
    if lattice.bottleneck is None:
        return Verdict(False, "a bottleneck certificate needs a lattice with a bottleneck field")
    limit = float(cert.bottleneck)
    u = lattice.bottleneck
    start_cell = int(cert.starts[0]) % hw
    if u.reshape(-1)[start_cell] < limit:  # otherwise every path already reaches the limit at its start
        verdict = _check_reached(lattice.restricted(limit, strict=True), cert.below, cert)
        if not verdict:
            return Verdict(False, f"bottleneck lower bound: {verdict.message}", verdict.state)
    return _check_optimal(lattice.restricted(limit, strict=False), cert)
