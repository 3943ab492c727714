"""Label-setting search to a set of goal states, with labels (objective, distance since the last fix).

The place-goal search (:mod:`ark.planner.search`) keeps one label per state. Two things need more: a goal that is
a *set* of states (every pose from which a landmark is acquirable) and the paper's uncertainty metric, whose
value depends on the path, not only on the state reached: position uncertainty grows with the distance driven
since the last landmark fix. A label here is a pair ``(a, x)``: ``a`` the objective so far, ``x`` the metres
driven since the last fix (0 at a start: its pose is given, and on entering a fix state). A move from a state to
``t`` that drives ``l`` metres (``l`` = 0 for a turn) and costs ``w`` extends ``(a, x)`` to ``(a', x')`` with
``x' = 0`` if ``t`` is a fix else ``x + l``, and by mode:

- ``ADDITIVE``: ``a' = a + w`` (x plays no part: one label a state, this is Dijkstra);
- ``MINIMAX``: ``a' = max(a, x + l)``, the largest uncertainty (metres of dead reckoning) along the path, counted
  on arrival at a fix before it resets;
- ``BOUNDED``: ``a' = a + w``, and the move is allowed only if ``x + l <= limit`` (the cheapest path whose
  uncertainty never exceeds ``limit``);
- ``FIELD``: ``a' = max(a, f)`` with ``f`` the largest per-cell value the move sweeps (the ``uncertainty-bound``
  metric's lower-bound field), x unused.

Every extension is monotone in both components, so labels are settled in order of ``a`` (ties by ``x``) and a
label is dropped when a settled label at its state has ``x`` no larger (then it dominates: its ``a`` is no larger
either). The search stops when a goal state's label is settled: its ``a`` is the optimum over the goal set. The
settled labels are the certificate that :mod:`ark.planner.label_certificate` checks without this module.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
import numpy.typing as npt

from ark.errors import InvalidArgument
from ark.planner.lattice import LatticeSpec, forward_legal, swept_max

__all__ = ["ADDITIVE", "BOUNDED", "FIELD", "MINIMAX", "LabelSearch", "search"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]


ADDITIVE, MINIMAX, BOUNDED, FIELD = 0, 1, 2, 3
MODES = {"additive": ADDITIVE, "minimax": MINIMAX, "bounded": BOUNDED, "field": FIELD}


@numba.njit(cache=True, inline="always")
def _less(a: FloatArray, x: FloatArray, i: int, j: int) -> bool:  # pragma: no cover
    less: bool = a[i] < a[j] or (a[i] == a[j] and x[i] < x[j])
    return less


@numba.njit(cache=True)
def _grown(arr: npt.NDArray[Any], size: int) -> npt.NDArray[Any]:  # pragma: no cover
    out = np.zeros(size, dtype=arr.dtype)
    out[: len(arr)] = arr
    return out


@numba.njit(cache=True, nogil=True)
def _search(  # pragma: no cover
    free: BoolArray,
    fwd: BoolArray,
    weight: FloatArray,
    fwdval: FloatArray,
    step_cost: FloatArray,
    turn_cost: float,
    vectors: IntArray,
    length: FloatArray,
    fix: BoolArray,
    goal: BoolArray,
    starts: IntArray,
    mode: int,
    limit: float,
    tol: float,
    cap: int,
    max_labels: int,
) -> tuple[int, int, FloatArray, FloatArray, IntArray, IntArray, BoolArray]:
    """Returns (goal label, -1 when none or -2 past ``max_labels``; labels used, a, x, state, parent, settled)."""
    K, H, W = free.shape
    HW = H * W
    n_states = K * HW
    minx = np.full(n_states, np.inf)
    la = np.empty(cap)
    lx = np.empty(cap)
    ls = np.empty(cap, dtype=np.int64)
    lp = np.empty(cap, dtype=np.int64)
    done = np.zeros(cap, dtype=np.bool_)
    heap = np.empty(cap, dtype=np.int64)
    n = 0  # labels made
    hn = 0  # heap size
    for s in starts:  # settled at once: nothing is cheaper than a start's (0, 0)
        if n == cap:
            return -2, n, la, lx, ls, lp, done
        if minx[s] == 0.0:
            continue
        minx[s] = 0.0
        done[n] = True
        la[n] = 0.0
        lx[n] = 0.0
        ls[n] = s
        lp[n] = -1
        heap[hn] = n
        hn += 1
        n += 1
    # heapify the starts (all equal keys: already a heap)
    while hn > 0:
        top = heap[0]
        hn -= 1
        if hn > 0:  # sift the last entry down from the root
            last = heap[hn]
            i = 0
            while True:
                ch = 2 * i + 1
                if ch >= hn:
                    break
                if ch + 1 < hn and _less(la, lx, heap[ch + 1], heap[ch]):
                    ch += 1
                if not _less(la, lx, heap[ch], last):
                    break
                heap[i] = heap[ch]
                i = ch
            heap[i] = last
        s = ls[top]
        x = lx[top]
        if lp[top] >= 0:
            if minx[s] <= x:
                continue  # dominated by a settled label of its state
            minx[s] = x
            done[top] = True
        if goal[s]:
            return top, n, la, lx, ls, lp, done
        a = la[top]
        k = s // HW
        cell = s - k * HW
        r = cell // W
        c = cell - r * W
        for m in range(3):
            if m < 2:
                k2 = (k + 1 if k + 1 < K else 0) if m == 0 else (k - 1 if k > 0 else K - 1)
                if not free[k2, r, c]:
                    continue
                r2 = r
                c2 = c
                step = 0.0
                w = turn_cost
                f = -np.inf
            else:
                if not fwd[k, r, c]:
                    continue
                k2 = k
                r2 = r + vectors[k, 1]
                c2 = c + vectors[k, 0]
                step = length[k]
                w = step_cost[k] * (weight[r, c] + weight[r2, c2]) * 0.5
                f = fwdval[k, r, c]
            t = (k2 * H + r2) * W + c2
            arrive = x + step
            if mode == BOUNDED and arrive > limit + tol:
                continue
            x2 = 0.0 if (fix[k2, r2, c2] or mode in (ADDITIVE, FIELD)) else arrive
            if minx[t] <= x2:
                continue
            if mode == MINIMAX:
                a2 = max(a, arrive)
            elif mode == FIELD:
                a2 = max(a, f)
            else:
                a2 = a + w
            if n == cap:  # grow the label arrays (and the heap, never longer than them) in place of a restart
                if cap >= max_labels:
                    return -2, n, la, lx, ls, lp, done
                cap = min(max_labels, 2 * cap)
                la = _grown(la, cap)
                lx = _grown(lx, cap)
                ls = _grown(ls, cap)
                lp = _grown(lp, cap)
                done = _grown(done, cap)
                heap = _grown(heap, cap)
            la[n] = a2
            lx[n] = x2
            ls[n] = t
            lp[n] = top
            i = hn  # sift up
            hn += 1
            while i > 0:
                parent = (i - 1) >> 1
                if not _less(la, lx, n, heap[parent]):
                    break
                heap[i] = heap[parent]
                i = parent
            heap[i] = n
            n += 1
    return -1, n, la, lx, ls, lp, done


@dataclass(frozen=True, eq=False)
class LabelSearch:
    """What a label search leaves: the settled labels (objective ``a``, distance since fix ``x``, ``state``,
    ``parent`` label or -1 at a start) and the settled goal label (``goal`` index into them, -1 when none)."""

    mode: int
    limit: float
    a: FloatArray
    x: FloatArray
    state: IntArray
    parent: IntArray
    goal: int
    made: int

    @property
    def value(self) -> float:
        """The goal label's objective (inf when no goal was reached)."""
        return float(self.a[self.goal]) if self.goal >= 0 else float("inf")

    def path(self) -> IntArray:
        """The states from a start to the goal (empty when none was reached)."""
        if self.goal < 0:
            return np.zeros(0, dtype=np.int64)
        out = []
        i = self.goal
        while i >= 0:
            out.append(int(self.state[i]))
            i = int(self.parent[i])
        return np.array(out[::-1], dtype=np.int64)


