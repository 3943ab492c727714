"""The planning grid: a rasterised world with its distance field and per-heading free space.

Build once, search many times::

    grid = Grid.from_world(world, resolution=0.05, headings=16)        # or Grid.from_raster(raster)
    result = ark.plan(grid, "RoboticsLab", "Jenkin")
    grid2 = grid.with_obstacle(Cylinder("blockage", (x, y), 0.3))      # cheap: only the new item is rasterised
    result2 = ark.plan(grid2, here, "Jenkin")

Rasterisation (cell (r, c) is the square of side ``resolution`` centred on ``origin + (c, r) * resolution``):
a wall or closed door occupies every cell its segment touches (closed squares); a cylinder every cell its
disc meets; open doors occupy nothing; an unknown door is planned as open, but the cells whose centre lies
within one cell of its segment multiply forward cost by ``unknown_door_cost``. Regions multiply forward
cost by their ``cost`` in every cell whose centre lies inside the polygon (the largest wins where they overlap).
Outside the map counts as occupied for the footprint, so a plan never leaves the map.

The distance field is the exact Euclidean distance (metres) from each cell centre to the centre of the
nearest occupied cell, the cells just outside the map counting as occupied. Free space for heading k: no
occupied cell (and no cell outside the map) meets the footprint placed at the cell centre with heading k,
inflated by ``margin``. For the circular footprint this is exact at cell level (a cell is kept only if no
occupied square is nearer than radius + margin), so every free pose keeps the whole footprint clear of every
rasterised structure. A polygon footprint uses the conservative test "cell centre within margin + half a
cell diagonal of the polygon", with the polygon swept over the angles half-way to both neighbouring headings,
so turning in place between two free states keeps it clear too.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from ark.errors import InvalidArgument
from ark.params import load as load_params
from ark.planner.lattice import HEADING_COUNTS, ByteArray, heading_angles, pack_mask, read_mask, unpack_mask
from ark.world.model import Cylinder, Point, Wall, World
from ark.world.raster import OccupancyRaster
from ark.world.rosmap import FilterMask

__all__ = ["SPEED_BASE", "SPEED_MULTIPLIER", "Footprint", "Grid", "footprint_kernels", "resample"]

BoolArray = npt.NDArray[np.bool_]
FloatArray = npt.NDArray[np.float64]

# A footprint: a circle's radius in metres, or a convex polygon's vertices in the robot frame (x ahead).
Footprint = float | Sequence[Point]

DEFAULT_UNKNOWN_DOOR_COST = 2.0  # forward-cost multiplier on an unknown door's cells (see SPEC PLAN-6)

# A speed mask's percent limit is SPEED_BASE + SPEED_MULTIPLIER * value: Nav2's speed filter tutorial values
# (a darker pixel, a larger OccupancyGrid value, a lower limit).
SPEED_BASE = 100.0
SPEED_MULTIPLIER = -1.0


def _cell_centres(shape: tuple[int, int], origin: Point, res: float) -> tuple[FloatArray, FloatArray]:
    rows, cols = shape
    xs = origin[0] + res * np.arange(cols, dtype=np.float64)
    ys = origin[1] + res * np.arange(rows, dtype=np.float64)
    return xs, ys


def _window(lo: float, hi: float, o: float, res: float, n: int) -> tuple[int, int]:
    """Index range [a, b) of cells whose square may meet the interval [lo, hi]."""
    a = max(0, math.floor((lo - o) / res + 0.5) - 1)
    b = min(n, math.floor((hi - o) / res + 0.5) + 2)
    return a, b


def _mark_segment(mask: BoolArray, origin: Point, res: float, p: Point, q: Point) -> None:
    """Mark every cell whose closed square the segment p-q touches (separating-axis test)."""
    rows, cols = mask.shape
    c0, c1 = _window(min(p[0], q[0]), max(p[0], q[0]), origin[0], res, cols)
    r0, r1 = _window(min(p[1], q[1]), max(p[1], q[1]), origin[1], res, rows)
    if c0 >= c1 or r0 >= r1:
        return
    h = res / 2
    cx = origin[0] + res * np.arange(c0, c1)[None, :]
    cy = origin[1] + res * np.arange(r0, r1)[:, None]
    eps = 1e-12
    hit = (cx + h >= min(p[0], q[0]) - eps) & (cx - h <= max(p[0], q[0]) + eps) & np.ones_like(cy, dtype=bool)
    hit &= (cy + h >= min(p[1], q[1]) - eps) & (cy - h <= max(p[1], q[1]) + eps)
    nx, ny = -(q[1] - p[1]), q[0] - p[0]
    hit &= np.abs(nx * (cx - p[0]) + ny * (cy - p[1])) <= h * (abs(nx) + abs(ny)) + eps
    mask[r0:r1, c0:c1] |= hit


def _mark_disc(mask: BoolArray, origin: Point, res: float, centre: Point, radius: float) -> None:
    """Mark every cell whose square meets the closed disc."""
    rows, cols = mask.shape
    c0, c1 = _window(centre[0] - radius, centre[0] + radius, origin[0], res, cols)
    r0, r1 = _window(centre[1] - radius, centre[1] + radius, origin[1], res, rows)
    if c0 >= c1 or r0 >= r1:
        return
    h = res / 2
    dx = np.maximum(np.abs(origin[0] + res * np.arange(c0, c1)[None, :] - centre[0]) - h, 0.0)
    dy = np.maximum(np.abs(origin[1] + res * np.arange(r0, r1)[:, None] - centre[1]) - h, 0.0)
    mask[r0:r1, c0:c1] |= dx * dx + dy * dy <= radius * radius


def _mark_obstacle(mask: BoolArray, origin: Point, res: float, item: Wall | Cylinder) -> None:
    if isinstance(item, Wall):
        _mark_segment(mask, origin, res, item.start, item.end)
    else:
        _mark_disc(mask, origin, res, item.center, item.radius)


def _inside_polygon(xs: FloatArray, ys: FloatArray, poly: Sequence[Point]) -> BoolArray:
    """Even-odd point-in-polygon test of every (xs[c], ys[r]) cell centre."""
    X, Y = np.meshgrid(xs, ys)
    inside = np.zeros(X.shape, dtype=bool)
    n = len(poly)
    for i in range(n):
        (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % n]
        if y1 == y2:
            continue
        crosses = (min(y1, y2) <= Y) & (max(y1, y2) > Y)
        x_at = x1 + (Y - y1) * (x2 - x1) / (y2 - y1)
        inside ^= crosses & (x_at > X)
    return inside


def _segment_distance(X: FloatArray, Y: FloatArray, p: Point, q: Point) -> FloatArray:
    dx, dy = q[0] - p[0], q[1] - p[1]
    L2 = dx * dx + dy * dy
    t = np.zeros_like(X) if L2 == 0 else np.clip(((X - p[0]) * dx + (Y - p[1]) * dy) / L2, 0.0, 1.0)
    result: FloatArray = np.hypot(X - (p[0] + t * dx), Y - (p[1] + t * dy))
    return result


def footprint_kernels(footprint: Footprint, margin: float, res: float, headings: int) -> list[list[tuple[int, int]]]:
    """Per heading, the cell offsets ``(dx, dy)`` an occupied cell may have and still meet the footprint."""
    if isinstance(footprint, (int, float)):
        reach = float(footprint) + margin
        if reach <= 0:
            raise InvalidArgument(f"footprint radius + margin must be positive, got {reach}")
        n = math.ceil(reach / res) + 1
        offs = [
            (i, j)
            for i in range(-n, n + 1)
            for j in range(-n, n + 1)
            if math.hypot(max(abs(i) - 0.5, 0.0), max(abs(j) - 0.5, 0.0)) * res < reach
        ]
        return [offs] * headings
    poly = [(float(x), float(y)) for x, y in footprint]
    if len(poly) < 3:
        raise InvalidArgument("a polygon footprint needs at least 3 vertices")
    radius = max(math.hypot(x, y) for x, y in poly)
    # Heading k's footprint is the polygon swept over the angles half-way to both neighbouring headings, so a
    # rotation k -> k +- 1 (legal when both states are free) is covered by the two states' kernels. Angles are
    # sampled every `step` radians; a point of the sweep is then within radius * step / 2 of a sample.
    step = min(0.05, res / (2 * radius))
    slack = margin + res * math.sqrt(2) / 2 + radius * step / 2
    n = math.ceil((radius + slack) / res) + 1
    grid = res * np.arange(-n, n + 1, dtype=np.float64)
    X, Y = np.meshgrid(grid, grid)
    angles = heading_angles(headings).tolist()
    kernels = []
    for k, theta in enumerate(angles):
        before = (theta - angles[k - 1]) % (2 * math.pi)
        after = (angles[(k + 1) % headings] - theta) % (2 * math.pi)
        samples = np.arange(theta - before / 2, theta + after / 2 + step, step)
        near = np.zeros(X.shape, dtype=bool)
        for a in samples.tolist():
            ct, st = math.cos(a), math.sin(a)
            rot = [(ct * x - st * y, st * x + ct * y) for x, y in poly]
            near |= _inside_polygon(grid, grid, rot)
            for i in range(len(rot)):
                near |= _segment_distance(X, Y, rot[i], rot[(i + 1) % len(rot)]) <= slack
        rr, cc = np.nonzero(near)
        kernels.append([(int(c) - n, int(r) - n) for r, c in zip(rr, cc, strict=True)])
    return kernels


def _blocked(occupied: BoolArray, kernel: list[tuple[int, int]], outside: bool) -> BoolArray:
    """Cells where some kernel offset lands on an occupied cell (or outside the grid, if ``outside``)."""
    rows, cols = occupied.shape
    n = max(max(abs(i), abs(j)) for i, j in kernel)
    padded = np.full((rows + 2 * n, cols + 2 * n), outside, dtype=bool)
    padded[n : n + rows, n : n + cols] = occupied
    out = np.zeros((rows, cols), dtype=bool)
    for i, j in kernel:
        out |= padded[n + j : n + j + rows, n + i : n + i + cols]
    return out


def _free_space(occupied: BoolArray, kernels: list[list[tuple[int, int]]], outside: bool) -> BoolArray:
    """(K, rows, cols), or (1, rows, cols) when every heading has the same kernel (a circular footprint)."""
    if all(k is kernels[0] for k in kernels):
        return (~_blocked(occupied, kernels[0], outside))[None]
    return np.stack([~_blocked(occupied, k, outside) for k in kernels])


def _overlaps(n_fine: int, fine: float, coarse: float) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """Along one axis of ``n_fine`` cells of size ``fine``: for each cell of size ``coarse`` (same start), the
    fine cells [lo, hi) it overlaps with positive length (hi may run past the raster)."""
    n = max(1, math.ceil(n_fine * fine / coarse - 1e-9))
    edges = np.arange(n + 1, dtype=np.float64) * (coarse / fine)
    return np.floor(edges[:-1] + 1e-9).astype(np.int64), np.ceil(edges[1:] - 1e-9).astype(np.int64)


def _resample_max(values: FloatArray, fine: float, coarse: float, beyond: float) -> FloatArray:
    """As :func:`resample` for numbers: a coarse cell takes the largest value of the fine cells it overlaps
    (``beyond`` where it reaches past the raster)."""
    out = values
    for axis in (0, 1):
        n_fine = out.shape[axis]
        lo, hi = _overlaps(n_fine, fine, coarse)
        n = len(lo)
        moved = np.moveaxis(out, axis, 0)
        merged = np.empty((n, *moved.shape[1:]))
        for i in range(n):
            part = moved[lo[i] : min(hi[i], n_fine)]
            merged[i] = part.max(axis=0) if len(part) else beyond
            if hi[i] > n_fine:
                merged[i] = np.maximum(merged[i], beyond)
        out = np.moveaxis(merged, 0, axis)
    return np.ascontiguousarray(out, dtype=np.float64)


def resample(occupied: BoolArray, fine: float, coarse: float) -> BoolArray:
    """Conservative resampling of a raster of cell size ``fine`` to cell size ``coarse`` (same lower-left corner):
    a coarse cell is set when any fine cell its square overlaps (with positive area) is set, and cells beyond
    the raster's edge count as set. Exact merging by OR when ``coarse`` is an integer multiple of ``fine``."""
    if math.isclose(coarse, fine, rel_tol=1e-9):
        return occupied
    out = occupied
    for axis in (0, 1):
        n_fine = out.shape[axis]
        lo, hi = _overlaps(n_fine, fine, coarse)
        beyond = hi > n_fine
        moved = np.moveaxis(out, axis, 0)
        counts = np.concatenate([np.zeros((1, *moved.shape[1:]), dtype=np.int64), np.cumsum(moved, axis=0)])
        merged = (counts[np.minimum(hi, n_fine)] - counts[np.minimum(lo, n_fine)]) > 0
        merged[beyond] = True
        out = np.moveaxis(merged, 0, axis)
    return np.ascontiguousarray(out, dtype=bool)


