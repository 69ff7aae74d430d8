"""Top-down views of triangle geometry by ray casting: occupancy in a height band and a
rendered colour image. Works on any open3d RaycastingScene (a simulated world or a meshed
scan), so real buildings and the sim share one code path.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np
import open3d as o3d

from nava3_bt.mapping.grid import FREE, OCCUPIED, UNKNOWN, GridFrame, OccupancyGrid

Polygon2 = Sequence[tuple[float, float]]


def polygon_mask(frame: GridFrame, polygons: Sequence[Polygon2]) -> np.ndarray:
    """Boolean (height, width) mask of the cells whose centres fall in any polygon."""
    mask = np.zeros((frame.height, frame.width), dtype=np.uint8)
    for polygon in polygons:
        cells = frame.to_cells(np.asarray(polygon)) - 0.5  # cell centres sit at integers
        # fillPoly works in fixed point; 8 fractional bits keep sub-cell accuracy.
        cv2.fillPoly(
            mask, [np.round(cells * 256).astype(np.int32)], 1, lineType=cv2.LINE_8, shift=8
        )
    return mask.astype(bool)


def occupancy_from_scene(
    scene: o3d.t.geometry.RaycastingScene,
    frame: GridFrame,
    band: tuple[float, float],
    known: np.ndarray | None = None,
) -> OccupancyGrid:
    """Cells with geometry inside the height band [z_min, z_max] are occupied.

    A downward ray from z_max finds any surface whose top lies in the band; an inside test
    at z_max catches solids that span the top of the band (walls, overhangs). Cells outside
    `known` (for example outside every room) are unknown.
    """
    z_min, z_max = band
    xs, ys = frame.cell_centers()
    count = xs.size
    rays = np.zeros((count, 6), dtype=np.float32)
    rays[:, 0], rays[:, 1], rays[:, 2] = xs.ravel(), ys.ravel(), z_max
    rays[:, 5] = -1.0
    t_hit = scene.cast_rays(o3d.core.Tensor.from_numpy(rays))["t_hit"].numpy()
    top_in_band = z_max - t_hit > z_min  # inf (no hit) gives False
    inside = (
        scene.compute_occupancy(
            o3d.core.Tensor.from_numpy(np.ascontiguousarray(rays[:, :3]))
        ).numpy()
        > 0.5
    )
    occupied = (top_in_band | inside).reshape(frame.height, frame.width)
    data = np.where(occupied, OCCUPIED, FREE).astype(np.int8)
    if known is not None:
        data[~known] = UNKNOWN
    return OccupancyGrid(data=data, frame=frame)


def render_topdown(
    scene: o3d.t.geometry.RaycastingScene,
    frame: GridFrame,
    colors_of_geometry: np.ndarray,
    z_top: float,
    shade_height: float,
    background: tuple[int, int, int] = (255, 255, 255),
    known: np.ndarray | None = None,
) -> np.ndarray:
    """North-up RGB uint8 image (height, width, 3) seen from above z_top.

    Colour is the hit geometry's colour, darkened for sloped surfaces and lightened with
    height so furniture stands out from the floor. `colors_of_geometry[g]` is geometry g's
    RGB in 0-1, with one extra last row used for misses.
    """
    xs, ys = frame.cell_centers()
    rays = np.zeros((xs.size, 6), dtype=np.float32)
    rays[:, 0], rays[:, 1], rays[:, 2] = xs.ravel(), ys.ravel(), z_top
    rays[:, 5] = -1.0
    hits = scene.cast_rays(o3d.core.Tensor.from_numpy(rays))
    t_hit = hits["t_hit"].numpy()
    geometry = hits["geometry_ids"].numpy().astype(np.int64)
    geometry[geometry >= len(colors_of_geometry) - 1] = len(colors_of_geometry) - 1
    normals = hits["primitive_normals"].numpy()
    height = np.where(np.isfinite(t_hit), z_top - t_hit, 0.0)
    tone = (0.62 + 0.38 * np.abs(normals[:, 2])) * (
        0.80 + 0.20 * np.clip(height / shade_height, 0.0, 1.0)
    )
    rgb = np.clip(colors_of_geometry[geometry] * tone[:, None], 0.0, 1.0)
    image = (rgb * 255.0 + 0.5).astype(np.uint8).reshape(frame.height, frame.width, 3)
    miss = ~np.isfinite(t_hit).reshape(frame.height, frame.width)
    if known is not None:
        miss |= ~known
    image[miss] = background
    return np.ascontiguousarray(np.flipud(image))
