"""2½-D landmark visibility for the pan-tilt camera: from which poses a landmark can be acquired.

The world's items have a 2-D extent and a constant elevation range (paper, Section 2: elevation "is not used by
the path planner although it is used by the landmark acquisition process"). A landmark is *acquirable* from a
pose when the segment from the camera (the pose's (x, y) at ``camera.mount_height``) to some point of the
landmark's elevation interval is clear of every occluder's 2½-D extent, no longer than the camera's range, at a
tilt within the tilt stops, and at a pan (bearing minus the robot's heading) within the pan stops.

Occluders: walls and cylinders with their elevation ranges (the world's ``elevation`` where an item has none;
unbounded when the world has none either), and doors by state: a closed door is a wall of the world's
elevation; an ``unknown`` door counts as closed too, so a planned acquisition never relies on seeing through a
door that may be shut; an open door occludes nothing. A landmark with no elevation of its own spans the world's
elevation (a point at camera height when the world has none). The occluder a landmark is mounted on (the wall or
pillar its position lies on, to within ``MOUNT_TOLERANCE``) does not hide it: the model gives a landmark no
facing, so it is seen from either side of its mount.

Why it is exact: along the segment from camera C (height h) to the landmark's point (x_L, y_L, z), the height at
fraction t of the way is h + t (z - h). An occluder whose 2-D extent the segment's ground track meets for t in
[ta, tb] with elevation [e0, e1] hides exactly the z with h + t (z - h) in [e0, e1] for some t in [ta, tb]:
for fixed t that is z in [h + (e0 - h)/t, h + (e1 - h)/t], and since the bounds are monotone in t the union over
[ta, tb] is the interval spanned by the bounds at ta and tb. Range and tilt are intervals of z too, so the visible
part of the landmark is an interval minus a finite union of closed intervals, computed exactly.
:func:`sight` answers one pose (with the pan and tilt to point at the chosen point); :func:`acquirable`
answers every cell of a grid for every heading with the same kernel.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from ark.errors import InvalidArgument
from ark.params import RobotParams
from ark.world.model import Cylinder, Door, Landmark, Wall, World

__all__ = [
    "MOUNT_TOLERANCE", "Camera", "Occluders", "Sight", "acquirable", "find_landmark", "landmark_elevation",
    "line_clear", "occluders", "sight",
]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

MOUNT_TOLERANCE = 1e-3  # metres: an occluder this close to the landmark's position is its mount
_UNBOUNDED = 1e9  # metres: the elevation of an item in a world that gives none (taller than any sight line)
_INSET = 0.01  # metres: the chosen point keeps this far (at most half the gap) from an occluded part


@dataclass(frozen=True, slots=True)
class Camera:
    """The pan-tilt camera (``[camera]`` of ``robot.toml``); angles in radians, rates in rad/s."""

    height: float
    pan_min: float
    pan_max: float
    tilt_min: float
    tilt_max: float
    pan_rate: float
    tilt_rate: float
    range: float
    hfov: float
    vfov: float

    @classmethod
    def from_params(cls, p: RobotParams) -> Camera:
        """The camera of a robot's parameters."""
        return cls(p.camera_height, p.camera_pan_min, p.camera_pan_max, p.camera_tilt_min, p.camera_tilt_max,
                   p.camera_pan_rate, p.camera_tilt_rate, p.camera_range, p.camera_hfov, p.camera_vfov)

    def slew_time(self, pan: float, tilt: float, from_pan: float = 0.0, from_tilt: float = 0.0) -> float:
        """Seconds to move both axes (at once, each at its rate) from ``(from_pan, from_tilt)`` to ``(pan, tilt)``."""
        return max(abs(pan - from_pan) / self.pan_rate, abs(tilt - from_tilt) / self.tilt_rate)


@dataclass(frozen=True, eq=False)
class Occluders:
    """The occluders of a world as arrays: kind 0 a wall (a, b its ends), 1 a cylinder (a its centre,
    ``b[0]`` its radius); ``elev[i]`` its elevation range [e0, e1]."""

    kind: npt.NDArray[np.int64]
    a: FloatArray
    b: FloatArray
    elev: FloatArray
    names: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.names)


@dataclass(frozen=True, slots=True)
class Sight:
    """The answer for one pose: whether the landmark is acquirable, and if so the point aimed at
    (``z`` on its elevation interval), the ``pan`` and ``tilt`` to aim there (radians) and the 3-D ``distance``."""

    landmark: str
    visible: bool
    pan: float = math.nan
    tilt: float = math.nan
    z: float = math.nan
    distance: float = math.nan


