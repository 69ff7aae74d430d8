"""RGB, planar depth and instance ids of a world from a pinhole camera, by ray casting.

Filament's offscreen renderer is unusably slow without a GPU here, so RGB is shaded by
hand: Lambert with a ceiling light plus a camera headlight, per-instance albedo, and a
fixed world-space texture so surfaces are not flat (a pointing model needs some texture).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d

from nava3_bt.frames import CameraIntrinsics
from nava3_bt.sim_stubs.scene import SceneGeometry

LIGHT_DIRECTION = (np.array([0.25, 0.35, 0.9]) / np.linalg.norm([0.25, 0.35, 0.9])).astype(
    np.float32
)
TEXTURE_CELL = 0.025  # metres: the size of the texture speckles
TEXTURE_AMPLITUDE = 0.035
HASH_WEIGHTS = np.array([12.9898, 78.233, 37.719], dtype=np.float32)
LEVELS = 128  # quantised intensities in the colour table
MAX_INTENSITY = 1.1  # ambient + light + headlight + speckle peak


@dataclass(frozen=True)
class Cylinder:
    """An upright cylinder standing on the floor that is not in the scene (a person)."""

    x: float
    y: float
    radius: float
    height: float
    instance: int


@dataclass(frozen=True)
class RenderedView:
    rgb: np.ndarray  # uint8 HxWx3
    depth: np.ndarray  # float32 HxW planar z in metres, NaN where nothing was hit
    instance_ids: np.ndarray  # int32 HxW, SceneGeometry instance indices (0 = nothing)


class Renderer:
    """Renders one camera's views; ray directions are computed once per intrinsics."""

    def __init__(self, geometry: SceneGeometry, intrinsics: CameraIntrinsics) -> None:
        self.geometry = geometry
        self.intrinsics = intrinsics
        u, v = np.meshgrid(np.arange(intrinsics.width), np.arange(intrinsics.height))
        # Pixel integers are pixel centres (RealSense's convention), and the optical z
        # component is 1 so that t_hit is planar depth.
        self._directions = (
            np.stack(
                [
                    (u - intrinsics.cx) / intrinsics.fx,
                    (v - intrinsics.cy) / intrinsics.fy,
                    np.ones_like(u, float),
                ],
                axis=-1,
            )
            .reshape(-1, 3)
            .astype(np.float32)
        )
        self._inverse_lengths = (1.0 / np.linalg.norm(self._directions, axis=1)).astype(np.float32)
        self._rays = np.empty((self._directions.shape[0], 6), dtype=np.float32)
        # A contiguous copy of the world-frame directions: shading reads it column-wise
        # several times, and strided access to the ray buffer costs several ms a frame.
        self._world_directions = np.empty_like(self._directions)
        self._palette = palette_for(geometry.albedo)

    def render(
        self,
        world_from_camera: np.ndarray,
        threads: int = 0,
        cylinders: tuple[Cylinder, ...] = (),
    ) -> RenderedView:
        """One view from a camera pose; `threads` 0 lets open3d use every core. `cylinders`
        are drawn where they stand in front of the scene."""
        rotation = world_from_camera[:3, :3].astype(np.float32)
        directions = self._world_directions
        np.matmul(self._directions, rotation.T, out=directions)
        self._rays[:, 3:] = directions
        self._rays[:, :3] = world_from_camera[:3, 3]
        hits = self.geometry.scene.cast_rays(
            o3d.core.Tensor.from_numpy(self._rays), nthreads=threads
        )
        height, width = self.intrinsics.height, self.intrinsics.width
        t_hit = hits["t_hit"].numpy()
        instances = self.geometry.instance_indices(hits["geometry_ids"].numpy())
        normals = hits["primitive_normals"].numpy()
        origin = world_from_camera[:3, 3].astype(np.float32)
        rgb = shade(
            origin,
            directions,
            self._inverse_lengths,
            t_hit,
            normals,
            instances,
            self._palette,
        )
        for cylinder in cylinders:
            self._draw_cylinder(cylinder, world_from_camera, t_hit, instances, normals, rgb)
        depth = np.where(np.isfinite(t_hit), t_hit, np.nan).astype(np.float32)
        return RenderedView(
            rgb=rgb.reshape(height, width, 3),
            depth=depth.reshape(height, width),
            instance_ids=instances.reshape(height, width).astype(np.int32),
        )

    def _draw_cylinder(
        self,
        cylinder: Cylinder,
        world_from_camera: np.ndarray,
        t_hit: np.ndarray,
        instances: np.ndarray,
        normals: np.ndarray,
        rgb: np.ndarray,
    ) -> None:
        """Intersect only the rays of the cylinder's image box with its side; where it is
        nearer than the scene, it replaces depth, instance and colour (in place)."""
        window = self._image_box(cylinder, world_from_camera)
        if window is None:
            return
        r0, r1, c0, c1 = window
        width = self.intrinsics.width
        rows = np.arange(r0, r1)
        index = (rows[:, None] * width + np.arange(c0, c1)[None, :]).ravel()
        d = self._world_directions[index]
        origin = world_from_camera[:3, 3].astype(np.float32)
        px, py = origin[0] - cylinder.x, origin[1] - cylinder.y
        a = d[:, 0] ** 2 + d[:, 1] ** 2
        b = 2.0 * (px * d[:, 0] + py * d[:, 1])
        c = px * px + py * py - cylinder.radius**2
        if c <= 0.0:
            return  # the camera is inside it: nothing sensible to draw
        disc = b * b - 4.0 * a * c
        ok = (disc >= 0.0) & (a > 1e-9)
        t = np.full(index.shape, np.inf, dtype=np.float32)
        t[ok] = (-b[ok] - np.sqrt(disc[ok])) / (2.0 * a[ok])
        z = origin[2] + t * d[:, 2]
        hit = ok & (t > 0.0) & (z >= 0.0) & (z <= cylinder.height) & (t < t_hit[index])
        if not hit.any():
            return
        chosen = index[hit]
        th = t[hit]
        t_hit[chosen] = th
        instances[chosen] = cylinder.instance
        side = np.zeros((chosen.size, 3), dtype=np.float32)
        side[:, 0] = (px + th * d[hit, 0]) / cylinder.radius
        side[:, 1] = (py + th * d[hit, 1]) / cylinder.radius
        normals[chosen] = side
        rgb[chosen] = shade(
            origin,
            d[hit],
            self._inverse_lengths[chosen],
            th,
            side,
            instances[chosen],
            self._palette,
        )

    def _image_box(
        self, cylinder: Cylinder, world_from_camera: np.ndarray
    ) -> tuple[int, int, int, int] | None:
        """The pixel rows and columns the cylinder can cover, or None if it is behind."""
        camera_from_world = np.linalg.inv(world_from_camera)
        corners = np.array(
            [
                (cylinder.x + sx * cylinder.radius, cylinder.y + sy * cylinder.radius, z)
                for sx in (-1, 1)
                for sy in (-1, 1)
                for z in (0.0, cylinder.height)
            ]
        )
        optical = corners @ camera_from_world[:3, :3].T + camera_from_world[:3, 3]
        k = self.intrinsics
        if (optical[:, 2] <= 0.05).all():
            return None
        if (optical[:, 2] <= 0.05).any():
            return (0, k.height, 0, k.width)  # straddles the camera plane: test every ray
        u = k.fx * optical[:, 0] / optical[:, 2] + k.cx
        v = k.fy * optical[:, 1] / optical[:, 2] + k.cy
        c0, c1 = max(0, int(np.floor(u.min()))), min(k.width, int(np.ceil(u.max())) + 1)
        r0, r1 = max(0, int(np.floor(v.min()))), min(k.height, int(np.ceil(v.max())) + 1)
        if c0 >= c1 or r0 >= r1:
            return None
        return (r0, r1, c0, c1)


