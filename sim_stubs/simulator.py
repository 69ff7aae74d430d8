"""The simulator: one world, one clock, a kinematic base and its camera, stepped together."""

from __future__ import annotations

from dataclasses import dataclass, field

from nava3_bt.clock import SimClock
from nava3_bt.drivers.motion_limits import BaseLimits
from nava3_bt.frames import CameraIntrinsics, CameraMount, Pose2D
from nava3_bt.sim_stubs.kinematic_base import KinematicBase, OdometryDrift
from nava3_bt.sim_stubs.people import Crowd
from nava3_bt.sim_stubs.renderer import Cylinder
from nava3_bt.sim_stubs.scene import SceneGeometry
from nava3_bt.sim_stubs.sim_camera import DepthNoise, SimCamera
from nava3_bt.sim_stubs.world import World
from nava3_bt.sim_stubs.world_map import occupancy_grid

COLLISION_RESOLUTION = 0.02  # m: the base stops within this of a real contact


@dataclass(frozen=True)
class RobotSpec:
    """The simulated robot: kinematics, footprint, limits, camera."""

    model: str = "unicycle"
    radius: float = 0.3
    height: float = 1.2
    limits: BaseLimits | None = None
    mount: CameraMount = field(default_factory=lambda: CameraMount(height=1.0, pitch_deg=10.0))
    intrinsics: CameraIntrinsics = field(default_factory=CameraIntrinsics.d435i_color_640x480)


class Simulator:
    """Owns the clock; `step(dt)` advances time and the base together (lock-step)."""

    def __init__(
        self,
        world: World,
        *,
        start: Pose2D,
        robot: RobotSpec | None = None,
        depth_noise: DepthNoise | None = None,
        drift: OdometryDrift | None = None,
        crowd: Crowd | None = None,
    ) -> None:
        """`crowd`: people walking through the world (rendered, collided with, not mapped)."""
        self.world = world
        self.robot = robot or RobotSpec()
        self.clock = SimClock()
        self.crowd = crowd
        people = crowd.people if crowd is not None else []
        self.geometry = SceneGeometry(world, include_ceiling=True, people=len(people))
        self.collision_grid = occupancy_grid(
            world, self.geometry, COLLISION_RESOLUTION, band=(0.02, self.robot.height), margin=0.2
        )
        self.base = KinematicBase(
            clock=self.clock,
            collision_grid=self.collision_grid,
            start=start,
            model=self.robot.model,
            limits=self.robot.limits,
            radius=self.robot.radius,
            drift=drift,
            moving=crowd.circles if crowd is not None else None,
        )
        self.camera = SimCamera(
            geometry=self.geometry,
            base=self.base,
            clock=self.clock,
            intrinsics=self.robot.intrinsics,
            mount=self.robot.mount,
            noise=depth_noise,
            cylinders=self._people_cylinders if crowd is not None else None,
        )

    def step(self, dt: float) -> None:
        self.clock.advance(dt)
        self.base.step(dt)
        if self.crowd is not None and self.crowd.step(dt, self.base.true_pose(), self.robot.radius):
            self.base.touch()

    def _people_cylinders(self) -> tuple[Cylinder, ...]:
        assert self.crowd is not None
        return tuple(
            Cylinder(p.x, p.y, p.radius, p.height, index)
            for p, index in zip(self.crowd.people, self.geometry.person_indices, strict=True)
        )
