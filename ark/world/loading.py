"""One entry point for every map format: world-language files and ROS map_server YAML."""

from __future__ import annotations

from pathlib import Path

from ark.world.model import World
from ark.world.parser import load_world
from ark.world.raster import OccupancyRaster

__all__ = ["is_ros_map", "load_map"]


def is_ros_map(path: str | Path) -> bool:
    """Whether ``path`` names a ROS map_server YAML (by its ``.yaml``/``.yml`` suffix)."""
    return Path(path).suffix.lower() in (".yaml", ".yml")


def load_map(path: str | Path) -> World | OccupancyRaster:
    """A ``World`` for a world-language file, an ``OccupancyRaster`` for a map_server YAML.

    Raises ``MapError`` for any problem with either format.
    """
    if is_ros_map(path):
        from ark.world import rosmap  # numpy and image reading only when a raster is asked for

        return rosmap.load(path)
    return load_world(path)