def _elevation(item_elev: tuple[float, float] | None, world: World) -> tuple[float, float]:
    if item_elev is not None:
        return item_elev
    if world.elevation is not None:
        return world.elevation
    return (-_UNBOUNDED, _UNBOUNDED)


def occluders(world: World, extra: Sequence[Wall | Cylinder] = (), open_doors: Sequence[str] = ()) -> Occluders:
    """The occluders of ``world`` (see the module docstring) plus ``extra`` items; the doors named in
    ``open_doors`` are taken as open whatever the map says (the simulator's truth at some moment)."""
    kinds: list[int] = []
    a: list[tuple[float, float]] = []
    b: list[tuple[float, float]] = []
    elev: list[tuple[float, float]] = []
    names: list[str] = []
    items: list[Wall | Cylinder | Door] = [*world.obstacles, *world.doors, *extra]
    for item in items:
        if isinstance(item, Door):
            if item.state == "open" or item.name in open_doors:
                continue
            kinds.append(0)
            a.append(item.start)
            b.append(item.end)
            elev.append(_elevation(None, world))
        elif isinstance(item, Wall):
            kinds.append(0)
            a.append(item.start)
            b.append(item.end)
            elev.append(_elevation(item.elevation, world))
        else:
            kinds.append(1)
            a.append(item.center)
            b.append((item.radius, 0.0))
            elev.append(_elevation(item.elevation, world))
        names.append(item.name)
    return Occluders(np.array(kinds, dtype=np.int64), np.array(a, dtype=np.float64).reshape(-1, 2),
                     np.array(b, dtype=np.float64).reshape(-1, 2), np.array(elev, dtype=np.float64).reshape(-1, 2),
                     tuple(names))


def find_landmark(world: World, name: str) -> Landmark:
    """The landmark called ``name``; :class:`InvalidArgument` listing the known ones when there is none."""
    for lm in world.landmarks:
        if lm.name == name:
            return lm
    known = ", ".join(sorted(lm.name for lm in world.landmarks)) or "none"
    raise InvalidArgument(f"no landmark named {name!r} (known: {known})")


def landmark_elevation(world: World, landmark: Landmark, camera: Camera) -> tuple[float, float]:
    """The landmark's elevation interval (see the module docstring for the defaults)."""
    if landmark.elevation is not None:
        return landmark.elevation
    if world.elevation is not None:
        return world.elevation
    return (camera.height, camera.height)


@numba.njit(cache=True, nogil=True)
def _track_hit(  # pragma: no cover
    kind: int, ax: float, ay: float, bx: float, by: float, cx: float, cy: float, dx: float, dy: float
) -> tuple[float, float]:
    """The t-range [ta, tb] (within [0, 1]) where the ground track C + t D meets the occluder; ta > tb: none."""
    if kind == 1:
        fx, fy = cx - ax, cy - ay
        aa = dx * dx + dy * dy
        bb = 2.0 * (fx * dx + fy * dy)
        cc = fx * fx + fy * fy - bx * bx
        disc = bb * bb - 4.0 * aa * cc
        if aa == 0.0 or disc < 0.0:
            return (1.0, 0.0) if cc > 0.0 else (0.0, 1.0)
        root = math.sqrt(disc)
        return max(0.0, (-bb - root) / (2.0 * aa)), min(1.0, (-bb + root) / (2.0 * aa))
    ex, ey = bx - ax, by - ay
    denom = dx * ey - dy * ex
    wx, wy = ax - cx, ay - cy
    if abs(denom) <= 1e-15 * (abs(dx) + abs(dy)) * (abs(ex) + abs(ey)):
        if abs(wx * dy - wy * dx) > 1e-12 * (abs(dx) + abs(dy)):
            return 1.0, 0.0  # parallel, apart
        dd = dx * dx + dy * dy
        if dd == 0.0:
            return 1.0, 0.0
        t1 = (wx * dx + wy * dy) / dd
        t2 = ((bx - cx) * dx + (by - cy) * dy) / dd
        return max(0.0, min(t1, t2)), min(1.0, max(t1, t2))  # collinear: the overlap
    t = (wx * ey - wy * ex) / denom
    s = (wx * dy - wy * dx) / denom
    eps = 1e-12
    if -eps <= t <= 1.0 + eps and -eps <= s <= 1.0 + eps:
        t = min(1.0, max(0.0, t))
        return t, t
    return 1.0, 0.0


