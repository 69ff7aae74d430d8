"""Rendering geometry: depth, instance ids and back-projection land where the world says."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nava3_bt.frames import (
    CameraIntrinsics,
    CameraMount,
    Pose2D,
    backproject,
    transform_points,
    world_from_base,
)
from nava3_bt.sim_stubs.renderer import Renderer
from nava3_bt.sim_stubs.scene import SceneGeometry

INTRINSICS = CameraIntrinsics.d435i_color_640x480()


def _render(world, pose: Pose2D, mount: CameraMount):
    geometry = SceneGeometry(world)
    world_from_camera = world_from_base(pose) @ mount.base_from_camera()
    return geometry, Renderer(geometry, INTRINSICS).render(world_from_camera), world_from_camera


def _distance_to_box_surface(point: np.ndarray, center: tuple[float, float, float], size) -> float:
    """Distance from a point to the surface of an axis-aligned box."""
    offset = np.abs(point - np.asarray(center)) - np.asarray(size) / 2.0
    outside = np.linalg.norm(np.maximum(offset, 0.0))
    inside = min(offset.max(), 0.0)
    return float(abs(outside + inside))


def test_box_at_known_pose_gives_the_right_depth_and_instance(room_world) -> None:
    # Level camera 1.0 m up at (1, 2) looking +x; the crate's face is at x = 3.5.
    geometry, view, _ = _render(
        room_world, Pose2D(1.0, 2.0, 0.0), CameraMount(height=1.0, pitch_deg=0.0)
    )
    u, v = round(INTRINSICS.cx), round(INTRINSICS.cy)
    assert view.depth[v, u] == pytest.approx(2.5, abs=0.01)
    assert geometry.instance(int(view.instance_ids[v, u])).id == "crate"
    # Planar depth: every pixel on the crate's face reports the same z, not the ray length.
    face = view.instance_ids == geometry.index_of_id["crate"]
    assert face.sum() > 1000
    assert np.nanmax(np.abs(view.depth[face] - 2.5)) < 0.01


def test_mug_on_the_crate_is_its_own_instance(room_world) -> None:
    geometry, view, _ = _render(
        room_world, Pose2D(1.0, 2.0, 0.0), CameraMount(height=1.6, pitch_deg=15.0)
    )
    mug = view.instance_ids == geometry.index_of_id["mug"]
    assert mug.any()
    assert geometry.instance(geometry.index_of_id["mug"]).category == "cup"


@pytest.mark.parametrize(
    ("pose", "mount"),
    [
        (Pose2D(1.0, 2.0, 0.0), CameraMount(height=1.0, pitch_deg=12.0)),
        (Pose2D(4.0, 0.6, math.pi / 2), CameraMount(x=0.1, y=-0.05, height=0.8, pitch_deg=-5.0)),
        (Pose2D(2.0, 3.4, -0.6), CameraMount(height=1.3, pitch_deg=20.0, yaw_deg=-10.0)),
    ],
)
def test_backprojected_pixels_land_on_the_object_surface(
    room_world, pose: Pose2D, mount: CameraMount
) -> None:
    geometry, view, world_from_camera = _render(room_world, pose, mount)
    crate = geometry.index_of_id["crate"]
    rows, cols = np.nonzero(view.instance_ids == crate)
    assert rows.size > 100
    rng = np.random.default_rng(7)
    for k in rng.choice(rows.size, size=25, replace=False):
        v, u = int(rows[k]), int(cols[k])
        in_camera = backproject(u, v, float(view.depth[v, u]), INTRINSICS)
        in_world = transform_points(world_from_camera, in_camera)
        assert _distance_to_box_surface(in_world, (4.0, 2.0, 0.75), (1.0, 1.0, 1.5)) < 0.02


def test_window_panes_and_open_doors(room_world) -> None:
    geometry, view, _ = _render(
        room_world, Pose2D(3.0, 2.0, math.pi), CameraMount(height=1.0, pitch_deg=0.0)
    )
    # Looking west through the 1 m door: the centre ray leaves the room, nothing behind it.
    u, v = round(INTRINSICS.cx), round(INTRINSICS.cy)
    assert view.instance_ids[v, u] == 0 and np.isnan(view.depth[v, u])
    geometry, view, _ = _render(
        room_world, Pose2D(2.0, 2.0, 0.0), CameraMount(height=1.8, pitch_deg=0.0)
    )
    # Looking east above the crate and mug at 1.8 m: the window pane in the east wall (sill 0.9, top 2.1).
    hit = geometry.instance(int(view.instance_ids[v, u]))
    assert hit.category == "window"
    assert view.depth[v, u] == pytest.approx(4.0, abs=0.05)


def test_rgb_is_shaded_and_textured_not_flat(room_world) -> None:
    geometry, view, _ = _render(
        room_world, Pose2D(1.0, 2.0, 0.0), CameraMount(height=1.0, pitch_deg=10.0)
    )
    assert view.rgb.dtype == np.uint8 and view.rgb.shape == (480, 640, 3)
    crate = view.instance_ids == geometry.index_of_id["crate"]
    red = view.rgb[crate].astype(float)
    assert red[:, 0].mean() > 1.5 * red[:, 1].mean()  # the crate is red
    assert red[:, 0].std() > 1.0  # texture: not one flat colour
