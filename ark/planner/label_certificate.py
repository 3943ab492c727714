"""Certificates of goal-set and uncertainty plans, and their independent checker (it imports no search code).

A :class:`LabelCertificate` answers a :class:`LabelProblem` (a lattice, start states, a goal-state mask, the fix
states and the metres each forward move drives) in one of the modes of :mod:`ark.planner.labels` (the mode
arithmetic is restated here on purpose). It carries a set L of labels ``(a, x)`` at states, the claimed optimum
``value`` (inf: "no goal state can be reached") and, when finite, a path. :func:`check` re-derives every move from
the lattice arrays and verifies:

1. every label is at a free state, with ``a >= 0``, ``x >= 0`` (``x = 0`` where the mode ignores it);
2. every start state holds a label ``(0, 0)``;
3. closure below the value: for every label at s and every legal move s -> t whose extension ``(a', x')`` is
   allowed (``BOUNDED``: ``x + l <= limit``) and has ``a' < value``, some label at t has ``a <= a'`` and ``x <= x'``;
4. every label at a goal state has ``a >= value`` (so with ``value = inf`` no goal state holds a label);
5. the path starts at a start, takes legal allowed moves, ends at a goal state, and its objective is ``value``.

Why this proves optimality: by induction along any allowed path, while its objective so far is below ``value``, its
true pair ``(a, x)`` at each state is dominated by a label there (2 and 3, the extension being monotone in both
components); at a goal state that contradicts 4. So no allowed path reaches the goal set below ``value``, and the
path of 5 attains it. With ``value = inf``, 3 says L's states are closed under every allowed move and 4 that they
hold no goal state: nothing reaches the goal set ("cannot"). Comparisons allow a relative tolerance of 1e-9.

The exact ``uncertainty`` metric has two phases: a ``MINIMAX`` certificate for the least largest uncertainty
``B*``, then a ``BOUNDED`` certificate (``limit = B*``) for the cheapest path within it; the ``uncertainty-bound``
metric pairs a ``FIELD`` certificate with an ``ADDITIVE`` one on the lattice restricted to cells with field value
``<= B*``. ``first`` holds the first phase.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np
import numpy.typing as npt

from ark.planner.certificate import Verdict
from ark.planner.lattice import LatticeSpec

__all__ = ["LabelCertificate", "LabelProblem", "check", "objective"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]

_ADDITIVE, _MINIMAX, _BOUNDED, _FIELD = 0, 1, 2, 3

_MESSAGES = {
    1: "a label is at a state that is not free or out of range",
    2: "a label is negative, not a number, or has a distance the mode ignores",
    3: "a start state has no (0, 0) label",
    4: "the labels are not closed under a move below the claimed value",
    5: "a goal state holds a label below the claimed value",
}


@dataclass(frozen=True, eq=False)
class LabelProblem:
    """A goal-set question on ``lattice``: ``starts`` (state numbers), ``goal`` and ``fix`` masks (K, rows, cols),
    ``length[k]`` the metres a forward move along heading k drives."""

    lattice: LatticeSpec
    starts: IntArray
    goal: BoolArray
    fix: BoolArray
    length: FloatArray

    def __post_init__(self) -> None:
        # the checker reads free space per heading; a circular footprint's lattice shares one plane for all
        object.__setattr__(self, "lattice", self.lattice.per_heading())


@dataclass(frozen=True, eq=False)
class LabelCertificate:
    """Evidence for a goal-set answer (see the module docstring); ``kind`` is ``optimal``, ``unreachable`` or
    ``endpoint`` (the start is outside the map or in collision: every start state given is not free)."""

    kind: str
    mode: int
    value: float
    a: FloatArray = field(default_factory=lambda: np.zeros(0))
    x: FloatArray = field(default_factory=lambda: np.zeros(0))
    state: IntArray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    path: IntArray | None = None
    limit: float = float("inf")
    restrict: bool = False  # the second phase of ``uncertainty-bound``: the lattice cut to field <= limit
    first: LabelCertificate | None = None

    @property
    def labelled_states(self) -> int:
        """How many distinct states carry a label (over both phases)."""
        own = len(np.unique(self.state))
        return own + (self.first.labelled_states if self.first is not None else 0)

    @property
    def cost(self) -> float:
        """The claimed optimum."""
        return self.value

    @property
    def bottleneck(self) -> float | None:
        """The first phase's optimum (the least largest uncertainty), when there is one."""
        return self.first.value if self.first is not None else None


def _forward(lat: LatticeSpec) -> BoolArray:
    """Forward legality, derived here: the state free and free for its heading at every swept offset."""
    free = lat.free
    K, H, W = free.shape
    ok = free.copy()
    for k in range(K):
        plane = np.pad(free[k], 3, constant_values=False)
        for j in range(int(lat.swept_n[k])):
            dx, dy = int(lat.swept[k, j, 0]), int(lat.swept[k, j, 1])
            ok[k] &= plane[3 + dy : 3 + dy + H, 3 + dx : 3 + dx + W]
    return ok


