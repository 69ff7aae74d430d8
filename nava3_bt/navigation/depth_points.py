"""Depth frames as points on the floor plane: what the obstacle layer marks and what the
localiser matches. A height band above the floor and below the robot's top keeps the
floor, the ceiling and table tops the robot passes under out."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nava3_bt.drivers.camera import RGBDFrame
from nava3_bt.frames import Pose2D, world_from_base


@dataclass(frozen=True)
class DepthPoints:
    """Points of one frame in the map frame (from the pose given), and the sensor origin."""

    origin: tuple[float, float]  # camera position on the floor plane
    obstacles: np.ndarray  # (N, 2) hits inside the height band
    free_ends: np.ndarray  # (M, 2) per bearing, where the observed free space ends...
    free_starts: np.ndarray  # (M,) ...and from how far (m): nearer, the floor is not seen
    scan: np.ndarray  # (K, 2) per image column the nearest band hit: a virtual laser scan
    obstacle_heights: np.ndarray  # (N,) the height of each hit above the floor
    # Nearer than the floor seen, a bearing's rays still cover every height above a line
    # falling from the camera: at planar distance s, heights >= camera_height + s * slope.
    camera_height: float
    low_slopes: np.ndarray  # (M,) per bearing, the slope of its lowest ray (< 0: downwards)
    # Beyond a bearing's nearest hit, its lowest ray that passed over it: where that ray's
    # return lies (M, 2; nan: none) and its slope (M,). Everything between stood lower than
    # that ray, or it would have been hit (what stands behind a chair, seen over it).
    over_ends: np.ndarray
    over_slopes: np.ndarray
    # (N,) per hit, whether a ray of its column passed over its bearing's nearest hit: the
    # camera saw above what it hit there (a box, a bag; not a person seen near, who fills
    # the column to the image's top).
    obstacle_seen_over: np.ndarray


# m, and m per m of range: how far behind a column's nearest hit its other hits still lie
# on the same surface (noise), not on something behind it.
SURFACE_DEPTH = 0.15
SURFACE_DEPTH_PER_M = 0.05


# m, and m per m of range: a pixel this much nearer or farther than a neighbour is on
# another surface (flying_pixels).
FLYING_DEPTH = 0.05
FLYING_DEPTH_PER_M = 0.03


def flying_pixels(depth: np.ndarray) -> np.ndarray:
    """Pixels whose depth lies apart from both neighbours' beside them and from a neighbour's
    above or below: at a depth edge stereo matching mixes the two sides, and the pixel reads
    a depth in between, on nothing. Left in, each edge of a person standing before a wall
    put a streak of points along the rays between them, and the obstacle layer closed a
    corridor with them (tea-01 under `realistic`). A real surface one pixel wide (a pole)
    has its neighbours above and below on it. Limit: mixed pixels whose depths agree from
    row to row (a straight edge a real stereo matcher smears alike) pass as a pole would."""
    tolerance = FLYING_DEPTH + FLYING_DEPTH_PER_M * depth
    padded = np.pad(depth, 1, constant_values=np.nan)
    height, width = depth.shape

    def apart(dr: int, dc: int) -> np.ndarray:
        neighbour = padded[1 + dr : 1 + dr + height, 1 + dc : 1 + dc + width]
        with np.errstate(invalid="ignore"):  # no depth there (a dropout, the border): not apart
            return np.abs(depth - neighbour) > tolerance

    return apart(0, -1) & apart(0, 1) & (apart(-1, 0) | apart(1, 0))


def depth_points(
    frame: RGBDFrame,
    pose: Pose2D,
    *,
    band: tuple[float, float],
    max_range: float = 6.0,
) -> DepthPoints:
    """`pose`: the base's pose estimate at capture; `band`: heights (m) that block the robot."""
    depth = frame.depth
    k = frame.intrinsics
    rows, cols = np.mgrid[0 : depth.shape[0], 0 : depth.shape[1]]
    valid = np.isfinite(depth) & (depth > 0.05) & ~flying_pixels(depth)
    z = np.where(valid, depth, max_range)
    z = np.minimum(z, max_range)
    # Optical frame points, then map frame: world_from_base(pose) @ base_from_camera.
    x = (cols - k.cx) * z / k.fx
    y = (rows - k.cy) * z / k.fy
    points = np.stack([x, y, z], axis=-1).reshape(-1, 3)
    transform = world_from_base(pose) @ frame.base_from_camera
    world = points @ transform[:3, :3].T + transform[:3, 3]
    world = world.reshape(depth.shape[0], depth.shape[1], 3)
    height = world[..., 2]
    seen = valid & (depth <= max_range)
    hit = seen & (height >= band[0]) & (height <= band[1])
    floor = seen & (height < band[0])
    obstacles = world[hit][:, :2]
    origin = transform[:2, 3]
    planar = np.linalg.norm(world[..., :2] - origin, axis=-1)
    columns = np.arange(depth.shape[1])
    # Per column (one bearing), the nearest surface in the band: the virtual scan the
    # localiser matches. Not the nearest hit itself: depth noise grows with range (a D435's
    # is ~2 cm at 3 m) and the nearest of a column's thirty hits on a wall lies ~2 sigma short
    # of it, which moved matches 4-10 cm. The median of the hits near the nearest is on it.
    hit_range = np.where(hit, planar, np.inf)
    nearest = np.argmin(hit_range, axis=0)
    first = hit_range[nearest, columns]
    has_hit = np.isfinite(first)
    near = hit_range <= first + np.maximum(SURFACE_DEPTH, SURFACE_DEPTH_PER_M * first)
    ordered = np.sort(np.where(near, hit_range, np.inf), axis=0)
    middle = np.where(has_hit, ordered[np.maximum(near.sum(axis=0) - 1, 0) // 2, columns], 0.0)
    direction = world[nearest, columns][:, :2] - origin
    direction /= np.maximum(np.linalg.norm(direction, axis=1, keepdims=True), 1e-9)
    scan = (origin + direction * middle[:, None])[has_hit]
    # Free space along each bearing: up to its nearest hit, else to its farthest floor point.
    floor_range = np.where(floor, planar, -1.0)
    farthest = np.argmax(floor_range, axis=0)
    has_floor = floor_range[farthest, columns] > 0.0
    ends = np.where(
        has_hit[:, None],
        world[nearest, columns][:, :2],
        world[farthest, columns][:, :2],
    )
    free_ends = ends[has_hit | has_floor]
    # Below the camera's lowest ray the floor near the robot is not seen: a ray passing over
    # a low box there says nothing about the box. Clearing starts at the nearest floor seen.
    nearest_floor = np.where(floor, planar, np.inf).min(axis=0)
    free_starts = np.where(np.isfinite(nearest_floor), nearest_floor, np.inf)[has_hit | has_floor]
    camera_height = float(transform[2, 3])
    # The lowest ray of each column that returned from outside the band (the floor, or
    # above the robot) behind the nearest hit's surface: it passed over everything before
    # (rows grow downwards: the largest row index). Not a return inside the band: that may
    # lie on the hit thing itself (a box's top, seen from above).
    behind = (
        seen & ~hit & (planar > (first + np.maximum(SURFACE_DEPTH, SURFACE_DEPTH_PER_M * first)))
    )
    row_index = np.where(behind, rows, -1).max(axis=0)
    has_over = has_hit & (row_index >= 0)
    over_row = np.maximum(row_index, 0)  # any row where there is none (masked below)
    over_point = world[over_row, columns]
    over_range = np.maximum(planar[over_row, columns], 1e-6)
    over_ends = np.where(has_over[:, None], over_point[:, :2], np.nan)
    over_slopes = np.where(has_over, (over_point[:, 2] - camera_height) / over_range, np.nan)
    # The image's bottom row holds each column's lowest ray (its direction does not depend
    # on the depth read there).
    bottom = world[-1, :, 2] - camera_height
    slopes = bottom / np.maximum(planar[-1], 1e-6)
    return DepthPoints(
        origin=(float(origin[0]), float(origin[1])),
        obstacles=obstacles,
        free_ends=free_ends,
        free_starts=free_starts,
        scan=scan,
        obstacle_heights=height[hit],
        camera_height=camera_height,
        low_slopes=slopes[has_hit | has_floor],
        over_ends=over_ends[has_hit | has_floor],
        over_slopes=over_slopes[has_hit | has_floor],
        obstacle_seen_over=has_over[cols[hit]],
    )
