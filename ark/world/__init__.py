"""ARK's world modelling language: model, parser, printer and ROS map_server import."""

from __future__ import annotations

from ark.world.model import (
    DOOR_STATES,
    REGION_KINDS,
    UNITS,
    Cylinder,
    Door,
    Landmark,
    Place,
    Region,
    Wall,
    World,
)

__all__ = [
    "DOOR_STATES",
    "REGION_KINDS",
    "UNITS",
    "Cylinder",
    "Door",
    "Landmark",
    "Place",
    "Region",
    "Wall",
    "World",
]
