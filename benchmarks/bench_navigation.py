"""Costs of localisation and the live obstacle layer (docs/navigation.md).

    taskset -c 0 .venv/bin/python benchmarks/bench_navigation.py [--frames 100] [--missions 2]

Reports, per decimated depth frame: projection, obstacle-layer update and scan match (ms,
mean and p95) against the targets (layer <= 5 ms, match <= 50 ms on one core); then the
tick p99 of office missions with live sensing and without (target: within 1 ms), and their
wall time under `ideal`, `realistic-navigation` and `realistic` side by side (target:
realistic <= 2x ideal), also per simulated second: under `realistic` the calibrated pointer's
misses make missions longer, which is searching, not the cost of sensing.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time

import numpy as np

from nava3_bt.drivers.robot_profile import load_profile
from nava3_bt.frames import Pose2D
from nava3_bt.mission.sim import SimMission, SimMissionConfig
from nava3_bt.navigation.depth_points import depth_points
from nava3_bt.navigation.live_sensing import _to_base
from nava3_bt.navigation.localisation import DepthScanLocaliser, match_scan
from nava3_bt.navigation.obstacle_layer import ObstacleLayer
from nava3_bt.sim_stubs.conditions import load_conditions
from nava3_bt.sim_stubs.simulator import Simulator
from nava3_bt.sim_stubs.world_file import load_world
from nava3_bt.sim_stubs.world_map import build_map


@dataclasses.dataclass(frozen=True)
class MissionRow:
    """Means over one variant's missions."""

    wall: float  # s
    tick_p99: float  # ms
    mission: float  # simulated s


STARTS = (Pose2D(8.7, 5.6, 0.0), Pose2D(9.5, 5.6, 1.57), Pose2D(20.0, 6.0, 3.1))


def _ms(values: list[float]) -> str:
    return f"mean {1000 * np.mean(values):6.2f} ms, p95 {1000 * np.quantile(values, 0.95):6.2f} ms"


def per_frame(frames: int) -> None:
    world = load_world("office")
    world_map = build_map(world)
    sim = Simulator(world, start=STARTS[0])
    layer = ObstacleLayer(world_map.grid)
    localiser = DepthScanLocaliser(world_map.grid)
    rng = np.random.default_rng(0)
    project, update, match = [], [], []
    for k in range(frames):
        pose = STARTS[k % len(STARTS)]
        pose = Pose2D(pose.x, pose.y, pose.yaw + float(rng.uniform(-1.0, 1.0)))
        sim.base._true = pose  # benchmark access: place the camera
        frame = sim.camera.capture_depth(4)
        began = time.perf_counter()
        points = depth_points(frame, pose, band=layer.settings.band)
        project.append(time.perf_counter() - began)
        began = time.perf_counter()
        layer.update(points, float(k))
        update.append(time.perf_counter() - began)
        believed = Pose2D(pose.x + 0.1, pose.y - 0.05, pose.yaw + math.radians(2))
        began = time.perf_counter()
        match_scan(
            localiser.field, _to_base(points.scan, pose), believed, localiser.correction,
            localiser.settings,
        )  # fmt: skip
        match.append(time.perf_counter() - began)
    print(f"per decimated frame ({frames} frames, 160x120):")
    print(f"  projection           {_ms(project)}")
    print(f"  obstacle layer       {_ms(update)}   (target <= 5 ms)")
    print(f"  scan match           {_ms(match)}   (target <= 50 ms)")


def missions(count: int) -> None:
    profile = load_profile("sim")
    rows = {}
    for label, conditions, sensing in (
        ("ideal, no live sensing", "ideal", False),
        ("ideal", "ideal", True),
        ("realistic-navigation", "realistic-navigation", True),
        ("realistic", "realistic", True),
    ):
        walls, ticks, times = [], [], []
        for k in range(count):
            config = SimMissionConfig(
                world="office",
                instruction="I want a cup of coffee",
                start=STARTS[k % 2],
                seed=k,
                goal="coffee_machine",
                conditions=load_conditions(conditions),
            )
            if sensing:
                mission = SimMission(config)
            else:  # the same mission with the layer and the localiser off
                navigation = dataclasses.replace(profile.navigation, live_sensing=False)
                mission = _rebuilt(config, navigation)
            report = mission.run()
            walls.append(report.wall_time_s)
            ticks.append(report.tick_p99_ms)
            times.append(report.mission_time_s)
        rows[label] = MissionRow(
            wall=float(np.mean(walls)),
            tick_p99=float(np.mean(ticks)),
            mission=float(np.mean(times)),
        )
    print(f"office coffee missions ({count} each; SIMULATED perception):")
    for label, row in rows.items():
        print(
            f"  {label:<24} wall {row.wall:6.2f} s   mission {row.mission:6.1f} s"
            f"   wall per mission s {row.wall / row.mission:5.3f}"
            f"   tick p99 {row.tick_p99:5.2f} ms"
        )
    tick_cost = rows["ideal"].tick_p99 - rows["ideal, no live sensing"].tick_p99
    print(f"  tick p99 cost of live sensing: {tick_cost:+.2f} ms (target within 1 ms)")
    ideal = rows["ideal"]
    for label in ("realistic", "realistic-navigation"):
        row = rows[label]
        print(f"  {label} / ideal wall time: {row.wall / ideal.wall:.2f}x (target <= 2x)")
        # Under `realistic` the calibrated pointer misses and the robot searches on: a longer
        # mission, not a slower executive. Per simulated second, the cost of the work itself.
        per_second = (row.wall / row.mission) / (ideal.wall / ideal.mission)
        print(
            f"    per simulated second: {per_second:.2f}x"
            f" (missions {row.mission / ideal.mission:.2f}x as long)"
        )


def _rebuilt(config: SimMissionConfig, navigation) -> SimMission:
    """The mission with another navigation profile (the sim profile's, changed)."""
    original = SimMission._navigation
    SimMission._navigation = lambda self, config: navigation  # benchmark-only override
    try:
        return SimMission(config)
    finally:
        SimMission._navigation = original


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=100, help="depth frames timed (>= 1)")
    parser.add_argument(
        "--missions", type=int, default=2, help="office missions per variant (0: none)"
    )
    args = parser.parse_args()
    if args.frames < 1 or args.missions < 0:
        parser.error("--frames must be >= 1 and --missions >= 0")
    per_frame(args.frames)
    if args.missions:
        missions(args.missions)


if __name__ == "__main__":
    main()
