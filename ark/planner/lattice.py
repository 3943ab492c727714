"""The (x, y, theta) lattice: heading vectors, the cells a forward move sweeps, and the lattice as plain data.

Headings are numbered counter-clockwise from +x; heading ``k``'s angle is the direction of its move vector
(so with 16 headings the angles are not evenly spaced: (2, 1) points at 26.57 degrees). A forward move goes
one lattice step along the heading's vector; a rotation changes ``k`` by one either way (mod ``K``).

A forward move from cell (r, c) with vector (dx, dy) is legal when every cell the centre's straight segment
passes through (the closed supercover: a diagonal step also touches both orthogonal neighbours, so corners
are never cut) is free for that heading. :func:`swept_offsets` lists those cells once per heading.

:class:`LatticeSpec` is the whole weighted lattice as arrays. It is what the search explores and what the
certificate checker re-derives every edge from, so the two share data but no code.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from ark.errors import InvalidArgument

__all__ = [
    "HEADING_COUNTS",
    "LatticeSpec",
    "forward_legal",
    "heading_angles",
    "move_vectors",
    "nearest_heading",
    "pack_mask",
    "read_mask",
    "state_index",
    "state_parts",
    "swept_max",
    "swept_offsets",
    "unpack_mask",
]

HEADING_COUNTS = (4, 8, 16)

_AXES = ((1, 0), (0, 1), (-1, 0), (0, -1))
_DIAGONALS = ((1, 1), (-1, 1), (-1, -1), (1, -1))
_KNIGHTS = ((2, 1), (1, 2), (-1, 2), (-2, 1), (-2, -1), (-1, -2), (1, -2), (2, -1))

IntArray = npt.NDArray[np.int64]
FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
ByteArray = npt.NDArray[np.uint8]


def pack_mask(mask: BoolArray) -> ByteArray:
    """A boolean mask as bits along its last axis: cell c is bit ``c & 7`` of byte ``c >> 3``; the bits past the
    last column are 0 (so a reader may bound-check against eight times the byte count)."""
    return np.packbits(np.asarray(mask, dtype=bool), axis=-1, bitorder="little")


def read_mask(bits: ByteArray, rows: npt.ArrayLike, cols: npt.ArrayLike) -> BoolArray:
    """The packed mask's cells (rows[i], cols[i]), all on the grid, read in place (over every leading plane)."""
    r, c = np.asarray(rows, dtype=np.int64), np.asarray(cols, dtype=np.int64)
    out: BoolArray = ((bits[..., r, c >> 3] >> (c & 7).astype(np.uint8)) & 1).astype(bool)
    return out


def unpack_mask(bits: ByteArray, cols: int) -> BoolArray:
    """Inverse of :func:`pack_mask` for a mask ``cols`` wide (a new array, a byte a cell)."""
    out: BoolArray = np.unpackbits(bits, axis=-1, count=cols, bitorder="little").view(np.bool_)
    return out


def move_vectors(headings: int) -> IntArray:
    """The forward move vectors ``(dx, dy)`` in cells for ``headings`` in {4, 8, 16}, counter-clockwise from +x."""
    if headings not in HEADING_COUNTS:
        raise InvalidArgument(f"headings must be one of {HEADING_COUNTS}, got {headings!r}")
    vecs = list(_AXES)
    if headings >= 8:
        vecs += _DIAGONALS
    if headings == 16:
        vecs += _KNIGHTS
    vecs.sort(key=lambda v: math.atan2(v[1], v[0]) % (2 * math.pi))
    return np.array(vecs, dtype=np.int64)


def heading_angles(headings: int) -> FloatArray:
    """Each heading's angle in radians, in [0, 2*pi): the direction of its move vector."""
    v = move_vectors(headings)
    return np.mod(np.arctan2(v[:, 1], v[:, 0]), 2 * np.pi).astype(np.float64)


def nearest_heading(theta: float, headings: int) -> int:
    """The heading index whose angle is closest to ``theta`` (radians)."""
    angles = heading_angles(headings)
    diff = np.abs(np.angle(np.exp(1j * (angles - theta))))
    return int(np.argmin(diff))


