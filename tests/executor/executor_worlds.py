"""The executor tests' small world: an 8 m x 5 m room split by a wall with two doors."""

from __future__ import annotations

from ark.world.model import Door, Place, Wall, World


def two_door_world(door_a: str = "unknown", door_b: str = "open") -> World:
    """An 8 m x 5 m room split at x = 4 by a wall with two 1 m doors: door_a (short route), door_b (long)."""
    walls = (
        Wall("south", (0.0, 0.0), (8.0, 0.0)),
        Wall("east", (8.0, 0.0), (8.0, 5.0)),
        Wall("north", (8.0, 5.0), (0.0, 5.0)),
        Wall("west", (0.0, 5.0), (0.0, 0.0)),
        Wall("mid_s", (4.0, 0.0), (4.0, 1.0)),
        Wall("mid_m", (4.0, 2.0), (4.0, 3.8)),
        Wall("mid_n", (4.0, 4.8), (4.0, 5.0)),
    )
    doors = (Door("door_a", (4.0, 1.0), (4.0, 2.0), door_a), Door("door_b", (4.0, 3.8), (4.0, 4.8), door_b))  # type: ignore[arg-type]
    places = (Place("Start", 1.5, 1.5), Place("Goal", 6.5, 1.5))
    return World("two_doors", (0.0, 8.0), (0.0, 5.0), None, places, walls, (), (), doors)