@numba.njit(cache=True, nogil=True)
def _visible_z(  # pragma: no cover
    cx: float,
    cy: float,
    ch: float,
    lx: float,
    ly: float,
    z0: float,
    z1: float,
    kind: npt.NDArray[np.int64],
    a: FloatArray,
    b: FloatArray,
    elev: FloatArray,
    tilt_min: float,
    tilt_max: float,
    reach: float,
    work: FloatArray,
) -> float:
    """The visible point of the landmark's interval [z0, z1] nearest its middle (kept ``_INSET`` from any occluded
    part), or NaN when no point of it is visible. ``work`` is scratch space of shape (n occluders, 2)."""
    dx, dy = lx - cx, ly - cy
    d = math.sqrt(dx * dx + dy * dy)
    if d > reach:
        return math.nan
    lo, hi = z0, z1
    vert = math.sqrt(reach * reach - d * d)
    lo = max(lo, ch - vert)
    hi = min(hi, ch + vert)
    if d > 0.0:
        lo = max(lo, ch + d * math.tan(tilt_min))
        hi = min(hi, ch + d * math.tan(tilt_max))
    if lo > hi:
        return math.nan
    cut = 1.0 - MOUNT_TOLERANCE / d if d > 0.0 else 0.0
    n = 0
    for i in range(len(kind)):
        ta, tb = _track_hit(kind[i], a[i, 0], a[i, 1], b[i, 0], b[i, 1], cx, cy, dx, dy)
        tb = min(tb, cut)
        if ta > tb:
            continue
        ta = max(ta, 1e-12)
        tb = max(tb, ta)
        e0, e1 = elev[i, 0], elev[i, 1]
        s = min(ch + (e0 - ch) / ta, ch + (e0 - ch) / tb)
        e = max(ch + (e1 - ch) / ta, ch + (e1 - ch) / tb)
        if e < lo or s > hi:
            continue
        work[n, 0] = s
        work[n, 1] = e
        n += 1
    mid = min(max(0.5 * (z0 + z1), lo), hi)
    if n == 0:
        return mid
    order = np.arange(n)  # insertion sort by block start: n is small, and numba's argsort is not cached
    for i in range(1, n):
        j = i
        while j > 0 and work[order[j - 1], 0] > work[order[j], 0]:
            order[j - 1], order[j] = order[j], order[j - 1]
            j -= 1
    best = math.nan
    best_gap = math.inf
    gap_lo = lo  # the free gap runs from gap_lo (closed iff gap_lo_closed) up to the next block's start
    gap_lo_closed = True
    j = 0
    while True:
        if j < n:
            blk_s = work[order[j], 0]
            blk_e = work[order[j], 1]
            j += 1
            while j < n and work[order[j], 0] <= blk_e:
                blk_e = max(blk_e, work[order[j], 1])
                j += 1
            gap_hi = min(blk_s, hi)
            gap_hi_closed = blk_s > hi
        else:
            blk_e = math.inf
            gap_hi = hi
            gap_hi_closed = True
        width = gap_hi - gap_lo
        if width > 0.0 or (width == 0.0 and gap_lo_closed and gap_hi_closed):
            inset = min(0.5 * width, _INSET)
            low = gap_lo if gap_lo_closed else gap_lo + inset
            high = gap_hi if gap_hi_closed else gap_hi - inset
            z = min(max(mid, low), high)
            if abs(z - mid) < best_gap:
                best_gap = abs(z - mid)
                best = z
        if blk_e >= hi:
            break
        gap_lo = blk_e
        gap_lo_closed = False
    return best


def line_clear(occ: Occluders, eye: tuple[float, float, float], target: tuple[float, float, float]) -> bool:
    """Whether the segment from ``eye`` to ``target`` (x, y, z) misses every occluder (the target's mount aside)."""
    work = np.empty((max(len(occ), 1), 2))
    z = _visible_z(eye[0], eye[1], eye[2], target[0], target[1], target[2], target[2], occ.kind, occ.a, occ.b,
                   occ.elev, -math.pi / 2, math.pi / 2, math.inf, work)
    return not math.isnan(z)


def _camera_args(cam: Camera) -> tuple[float, float, float]:
    return cam.tilt_min, cam.tilt_max, cam.range


def _wrap(angle: float) -> float:
    return math.remainder(angle, 2.0 * math.pi)


