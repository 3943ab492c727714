"""The simulated camera: is a landmark really in the camera's view, in the true world?

The planner decides acquirability on the map; the simulator knows more (a scenario's unmodelled boxes, railings
and people, and where its doors actually are). :func:`camera_sees` is the simulated frustum test: from the robot's
true pose with the camera at ``(pan, tilt)``, some sampled point of the landmark's elevation interval lies inside
the field of view (half the horizontal and vertical fields of view either side of the optical axis), within range,
and on a sight line clear of every true occluder. Occluders of unknown height (boxes, railings) are taken as full
height; people as cylinders 1.8 m tall; doors as the schedule has them at time ``t`` (an unscheduled ``unknown``
door is shut, as the simulator has it).
"""

from __future__ import annotations

import math

import numpy as np

from ark.sim.scenario import Scenario
from ark.sim.world import person_position
from ark.types import Pose
from ark.world.model import Cylinder, Door, Landmark, Wall, World
from ark.world.visibility import Camera, landmark_elevation, line_clear, occluders

__all__ = ["PERSON_HEIGHT", "camera_sees", "true_occluders"]

PERSON_HEIGHT = 1.8  # metres: people are taken as this tall for sight lines
_SAMPLES = 21  # points of the landmark's elevation interval tried


def _door_open(door: Door, scenario: Scenario, t: float) -> bool:
    state = door.state
    for sched in scenario.doors:
        if sched.door == door.name:
            for when, what in sched.events:
                if when <= t:
                    state = "open" if what == "open" else "closed"
    return state == "open"


def true_occluders(world: World, scenario: Scenario, t: float) -> tuple[list[Wall | Cylinder], tuple[str, ...]]:
    """The scenario's extra occluders at time ``t`` and the names of the doors open then."""
    extra: list[Wall | Cylinder] = []
    for box in scenario.boxes:
        pts = box.corners()
        extra += [Wall(f"{box.name}:{i}", pts[i], pts[(i + 1) % 4]) for i in range(4)]
    extra += [Wall(r.name, r.start, r.end) for r in scenario.railings]
    extra += [Cylinder(p.name, person_position(p, t), p.radius, (0.0, PERSON_HEIGHT)) for p in scenario.people]
    doors = tuple(d.name for d in world.doors if _door_open(d, scenario, t))
    return extra, doors


def camera_sees(world: World, scenario: Scenario, t: float, pose: Pose, pan: float, tilt: float,
                landmark: Landmark, camera: Camera) -> bool:
    """Whether ``landmark`` is in the view of the camera at ``(pan, tilt)`` from the true ``pose`` at time ``t``."""
    extra, open_doors = true_occluders(world, scenario, t)
    occ = occluders(world, extra, open_doors=open_doors)
    z0, z1 = landmark_elevation(world, landmark, camera)
    lx, ly = landmark.position
    d = math.hypot(lx - pose.x, ly - pose.y)
    axis = pose.theta + pan
    if abs(math.remainder(math.atan2(ly - pose.y, lx - pose.x) - axis, 2 * math.pi)) > camera.hfov / 2:
        return False
    for z in np.linspace(z0, z1, _SAMPLES).tolist():
        elevation = math.atan2(z - camera.height, d)
        if abs(elevation - tilt) > camera.vfov / 2 or math.hypot(d, z - camera.height) > camera.range:
            continue
        if line_clear(occ, (pose.x, pose.y, camera.height), (lx, ly, z)):
            return True
    return False
