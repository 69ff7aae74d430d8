"""The ros2 driver's figures against the ROS 2 issue's targets.

    python benchmarks/bench_ros2.py [--instruction TEXT] [--frames N]

1. cmd_vel stream during a whole office mission through `--robot ros2` against the simulated
   ROS 2 robot (DDS on loopback, real time): period jitter where the robot sees it, on the
   peer's side (target: 20 Hz, p99 jitter <= 5 ms), and at the driver's send.
2. Image pairing: what `Ros2Camera.capture` spends once a colour/depth pair has arrived
   (pick the pair by stamp, decode 640x480 rgb8 and 16UC1), per frame (target <= 2 ms).
3. Bag writing: a lock-step simulated mission (CPU-bound, so any cost shows in wall time)
   with and without the MCAP recorder (target: <= 10 % more wall time).
SIMULATED perception: the pointer reads ground-truth instance masks.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from nava3_bt.drivers.ros2 import Ros2Camera
from nava3_bt.frames import CameraMount, Pose2D
from nava3_bt.mission.sim import SimMission, SimMissionConfig
from nava3_bt.ros2.bag import BagRecorder
from nava3_bt.ros2.settings import Ros2Settings
from nava3_bt.sim_stubs.ros2_peer import Ros2RobotPeer
from tests.driver_rig import FloorRig

START = Pose2D(8.7, 5.6, 0.0)


def _jitter(times: list[float], period: float) -> str:
    periods = np.diff(times) * 1000.0
    jitter = np.abs(periods - period * 1000.0)
    rate = (len(times) - 1) / (times[-1] - times[0])
    return (
        f"{len(times)} Twists, {rate:.2f} Hz; period p50 {np.median(periods):.2f} ms, jitter p99"
        f" {np.quantile(jitter, 0.99):.2f} ms, max {jitter.max():.2f} ms"
    )


def cmd_vel_stream(instruction: str) -> None:
    mission = SimMission(
        SimMissionConfig(world="office", instruction=instruction, start=START, robot="ros2")
    )
    peer, base = mission.peer_robot.peer, mission.peer_robot.base
    began = time.monotonic()
    report = mission.run()
    ended = time.monotonic()
    received = [t.time for t in peer.twists if began <= t.time <= ended]
    sent = [t for t, _ in base.sent if began <= t <= ended]
    outcome = "SUCCESS" if report.success else "FAILURE"
    print(f"mission: {outcome} in {report.wall_time_s:.1f} s ({report.perception})")
    print(f"cmd_vel at the robot: {_jitter(received, 0.05)} (target p99 <= 5 ms)")
    print(f"cmd_vel at the driver: {_jitter(sent, 0.05)}")


class _Scene:
    def __init__(self) -> None:
        from nava3_bt.drivers.camera import RGBDFrame
        from nava3_bt.frames import CameraIntrinsics

        rng = np.random.default_rng(0)
        self.frame = RGBDFrame(
            rng.integers(0, 255, (480, 640, 3), dtype=np.uint8),
            rng.uniform(0.3, 6.0, (480, 640)).astype(np.float32),
            CameraIntrinsics.d435i_color_640x480(),
            np.eye(4),
            0.0,
        )

    def capture(self):
        return self.frame


def image_pairing(frames: int) -> None:
    settings = Ros2Settings(domain_id=90, network_interface="lo")
    with FloorRig() as rig:
        peer = Ros2RobotPeer(
            base=rig.base, lock=rig.lock, settings=settings, camera=_Scene(), camera_fps=15.0
        )
        camera = Ros2Camera(mount=CameraMount(height=1.0), settings=settings)
        try:
            for _ in range(frames):
                camera.capture()
        finally:
            camera.close()
            peer.close()
    ms = np.array(camera.pairing_seconds) * 1000.0
    print(
        f"image pairing + decoding, 640x480 rgb8 + 16UC1: {len(ms)} frames, p50 {np.median(ms):.2f} ms,"
        f" p99 {np.quantile(ms, 0.99):.2f} ms, max {ms.max():.2f} ms (target <= 2 ms)"
    )


def bag_cost(instruction: str, repeats: int) -> None:
    walls = {"without": [], "with": []}
    recorded = 0.0
    for _ in range(repeats):
        for mode in ("without", "with"):
            mission = SimMission(
                SimMissionConfig(world="office", instruction=instruction, start=START)
            )
            observers = []
            with tempfile.TemporaryDirectory() as folder:
                if mode == "with":
                    recorder = BagRecorder(Path(folder) / "bag", mission=mission, distro="humble")
                    observers.append(recorder)
                began = time.perf_counter()
                mission.run(observers=observers)
                if mode == "with":
                    recorder.close()
                    recorded = recorder.seconds
                walls[mode].append(time.perf_counter() - began)
    without, with_bag = np.median(walls["without"]), np.median(walls["with"])
    print(
        f"bag writing, lock-step office mission: {without:.2f} s without, {with_bag:.2f} s with"
        f" (median of {repeats}), +{(with_bag / without - 1) * 100:.1f} %; the recorder's own time"
        f" {recorded:.2f} s (target <= 10 %)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--instruction", default="I want a cup of coffee")
    parser.add_argument("--frames", type=int, default=50)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    cmd_vel_stream(args.instruction)
    image_pairing(args.frames)
    bag_cost(args.instruction, args.repeats)


if __name__ == "__main__":
    main()
