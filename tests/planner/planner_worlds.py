"""Small hand-built worlds shared by the planner tests (planning at 0.1 m keeps them quick)."""

from __future__ import annotations

from pathlib import Path

from ark.world.model import Cylinder, Door, Landmark, Place, Region, Wall, World

MAPS = Path(__file__).resolve().parents[2] / "maps"
ROS = MAPS / "ros"


def two_rooms(door_state: str = "open") -> World:
    """Two rooms joined by a door in a dividing wall, a pillar, and a ramp region on the far side."""
    return World(
        "two_rooms",
        (0.0, 8.0),
        (0.0, 4.0),
        places=(Place("West", 1.0, 1.0), Place("East", 7.0, 3.0), Place("Pillar", 2.5, 2.5)),
        obstacles=(
            Wall("divider_s", (4.0, 0.0), (4.0, 2.5)),
            Wall("divider_n", (4.0, 3.5), (4.0, 4.0)),
            Cylinder("pillar", (2.5, 2.5), 0.4),
        ),
        doors=(Door("door", (4.0, 2.5), (4.0, 3.5), door_state),),  # type: ignore[arg-type]
        landmarks=(Landmark("sign", "sign", (6.0, 0.5)),),
    )


def ramp_choice() -> World:
    """Two corridors from West to East: a short one over a ramp, a longer flat one."""
    return World(
        "ramp_choice",
        (0.0, 10.0),
        (0.0, 5.0),
        places=(Place("West", 1.0, 2.5), Place("East", 9.0, 2.5)),
        obstacles=(Wall("island_s", (2.0, 1.5), (8.0, 1.5)), Wall("island_n", (2.0, 3.5), (8.0, 3.5)),
                   Wall("island_w", (2.0, 1.5), (2.0, 3.5)), Wall("island_e", (8.0, 1.5), (8.0, 3.5))),
        regions=(Region("ramp", "ramp", ((3.0, 0.0), (7.0, 0.0), (7.0, 1.5), (3.0, 1.5)), 3.0),
                 Region("rough_n", "rough", ((3.0, 3.5), (7.0, 3.5), (7.0, 5.0), (3.0, 5.0)), 1.2)),
    )