def _distance_field(occupied: BoolArray, res: float) -> FloatArray:
    """Euclidean distance (m) from each cell centre to the nearest occupied cell centre (outside counts)."""
    padded = np.zeros((occupied.shape[0] + 2, occupied.shape[1] + 2), dtype=bool)
    padded[1:-1, 1:-1] = ~occupied
    dist: FloatArray = ndimage.distance_transform_edt(padded)[1:-1, 1:-1] * res
    return dist


@dataclass(frozen=True, eq=False)
class Grid:
    """A rasterised map ready to search (see the module docstring for every rule).

    ``occupied_bits`` is the occupancy as bits (a bit a cell, as :func:`~ark.planner.lattice.pack_mask` packs
    it; ``occupied`` unpacks it to (rows, cols)); ``dist`` is (rows, cols); ``free_bits`` is the free space as
    bits (a bit a state: the lattice and its kernels read it in place), one plane
    (1, rows, bytes) when free space does not depend on heading, else one per heading; ``free_cells`` unpacks
    it and ``free`` is that as (K, rows, cols) (a read-only view when one plane is shared); ``region_cost`` is
    the forward cost multiplier per cell (regions, unknown doors and speed masks); ``origin`` is the (x, y) of
    cell (0, 0)'s centre. ``dist`` is computed on first use (only the ``clearance`` metric reads it).
    """

    occupied_bits: ByteArray
    free_bits: ByteArray
    region_cost: FloatArray
    resolution: float
    origin: Point
    headings: int
    footprint: Footprint
    margin: float
    robot_radius: float
    kernels: list[list[tuple[int, int]]] = field(repr=False)
    places: dict[str, Point] = field(default_factory=dict)
    landmarks: tuple[Point, ...] = ()
    world: World | None = None
    source: str = "<grid>"

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols)."""
        return int(self.region_cost.shape[0]), int(self.region_cost.shape[1])

    @property
    def n_states(self) -> int:
        """K * rows * cols."""
        return self.headings * self.shape[0] * self.shape[1]

    @property
    def free_cells(self) -> BoolArray:
        """``free_bits`` unpacked: (1, rows, cols), or (K, rows, cols) when free space depends on heading (a new
        array, a byte a state)."""
        return unpack_mask(self.free_bits, self.shape[1])

    @property
    def free(self) -> BoolArray:
        """``free[k, r, c]``: the footprint fits at cell (r, c) with heading k (unpacked: a new array)."""
        free = self.free_cells
        if free.shape[0] == self.headings:
            return free
        return np.broadcast_to(free, (self.headings, *self.shape))

    @property
    def occupied(self) -> BoolArray:
        """``occupied_bits`` unpacked: (rows, cols), True where the map is occupied (a new array)."""
        return unpack_mask(self.occupied_bits, self.shape[1])

    def occupied_at(self, rows: npt.NDArray[np.int64], cols: npt.NDArray[np.int64]) -> BoolArray:
        """Whether each cell (rows[i], cols[i]) (all on the grid) is occupied, read from the bits."""
        return read_mask(self.occupied_bits, rows, cols)

    def state_free(self, k: int, row: int, col: int) -> bool:
        """Whether the footprint fits at cell (row, col) with heading k (read from the bits, nothing unpacked)."""
        plane = k if self.free_bits.shape[0] > 1 else 0
        return bool(read_mask(self.free_bits[plane], [row], [col])[0])

    @cached_property
    def dist(self) -> FloatArray:
        """The distance field (m), computed once on first use."""
        return _distance_field(self.occupied, self.resolution)

    def cell_of(self, x: float, y: float) -> tuple[int, int] | None:
        """The (row, col) of the cell containing (x, y), or None outside the grid."""
        c = math.floor((x - self.origin[0]) / self.resolution + 0.5)
        r = math.floor((y - self.origin[1]) / self.resolution + 0.5)
        if 0 <= r < self.shape[0] and 0 <= c < self.shape[1]:
            return r, c
        return None

    def centre_of(self, row: int, col: int) -> Point:
        """The (x, y) of a cell's centre."""
        return self.origin[0] + col * self.resolution, self.origin[1] + row * self.resolution

    def line_clear(self, p: Point, q: Point) -> bool:
        """Whether every cell the segment p-q touches is free at every heading (a straight drive keeps the
        footprint clear, to within half a cell diagonal between cell centres, like any lattice move)."""
        touched = np.zeros(self.shape, dtype=bool)
        _mark_segment(touched, self.origin, self.resolution, p, q)
        if self.cell_of(*p) is None or self.cell_of(*q) is None:
            return False
        rows, cols = np.nonzero(touched)
        return bool(read_mask(self.free_bits, rows, cols).all())

    @classmethod
    def from_world(
        cls,
        world: World,
        *,
        resolution: float = 0.05,
        headings: int = 16,
        footprint: Footprint | None = None,
        margin: float = 0.0,
        unknown_door_cost: float = DEFAULT_UNKNOWN_DOOR_COST,
        closed_doors: Sequence[str] = (),
    ) -> Grid:
        """Rasterise ``world``; ``closed_doors`` names doors to treat as closed whatever their state."""
        _check_common(resolution, headings, margin)
        if unknown_door_cost < 1.0:
            raise InvalidArgument(f"unknown_door_cost must be >= 1, got {unknown_door_cost}")
        cols = max(1, math.ceil(world.width / resolution - 1e-9))
        rows = max(1, math.ceil(world.height / resolution - 1e-9))
        origin = (world.x_range[0] + resolution / 2, world.y_range[0] + resolution / 2)
        occupied = np.zeros((rows, cols), dtype=bool)
        for item in world.obstacles:
            _mark_obstacle(occupied, origin, resolution, item)
        xs, ys = _cell_centres((rows, cols), origin, resolution)
        cost = np.ones((rows, cols), dtype=np.float64)
        for region in world.regions:
            cost = np.where(_inside_polygon(xs, ys, region.polygon), np.maximum(cost, region.cost), cost)
        X, Y = np.meshgrid(xs, ys)
        known = {d.name for d in world.doors}
        for name in closed_doors:
            if name not in known:
                raise InvalidArgument(f"no door named {name!r}")
        for door in world.doors:
            state = "closed" if door.name in closed_doors else door.state
            if state == "closed":
                _mark_segment(occupied, origin, resolution, door.start, door.end)
            elif state == "unknown":
                band = _segment_distance(X, Y, door.start, door.end) <= resolution
                cost = np.where(band, np.maximum(cost, unknown_door_cost), cost)
        return cls._assemble(
            occupied,
            cost,
            resolution,
            origin,
            headings,
            footprint,
            margin,
            places={p.name: (p.x, p.y) for p in world.places},
            landmarks=tuple(lm.position for lm in world.landmarks),
            world=world,
            source=world.landscape,
        )

    @classmethod
    def from_raster(
        cls,
        raster: OccupancyRaster,
        *,
        resolution: float | None = None,
        headings: int = 16,
        footprint: Footprint | None = None,
        margin: float = 0.0,
        unknown_as_occupied: bool = True,
    ) -> Grid:
        """Use an occupancy raster at its own ``resolution`` or any other, resampled conservatively (see
        :func:`resample`: a cell is occupied when any raster cell it overlaps is occupied, or unknown while
        ``unknown_as_occupied``)."""
        occ = raster.occupied | raster.unknown if unknown_as_occupied else raster.occupied.copy()
        res = raster.resolution if resolution is None else resolution
        _check_common(res, headings, margin)
        occ = resample(occ, raster.resolution, res)
        origin = (raster.origin[0] + res / 2, raster.origin[1] + res / 2)
        cost = np.ones(occ.shape, dtype=np.float64)
        return cls._assemble(
            np.ascontiguousarray(occ), cost, res, origin, headings, footprint, margin, source=raster.source
        )

    @classmethod
    def _assemble(
        cls,
        occupied: BoolArray,
        cost: FloatArray,
        res: float,
        origin: Point,
        headings: int,
        footprint: Footprint | None,
        margin: float,
        *,
        places: dict[str, Point] | None = None,
        landmarks: tuple[Point, ...] = (),
        world: World | None = None,
        source: str = "<grid>",
    ) -> Grid:
        if footprint is None:
            footprint = load_params().radius
        if isinstance(footprint, (int, float)):
            radius = float(footprint)
        else:
            radius = max(math.hypot(float(x), float(y)) for x, y in footprint)
        kernels = footprint_kernels(footprint, margin, res, headings)
        return cls(
            occupied_bits=pack_mask(occupied),
            free_bits=pack_mask(_free_space(occupied, kernels, outside=True)),
            region_cost=cost,
            resolution=float(res),
            origin=(float(origin[0]), float(origin[1])),
            headings=headings,
            footprint=footprint,
            margin=margin,
            robot_radius=radius,
            kernels=kernels,
            places=dict(places or {}),
            landmarks=landmarks,
            world=world,
            source=source,
        )

    def _mask_on_grid(self, values: FloatArray, mask_res: float, mask_origin: Point, what: str,
                      background: float) -> FloatArray:
        """``values`` (a mask's cells, already conservative per cell) laid on this grid's cells: resampled
        (largest value per cell) when the resolutions differ, then placed at its origin, which must fall on a
        cell corner of the grid; cells the mask does not cover get ``background``."""
        res = self.resolution
        if not math.isclose(mask_res, res, rel_tol=1e-9):
            values = _resample_max(values, mask_res, res, background)
        corner = (self.origin[0] - res / 2, self.origin[1] - res / 2)
        off = ((mask_origin[0] - corner[0]) / res, (mask_origin[1] - corner[1]) / res)
        dc, dr = round(off[0]), round(off[1])
        if abs(off[0] - dc) > 1e-6 or abs(off[1] - dr) > 1e-6:
            raise InvalidArgument(
                f"{what}: origin ({mask_origin[0]:g}, {mask_origin[1]:g}) is not on the map's cell grid (corner "
                f"({corner[0]:g}, {corner[1]:g}), {res:g} m cells): it is {off[0]:.3f}, {off[1]:.3f} cells away; "
                "give the mask the map's origin and resolution"
            )
        out = np.full(self.shape, background)
        rows, cols = values.shape
        r0, c0 = max(0, dr), max(0, dc)
        r1, c1 = min(self.shape[0], dr + rows), min(self.shape[1], dc + cols)
        if r0 < r1 and c0 < c1:
            out[r0:r1, c0:c1] = values[r0 - dr : r1 - dr, c0 - dc : c1 - dc]
        return out

    def with_keepout(self, mask: FilterMask) -> Grid:
        """A new grid where the mask's occupied cells (OccupancyGrid value 100, Nav2's keepout filter) are
        forbidden to every pose of the footprint: they count as occupied."""
        keep = self._mask_on_grid((mask.values >= 100).astype(np.float64), mask.resolution, mask.origin,
                                  f"keepout mask {mask.source}", 0.0) > 0
        return self._with_occupied(keep)

    def with_speed_mask(self, mask: FilterMask, *, base: float = SPEED_BASE,
                        multiplier: float = SPEED_MULTIPLIER) -> Grid:
        """A new grid with a Nav2 percent speed mask applied: a cell of value v > 0 limits the speed to
        ``L = base + multiplier * v`` percent, so forward cost there is multiplied by ``100 / L`` (as a region
        cost: the largest multiplier wins); 0 and unknown cells set no limit, a limit of 100 % or more costs
        nothing extra, and a limit of 0 % or less forbids the cell like a keepout."""
        if not (math.isfinite(base) and math.isfinite(multiplier)):
            raise InvalidArgument(f"speed mask base and multiplier must be finite, got {base!r}, {multiplier!r}")
        v = mask.values.astype(np.float64)
        limit = base + multiplier * v
        limited = v > 0
        factor = np.ones(v.shape)
        factor[limited & (limit > 0)] = 100.0 / np.minimum(limit[limited & (limit > 0)], 100.0)
        factor[limited & (limit <= 0)] = np.inf
        on_grid = self._mask_on_grid(factor, mask.resolution, mask.origin, f"speed mask {mask.source}", 1.0)
        stopped = np.isinf(on_grid)
        grid = self._with_occupied(stopped) if stopped.any() else self
        cost = np.maximum(self.region_cost, np.where(stopped, 1.0, on_grid))
        return replace(grid, region_cost=np.ascontiguousarray(cost))

    def _with_occupied(self, added: BoolArray) -> Grid:
        """A new grid with the cells ``added`` occupied; free space shrinks by their footprint dilation."""
        before = self.occupied
        added = added & ~before
        if not added.any():
            return self
        occupied = before | added
        if self.free_bits.shape[0] == 1:
            blocked = pack_mask(_blocked(added, self.kernels[0], outside=False))[None]
        else:
            blocked = pack_mask(np.stack([_blocked(added, kern, False) for kern in self.kernels]))
        return replace(self, occupied_bits=pack_mask(occupied), free_bits=self.free_bits & ~blocked)

    def with_obstacle(self, obstacle: Wall | Cylinder) -> Grid:
        """A new grid with ``obstacle`` added permanently; only the obstacle is rasterised.

        Free space shrinks by the footprint-dilated new cells only; the distance field is recomputed on first
        use (one exact transform), region costs are kept.
        """
        added = np.zeros(self.shape, dtype=bool)
        _mark_obstacle(added, self.origin, self.resolution, obstacle)
        grid = self._with_occupied(added)
        if grid is self:
            return self
        world = self.world
        if world is not None:
            world = replace(world, obstacles=(*world.obstacles, obstacle))
        return replace(grid, world=world)


def _check_common(resolution: float, headings: int, margin: float) -> None:
    if not (math.isfinite(resolution) and resolution > 0):
        raise InvalidArgument(f"resolution must be a positive number of metres, got {resolution!r}")
    if headings not in HEADING_COUNTS:
        raise InvalidArgument(f"headings must be one of {HEADING_COUNTS}, got {headings!r}")
    if not (math.isfinite(margin) and margin >= 0):
        raise InvalidArgument(f"margin must be >= 0 metres, got {margin!r}")