def _segment_touches_cell(dx: int, dy: int, i: int, j: int) -> bool:
    """Whether the segment (0,0)-(dx,dy) meets the closed square of cell (i, j) (Liang-Barsky clipping)."""
    t0, t1 = 0.0, 1.0
    for p, lo, hi in ((dx, i - 0.5, i + 0.5), (dy, j - 0.5, j + 0.5)):
        if p == 0:
            if not lo <= 0.0 <= hi:
                return False
            continue
        a, b = lo / p, hi / p
        if a > b:
            a, b = b, a
        t0, t1 = max(t0, a), min(t1, b)
        if t0 > t1:
            return False
    return True


def swept_offsets(headings: int) -> tuple[IntArray, IntArray]:
    """The cells a forward move sweeps, relative to its source cell, for every heading.

    Returns ``(offsets, counts)``: ``offsets[k, :counts[k]]`` are ``(dx, dy)`` cell offsets (the source cell
    excluded, the destination included, in order along the move); unused rows are zero.
    """
    vecs = move_vectors(headings)
    per_heading: list[list[tuple[int, int]]] = []
    for dx, dy in vecs.tolist():
        cells = [
            (i, j)
            for i in range(min(0, dx), max(0, dx) + 1)
            for j in range(min(0, dy), max(0, dy) + 1)
            if (i, j) != (0, 0) and _segment_touches_cell(dx, dy, i, j)
        ]
        cells.sort(key=lambda ij: ij[0] * dx + ij[1] * dy)
        per_heading.append(cells)
    width = max(len(c) for c in per_heading)
    offsets = np.zeros((headings, width, 2), dtype=np.int64)
    counts = np.zeros(headings, dtype=np.int64)
    for k, cells in enumerate(per_heading):
        counts[k] = len(cells)
        if cells:
            offsets[k, : len(cells)] = np.array(cells, dtype=np.int64)
    return offsets, counts


def forward_legal(free: BoolArray, swept: IntArray, swept_n: IntArray) -> BoolArray:
    """``out[k, r, c]``: the forward move out of state (k, r, c) is legal (the state and every swept cell free).

    ``free`` is (K, rows, cols) or (1, rows, cols) (the same free space at every heading)."""
    _, H, W = free.shape
    K = swept.shape[0]
    out = np.array(np.broadcast_to(free, (K, H, W)))
    for k in range(K):
        fk = k if free.shape[0] > 1 else 0
        for dx, dy in swept[k, : swept_n[k]].tolist():
            shifted = np.zeros((H, W), dtype=bool)  # shifted[r, c] = free[k, r + dy, c + dx], False off the grid
            if abs(dy) < H and abs(dx) < W:
                shifted[max(0, -dy) : H - max(0, dy), max(0, -dx) : W - max(0, dx)] = free[
                    fk, max(0, dy) : H - max(0, -dy), max(0, dx) : W - max(0, -dx)
                ]
            out[k] &= shifted
    return out


def swept_max(values: FloatArray, swept: IntArray, swept_n: IntArray) -> FloatArray:
    """``out[k, r, c]``: the largest of ``values`` over the cells the forward move out of (k, r, c) sweeps."""
    H, W = values.shape
    K = swept.shape[0]
    out = np.full((K, H, W), -np.inf)
    padded = np.full((H + 4, W + 4), np.inf)  # off the grid: never legal anyway
    padded[2:-2, 2:-2] = values
    for k in range(K):
        for dx, dy in swept[k, : swept_n[k]].tolist():
            np.maximum(out[k], padded[2 + dy : 2 + dy + H, 2 + dx : 2 + dx + W], out=out[k])
    return out


def state_index(k: int, row: int, col: int, shape: tuple[int, int]) -> int:
    """The state number of heading ``k`` at cell (row, col) on a grid of ``shape`` (rows, cols)."""
    return (k * shape[0] + row) * shape[1] + col


