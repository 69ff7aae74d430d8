"""ProjectToWorld: pointed pixels -> one world point (the paper's back-projection)."""

from __future__ import annotations

import numpy as np

from nava3_bt.behaviours.leaf import MissionLeaf, Status
from nava3_bt.frames import backproject, transform_points, world_from_base
from nava3_bt.observations import Detection, ScanView

DEPTH_WINDOW = 7  # px: half-size of the window the depth is read in (holes are common)


def robust_depth(depth: np.ndarray, u: float, v: float, window: int = DEPTH_WINDOW) -> float | None:
    """Median of the valid depths around (u, v); None if the window has none."""
    height, width = depth.shape
    col, row = round(u), round(v)
    patch = depth[
        max(0, row - window) : min(height, row + window + 1),
        max(0, col - window) : min(width, col + window + 1),
    ]
    valid = patch[np.isfinite(patch) & (patch > 0.0)]
    return float(np.median(valid)) if valid.size else None


def world_point(view: ScanView, u: float, v: float, depth: float) -> np.ndarray:
    """Pixel (u, v) at `depth` in a view -> x, y, z in the world, with the camera mount and
    the base pose at capture time."""
    in_camera = backproject(u, v, depth, view.frame.intrinsics)
    return transform_points(world_from_base(view.pose) @ view.frame.base_from_camera, in_camera)


def detection_point(detection: Detection) -> tuple[np.ndarray, float] | None:
    """World x, y, z of a detection and the depth it was read at; None without valid depth.

    Average the points, read depth robustly there, and go pixel -> camera -> robot -> world.
    """
    frame = detection.view.frame
    u, v = np.mean(np.asarray(detection.points), axis=0)
    depths = [
        d for p in detection.points if (d := robust_depth(frame.depth, *p, window=2)) is not None
    ]
    centre = robust_depth(frame.depth, u, v)
    # The mean of points on a thin or hollow object can fall on the background: then
    # trust the median depth at the points themselves.
    depth = centre
    if depths and (centre is None or centre > float(np.median(depths)) + 0.3):
        depth = float(np.median(depths))
    if depth is None:
        return None
    return world_point(detection.view, float(u), float(v), depth), depth


def project_detection(detection: Detection) -> tuple[float, float, float] | None:
    """World x, y of a detection (`detection_point`) and the depth it was read at."""
    found = detection_point(detection)
    if found is None:
        return None
    point, depth = found
    return float(point[0]), float(point[1]), depth


class ProjectToWorld(MissionLeaf):
    """The detection's pixels as one world point (`project_detection`)."""

    READS = ("detection",)
    WRITES = ("target_position",)

    def update(self) -> Status:
        projected = project_detection(self.bb.detection)
        if projected is None:
            self.bb.target_position = None  # not the last step's: nothing is placed now
            return self.fail("no valid depth at the pointed target")
        x, y, depth = projected
        self.bb.target_position = (x, y)
        self.feedback_message = f"target at ({x:.2f}, {y:.2f}), {depth:.2f} m away"
        return Status.SUCCESS
