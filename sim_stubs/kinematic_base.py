"""A kinematic mobile base: unicycle (wheeled) or holonomic (quadruped), with limits,
a command watchdog, e-stop, collision against the world and optional odometry drift.

It advances only in `step(dt)`, driven by the simulator's clock: no sleeping, no threads,
so a mission is deterministic for a seed and runs as fast as the CPU allows.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from nava3_bt.clock import Clock
from nava3_bt.drivers.base import Base, BaseHealth
from nava3_bt.drivers.motion_limits import BaseLimits
from nava3_bt.errors import UserError
from nava3_bt.frames import Pose2D, wrap_angle
from nava3_bt.mapping.grid import OccupancyGrid

MODELS = ("unicycle", "holonomic")


@dataclass(frozen=True)
class OdometryDrift:
    """Odometry error: a per-run scale error on each velocity, white noise on yaw rate, and
    wheel slips (odometry counts a short forward motion that did not happen)."""

    linear_scale_sigma: float = 0.02
    angular_scale_sigma: float = 0.02
    yaw_rate_noise: float = 0.01  # rad/s, standard deviation per step
    seed: int = 0
    slips_per_minute: float = 0.0  # of time spent driving
    slip_distance: tuple[float, float] = (0.0, 0.0)  # m, drawn uniformly per slip


# Circles (x, y, radius) of things that move: people. The base must not drive into them.
MovingObstacles = Callable[[], list[tuple[float, float, float]]]


class KinematicBase(Base):
    """A simulated base that implements the `Base` seam."""

    def __init__(
        self,
        *,
        name: str = "sim_base",
        clock: Clock,
        collision_grid: OccupancyGrid,
        start: Pose2D,
        model: str = "unicycle",
        limits: BaseLimits | None = None,
        radius: float = 0.3,
        command_timeout: float = 0.5,
        drift: OdometryDrift | None = None,
        moving: MovingObstacles | None = None,
    ) -> None:
        if model not in MODELS:
            raise UserError(f"unknown base model {model!r}: use one of {', '.join(MODELS)}")
        self.name = name
        self.model = model
        self.limits = limits or BaseLimits(max_lateral=0.0 if model == "unicycle" else 0.5)
        self.radius = radius
        self.command_timeout = command_timeout
        self._clock = clock
        self._grid = collision_grid
        clearance = collision_grid.clearance_at(start.x, start.y)
        if clearance < radius:
            raise UserError(
                f"start pose ({start.x:.2f}, {start.y:.2f}) is {clearance:.2f} m from an obstacle or the map's"
                f" edge; the base needs {radius:.2f} m"
            )
        self._true = start
        self._odom = start
        self._velocity = np.zeros(3)  # actual (linear, lateral, angular)
        self._command = np.zeros(3)
        self._last_command_time = -math.inf
        self._estop = False
        self._collided = False
        self._closed = False
        self._distance_travelled = 0.0
        # What the wheel encoders count (distance, heading turned), drift and slips included:
        # a protocol peer reports these, never the true motion.
        self._odometry_travel = (0.0, 0.0)
        self._moving = moving
        self.contacts = 0  # touches of the footprint with anything: a real base has no bumper
        self._drift = drift
        self._scale = (1.0, 1.0)  # odometry's per-run scale errors (linear, angular)
        if drift is not None:
            rng = np.random.default_rng(drift.seed)
            self._odom_rng = rng
            self._scale = (
                1.0 + rng.normal(0.0, drift.linear_scale_sigma),
                1.0 + rng.normal(0.0, drift.angular_scale_sigma),
            )

    # -- Base seam -------------------------------------------------------------------------
    def pose(self) -> Pose2D:
        """Odometry pose (equals the true pose when drift is off)."""
        return self._odom

    def set_velocity(self, linear: float, angular: float, lateral: float = 0.0) -> None:
        if self._closed or self._estop:
            return  # an e-stopped or closed base refuses motion
        if not all(math.isfinite(v) for v in (linear, angular, lateral)):
            raise ValueError(f"non-finite velocity command ({linear}, {angular}, {lateral})")
        lim = self.limits
        self._command = np.array(
            [
                float(np.clip(linear, -lim.max_linear, lim.max_linear)),
                float(np.clip(lateral, -lim.max_lateral, lim.max_lateral)),
                float(np.clip(angular, -lim.max_angular, lim.max_angular)),
            ]
        )
        self._last_command_time = self._clock.now()

    def stop(self) -> None:
        self._command = np.zeros(3)
        self._last_command_time = self._clock.now()

    def health(self) -> BaseHealth:
        return BaseHealth(
            estop=self._estop,
            collided=self._collided,
            message="e-stop pressed"
            if self._estop
            else ("in contact with an obstacle" if self._collided else ""),
        )

    def close(self) -> None:
        self._command = np.zeros(3)
        self._velocity = np.zeros(3)
        self._closed = True

    # -- simulation ------------------------------------------------------------------------
    def true_pose(self) -> Pose2D:
        """Ground truth, for evaluation only; the executive uses `pose()`."""
        return self._true

    @property
    def velocity(self) -> tuple[float, float, float]:
        """Actual body velocity (linear, lateral, angular) after limits."""
        return (float(self._velocity[0]), float(self._velocity[1]), float(self._velocity[2]))

    @property
    def command(self) -> tuple[float, float, float]:
        """The velocity last commanded (linear, lateral, angular), after limits."""
        return (float(self._command[0]), float(self._command[1]), float(self._command[2]))

    @property
    def distance_travelled(self) -> float:
        return self._distance_travelled

    @property
    def measured_velocity(self) -> tuple[float, float, float]:
        """The velocity as the encoders measure it: the actual one times odometry's scale
        errors (what a peer reports; `velocity` is the truth)."""
        linear_scale, angular_scale = self._scale
        linear, lateral, angular = self.velocity
        return (linear * linear_scale, lateral * linear_scale, angular * angular_scale)

    @property
    def odometry_travel(self) -> tuple[float, float]:
        """Distance (m, signed) and heading (rad) odometry has counted since the start:
        what a peer's wheel odometers report. Equal to the true motion when drift is off."""
        return self._odometry_travel

    def press_estop(self) -> None:
        self._estop = True
        self._command = np.zeros(3)
        self._velocity = np.zeros(3)

    def release_estop(self) -> None:
        self._estop = False

    def step(self, dt: float) -> None:
        """Advance the base by dt seconds of simulated time."""
        if dt <= 0.0:
            return
        if self._clock.now() - self._last_command_time > self.command_timeout:
            self._command = np.zeros(3)  # watchdog: commands stopped, so the base stops
        lim = self.limits
        max_delta = (
            np.array([lim.max_linear_accel, lim.max_lateral_accel, lim.max_angular_accel]) * dt
        )
        self._velocity += np.clip(self._command - self._velocity, -max_delta, max_delta)
        linear, lateral, angular = self._velocity
        if linear == 0.0 and lateral == 0.0 and angular == 0.0:
            return
        moved = self._integrate(self._true, linear, lateral, angular, dt)
        fraction = self._free_fraction(self._true, moved)
        if fraction < 1.0:
            moved = self._integrate(self._true, linear, lateral, angular, dt * fraction)
            self._velocity = np.zeros(3)
            self._command = np.zeros(3)
            if not self._collided:
                self.contacts += 1
            self._collided = True
        elif math.hypot(linear, lateral) > 0.0:
            self._collided = False
        self._distance_travelled += self._true.distance_to(moved)
        self._true = moved
        self._odom = self._odometry_step(linear, lateral, angular, dt * fraction)

    def _integrate(
        self, pose: Pose2D, linear: float, lateral: float, angular: float, dt: float
    ) -> Pose2D:
        # Midpoint heading integrates arcs to second order, plenty at simulator step sizes.
        heading = pose.yaw + 0.5 * angular * dt
        c, s = math.cos(heading), math.sin(heading)
        return Pose2D(
            x=float(pose.x + (c * linear - s * lateral) * dt),
            y=float(pose.y + (s * linear + c * lateral) * dt),
            yaw=wrap_angle(float(pose.yaw + angular * dt)),
        )

    def clearance_at(self, x: float, y: float) -> float:
        """Distance from (x, y) to the nearest obstacle, wall or person (truth: sim only)."""
        clearance = self._grid.clearance_at(x, y)
        if self._moving is not None:
            for cx, cy, r in self._moving():
                clearance = min(clearance, max(0.0, math.hypot(x - cx, y - cy) - r))
        return clearance

    def touch(self) -> None:
        """Something moved into the footprint (a person): a contact, the base stops."""
        if not self._collided:
            self.contacts += 1
        self._collided = True
        self._velocity = np.zeros(3)
        self._command = np.zeros(3)

    def _free_fraction(self, start: Pose2D, end: Pose2D) -> float:
        """The largest fraction of the step from start to end that keeps the footprint clear."""
        clearance, radius = self.clearance_at, self.radius
        if clearance(end.x, end.y) >= radius:
            return 1.0
        if clearance(end.x, end.y) > clearance(start.x, start.y):
            return 1.0  # moving away from a contact is always allowed
        low, high = 0.0, 1.0
        for _ in range(12):
            mid = 0.5 * (low + high)
            x = start.x + (end.x - start.x) * mid
            y = start.y + (end.y - start.y) * mid
            if clearance(x, y) >= radius:
                low = mid
            else:
                high = mid
        return low

    def _odometry_step(self, linear: float, lateral: float, angular: float, dt: float) -> Pose2D:
        if self._drift is None:
            self._count_travel(linear, angular, dt)
            return self._true
        linear_scale, angular_scale = self._scale
        noisy_angular = angular * angular_scale + self._odom_rng.normal(
            0.0, self._drift.yaw_rate_noise
        )
        slip = 0.0
        drift = self._drift
        # Drawn only when slips are configured, so drift without slips keeps its draws.
        if (
            drift.slips_per_minute > 0.0
            and linear != 0.0
            and self._odom_rng.random() < drift.slips_per_minute * dt / 60.0
        ):
            slip = math.copysign(float(self._odom_rng.uniform(*drift.slip_distance)), linear)
        counted = linear * linear_scale + (slip / dt if dt > 0 else 0.0)
        self._count_travel(counted, noisy_angular, dt)
        return self._integrate(self._odom, counted, lateral * linear_scale, noisy_angular, dt)

    def _count_travel(self, linear: float, angular: float, dt: float) -> None:
        distance, turned = self._odometry_travel
        self._odometry_travel = (distance + linear * dt, turned + angular * dt)