def _field_max(lat: LatticeSpec) -> FloatArray:
    """The largest field value a forward move sweeps, derived here (cells off the grid count as +inf)."""
    K, (H, W) = lat.free_bits.shape[0], lat.shape
    out = np.full((K, H, W), -np.inf)
    if lat.bottleneck is None:
        return out
    plane = np.pad(lat.bottleneck, 3, constant_values=np.inf)
    for k in range(K):
        for j in range(int(lat.swept_n[k])):
            dx, dy = int(lat.swept[k, j, 0]), int(lat.swept[k, j, 1])
            out[k] = np.maximum(out[k], plane[3 + dy : 3 + dy + H, 3 + dx : 3 + dx + W])
    return out


@numba.njit(cache=True, inline="always")
def _extend(  # pragma: no cover
    mode: int, a: float, x: float, step: float, w: float, f: float, fix_t: bool, limit: float, tol: float
) -> tuple[bool, float, float]:
    """(allowed, a', x') of the move: ``step`` metres driven, cost ``w``, field value ``f``, into a fix or not."""
    arrive = x + step
    if mode == _BOUNDED and arrive > limit + tol:
        return False, 0.0, 0.0
    x2 = 0.0 if mode in (_ADDITIVE, _FIELD) else 0.0 if fix_t else arrive
    if mode == _MINIMAX:
        return True, max(a, arrive), x2
    if mode == _FIELD:
        return True, max(a, f), x2
    return True, a + w, x2


@numba.njit(cache=True, inline="always")
def _move(  # pragma: no cover
    free: BoolArray, fwd: BoolArray, weight: FloatArray, fmax: FloatArray, step_cost: FloatArray, turn_cost: float,
    vectors: IntArray, length: FloatArray, k: int, r: int, c: int, i: int,
) -> tuple[bool, int, int, int, float, float, float]:
    """Move i (0: turn to k + 1, 1: turn to k - 1, 2: forward) out of (k, r, c): legal, target, metres, cost, field."""
    K = free.shape[0]
    if i < 2:
        k2 = (k + 1) % K if i == 0 else (k - 1) % K
        return free[k2, r, c], k2, r, c, 0.0, turn_cost, -np.inf
    r2 = r + vectors[k, 1]
    c2 = c + vectors[k, 0]
    if not fwd[k, r, c]:
        return False, k, r2, c2, 0.0, 0.0, 0.0
    return True, k, r2, c2, length[k], step_cost[k] * (weight[r, c] + weight[r2, c2]) * 0.5, fmax[k, r, c]


