"""The sonar ring: an exact cone model of each transducer, batched over all sensors and all shapes.

Each sensor sits on the robot's rim at its bearing and looks outwards along it; its beam is the wedge
of half-width ``beam/2`` with its apex at the sensor. The true range of a sensor is the distance from
the apex to the nearest point of any shape inside the wedge (not the nearest point along a few rays,
which would miss a thin railing between two rays). Segments and circles are handled exactly:

* a segment meets the (convex) wedge in a sub-segment, found by clipping its parameter against the two
  half-planes bounding the wedge; the nearest point is the apex's projection clamped to it;
* a circle's nearest point inside the wedge is either its unconstrained nearest point (when that lies
  inside the wedge) or the first entry point of one of the two boundary rays.

The kernel loops over sensors and primitives compiled with numba: a ring over a lab of a hundred
primitives costs microseconds, where the same arithmetic as numpy array operations costs a few hundred
(the overhead of many small arrays). Thick walls are given as capsules already decomposed into two
segments and two end circles (:mod:`ark.sim.geometry`), so the model matches the physics engine's shapes exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from numba import njit

from ark.params import RobotParams

__all__ = ["ConeReading", "SonarRing", "cone_ranges"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


@dataclass(frozen=True)
class ConeReading:
    """True (noise-free) ranges of every sensor and which obstacle gave each echo (-1: no echo).

    ``faithful[i]`` says the echo is the nearest surface in the beam: always so without specular loss; with
    it, False when a nearer surface was lost and the echo comes from farther away (an unsound reading).
    """

    ranges: FloatArray
    obstacle: IntArray
    faithful: npt.NDArray[np.bool_] | None = None


@njit(cache=True)
def _segment_distance(ax: float, ay: float, nl: tuple[float, float], nr: tuple[float, float],
                      x0: float, y0: float, x1: float, y1: float, cos_spec: float) -> float:  # pragma: no cover
    """Distance from apex A to the nearest point of one segment inside the wedge (inf: none)."""
    rx, ry = x0 - ax, y0 - ay  # P0 - A
    dx, dy = x1 - x0, y1 - y0
    t_lo, t_hi = 0.0, 1.0
    for nx, ny in (nl, nr):
        a = rx * nx + ry * ny
        b = dx * nx + dy * ny
        if b > 0:
            t_lo = max(t_lo, -a / b)
        elif b < 0:
            t_hi = min(t_hi, -a / b)
        elif a < 0:
            return np.inf
    if t_lo > t_hi:
        return np.inf
    length2 = dx * dx + dy * dy
    t = -(rx * dx + ry * dy) / length2 if length2 > 0 else 0.0
    t = min(max(t, t_lo), t_hi)
    qx, qy = rx + t * dx, ry + t * dy
    dist = math.sqrt(qx * qx + qy * qy)
    # specular loss: the incidence angle between the echo's path and the segment's normal is too wide
    if cos_spec > -1.0 and dist > 0 and length2 > 0 and abs(qx * dy - qy * dx) / (dist * math.sqrt(length2)) < cos_spec:
        return np.inf
    return dist


@njit(cache=True)
def _circle_distance(ax: float, ay: float, rays: tuple[tuple[float, float], tuple[float, float]],
                     nl: tuple[float, float], nr: tuple[float, float],
                     cx: float, cy: float, r: float, cos_spec: float) -> float:  # pragma: no cover
    """Distance from apex A to the nearest point of one disc inside the wedge (inf: none)."""
    rx, ry = cx - ax, cy - ay  # C - A
    centre = math.sqrt(rx * rx + ry * ry)
    if centre <= r:
        return 0.0
    scale = (centre - r) / centre
    qx, qy = rx * scale, ry * scale  # the unconstrained nearest point meets the surface head-on
    if qx * nl[0] + qy * nl[1] >= 0 and qx * nr[0] + qy * nr[1] >= 0:
        return centre - r
    best = np.inf
    for ux, uy in rays:  # otherwise the nearest point lies on a boundary ray: its first entry point
        proj = rx * ux + ry * uy
        disc = proj * proj - centre * centre + r * r
        if disc < 0:
            continue
        t = proj - math.sqrt(disc)
        if t < 0:
            continue
        if cos_spec > -1.0:
            ex, ey = t * ux - rx, t * uy - ry  # entry point minus centre: the outward normal times r
            if -(ex * ux + ey * uy) / r < cos_spec:
                continue
        best = min(best, t)
    return best


@njit(cache=True)
def _cone_kernel(apex: FloatArray, dirs: FloatArray, half: float, max_range: float,
                 segments: FloatArray, circles: FloatArray, segment_ids: IntArray, circle_ids: IntArray,
                 cos_spec: float, out_range: FloatArray, out_id: IntArray) -> None:  # pragma: no cover
    c, s = math.cos(half), math.sin(half)
    # bounding circles of the primitives: a cheap test skips those that cannot beat the best echo so far,
    # or that lie wholly behind the sensor (every point of a wedge narrower than 180 degrees is ahead of it)
    n_seg, n_circ = segments.shape[0], circles.shape[0]
    bx = np.empty(n_seg + n_circ)
    by = np.empty(n_seg + n_circ)
    br = np.empty(n_seg + n_circ)
    for j in range(n_seg):
        bx[j] = 0.5 * (segments[j, 0] + segments[j, 2])
        by[j] = 0.5 * (segments[j, 1] + segments[j, 3])
        br[j] = 0.5 * math.hypot(segments[j, 2] - segments[j, 0], segments[j, 3] - segments[j, 1])
    for j in range(n_circ):
        bx[n_seg + j], by[n_seg + j], br[n_seg + j] = circles[j, 0], circles[j, 1], circles[j, 2]
    for i in range(apex.shape[0]):
        dx, dy = dirs[i, 0], dirs[i, 1]
        left = (dx * c - dy * s, dx * s + dy * c)
        right = (dx * c + dy * s, -dx * s + dy * c)
        nl = (left[1], -left[0])  # inward normal: right of the left boundary ray
        nr = (-right[1], right[0])  # inward normal: left of the right boundary ray
        ax, ay = apex[i, 0], apex[i, 1]
        best, who = max_range, -1
        for j in range(n_seg + n_circ):
            ox, oy = bx[j] - ax, by[j] - ay
            if ox * dx + oy * dy < -br[j] or math.sqrt(ox * ox + oy * oy) - br[j] > best:
                continue
            if j < n_seg:
                d = _segment_distance(ax, ay, nl, nr, segments[j, 0], segments[j, 1], segments[j, 2],
                                      segments[j, 3], cos_spec)
                ident = segment_ids[j]
            else:
                k = j - n_seg
                d = _circle_distance(ax, ay, (left, right), nl, nr, circles[k, 0], circles[k, 1], circles[k, 2],
                                     cos_spec)
                ident = circle_ids[k]
            if d < best or (d == best and who < 0):
                best, who = d, ident
        if best <= max_range:
            out_range[i], out_id[i] = best, who
        else:
            out_range[i], out_id[i] = max_range, -1


@njit(cache=True)
def _ring_kernel(x: float, y: float, theta: float, bearings: FloatArray, radius: float, half: float,
                 max_range: float, segments: FloatArray, circles: FloatArray, segment_ids: IntArray,
                 circle_ids: IntArray, cos_spec: float, out_range: FloatArray,
                 out_id: IntArray) -> None:  # pragma: no cover
    n = bearings.shape[0]
    apex = np.empty((n, 2))
    dirs = np.empty((n, 2))
    for i in range(n):
        dirs[i, 0], dirs[i, 1] = math.cos(theta + bearings[i]), math.sin(theta + bearings[i])
        apex[i, 0], apex[i, 1] = x + radius * dirs[i, 0], y + radius * dirs[i, 1]
    _cone_kernel(apex, dirs, half, max_range, segments, circles, segment_ids, circle_ids, cos_spec, out_range, out_id)


def cone_ranges(
    apex: FloatArray,
    dirs: FloatArray,
    half_width: float,
    max_range: float,
    segments: FloatArray,
    circles: FloatArray,
    segment_ids: IntArray,
    circle_ids: IntArray,
    specular: float | None = None,
) -> ConeReading:
    """Exact nearest echo inside each sensor's wedge.

    ``apex`` and ``dirs`` are (S, 2): sensor positions and unit look directions in the world frame;
    ``segments`` is (N, 4) ``x0, y0, x1, y1``; ``circles`` is (M, 3) ``cx, cy, r``; the id arrays name
    the obstacle each primitive belongs to. ``specular`` (radians) drops echoes whose incidence angle
    exceeds it. Echoes beyond ``max_range`` are no echo: range ``max_range``, obstacle -1.
    """
    n = apex.shape[0]
    out_range = np.empty(n, dtype=np.float64)
    out_id = np.empty(n, dtype=np.int64)
    cos_spec = -2.0 if specular is None else math.cos(specular)
    _cone_kernel(np.ascontiguousarray(apex, dtype=np.float64), np.ascontiguousarray(dirs, dtype=np.float64),
                 half_width, max_range, segments, circles, segment_ids, circle_ids, cos_spec, out_range, out_id)
    return ConeReading(out_range, out_id)


class SonarRing:
    """The robot's sonar ring: sensor placement from the parameters, noise, clamping and specular loss.

    ``noise`` scales the relative error (1.0 = the configured accuracy, uniform within +-accuracy);
    ``specular_deg`` (None = off) is the incidence angle beyond which a surface gives no echo.
    """

    def __init__(self, params: RobotParams, *, noise: float = 1.0, specular_deg: float | None = None) -> None:
        self.params = params
        self.bearings = np.array(params.sonar_bearings, dtype=np.float64)
        self.noise = noise
        self.specular = None if specular_deg is None else math.radians(specular_deg)
        self._cos_spec = -2.0 if self.specular is None else math.cos(self.specular)
        self._noise_block = np.empty((0, 0))
        self._noise_next = 0

    def geometry(self, x: float, y: float, theta: float) -> tuple[FloatArray, FloatArray]:
        """Sensor apexes on the rim and unit look directions in the world frame, for a robot pose."""
        angles = theta + self.bearings
        dirs = np.stack((np.cos(angles), np.sin(angles)), axis=1)
        apex = np.array([x, y]) + self.params.radius * dirs
        return apex, dirs

    def true_ranges(
        self,
        x: float,
        y: float,
        theta: float,
        segments: FloatArray,
        circles: FloatArray,
        segment_ids: IntArray,
        circle_ids: IntArray,
    ) -> ConeReading:
        """Noise-free exact cone ranges for a robot pose."""
        p = self.params
        n = self.bearings.shape[0]
        out_range = np.empty(n, dtype=np.float64)
        out_id = np.empty(n, dtype=np.int64)
        _ring_kernel(x, y, theta, self.bearings, p.radius, p.sonar_beam_width / 2.0, p.sonar_max_range, segments,
                     circles, segment_ids, circle_ids, self._cos_spec, out_range, out_id)
        if self.specular is None:
            return ConeReading(out_range, out_id, out_id >= 0)
        exact_range = np.empty(n, dtype=np.float64)
        exact_id = np.empty(n, dtype=np.int64)
        _ring_kernel(x, y, theta, self.bearings, p.radius, p.sonar_beam_width / 2.0, p.sonar_max_range, segments,
                     circles, segment_ids, circle_ids, -2.0, exact_range, exact_id)
        return ConeReading(out_range, out_id, (out_id >= 0) & (out_range == exact_range))

    def measure(self, reading: ConeReading, rng: np.random.Generator) -> tuple[float, ...]:
        """What the sensors report: about 1 % noise, clamped to [min, max]; no echo reads max range."""
        p = self.params
        if self._noise_next >= self._noise_block.shape[0]:
            # draw noise for many rings at once: the same stream of numbers, far fewer calls
            self._noise_block = rng.uniform(-1.0, 1.0, size=(256, reading.ranges.shape[0]))
            self._noise_next = 0
        u = self._noise_block[self._noise_next]
        self._noise_next += 1
        hi = p.sonar_max_range
        noisy = np.clip(reading.ranges * (1.0 + (self.noise * p.sonar_accuracy) * u), p.sonar_min_range, hi)
        return tuple(np.where(reading.obstacle >= 0, noisy, hi).tolist())
