"""ROS map_server maps (map.yaml + PGM/PNG) in, as the occupancy grid and a top-down view."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from nava3_bt.errors import MapError
from nava3_bt.mapping.grid import FREE, OCCUPIED, UNKNOWN, GridFrame, OccupancyGrid
from nava3_bt.yaml_document import (
    Section,
    choice,
    located_problems,
    number,
    numbers,
    read_document,
    text,
)


def read_ros_map(path: Path) -> tuple[OccupancyGrid, dict]:
    """map_server semantics: p = (255 - pixel) / 255 (or pixel / 255 with negate), occupied
    above occupied_thresh, free below free_thresh, unknown between; row 0 of the image is the
    highest y. The origin is the lower-left corner of the lower-left cell (yaw must be 0)."""
    data, lines = read_document(path, "map_server map", MapError)
    with located_problems(path, lines, MapError):
        top = Section(data, "")
        image_name = top.get("image", text)
        resolution = top.get("resolution", number)
        origin = top.get("origin", numbers(3))
        negate = top.get("negate", lambda v, p: int(number(v, p)), 0)
        occupied = top.get("occupied_thresh", number, 0.65)
        free = top.get("free_thresh", number, 0.196)
        mode = top.get("mode", choice(("trinary", "scale", "raw")), "trinary")
        for key in list(top.data):  # our own block and anything else map_server ignores
            top.seen.add(key)
        top.done()
    if resolution <= 0:
        raise MapError(f"{path}: resolution must be positive")
    if abs(origin[2]) > 1e-9:
        raise MapError(
            f"{path}: a rotated origin (yaw {origin[2]}) is not supported; rotate the map image"
        )
    image_path = (path.parent / image_name).resolve()
    image = cv2.imread(str(image_path), cv2.IMREAD_GRAYSCALE)
    if image is None:
        raise MapError(f"{path}: cannot read the map image {image_path}")
    value = image.astype(np.float64) / 255.0
    probability = value if negate else 1.0 - value
    grid = np.full(image.shape, UNKNOWN, dtype=np.int8)
    if mode == "raw":
        grid = np.where(image == 255, UNKNOWN, np.clip(image, 0, 100)).astype(np.int8)
        grid = np.where(grid >= 65, OCCUPIED, np.where(grid <= 19, FREE, UNKNOWN)).astype(np.int8)
    else:
        grid[probability > occupied] = OCCUPIED
        grid[probability < free] = FREE
    grid = np.flipud(grid).copy()  # row 0 at the lowest y
    frame = GridFrame(
        origin_x=origin[0],
        origin_y=origin[1],
        resolution=resolution,
        width=grid.shape[1],
        height=grid.shape[0],
    )
    return OccupancyGrid(grid, frame), {"image": str(image_path), "mode": mode, "negate": negate}


def grid_image(grid: OccupancyGrid) -> np.ndarray:
    """North-up RGB picture of a grid: free light, occupied dark, unknown grey."""
    colours = np.zeros((*grid.data.shape, 3), dtype=np.uint8)
    colours[grid.data == FREE] = (242, 242, 238)
    colours[grid.data == OCCUPIED] = (40, 40, 48)
    colours[grid.data == UNKNOWN] = (170, 170, 170)
    return np.flipud(colours).copy()
