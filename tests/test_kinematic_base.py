"""The kinematic base: limits, watchdog, e-stop, collisions, odometry drift, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nava3_bt.drivers.motion_limits import BaseLimits
from nava3_bt.errors import UserError
from nava3_bt.frames import Pose2D
from nava3_bt.sim_stubs.kinematic_base import OdometryDrift
from nava3_bt.sim_stubs.sim_camera import DepthNoise
from nava3_bt.sim_stubs.simulator import RobotSpec, Simulator

DT = 0.02


def _drive(
    sim: Simulator, seconds: float, linear: float, angular: float = 0.0, lateral: float = 0.0
) -> None:
    for _ in range(round(seconds / DT)):
        sim.base.set_velocity(linear, angular, lateral)
        sim.step(DT)


def test_collision_stops_the_base_at_the_wall(room_world) -> None:
    sim = Simulator(room_world, start=Pose2D(1.0, 1.0, 0.0))
    _drive(sim, 10.0, 0.5)  # due east along y = 1, below the crate, into the east wall
    pose = sim.base.true_pose()
    # East wall inner face is at x = 5.94; the 0.3 m footprint stops within 3 cm of it.
    assert pose.x == pytest.approx(5.94 - 0.3, abs=0.03)
    assert sim.base.health().collided and not sim.base.health().ok
    assert sim.base.velocity == (0.0, 0.0, 0.0)
    _drive(sim, 1.0, -0.3)  # backing away clears the contact
    assert not sim.base.health().collided
    assert sim.base.true_pose().x < pose.x - 0.1


def test_velocity_and_acceleration_limits(room_world) -> None:
    limits = BaseLimits(
        max_linear=0.5, max_angular=1.0, max_linear_accel=0.5, max_angular_accel=2.0
    )
    sim = Simulator(room_world, start=Pose2D(1.0, 2.0, 0.0), robot=RobotSpec(limits=limits))
    sim.base.set_velocity(5.0, 9.0)
    sim.step(0.1)
    linear, _, angular = sim.base.velocity
    assert linear == pytest.approx(0.05) and angular == pytest.approx(0.2)  # accel-limited
    _drive(sim, 1.5, 5.0, 9.0)
    linear, _, angular = sim.base.velocity
    assert linear == pytest.approx(0.5) and angular == pytest.approx(1.0)  # clamped


def test_watchdog_stops_the_base_when_commands_stop(room_world) -> None:
    sim = Simulator(room_world, start=Pose2D(1.0, 2.0, 0.0))
    _drive(sim, 0.5, 0.0, 1.0)
    assert sim.base.velocity[2] > 0.4
    for _ in range(round(1.5 / DT)):  # no commands for 1.5 s
        sim.step(DT)
    assert sim.base.velocity == (0.0, 0.0, 0.0)


def test_estop_refuses_motion_until_released(room_world) -> None:
    sim = Simulator(room_world, start=Pose2D(1.0, 2.0, 0.0))
    sim.base.press_estop()
    _drive(sim, 1.0, 0.5)
    assert sim.base.true_pose() == Pose2D(1.0, 2.0, 0.0)
    assert sim.base.health().estop and not sim.base.health().ok
    sim.base.release_estop()
    _drive(sim, 1.0, 0.5)
    assert sim.base.true_pose().x > 1.2


def test_unicycle_ignores_lateral_and_holonomic_strafes(room_world) -> None:
    wheeled = Simulator(room_world, start=Pose2D(1.5, 2.0, 0.0))
    _drive(wheeled, 1.0, 0.0, 0.0, lateral=0.5)
    assert wheeled.base.true_pose().y == pytest.approx(2.0)
    legged = Simulator(
        room_world, start=Pose2D(1.5, 2.0, 0.0), robot=RobotSpec(model="holonomic", radius=0.35)
    )
    _drive(legged, 2.0, 0.0, 0.0, lateral=0.4)
    assert legged.base.true_pose().y > 2.5


def test_arc_integration_follows_a_circle(room_world) -> None:
    sim = Simulator(
        room_world,
        start=Pose2D(1.5, 2.0, 0.0),
        robot=RobotSpec(limits=BaseLimits(max_linear_accel=100, max_angular_accel=100)),
    )
    _drive(sim, math.pi / 0.5, 0.25, 0.5)  # half a turn on a 0.5 m radius circle
    pose = sim.base.true_pose()
    assert pose.x == pytest.approx(1.5, abs=0.03) and pose.y == pytest.approx(3.0, abs=0.03)


def test_start_inside_an_obstacle_is_a_clear_error(room_world) -> None:
    with pytest.raises(UserError, match=r"start pose \(4.00, 2.00\) is 0.00 m from an obstacle"):
        Simulator(room_world, start=Pose2D(4.0, 2.0, 0.0))


def _episode(world, seed: int) -> tuple[Pose2D, Pose2D, np.ndarray]:
    sim = Simulator(
        world,
        start=Pose2D(1.0, 2.0, 0.0),
        drift=OdometryDrift(seed=seed),
        depth_noise=DepthNoise(seed=seed),
    )
    _drive(sim, 2.0, 0.4, 0.3)
    return sim.base.pose(), sim.base.true_pose(), sim.camera.capture().depth


def test_same_seed_same_episode_and_drift_is_real(room_world) -> None:
    odom_a, true_a, depth_a = _episode(room_world, seed=3)
    odom_b, true_b, depth_b = _episode(room_world, seed=3)
    assert odom_a == odom_b and true_a == true_b
    np.testing.assert_array_equal(depth_a, depth_b)
    odom_c, true_c, depth_c = _episode(room_world, seed=4)
    assert true_c == true_a  # ground truth does not depend on sensor noise
    assert odom_c != odom_a
    assert not np.array_equal(np.nan_to_num(depth_c), np.nan_to_num(depth_a))
    assert odom_a.distance_to(true_a) > 1e-4  # odometry drifts from the truth


def test_camera_frames_mark_invalid_depth_and_carry_the_mount(room_world) -> None:
    sim = Simulator(
        room_world, start=Pose2D(1.0, 2.0, 0.0), depth_noise=DepthNoise(dropout=0.05, seed=1)
    )
    frame = sim.camera.capture()
    assert frame.rgb.shape == (480, 640, 3) and frame.depth.dtype == np.float32
    invalid = ~frame.valid_depth
    assert 0.04 < invalid.mean() < 0.5
    assert np.isnan(frame.depth[invalid]).all()
    np.testing.assert_allclose(frame.base_from_camera, sim.robot.mount.base_from_camera())
    assert frame.timestamp == sim.clock.now()
