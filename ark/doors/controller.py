"""The executor's reactive controller: the shipped behaviours with door transit slotted in for a world's doors.

For a world with doors the controller also routes every goal list it is given through the doors' centre
lines (:func:`ark.doors.approach.doorway_goals`): a route that reaches a doorway obliquely or hugging a
jamb is replaced, inside the door's approach box, by a waypoint on the door's normal at a standoff before
it and one after it, so the robot turns square at the first and door transit carries it through the middle.
Before that, every subgoal but the last is moved off the walls it hugs (:func:`ark.doors.approach.off_structure`),
where avoid and escape would never let the robot reach it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from ark.arbiter.arbiter import DEFAULT_BEHAVIOURS, with_behaviour
from ark.arbiter.controller import ReactiveController
from ark.behaviours.common import Behaviour
from ark.behaviours.goal_first import GOAL_FIRST
from ark.doors.approach import doorway_goals, off_structure, structure_clearance
from ark.doors.geometry import door_geometry
from ark.doors.transit import door_hold, door_transit
from ark.errors import InvalidArgument
from ark.params import RobotParams
from ark.types import Pose
from ark.world.model import Door, World

__all__ = ["DoorwayController", "controller_for"]


class DoorwayController(ReactiveController):
    """A reactive controller whose SETGOAL sends every goal list through ``doors`` centred and square."""

    def __init__(self, params: RobotParams, behaviours: Sequence[Behaviour], doors: Sequence[Door],
                 clearance: Callable[[float, float], float], *, passive: bool = False,
                 world: World | None = None) -> None:
        super().__init__(params, behaviours, passive=passive)
        self.doors = tuple(doors)
        self.clearance = clearance
        self.world = world

    def setgoal(self, goal: Pose | Sequence[Pose]) -> None:
        """SETGOAL, with subgoals moved off hugged walls and each door crossing of the goal list (from the current
        estimate) on the door's centre line."""
        if isinstance(goal, Pose):
            goals: Sequence[Pose] = (goal,)
        else:
            try:
                goals = tuple(goal)
            except TypeError:
                raise InvalidArgument(
                    f"setgoal needs a Pose or a sequence of Poses, got {type(goal).__name__}") from None
        if all(isinstance(g, Pose) and math.isfinite(g.x) and math.isfinite(g.y) for g in goals):
            if self.world is not None:
                goals = off_structure(goals, self.world, self.params)
            goals = doorway_goals(goals, self.getpos(), self.doors, self.params, self.clearance)
        super().setgoal(goals)  # validates every pose


def controller_for(world: World, params: RobotParams, *, passive: bool = False) -> ReactiveController:
    """Escape > door hold > goal first > avoid > door transit > move, under the governor, for ``world``'s doors.

    Goal first (:mod:`ark.behaviours.goal_first`) drives to a goal nearer than what avoid would turn away
    from. Door hold and door transit (and the centred door crossing of goal lists) are left out when the world
    has no door the robot fits through: escape > goal first > avoid > move. ``passive`` makes the governor
    allow for moving obstacles (people) no faster than ``safety.person_speed``.
    """
    reaching = with_behaviour(DEFAULT_BEHAVIOURS, GOAL_FIRST, after="escape")
    if not door_geometry(world.doors, params):
        return ReactiveController(params, reaching, passive=passive)
    behaviours = with_behaviour(reaching, door_hold(world.doors, params), after="escape")
    behaviours = with_behaviour(behaviours, door_transit(world.doors, params), after="avoid")
    doors = [d for d in world.doors if d.state != "closed"]
    return DoorwayController(params, behaviours, doors, structure_clearance(world), passive=passive,
                            world=world)
