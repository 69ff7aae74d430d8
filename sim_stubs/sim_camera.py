"""The simulated RGB-D camera: renders the world from the base's true pose.

SIMULATION: frames carry ground-truth instance ids, which only sim perception may use.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from nava3_bt.clock import Clock
from nava3_bt.drivers.camera import Camera, RGBDFrame
from nava3_bt.frames import CameraIntrinsics, CameraMount, world_from_base
from nava3_bt.sim_stubs.kinematic_base import KinematicBase
from nava3_bt.sim_stubs.renderer import Cylinder, Renderer
from nava3_bt.sim_stubs.scene import SceneGeometry


@dataclass(frozen=True)
class DepthNoise:
    """D435-like depth error: sigma grows with z^2; random dropouts; a valid range."""

    sigma_at_1m: float = 0.002  # m of standard deviation at 1 m, scaled by z^2
    dropout: float = 0.01  # fraction of pixels with no depth
    min_range: float = 0.1
    max_range: float = 10.0
    seed: int = 0
    flying_pixels: float = 0.0  # share of depth-edge pixels that read a depth in between


EDGE_JUMP = 0.1  # m between neighbours: a depth edge, where real stereo depth smears


class SimCamera(Camera):
    """A `Camera` over the renderer, mounted on a simulated base."""

    def __init__(
        self,
        *,
        name: str = "sim_camera",
        geometry: SceneGeometry,
        base: KinematicBase,
        clock: Clock,
        intrinsics: CameraIntrinsics | None = None,
        mount: CameraMount | None = None,
        noise: DepthNoise | None = None,
        cylinders: Callable[[], tuple[Cylinder, ...]] | None = None,
    ) -> None:
        """`cylinders`: the people to draw at capture time (they move)."""
        self.name = name
        self._intrinsics = intrinsics or CameraIntrinsics.d435i_color_640x480()
        self.mount = mount or CameraMount()
        self._base_from_camera = self.mount.base_from_camera()
        self._renderer = Renderer(geometry, self._intrinsics)
        self._base = base
        self._clock = clock
        self._noise = noise
        self._cylinders = cylinders
        self._decimated: dict[int, Renderer] = {}
        self._stream_rng = np.random.default_rng([noise.seed if noise else 0, 17])
        self._rng = np.random.default_rng(noise.seed) if noise is not None else None

    @property
    def intrinsics(self) -> CameraIntrinsics:
        return self._intrinsics

    def capture(self) -> RGBDFrame:
        world_from_camera = world_from_base(self._base.true_pose()) @ self._base_from_camera
        view = self._renderer.render(
            world_from_camera, cylinders=self._cylinders() if self._cylinders else ()
        )
        depth = view.depth
        if self._noise is not None and self._rng is not None:
            depth = add_depth_noise(depth, self._noise, self._rng)
        return RGBDFrame(
            rgb=view.rgb,
            depth=depth,
            intrinsics=self._intrinsics,
            base_from_camera=self._base_from_camera.copy(),
            timestamp=self._clock.now(),
            instance_ids=view.instance_ids,
        )

    def capture_depth(self, decimation: int) -> RGBDFrame:
        """A low-resolution render (1/decimation per side) rather than a full frame sliced:
        streaming depth at 5 Hz costs a sixteenth of a full capture."""
        renderer = self._decimated.get(decimation)
        if renderer is None:
            scaled = self._intrinsics.decimated(decimation)
            renderer = self._decimated[decimation] = Renderer(self._renderer.geometry, scaled)
        world_from_camera = world_from_base(self._base.true_pose()) @ self._base_from_camera
        view = renderer.render(
            world_from_camera, cylinders=self._cylinders() if self._cylinders else ()
        )
        depth = view.depth
        if self._noise is not None:
            # Its own noise stream: streaming must not shift the noise of full captures.
            depth = add_depth_noise(depth, self._noise, self._stream_rng)
        return RGBDFrame(
            rgb=view.rgb,
            depth=depth,
            intrinsics=renderer.intrinsics,
            base_from_camera=self._base_from_camera.copy(),
            timestamp=self._clock.now(),
            instance_ids=view.instance_ids,
        )

    def close(self) -> None:
        pass


def add_depth_noise(depth: np.ndarray, noise: DepthNoise, rng: np.random.Generator) -> np.ndarray:
    """Depth with D435-like error and dropouts; invalid pixels become NaN."""
    noisy = depth + rng.standard_normal(depth.shape, dtype=np.float32) * (
        noise.sigma_at_1m * depth * depth
    )
    invalid = (rng.random(depth.shape, dtype=np.float32) < noise.dropout) | ~(
        (noisy >= noise.min_range) & (noisy <= noise.max_range)
    )
    noisy[invalid] = np.nan
    if noise.flying_pixels > 0.0:  # no draws otherwise: runs without it keep their noise
        _fly_edges(noisy, depth, noise.flying_pixels, rng)
    return noisy.astype(np.float32)


def _fly_edges(
    noisy: np.ndarray, depth: np.ndarray, share: float, rng: np.random.Generator
) -> None:
    """Edge flying pixels: at a depth jump, a pixel reads somewhere between the two sides,
    as stereo matching mixes foreground and background there (in place)."""
    right = np.full_like(depth, np.nan)
    right[:, :-1] = depth[:, 1:]
    with np.errstate(invalid="ignore"):
        edge = np.abs(depth - right) > EDGE_JUMP
    edge &= rng.random(depth.shape, dtype=np.float32) < share
    mix = rng.random(int(edge.sum()), dtype=np.float32)
    noisy[edge] = depth[edge] + (right[edge] - depth[edge]) * mix
