"""Doors, in one place: their geometry, the centre-line approach that routes cross them on, the door-transit
behaviour, and the reactive controller that puts the two together.

* :mod:`ark.doors.geometry`: door frames, transit zones, crossings of a path, standoffs, the door ahead of a pose;
* :mod:`ark.doors.approach`: the subgoal rewrite that crosses every door square and centred;
* :mod:`ark.doors.transit`: the door-transit behaviour (a pure transition over ``ops``);
* :mod:`ark.doors.controller`: escape > avoid > door transit > move, with every goal list rewritten.

The executor (planner wrapper, supervisor) and the behaviours use these; none of them re-derives door geometry.
"""

from ark.doors.approach import doorway_goals, off_structure, structure_clearance, through_doors
from ark.doors.controller import DoorwayController, controller_for
from ark.doors.geometry import (
    Crossing,
    DoorGeometry,
    crossings,
    door_ahead,
    door_frame,
    door_geometry,
    in_zone,
    standoffs,
)
from ark.doors.transit import DoorMode, DoorState, door_transit

__all__ = ["Crossing", "DoorGeometry", "DoorMode", "DoorState", "DoorwayController", "controller_for", "crossings",
           "door_ahead", "door_frame", "door_geometry", "door_transit", "doorway_goals", "in_zone", "off_structure",
           "standoffs", "structure_clearance", "through_doors"]
