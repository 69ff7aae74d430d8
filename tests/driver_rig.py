"""A simulated base on an open floor, stepped on wall time: the robot side of driver tests."""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from nava3_bt.clock import SimClock
from nava3_bt.drivers.motion_limits import BaseLimits
from nava3_bt.frames import Pose2D
from nava3_bt.mapping.grid import GridFrame, OccupancyGrid
from nava3_bt.sim_stubs.kinematic_base import KinematicBase, OdometryDrift
from nava3_bt.sim_stubs.realtime_sim import RealTimeSim

# The simulated robot's hardware is looser than any driver limit, so what the tests see
# is the driver's limiting, not the simulator's.
HARDWARE = BaseLimits(
    max_linear=4.0,
    max_lateral=1.0,
    max_angular=4.0,
    max_linear_accel=50.0,
    max_lateral_accel=50.0,
    max_angular_accel=50.0,
)


# Wheel slips ten times a second of driving, 2 cm each: odometry runs clearly ahead of the
# truth within a second, so a peer that reported the truth would be caught.
SLIPPING = OdometryDrift(
    linear_scale_sigma=0.0,
    angular_scale_sigma=0.0,
    yaw_rate_noise=0.0,
    slips_per_minute=600.0,
    slip_distance=(0.02, 0.02),
)


class FloorRig:
    """A KinematicBase at (10, 10) on a free 20 m x 20 m floor, stepped at 200 Hz of wall time."""

    def __init__(self, model: str = "unicycle", drift: OdometryDrift | None = None) -> None:
        self.clock = SimClock()
        frame = GridFrame(origin_x=0.0, origin_y=0.0, resolution=0.05, width=400, height=400)
        grid = OccupancyGrid(np.zeros((400, 400), dtype=np.int8), frame)
        self.base = KinematicBase(
            clock=self.clock,
            collision_grid=grid,
            start=Pose2D(10.0, 10.0, 0.0),
            model=model,
            limits=HARDWARE,
            drift=drift,
        )
        self.sim = RealTimeSim(step=self._step)
        self.lock = self.sim.lock

    def _step(self, dt: float) -> None:
        self.clock.advance(dt)
        self.base.step(dt)

    def __enter__(self) -> FloorRig:
        self.sim.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.sim.stop()


def wait_for(condition: Callable[[], bool], timeout: float = 2.0) -> bool:
    """Poll `condition` until it holds or `timeout` s pass; True if it held."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.01)
    return condition()


def hold(seconds: float, action: Callable[[], None], period: float = 0.05) -> None:
    """Call `action` every `period` s for `seconds`, as a ticking executive would."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        action()
        time.sleep(period)


def drive_straight_and_settle(driver, rig: FloorRig, seconds: float = 1.5) -> tuple[Pose2D, Pose2D]:
    """Drive `driver` straight at 0.4 m/s for `seconds`, stop, let the feedback settle; the
    base's (true pose, odometry) then."""
    hold(seconds, lambda: driver.set_velocity(0.4, 0.0))
    driver.stop()
    assert wait_for(lambda: rig.base.velocity == (0.0, 0.0, 0.0))
    time.sleep(0.3)  # a feedback period or a status poll after the stop
    with rig.lock:
        return rig.base.true_pose(), rig.base.pose()


def assert_reports_odometry(
    seen: Pose2D, truth: Pose2D, odometry: Pose2D, origin: tuple[float, float] = (0.0, 0.0)
) -> None:
    """`seen` (a driver's pose, in a frame whose origin is `origin` in the rig's) is the
    base's odometry, not the truth: the slips put the two well apart."""
    x, y = seen.x + origin[0], seen.y + origin[1]
    assert odometry.distance_to(truth) > 0.1  # the slips put odometry well ahead
    assert math.hypot(x - odometry.x, y - odometry.y) < 0.02
    assert math.hypot(x - truth.x, y - truth.y) > 0.08