def palette_for(albedo: np.ndarray) -> np.ndarray:
    """(instances * LEVELS, 3) uint8: each instance's albedo at every quantised intensity.

    Shading then ends in one table lookup per pixel instead of float colour arithmetic,
    which keeps a frame's shading well below the ray cast's cost.
    """
    levels = np.linspace(0.0, MAX_INTENSITY, LEVELS, dtype=np.float32)
    table = albedo[:, None, :] * levels[None, :, None]
    return (np.clip(table, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8).reshape(-1, 3)


def shade(
    origin: np.ndarray,
    directions: np.ndarray,
    inverse_lengths: np.ndarray,
    t_hit: np.ndarray,
    normals: np.ndarray,
    instances: np.ndarray,
    palette: np.ndarray,
) -> np.ndarray:
    """Per-ray colour (N, 3) uint8 from hit geometry; misses (instance 0) come out black.

    float32 throughout: this runs on every pixel of every frame.
    """
    t = np.where(np.isfinite(t_hit), t_hit, np.float32(0.0))
    facing = np.einsum("ij,ij->i", normals, directions) * inverse_lengths
    # Normals follow triangle winding; flip those facing away so the light sees the front.
    lambert = (normals @ LIGHT_DIRECTION) * -np.sign(facing)
    np.clip(lambert, 0.0, 1.0, out=lambert)
    intensity = np.float32(0.30) + np.float32(0.45) * lambert + np.float32(0.30) * np.abs(facing)
    points = directions * t[:, None]
    points += origin
    points *= np.float32(1.0 / TEXTURE_CELL)
    # Classic shader hash of the texture cell: stable speckle fixed to world surfaces.
    phase = np.floor(points) @ HASH_WEIGHTS
    speckle = np.sin(phase) * np.float32(43758.5453)
    speckle -= np.floor(speckle)
    intensity += (speckle - np.float32(0.5)) * np.float32(2.0 * TEXTURE_AMPLITUDE)
    level = (intensity * np.float32((LEVELS - 1) / MAX_INTENSITY)).astype(np.int32)
    np.clip(level, 0, LEVELS - 1, out=level)
    return np.take(palette, instances * LEVELS + level, axis=0)
