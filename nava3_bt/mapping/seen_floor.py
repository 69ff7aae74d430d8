"""The floor the camera has seen, on the map: how much of a region a search has looked at.

A region is searched until most of its free floor has been in view (or its waypoint budget
ends), not for a fixed number of waypoints: a single-room world is searched until it has
been seen. Each scan view marks a fan on the map: from the camera, along every sampled image
column, out to the farthest depth that column measured (at most `max_range`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np

from nava3_bt.frames import backproject, transform_points, world_from_base
from nava3_bt.mapping.grid import FREE, OccupancyGrid
from nava3_bt.mapping.raycast_views import polygon_mask
from nava3_bt.observations import ScanView

COLUMN_STEP = 8  # px between the image columns a view is sampled at
ROW_STEP = 8


class SeenFloor:
    """A boolean layer over the occupancy grid: cells some scan view has looked at."""

    def __init__(self, grid: OccupancyGrid, max_range: float = 4.0) -> None:
        self.grid = grid
        self.max_range = max_range
        self.seen = np.zeros(grid.data.shape, dtype=bool)
        self._region_masks: dict[tuple, np.ndarray] = {}

    def mark_scan(self, views: Sequence[ScanView]) -> None:
        for view in views:
            self.mark_view(view)

    def mark_view(self, view: ScanView) -> None:
        """The view's fan: camera position, then per sampled column its farthest seen point."""
        frame = view.frame
        k = frame.intrinsics
        world_from_camera = world_from_base(view.pose) @ frame.base_from_camera
        camera = transform_points(world_from_camera, np.zeros(3))[:2]
        fan = [tuple(camera)]
        for u in range(0, k.width, COLUMN_STEP):
            column = frame.depth[::ROW_STEP, u]
            valid = column[np.isfinite(column) & (column > 0.0)]
            # No depth in the column (too far, or a hole): see as far as the range allows.
            depth = float(valid.max()) if valid.size else self.max_range
            point = transform_points(world_from_camera, backproject(u, k.cy, depth, k))[:2]
            reach = min(self.max_range, math.dist(point, camera))
            angle = math.atan2(point[1] - camera[1], point[0] - camera[0])
            fan.append((camera[0] + reach * math.cos(angle), camera[1] + reach * math.sin(angle)))
        mask = polygon_mask(self.grid.frame, [fan])
        self.seen |= mask & (self.grid.data == FREE)

    def _region_mask(self, polygon: Sequence[tuple[float, float]]) -> np.ndarray:
        key = tuple(polygon)
        if key not in self._region_masks:
            self._region_masks[key] = polygon_mask(self.grid.frame, [polygon]) & (
                self.grid.data == FREE
            )
        return self._region_masks[key]

    def coverage(self, polygon: Sequence[tuple[float, float]]) -> float:
        """The share of the region's free floor seen so far (1.0 for a region with none)."""
        floor = self._region_mask(polygon)
        total = int(floor.sum())
        return 1.0 if total == 0 else float((self.seen & floor).sum()) / total

    def unseen_near(self, point: tuple[float, float], radius: float) -> int:
        """Free cells not yet seen within `radius` of a point: what a scan there could add."""
        frame = self.grid.frame
        row, col = frame.cell_of(*point)
        cells = max(1, round(radius / frame.resolution))
        r0, r1 = max(0, row - cells), min(frame.height, row + cells + 1)
        c0, c1 = max(0, col - cells), min(frame.width, col + cells + 1)
        unseen = (self.grid.data[r0:r1, c0:c1] == FREE) & ~self.seen[r0:r1, c0:c1]
        disk = np.zeros_like(unseen, dtype=np.uint8)
        cv2.circle(disk, (col - c0, row - r0), cells, 1, -1)
        return int((unseen & disk.astype(bool)).sum())
