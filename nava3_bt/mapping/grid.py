"""Metric grids in the map frame and the occupancy grid (ROS OccupancyGrid conventions)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy import ndimage

FREE = 0
OCCUPIED = 100
UNKNOWN = -1


@dataclass(frozen=True)
class GridFrame:
    """A regular grid on the floor: cell (row 0, col 0) has its lower-left corner at origin.

    Row 0 is the LOWEST y, as in ROS OccupancyGrid; images for people are drawn north-up,
    which is `np.flipud` of a grid array.
    """

    origin_x: float
    origin_y: float
    resolution: float
    width: int  # columns (x)
    height: int  # rows (y)

    @classmethod
    def covering(cls, bounds: tuple[float, float, float, float], resolution: float) -> GridFrame:
        x0, y0, x1, y1 = bounds
        width = max(1, math.ceil((x1 - x0) / resolution - 1e-9))
        height = max(1, math.ceil((y1 - y0) / resolution - 1e-9))
        return cls(origin_x=x0, origin_y=y0, resolution=resolution, width=width, height=height)

    def cell_centers(self) -> tuple[np.ndarray, np.ndarray]:
        """World x and y of every cell centre, each (height, width)."""
        xs = self.origin_x + (np.arange(self.width) + 0.5) * self.resolution
        ys = self.origin_y + (np.arange(self.height) + 0.5) * self.resolution
        return np.meshgrid(xs, ys)

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        """(row, col) of the cell containing (x, y); may be outside the grid."""
        return (
            math.floor((y - self.origin_y) / self.resolution),
            math.floor((x - self.origin_x) / self.resolution),
        )

    def center_of(self, row: int, col: int) -> tuple[float, float]:
        return (
            self.origin_x + (col + 0.5) * self.resolution,
            self.origin_y + (row + 0.5) * self.resolution,
        )

    def centres_of(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """World (x, y) of the centres of cells (rows[i], cols[i]), as (N, 2)."""
        return np.stack(
            [
                self.origin_x + (np.asarray(cols) + 0.5) * self.resolution,
                self.origin_y + (np.asarray(rows) + 0.5) * self.resolution,
            ],
            axis=1,
        )

    def contains_cell(self, row: int, col: int) -> bool:
        return 0 <= row < self.height and 0 <= col < self.width

    def to_cells(self, points: np.ndarray) -> np.ndarray:
        """(N, 2) world x, y -> (N, 2) fractional (col, row) for rasterising polygons."""
        pts = np.asarray(points, dtype=float)
        return np.stack(
            [
                (pts[:, 0] - self.origin_x) / self.resolution,
                (pts[:, 1] - self.origin_y) / self.resolution,
            ],
            axis=1,
        )

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        return (
            self.origin_x,
            self.origin_y,
            self.origin_x + self.width * self.resolution,
            self.origin_y + self.height * self.resolution,
        )


@dataclass(frozen=True)
class OccupancyGrid:
    """int8 cells with ROS values: -1 unknown, 0 free, 100 occupied; row 0 at the lowest y."""

    data: np.ndarray
    frame: GridFrame

    def __post_init__(self) -> None:
        if self.data.shape != (self.frame.height, self.frame.width):
            raise ValueError(
                f"grid data {self.data.shape} does not match frame {self.frame.height}x{self.frame.width}"
            )

    def value_at(self, x: float, y: float) -> int:
        row, col = self.frame.cell_of(x, y)
        if not self.frame.contains_cell(row, col):
            return UNKNOWN
        return int(self.data[row, col])

    def is_free(self, x: float, y: float) -> bool:
        return self.value_at(x, y) == FREE

    @cached_property
    def clearance(self) -> np.ndarray:
        """Metres from each cell centre to the nearest non-free cell (0 inside obstacles)."""
        free = self.data == FREE
        return ndimage.distance_transform_edt(free) * self.frame.resolution

    def clearance_at(self, x: float, y: float) -> float:
        """Distance from (x, y) to the nearest non-free cell's edge, in metres."""
        row, col = self.frame.cell_of(x, y)
        if not self.frame.contains_cell(row, col):
            return 0.0
        # EDT measures centre to centre; the obstacle's edge is half a cell nearer.
        return max(0.0, float(self.clearance[row, col]) - 0.5 * self.frame.resolution)

    def counts(self) -> dict[str, int]:
        return {
            "free": int(np.count_nonzero(self.data == FREE)),
            "occupied": int(np.count_nonzero(self.data == OCCUPIED)),
            "unknown": int(np.count_nonzero(self.data == UNKNOWN)),
        }