def search(
    lattice: LatticeSpec,
    starts: IntArray,
    goal: BoolArray,
    *,
    mode: int = ADDITIVE,
    fix: BoolArray | None = None,
    length: FloatArray | None = None,
    limit: float = float("inf"),
    max_labels: int = 60_000_000,
) -> LabelSearch:
    """Search ``lattice`` from ``starts`` (label (0, 0) each) to any state of the ``goal`` mask (K, rows, cols).

    ``fix`` (K, rows, cols) marks the fix states and ``length[k]`` the metres a forward move along heading k drives
    (both needed by ``MINIMAX`` and ``BOUNDED``); ``FIELD`` uses ``lattice.bottleneck``. Labels beyond
    ``max_labels`` raise :class:`InvalidArgument` (use a coarser grid).
    """
    lattice = lattice.per_heading()  # this exact search keeps (K, rows, cols) tables anyway
    free = lattice.free
    shape = free.shape
    if goal.shape != shape:
        raise InvalidArgument(f"goal mask of shape {goal.shape}, lattice of {shape}")
    fix_arr = np.zeros(shape, dtype=bool) if fix is None else np.ascontiguousarray(fix, dtype=bool)
    len_arr = np.zeros(lattice.headings) if length is None else np.asarray(length, dtype=np.float64)
    if mode == FIELD:
        if lattice.bottleneck is None:
            raise InvalidArgument("the field mode needs a lattice with a bottleneck field")
        fwdval = swept_max(lattice.bottleneck, lattice.swept, lattice.swept_n)
    else:
        fwdval = np.zeros((1, 1, 1))
    fwd = forward_legal(free, lattice.swept, lattice.swept_n)
    tol = 1e-9 * max(1.0, limit) if np.isfinite(limit) else 0.0
    flat_goal = np.ascontiguousarray(goal, dtype=bool).reshape(-1)
    cap = min(max_labels, max(1024, lattice.n_states // 8 + 2 * len(starts)))
    g, n, a, x, st, par, done = _search(
        free, fwd, lattice.weight, fwdval, lattice.step_cost, float(lattice.turn_cost), lattice.vectors,
        len_arr, fix_arr, flat_goal, np.asarray(starts, dtype=np.int64), mode, float(limit), tol, cap, max_labels,
    )
    if g == -2:
        raise InvalidArgument(f"more than {max_labels} labels: plan at a coarser resolution")
    keep = np.flatnonzero(done[:n])
    remap = np.full(n, -1, dtype=np.int64)
    remap[keep] = np.arange(len(keep))
    parent = np.where(par[keep] >= 0, remap[np.maximum(par[keep], 0)], -1)
    return LabelSearch(mode, float(limit), a[keep].copy(), x[keep].copy(), st[keep].copy(), parent,
                       int(remap[g]) if g >= 0 else -1, int(n))