@numba.njit(cache=True, nogil=True)
def _check(  # pragma: no cover
    free: BoolArray, fwd: BoolArray, weight: FloatArray, fmax: FloatArray, step_cost: FloatArray, turn_cost: float,
    vectors: IntArray, length: FloatArray, fix: BoolArray, goal: BoolArray, starts: IntArray,
    a: FloatArray, x: FloatArray, state: IntArray, mode: int, limit: float, value: float, tol: float,
) -> tuple[int, int]:
    K, H, W = free.shape
    HW = H * W
    n = len(a)
    n_states = K * HW
    for i in range(n):
        s = state[i]
        if s < 0 or s >= n_states:
            return 1, i
        if not free[s // HW, (s % HW) // W, s % W]:
            return 1, i
        if not (a[i] >= 0.0 and x[i] >= 0.0 and a[i] < np.inf and x[i] < np.inf):
            return 2, i
        if (mode in (_ADDITIVE, _FIELD)) and x[i] != 0.0:
            return 2, i
    # each state's labels are order[offset[s]:offset[s + 1]] (a counting sort: numba's argsort is not cached)
    count = np.zeros(n_states, dtype=np.int64)
    for i in range(n):
        count[state[i]] += 1
    offset = np.zeros(n_states + 1, dtype=np.int64)
    for s in range(n_states):
        offset[s + 1] = offset[s] + count[s]
    fill = offset[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        order[fill[state[i]]] = i
        fill[state[i]] += 1
    for s in starts:
        ok = False
        for j in range(offset[s], offset[s + 1]):
            if a[order[j]] == 0.0 and x[order[j]] == 0.0:
                ok = True
        if not ok:
            return 3, s
    for i in range(n):
        s = state[i]
        k = s // HW
        cell = s - k * HW
        r = cell // W
        c = cell - r * W
        if goal[k, r, c] and a[i] < value - tol:
            return 5, i
        for m in range(3):
            legal, k2, r2, c2, step, w, f = _move(free, fwd, weight, fmax, step_cost, turn_cost, vectors, length,
                                                  k, r, c, m)
            if not legal:
                continue
            allowed, a2, x2 = _extend(mode, a[i], x[i], step, w, f, fix[k2, r2, c2], limit, tol)
            if not allowed or not a2 < value - tol:
                continue
            t = (k2 * H + r2) * W + c2
            dominated = False
            for j in range(offset[t], offset[t + 1]):
                q = order[j]
                if a[q] <= a2 + tol and x[q] <= x2 + tol:
                    dominated = True
                    break
            if not dominated:
                return 4, i
    return 0, -1


def objective(problem: LabelProblem, cert: LabelCertificate, path: IntArray) -> float | None:
    """The objective of ``path`` under ``cert``'s mode (None when a step is not a legal allowed move)."""
    lat = _lattice(problem, cert)
    fwd, fmax, free = _forward(lat), _field_max(lat), lat.free
    H, W = lat.shape
    tol = 1e-9 * max(1.0, cert.limit) if np.isfinite(cert.limit) else 0.0
    a, x = 0.0, 0.0
    for s, t in zip(path[:-1].tolist(), path[1:].tolist(), strict=True):
        k, rem = divmod(int(s), H * W)
        r, c = divmod(rem, W)
        for m in range(3):
            legal, k2, r2, c2, step, w, f = _move(free, fwd, lat.weight, fmax, lat.step_cost,
                                                  float(lat.turn_cost), lat.vectors, problem.length, k, r, c, m)
            if legal and (k2 * H + r2) * W + c2 == t:
                allowed, a, x = _extend(cert.mode, a, x, step, w, f, bool(problem.fix[k2, r2, c2]), cert.limit, tol)
                if not allowed:
                    return None
                break
        else:
            return None
    return a


def _lattice(problem: LabelProblem, cert: LabelCertificate) -> LatticeSpec:
    return problem.lattice.restricted(cert.limit, strict=False) if cert.restrict else problem.lattice


def _check_one(problem: LabelProblem, cert: LabelCertificate) -> Verdict:
    lat = _lattice(problem, cert)
    if cert.mode == _FIELD and lat.bottleneck is None:
        return Verdict(False, "a field certificate needs a lattice with a field")
    value = float(cert.value)
    if len(problem.starts) == 0:
        return Verdict(False, "no start state")
    tol = 1e-9 * max(1.0, value if np.isfinite(value) else 1.0, cert.limit if np.isfinite(cert.limit) else 1.0)
    code, where = _check(
        lat.free, _forward(lat), lat.weight, _field_max(lat), lat.step_cost, float(lat.turn_cost), lat.vectors,
        np.asarray(problem.length, dtype=np.float64), problem.fix, problem.goal, problem.starts,
        np.asarray(cert.a, dtype=np.float64), np.asarray(cert.x, dtype=np.float64),
        np.asarray(cert.state, dtype=np.int64), int(cert.mode), float(cert.limit), value, tol,
    )
    if code:
        return Verdict(False, _MESSAGES[code], int(where))
    if not np.isfinite(value):
        return Verdict(True, "the labelled states are closed and hold no goal state")
    path = cert.path
    if path is None or len(path) == 0:
        return Verdict(False, "the path is missing")
    if int(path[0]) not in set(problem.starts.tolist()) or not problem.goal.ravel()[int(path[-1])]:
        return Verdict(False, "the path does not run from a start state to a goal state")
    got = objective(problem, cert, path)
    if got is None:
        return Verdict(False, "the path takes an illegal or disallowed move")
    if abs(got - value) > tol:
        return Verdict(False, f"the path's objective {got!r} is not the claimed value {value!r}")
    return Verdict(True)


def check(cert: LabelCertificate, problem: LabelProblem) -> Verdict:
    """Verify ``cert`` against ``problem`` independently of the search (see the module docstring)."""
    if cert.kind == "endpoint":
        n, free = problem.lattice.n_states, problem.lattice.free.ravel()
        if any(0 <= int(s) < n and free[int(s)] for s in problem.starts):
            return Verdict(False, "a start state is free")
        return Verdict(True, "every start state is outside the map or in collision")
    if cert.first is not None:
        verdict = _check_one(problem, cert.first)
        if not verdict:
            return Verdict(False, f"first phase: {verdict.message}", verdict.state)
        if not np.isfinite(cert.first.value) or cert.limit != cert.first.value:
            return Verdict(False, "the second phase's limit is not the first phase's (finite) value")
    verdict = _check_one(problem, cert)
    if verdict and (cert.kind == "unreachable") != (not np.isfinite(cert.value)):
        return Verdict(False, "the kind does not match the claimed value")
    return verdict
