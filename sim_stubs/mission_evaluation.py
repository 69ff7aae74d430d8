"""How a simulated mission is scored (NavA3's metrics, measured against ground truth).

NE: distance from the robot's final true position to the nearest point of the target's
footprint. Success: NE <= 1.0 m and a clear line of sight from the camera to the target.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import open3d as o3d
from shapely.geometry import Point

from nava3_bt.frames import CameraMount, Pose2D, world_from_base
from nava3_bt.sim_stubs.scene import SceneGeometry
from nava3_bt.sim_stubs.world import Solid, World

SUCCESS_DISTANCE = 1.0


@dataclass(frozen=True)
class Evaluation:
    navigation_error_m: float
    line_of_sight: bool

    @property
    def success(self) -> bool:
        return self.navigation_error_m <= SUCCESS_DISTANCE and self.line_of_sight


def navigation_error(solid: Solid, pose: Pose2D) -> float:
    return float(solid.footprint().distance(Point(pose.x, pose.y)))


def line_of_sight(geometry: SceneGeometry, solid: Solid, pose: Pose2D, mount: CameraMount) -> bool:
    """Whether a ray from the camera reaches the target first, at any of its sample points."""
    camera = (world_from_base(pose) @ mount.base_from_camera())[:3, 3]
    box = solid.box
    c, s = math.cos(box.yaw), math.sin(box.yaw)
    samples = []
    for u in (-0.35, 0.0, 0.35):
        for v in (-0.35, 0.0, 0.35):
            for w in (0.25, 0.5, 0.95):
                dx, dy = u * box.size[0], v * box.size[1]
                samples.append(
                    (box.x + c * dx - s * dy, box.y + s * dx + c * dy, box.z + w * box.size[2])
                )
    points = np.asarray(samples, dtype=np.float32)
    directions = points - camera.astype(np.float32)
    rays = np.hstack(
        [np.repeat(camera[None, :].astype(np.float32), len(points), axis=0), directions]
    )
    hits = geometry.scene.cast_rays(
        o3d.core.Tensor.from_numpy(np.ascontiguousarray(rays, dtype=np.float32))
    )
    instances = geometry.instance_indices(hits["geometry_ids"].numpy())
    return bool(np.any(instances == geometry.index_of_id[solid.id]))


def evaluate(
    world: World, geometry: SceneGeometry, goal_id: str, pose: Pose2D, mount: CameraMount
) -> Evaluation:
    solid = world.solid(goal_id)
    return Evaluation(navigation_error(solid, pose), line_of_sight(geometry, solid, pose, mount))
