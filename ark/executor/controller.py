"""The executor's reactive controller: the shipped behaviours with door transit slotted in for a world's doors."""

from __future__ import annotations

from ark.arbiter.arbiter import DEFAULT_BEHAVIOURS, with_behaviour
from ark.arbiter.controller import ReactiveController
from ark.behaviours.door_transit import door_geometry, door_transit
from ark.params import RobotParams
from ark.world.model import World

__all__ = ["controller_for"]


def controller_for(world: World, params: RobotParams, *, passive: bool = False) -> ReactiveController:
    """Escape > avoid > door transit > move, under the governor, for ``world``'s doors.

    Door transit is left out when the world has no door the robot fits through. ``passive`` makes the
    governor allow for moving obstacles (people) no faster than ``safety.person_speed``.
    """
    behaviours = DEFAULT_BEHAVIOURS
    if door_geometry(world.doors, params):
        behaviours = with_behaviour(DEFAULT_BEHAVIOURS, door_transit(world.doors, params), after="avoid")
    return ReactiveController(params, behaviours, passive=passive)
