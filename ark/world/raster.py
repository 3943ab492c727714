"""An occupancy raster: the alternative to a vector ``World`` for maps that come as images (ROS map_server).

Cell ``[r, c]`` covers x in ``origin[0] + c*resolution .. + resolution`` and y in
``origin[1] + r*resolution .. + resolution``: row 0 is the *bottom* of the map (y grows with the row),
unlike the image it came from, whose first row is the top.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = ["OccupancyRaster"]


@dataclass(frozen=True, eq=False)
class OccupancyRaster:
    """Occupied, free and unknown cells of a grid map, with its resolution (m/cell) and origin.

    ``occupied`` and ``unknown`` are boolean arrays of shape (rows, cols); a cell is free when it is
    neither. ``origin`` is the (x, y) of the lower-left corner of cell (0, 0), in metres; ``yaw`` is
    the map_server origin's rotation (radians), kept for information (planning happens in the map frame).
    """

    occupied: npt.NDArray[np.bool_]
    unknown: npt.NDArray[np.bool_]
    resolution: float
    origin: tuple[float, float]
    yaw: float = 0.0
    source: str = "<raster>"

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols)."""
        rows, cols = self.occupied.shape
        return int(rows), int(cols)

    @property
    def free(self) -> npt.NDArray[np.bool_]:
        """Cells known to be free."""
        result: npt.NDArray[np.bool_] = ~(self.occupied | self.unknown)
        return result

    @property
    def x_range(self) -> tuple[float, float]:
        """The map's extent along x in metres."""
        return self.origin[0], self.origin[0] + self.shape[1] * self.resolution

    @property
    def y_range(self) -> tuple[float, float]:
        """The map's extent along y in metres."""
        return self.origin[1], self.origin[1] + self.shape[0] * self.resolution
