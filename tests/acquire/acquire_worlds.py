"""Small worlds for the acquisition tests (planning at 0.1 m keeps them quick)."""

from __future__ import annotations

from ark.world.model import Landmark, Place, Wall, World


def room_behind_walls(height: float) -> World:
    """A 10 m x 6 m hall; a 3 m x 2 m room in its east part, sealed by walls of ``height`` metres, holds a dial
    at 1.5-1.6 m. The robot starts in the west, behind a full-height screen (3 m, the hall's elevation) that
    hides the dial: it must drive round one end of it."""
    h = (0.0, height)
    return World(
        "room",
        (0.0, 10.0),
        (0.0, 6.0),
        elevation=(0.0, 3.0),
        places=(Place("Start", 1.0, 3.0), Place("Far", 1.0, 5.0)),
        obstacles=(
            Wall("hall_s", (0.0, 0.0), (10.0, 0.0)), Wall("hall_e", (10.0, 0.0), (10.0, 6.0)),
            Wall("hall_n", (10.0, 6.0), (0.0, 6.0)), Wall("hall_w", (0.0, 6.0), (0.0, 0.0)),
            Wall("room_s", (6.0, 2.0), (9.0, 2.0), h), Wall("room_e", (9.0, 2.0), (9.0, 4.0), h),
            Wall("room_n", (9.0, 4.0), (6.0, 4.0), h), Wall("room_w", (6.0, 4.0), (6.0, 2.0), h),
            Wall("screen", (3.0, 1.2), (3.0, 4.8)),
        ),
        landmarks=(Landmark("dial", "dial", (7.5, 3.0), (1.5, 1.6)),),
    )


def free_standing_dial() -> World:
    """A 6 m x 4 m room with a free-standing dial (1.2-1.4 m) at its centre and nothing else: every pose near
    enough sees it."""
    return World(
        "dial_room",
        (0.0, 6.0),
        (0.0, 4.0),
        elevation=(0.0, 3.0),
        places=(Place("Start", 1.0, 1.0),),
        obstacles=(Wall("s", (0.0, 0.0), (6.0, 0.0)), Wall("e", (6.0, 0.0), (6.0, 4.0)),
                   Wall("n", (6.0, 4.0), (0.0, 4.0)), Wall("w", (0.0, 4.0), (0.0, 0.0))),
        landmarks=(Landmark("dial", "dial", (4.5, 2.0), (1.2, 1.4)),),
    )