def state_parts(state: int, shape: tuple[int, int]) -> tuple[int, int, int]:
    """Inverse of :func:`state_index`: ``(k, row, col)``."""
    cell = state % (shape[0] * shape[1])
    return state // (shape[0] * shape[1]), cell // shape[1], cell % shape[1]


@dataclass(frozen=True, eq=False)
class LatticeSpec:
    """The weighted lattice as arrays (states are ``(k * H + row) * W + col``).

    - ``free_bits``: which states the footprint fits, as :func:`pack_mask` bits along the columns (a bit a
      state: the search and the checker read it in place). It is (K, rows, bytes), or (1, rows, bytes) when
      every heading shares the same free space (a circular footprint). :attr:`free` unpacks it.
    - ``weight`` (rows, cols): a forward move from (k, r, c) to (k, r + dy, c + dx) is legal when every swept
      cell is free for k; it costs ``step_cost[k] * (weight[r, c] + weight[r + dy, c + dx]) / 2``.
    - A rotation (k -> k +- 1 mod K) is legal when both states are free; it costs ``turn_cost``.
    - ``bottleneck`` (uncertainty metric only): a per-cell value whose maximum over every cell a path's
      centre visits is minimised before the additive cost.
    """

    free_bits: ByteArray
    weight: FloatArray
    step_cost: FloatArray
    turn_cost: float
    vectors: IntArray
    swept: IntArray
    swept_n: IntArray
    bottleneck: FloatArray | None = None

    @classmethod
    def from_free(
        cls,
        free: BoolArray,
        weight: FloatArray,
        step_cost: FloatArray,
        turn_cost: float,
        vectors: IntArray,
        swept: IntArray,
        swept_n: IntArray,
        bottleneck: FloatArray | None = None,
    ) -> LatticeSpec:
        """The lattice of a boolean free space ``free`` (K, rows, cols) or (1, rows, cols), packed to bits."""
        if free.ndim != 3 or free.shape[1:] != weight.shape:
            raise InvalidArgument(f"free space {free.shape} does not match the weights {weight.shape}")
        return cls(pack_mask(free), weight, step_cost, turn_cost, vectors, swept, swept_n, bottleneck)

    @property
    def headings(self) -> int:
        """K, the number of headings."""
        return int(self.vectors.shape[0])

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols) of the grid."""
        return int(self.weight.shape[0]), int(self.weight.shape[1])

    @property
    def n_states(self) -> int:
        """K * rows * cols."""
        return self.headings * self.shape[0] * self.shape[1]

    @property
    def free(self) -> BoolArray:
        """``free_bits`` unpacked: (K or 1, rows, cols) booleans (a new array, a byte a state)."""
        return unpack_mask(self.free_bits, self.shape[1])

    def is_free(self) -> BoolArray:
        """:attr:`free` as (K, rows, cols) (a read-only view when one plane is shared by every heading)."""
        free = self.free
        if free.shape[0] == self.headings:
            return free
        return np.broadcast_to(free, (self.headings, *self.shape))

    def per_heading(self) -> LatticeSpec:
        """This lattice with a plane of ``free_bits`` per heading, for kernels that index every heading."""
        if self.free_bits.shape[0] == self.headings:
            return self
        planes = np.broadcast_to(self.free_bits, (self.headings, *self.free_bits.shape[1:]))
        return replace(self, free_bits=np.ascontiguousarray(planes))

    def restricted(self, limit: float, *, strict: bool) -> LatticeSpec:
        """The sub-lattice whose cells have ``bottleneck < limit`` (strict) or ``<= limit``, as a plain lattice."""
        if self.bottleneck is None:
            raise InvalidArgument("restricted() needs a lattice with a bottleneck field")
        keep = self.bottleneck < limit if strict else self.bottleneck <= limit
        free_bits = np.ascontiguousarray(self.free_bits & pack_mask(keep)[None, :, :])
        return LatticeSpec(free_bits, self.weight, self.step_cost, self.turn_cost, self.vectors, self.swept,
                           self.swept_n)