def sight(world: World | Occluders, pose: tuple[float, float, float], landmark: Landmark, camera: Camera,
          *, world_for_defaults: World | None = None) -> Sight:
    """Whether ``landmark`` is acquirable from ``pose`` = (x, y, heading in radians), and how to aim at it.

    ``world`` is a world (its occluders are derived) or prepared :class:`Occluders`, in which case
    ``world_for_defaults`` supplies the default elevations.
    """
    occ = occluders(world) if isinstance(world, World) else world
    defaults = world if isinstance(world, World) else world_for_defaults
    if defaults is None:
        raise InvalidArgument("sight() on prepared occluders needs world_for_defaults")
    z0, z1 = landmark_elevation(defaults, landmark, camera)
    x, y, theta = pose
    lx, ly = landmark.position
    work = np.empty((max(len(occ), 1), 2))
    z = _visible_z(x, y, camera.height, lx, ly, z0, z1, occ.kind, occ.a, occ.b, occ.elev, *_camera_args(camera), work)
    if math.isnan(z):
        return Sight(landmark.name, False)
    pan = _wrap(math.atan2(ly - y, lx - x) - theta)
    d = math.hypot(lx - x, ly - y)
    tilt = math.atan2(z - camera.height, d)
    within_stops = camera.pan_min <= pan <= camera.pan_max  # else in sight, but behind the pan unit's stops
    return Sight(landmark.name, within_stops, pan, tilt, z, math.hypot(d, z - camera.height))


@numba.njit(cache=True, nogil=True)
def _visible_cells(  # pragma: no cover
    xs: FloatArray,
    ys: FloatArray,
    ch: float,
    lx: float,
    ly: float,
    z0: float,
    z1: float,
    kind: npt.NDArray[np.int64],
    a: FloatArray,
    b: FloatArray,
    elev: FloatArray,
    tilt_min: float,
    tilt_max: float,
    reach: float,
    out: BoolArray,
    bearing: FloatArray,
) -> None:
    work = np.empty((max(len(kind), 1), 2))
    for r in range(len(ys)):
        dy = ly - ys[r]
        if abs(dy) > reach:
            continue
        for c in range(len(xs)):
            dx = lx - xs[c]
            if dx * dx + dy * dy > reach * reach:
                continue
            z = _visible_z(xs[c], ys[r], ch, lx, ly, z0, z1, kind, a, b, elev, tilt_min, tilt_max, reach, work)
            if not math.isnan(z):
                out[r, c] = True
                bearing[r, c] = math.atan2(dy, dx)


def _near(occ: Occluders, centre: tuple[float, float], reach: float) -> Occluders:
    """The occluders whose bounding box meets the disc of ``reach`` round ``centre`` (every sight line lies in it)."""
    if len(occ) == 0:
        return occ
    radius = np.where(occ.kind == 1, occ.b[:, 0], 0.0)
    lo = np.where(occ.kind[:, None] == 1, occ.a - radius[:, None], np.minimum(occ.a, occ.b))
    hi = np.where(occ.kind[:, None] == 1, occ.a + radius[:, None], np.maximum(occ.a, occ.b))
    c = np.asarray(centre)
    gap = np.maximum(0.0, np.maximum(lo - c, c - hi))
    keep = np.hypot(gap[:, 0], gap[:, 1]) <= reach
    idx = np.flatnonzero(keep)
    return Occluders(occ.kind[idx], occ.a[idx], occ.b[idx], occ.elev[idx], tuple(occ.names[i] for i in idx))


def acquirable(occ: Occluders, world: World, landmark: Landmark, camera: Camera, xs: FloatArray, ys: FloatArray,
               headings: FloatArray) -> BoolArray:
    """``out[k, r, c]``: ``landmark`` is acquirable from (xs[c], ys[r]) facing ``headings[k]`` (radians)."""
    z0, z1 = landmark_elevation(world, landmark, camera)
    near = _near(occ, landmark.position, camera.range)
    vis = np.zeros((len(ys), len(xs)), dtype=bool)
    bearing = np.zeros((len(ys), len(xs)))
    _visible_cells(np.ascontiguousarray(xs, dtype=np.float64), np.ascontiguousarray(ys, dtype=np.float64),
                   camera.height, landmark.position[0], landmark.position[1], z0, z1, near.kind,
                   np.ascontiguousarray(near.a), np.ascontiguousarray(near.b), np.ascontiguousarray(near.elev),
                   *_camera_args(camera), vis, bearing)
    out = np.zeros((len(headings), len(ys), len(xs)), dtype=bool)
    for k, theta in enumerate(np.asarray(headings, dtype=np.float64).tolist()):
        pan = np.remainder(bearing - theta + math.pi, 2 * math.pi) - math.pi
        out[k] = vis & (pan >= camera.pan_min) & (pan <= camera.pan_max)
    return out
