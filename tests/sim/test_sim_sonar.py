"""The exact sonar cone against a dense fan of pymunk rays, thin railings, specular loss, noise and clamping."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import ark.params
from ark.sim.robot import SimRobot
from ark.sim.scenario import Box, Railing, Scenario
from ark.sim.sonar import SonarRing, cone_ranges
from ark.sim.world import OBSTACLE_FILTER, SimWorld
from ark.types import Pose
from ark.world.model import Cylinder, Wall, World

P = ark.params.load()
ROOM = World("room", (0.0, 8.0), (0.0, 6.0), obstacles=(
    Wall("s", (0.0, 0.0), (8.0, 0.0)), Wall("e", (8.0, 0.0), (8.0, 6.0)),
    Wall("n", (8.0, 6.0), (0.0, 6.0)), Wall("w", (0.0, 6.0), (0.0, 0.0))))


def _fan(space: Any, apex: np.ndarray, direction: float, half: float, rays: int, reach: float) -> float:
    """Nearest first hit over ``rays`` evenly spread rays across the beam (pymunk's own ray query)."""
    best = math.inf
    for a in np.linspace(direction - half, direction + half, rays):
        end = (apex[0] + reach * math.cos(a), apex[1] + reach * math.sin(a))
        hit = space.segment_query_first((float(apex[0]), float(apex[1])), end, 0.0, OBSTACLE_FILTER)
        if hit is not None:
            best = min(best, hit.alpha * reach)
    return best


scenes = st.fixed_dictionaries({
    "pillars": st.lists(st.tuples(st.integers(10, 70), st.integers(10, 50), st.integers(1, 5)), max_size=3),
    "rails": st.lists(st.tuples(st.integers(10, 70), st.integers(10, 50), st.integers(0, 17), st.integers(3, 15)),
                      max_size=2),
    "box": st.one_of(st.none(), st.tuples(st.integers(15, 65), st.integers(15, 45), st.integers(0, 8))),
    "pose": st.tuples(st.integers(10, 70), st.integers(10, 50), st.integers(0, 35)),
})


@settings(max_examples=8, deadline=None)
@given(scenes)
def test_cone_matches_a_dense_ray_fan(scene: dict[str, object]) -> None:
    """SIM-3: the exact cone is never farther than a dense pymunk ray fan, and the fan converges to it."""
    pillars = tuple(Cylinder(f"p{i}", (x / 10, y / 10), r / 10) for i, (x, y, r) in enumerate(scene["pillars"]))  # type: ignore[attr-defined]
    rails = tuple(Railing(f"r{i}", (x / 10, y / 10), (x / 10 + n / 10 * math.cos(math.radians(a * 10)),
                                                      y / 10 + n / 10 * math.sin(math.radians(a * 10))))
                  for i, (x, y, a, n) in enumerate(scene["rails"]))  # type: ignore[attr-defined]
    box = scene["box"]
    boxes = () if box is None else (Box("b", (box[0] / 10, box[1] / 10), (0.5, 0.3), box[2] * 10.0),)  # type: ignore[index]
    world = World("room", ROOM.x_range, ROOM.y_range, obstacles=ROOM.obstacles + pillars)
    scenario = Scenario(start=(0.0, 0.0, None), goals=((1.0, 1.0, None),), world=world, railings=rails, boxes=boxes)
    sim = SimWorld(world, scenario)
    x, y, t = scene["pose"]  # type: ignore[misc]
    ring = SonarRing(P)
    pose = Pose(x / 10, y / 10, math.radians(t * 10))
    # a robot overlapping an obstacle is no scene to measure (pymunk's rays report 0 from inside a shape)
    assume(sim.space.point_query_nearest((pose.x, pose.y), P.radius + 0.05, OBSTACLE_FILTER) is None)
    reading = ring.true_ranges(pose.x, pose.y, pose.theta, *sim.sonar_arrays())
    apex, dirs = ring.geometry(pose.x, pose.y, pose.theta)
    half = P.sonar_beam_width / 2
    for i in range(P.sonar_count):
        direction = math.atan2(dirs[i, 1], dirs[i, 0])
        coarse = _fan(sim.space, apex[i], direction, half, 65, 12.0)
        dense = _fan(sim.space, apex[i], direction, half, 1025, 12.0)
        cone = reading.ranges[i]
        if reading.obstacle[i] < 0:
            assert dense >= P.sonar_max_range - 1e-9 or math.isinf(dense)
            continue
        assert cone <= dense + 1e-9 and dense <= coarse + 1e-12  # nested fans: denser is never farther
        assert dense - cone <= 5e-3, (i, cone, dense, coarse)


def test_thin_railing_between_rays_is_seen() -> None:
    """SIM-3: a 2 cm railing that a 5-ray fan misses between its rays is still seen by the exact cone."""
    # a post 1 m ahead, 3.75 degrees off the axis: halfway between two rays of a 5-ray fan over 30 degrees
    rail = Railing("rail", (2.135, 3.0605), (2.135, 3.0705))
    scenario = Scenario(start=(1.0, 3.0, 0.0), goals=((5.0, 3.0, None),), world=ROOM, railings=(rail,))
    sim = SimWorld(ROOM, scenario)
    ring = SonarRing(P)
    reading = ring.true_ranges(1.0, 3.0, 0.0, *sim.sonar_arrays())
    apex, _ = ring.geometry(1.0, 3.0, 0.0)
    fan = _fan(sim.space, apex[0], 0.0, P.sonar_beam_width / 2, 5, 12.0)
    assert sim.obstacles[int(reading.obstacle[0])].name == "rail"
    assert reading.ranges[0] < 1.0 < fan


def test_specular_loss_drops_grazing_echoes_only() -> None:
    """SIM-4: with specular loss a wall met at a grazing angle gives no echo; met head-on it still does."""
    world = World("w", (0.0, 6.0), (-30.0, 30.0), obstacles=(Wall("wall", (3.0, -30.0), (3.0, 30.0)),))
    scenario = Scenario(start=(1.0, 3.0, 0.0), goals=((2.0, 3.0, None),), world=world)
    sim = SimWorld(world, scenario)
    arrays = sim.sonar_arrays()
    plain, lossy = SonarRing(P), SonarRing(P, specular_deg=40.0)
    head_on = lossy.true_ranges(1.0, 3.0, 0.0, *arrays)
    assert head_on.obstacle[0] >= 0
    grazing_plain = plain.true_ranges(1.0, 3.0, math.radians(60), *arrays)
    grazing = lossy.true_ranges(1.0, 3.0, math.radians(60), *arrays)
    assert grazing_plain.obstacle[0] >= 0 and grazing.obstacle[0] < 0
    assert grazing.ranges[0] == P.sonar_max_range


def test_noise_is_bounded_and_readings_are_clamped() -> None:
    """SIM-2: noise stays within the accuracy, readings are clamped to [min, max], no echo reads max range."""
    ring = SonarRing(P)
    rng = np.random.default_rng(3)
    apex, dirs = ring.geometry(1.0, 1.0, 0.0)
    segs = np.array([[1.2, 0.0, 1.2, 2.0], [4.0, -5.0, 4.0, 5.0]])
    reading = cone_ranges(apex, dirs, P.sonar_beam_width / 2, P.sonar_max_range, segs, np.zeros((0, 3)),
                          np.array([0, 1]), np.zeros(0, dtype=np.int64))
    for _ in range(50):
        measured = ring.measure(reading, rng)
        for r, true, who in zip(measured, reading.ranges, reading.obstacle, strict=True):
            assert P.sonar_min_range <= r <= P.sonar_max_range
            if who < 0:
                assert r == P.sonar_max_range
            elif true > P.sonar_min_range * (1 + P.sonar_accuracy):
                assert abs(r - true) <= P.sonar_accuracy * true + 1e-12
    assert reading.ranges[0] < P.sonar_min_range  # the near wall is inside the blanking distance ...
    assert ring.measure(reading, rng)[0] == P.sonar_min_range  # ... and reads as the minimum range


def test_robot_sonar_age_is_one_period() -> None:
    """SIM-6: the ring the controller reads was fired exactly one control period ago."""
    scenario = Scenario(start=(4.0, 3.0, 0.0), goals=((5.0, 3.0, None),), world=ROOM)
    robot = SimRobot(SimWorld(ROOM, scenario), P, Pose(4.0, 3.0, 0.0))
    for _ in range(5):
        robot.wait(P.control_period)
        age = robot.read_odometry().stamp - robot.read_sonar().stamp
        assert math.isclose(age, P.control_period, abs_tol=1e-12)
        assert age <= P.sensing_age + 1e-12  # the age TIME-1 budgets for
        assert age + P.control_period + P.actuation_delay <= P.reaction_latency + 1e-12


def test_sonar_ray_queries_see_obstacles_never_the_robot() -> None:
    """SIM-1: the obstacle filter lets a ray through the robot's own body to the wall behind it."""
    scenario = Scenario(start=(4.0, 3.0, 0.0), goals=((5.0, 3.0, None),), world=ROOM)
    sim = SimWorld(ROOM, scenario)
    SimRobot(sim, P, Pose(4.0, 3.0, 0.0))
    hit = sim.space.segment_query_first((1.0, 3.0), (7.9, 3.0), 0.0, OBSTACLE_FILTER)
    assert hit is None  # nothing but the robot lies on this ray
    hit = sim.space.segment_query_first((1.0, 3.0), (9.0, 3.0), 0.0, OBSTACLE_FILTER)
    assert hit is not None
    assert hit.point.x == pytest.approx(8.0 - scenario.wall_thickness / 2)
