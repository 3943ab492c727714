"""The 2½-D visibility test against an independent dense ray check (ACQ-1, ACQ-2)."""

from __future__ import annotations

import math
import random
from pathlib import Path

import numpy as np
from acquire_worlds import room_behind_walls

from ark.params import load as load_params
from ark.world.model import Cylinder, Door, Landmark, Wall, World
from ark.world.parser import load_world
from ark.world.visibility import Camera, acquirable, find_landmark, occluders, sight

CAMERA = Camera.from_params(load_params())


def _solids(world: World) -> list[tuple[Wall | Cylinder, tuple[float, float]]]:
    default = world.elevation if world.elevation is not None else (-1e9, 1e9)
    solids: list[tuple[Wall | Cylinder, tuple[float, float]]] = [(o, o.elevation or default) for o in world.obstacles]
    solids += [(Wall(d.name, d.start, d.end), default) for d in world.doors if d.state != "open"]
    return solids


def _blocked_points(world: World, p: np.ndarray, w: float) -> np.ndarray:
    """Which 3-D points (rows of p) lie in some occluder's solid, walls thickened to boxes w either side."""
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    hit = np.zeros(len(p), dtype=bool)
    for o, (e0, e1) in _solids(world):
        inside_z = (e0 - w <= z) & (z <= e1 + w)
        if isinstance(o, Cylinder):
            hit |= inside_z & (np.hypot(x - o.center[0], y - o.center[1]) <= o.radius + w)
        else:
            (ax, ay), (bx, by) = o.start, o.end
            dx, dy = bx - ax, by - ay
            t = np.clip(((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy), 0.0, 1.0)
            hit |= inside_z & (np.hypot(x - ax - t * dx, y - ay - t * dy) <= w)
    return hit


def _dense_clear_z(world: World, pose: tuple[float, float], lm: Landmark, w: float, zs: list[float]) -> list[float]:
    """The z of ``zs`` whose sight line from the camera to the landmark's point at z is in range and tilt and whose
    sample points (every w, the last 2 w, the landmark's mount, left out) all miss every solid."""
    cx, cy = pose
    lx, ly = lm.position
    d = math.hypot(lx - cx, ly - cy)
    out = []
    for z in zs:
        length = math.hypot(d, z - CAMERA.height)
        tilt = math.atan2(z - CAMERA.height, d)
        if length > CAMERA.range or not CAMERA.tilt_min <= tilt <= CAMERA.tilt_max:
            continue
        t = np.arange(1, max(2, math.ceil(length / w))) * w / length
        t = t[t * length <= length - 2 * w]
        pts = np.stack([cx + t * (lx - cx), cy + t * (ly - cy), CAMERA.height + t * (z - CAMERA.height)], axis=1)
        if not _blocked_points(world, pts, w).any():
            out.append(z)
    return out


def _random_world(rng: random.Random) -> World:
    obstacles: list[Wall | Cylinder] = []
    for i in range(rng.randint(1, 5)):
        e = (0.0, rng.uniform(0.3, 2.5)) if rng.random() < 0.8 else None
        if rng.random() < 0.6:
            a = (rng.uniform(0, 8), rng.uniform(0, 8))
            b = (a[0] + rng.uniform(-3, 3), a[1] + rng.uniform(-3, 3))
            obstacles.append(Wall(f"w{i}", a, b, e))
        else:
            obstacles.append(Cylinder(f"c{i}", (rng.uniform(0, 8), rng.uniform(0, 8)), rng.uniform(0.1, 0.8), e))
    z = rng.uniform(0.2, 2.0)
    lm = Landmark("lm", "dial", (rng.uniform(2, 6), rng.uniform(2, 6)), (z, z + rng.uniform(0.0, 0.8)))
    door = Door("d", (rng.uniform(0, 8), 1.0), (rng.uniform(0, 8), 1.5), rng.choice(["open", "closed", "unknown"]))
    return World("random", (0.0, 8.0), (0.0, 8.0), elevation=(0.0, 3.0), obstacles=tuple(obstacles),
                 landmarks=(lm,), doors=(door,))


def _exact_clear_z(world: World, pose: tuple[float, float], lm: Landmark, zs: list[float]) -> list[bool]:
    facing = math.atan2(lm.position[1] - pose[1], lm.position[0] - pose[0])
    return [sight(world, (*pose, facing), Landmark(lm.name, lm.kind, lm.position, (z, z)), CAMERA).visible for z in zs]


def test_acq_1_visibility_agrees_with_a_dense_ray_check() -> None:
    """ACQ-1: on random 2½-D worlds and poses, for sampled points of the landmark, a sight line that the dense ray
    check (points every 2 mm against walls as 4 mm-thick boxes, cylinders and elevation ranges grown by 2 mm) finds
    clear is one the exact test finds clear (never the other way round), they disagree only on lines grazing an edge
    (under 2 % of them), and the whole-landmark answer is acquirable exactly when some point is."""
    rng = random.Random(16)
    lines = disagree = visible = 0
    for _ in range(150):
        world = _random_world(rng)
        lm = world.landmarks[0]
        pose = (rng.uniform(0, 8), rng.uniform(0, 8))
        assert lm.elevation is not None
        zs = np.linspace(*lm.elevation, 21).tolist()
        dense = set(_dense_clear_z(world, pose, lm, 0.002, zs))
        exact = _exact_clear_z(world, pose, lm, zs)
        for z, ok in zip(zs, exact, strict=True):
            if z in dense:
                assert ok, (world, pose, z)
            disagree += ok != (z in dense)
            lines += 1
        whole = sight(world, (*pose, math.atan2(lm.position[1] - pose[1], lm.position[0] - pose[0])), lm, CAMERA)
        if any(exact):
            assert whole.visible
        if whole.visible:
            visible += 1
            assert lm.elevation[0] <= whole.z <= lm.elevation[1]
            assert _exact_clear_z(world, pose, lm, [whole.z]) == [True]
    assert visible >= 20 and visible <= 130  # the sample exercises both answers
    assert disagree <= 0.02 * lines


def test_acq_1_grid_kernel_matches_the_single_pose_test() -> None:
    """ACQ-1: the per-cell kernel the planner uses gives the single-pose answer at every cell and heading."""
    world = room_behind_walls(1.2)
    lm = find_landmark(world, "dial")
    xs, ys = np.arange(0.25, 10, 0.5), np.arange(0.25, 6, 0.5)
    heads = np.linspace(0, 2 * math.pi, 8, endpoint=False)
    grid = acquirable(occluders(world), world, lm, CAMERA, xs, ys, heads)
    for k, th in enumerate(heads.tolist()):
        for r, y in enumerate(ys.tolist()):
            for c, x in enumerate(xs.tolist()):
                assert grid[k, r, c] == sight(world, (x, y, th), lm, CAMERA).visible, (k, x, y)
    assert grid.any() and not grid.all()


def test_acq_2_low_walls_are_seen_over_tall_ones_are_not() -> None:
    """ACQ-2: the dial in a room walled to 1.2 m is seen from the hall (over the wall, tilted up); walled to 2.5 m,
    from nowhere outside; and the pan stops rule out the blind spot behind the robot."""
    low, tall = room_behind_walls(1.2), room_behind_walls(2.5)
    lm = find_landmark(low, "dial")
    s = sight(low, (4.0, 3.0, 0.0), lm, CAMERA)
    assert s.visible and s.tilt > 0 and abs(s.pan) < 1e-9 and 1.5 <= s.z <= 1.6
    assert not sight(tall, (4.0, 3.0, 0.0), lm, CAMERA).visible
    assert not sight(low, (4.0, 3.0, math.pi), lm, CAMERA).visible  # the dial dead astern, beyond the pan stops
    assert not sight(low, (5.7, 3.0, 0.0), lm, CAMERA).visible  # too close to the wall: the line dips into it


def test_acq_2_industrial_bay_dial_3() -> None:
    """ACQ-2: dial 3 (on the turbine mock-up's north face) is seen from its inspection point, not from behind the
    turbine nor past a full-height pillar; an open door hides nothing, a closed or unknown one does."""
    bay = load_world(Path(__file__).resolve().parents[2] / "maps" / "industrial-bay.ark")
    lm = find_landmark(bay, "dial_3")
    assert sight(bay, (38.0, 8.3, -math.pi / 2), lm, CAMERA).visible
    assert not sight(bay, (38.0, 2.0, math.pi / 2), lm, CAMERA).visible
    assert not sight(bay, (38.0, 12.0, -math.pi / 2), lm, CAMERA).visible
    wall = World("d", (0, 10), (0, 10), elevation=(0, 3), landmarks=(Landmark("m", "dial", (8, 5), (1, 1.2)),),
                 doors=(Door("door", (5, 4), (5, 6), "open"),))
    assert sight(wall, (2, 5, 0), wall.landmarks[0], CAMERA).visible
    for state in ("closed", "unknown"):
        shut = World("d", (0, 10), (0, 10), elevation=(0, 3), landmarks=wall.landmarks,
                     doors=(Door("door", (5, 4), (5, 6), state),))  # type: ignore[arg-type]
        assert not sight(shut, (2, 5, 0), shut.landmarks[0], CAMERA).visible
