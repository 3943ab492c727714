"""ARK's world modelling language: model, parser, printer and ROS map_server import."""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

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

if TYPE_CHECKING:
    from ark.world.jsonio import world_from_json, world_to_json
    from ark.world.loading import load_map
    from ark.world.parser import load_world, parse_world
    from ark.world.printer import print_world
    from ark.world.validate import Problem, problems

# Names whose modules import lark (or numpy) load on first use, so the model stays cheap to import.
_LAZY: dict[str, str] = {
    "Problem": "ark.world.validate",
    "load_map": "ark.world.loading",
    "load_world": "ark.world.parser",
    "parse_world": "ark.world.parser",
    "print_world": "ark.world.printer",
    "problems": "ark.world.validate",
    "world_from_json": "ark.world.jsonio",
    "world_to_json": "ark.world.jsonio",
}

__all__ = [
    "DOOR_STATES",
    "REGION_KINDS",
    "UNITS",
    "Cylinder",
    "Door",
    "Landmark",
    "Place",
    "Problem",
    "Region",
    "Wall",
    "World",
    "load_map",
    "load_world",
    "parse_world",
    "print_world",
    "problems",
    "world_from_json",
    "world_to_json",
]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'ark.world' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)
