"""Benchmark of the simulator's hot paths against the sim-world targets.

    python benchmarks/bench_sim.py [--world office] [--frames 30] [--steps 20000]

Targets (issue 2): render 640x480 RGB + depth + instance ids <= 80 ms per frame on one
core (the ray cast alone is reported too), world build <= 2 s, one sim step <= 1 ms.
For a strict one-core figure run it under `taskset -c 0`: with open3d at one thread numpy
and the OS may still use the second core.
Figures are per item (median and 90th percentile over repeats); nothing here is a test.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time

import numpy as np
import open3d as o3d
from shapely.geometry import Point

from nava3_bt.frames import Pose2D, world_from_base
from nava3_bt.sim_stubs.renderer import Renderer
from nava3_bt.sim_stubs.simulator import RobotSpec, Simulator
from nava3_bt.sim_stubs.world_file import load_world

TARGETS_MS = {"render": 80.0, "build": 2000.0, "step": 1.0}


def _stats(samples_s: list[float]) -> tuple[float, float]:
    ms = sorted(s * 1000.0 for s in samples_s)
    return statistics.median(ms), ms[min(len(ms) - 1, math.ceil(0.9 * len(ms)) - 1)]


def _spawn_poses(world, count: int, seed: int = 0) -> list[Pose2D]:
    rng = np.random.default_rng(seed)
    areas = world.spawn_areas or ()
    poses = []
    while len(poses) < count:
        area = areas[int(rng.integers(len(areas)))].shape if areas else world.footprint
        x0, y0, x1, y1 = area.bounds
        x, y = rng.uniform(x0, x1), rng.uniform(y0, y1)
        if area.contains(Point(x, y)):
            poses.append(Pose2D(float(x), float(y), float(rng.uniform(-math.pi, math.pi))))
    return poses


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--world", default="office")
    parser.add_argument("--frames", type=int, default=30, help="frames rendered per thread setting")
    parser.add_argument("--steps", type=int, default=20000, help="sim steps timed")
    parser.add_argument("--builds", type=int, default=5, help="world builds timed")
    args = parser.parse_args()

    rows: list[tuple[str, float, float, float | None]] = []
    builds = []
    for _ in range(args.builds):
        start = time.perf_counter()
        world = load_world(args.world)
        sim = Simulator(world, start=_spawn_poses(world, 1)[0], robot=RobotSpec())
        builds.append(time.perf_counter() - start)
    rows.append(
        (
            "world build (load + validate + scene + collision grid)",
            *_stats(builds),
            TARGETS_MS["build"],
        )
    )

    poses = _spawn_poses(world, args.frames, seed=1)
    renderer = Renderer(sim.geometry, sim.robot.intrinsics)
    mount = sim.robot.mount.base_from_camera()
    usable = len(os.sched_getaffinity(0))
    for threads, label in ((1, "open3d 1 thread"), (0, f"open3d all threads, {usable} CPU(s)")):
        renders, casts = [], []
        renderer.render(world_from_base(poses[0]) @ mount, threads=threads)  # warm the BVH
        for pose in poses:
            transform = world_from_base(pose) @ mount
            start = time.perf_counter()
            renderer.render(transform, threads=threads)
            renders.append(time.perf_counter() - start)
            rays = o3d.core.Tensor.from_numpy(renderer._rays)
            start = time.perf_counter()
            sim.geometry.scene.cast_rays(rays, nthreads=threads)
            casts.append(time.perf_counter() - start)
        rows.append(
            (f"render 640x480 RGB+depth+ids, {label}", *_stats(renders), TARGETS_MS["render"])
        )
        rows.append((f"  of which the ray cast, {label}", *_stats(casts), None))

    steps = []
    base = sim.base
    for i in range(args.steps):
        base.set_velocity(0.4, 0.6 * math.sin(i / 200.0))
        start = time.perf_counter()
        sim.step(0.02)
        steps.append(time.perf_counter() - start)
        if base.health().collided:
            base.set_velocity(-0.3, 1.0)
    rows.append(("sim step (clock + kinematics + collision)", *_stats(steps), TARGETS_MS["step"]))

    print(
        f"nava3 sim benchmark: world {world.name!r}, {len(sim.geometry.instances) - 1} instances, "
        f"{usable} of {os.cpu_count()} CPUs usable (pin with `taskset -c 0` for one core), "
        f"open3d {o3d.__version__}"
    )
    print(f"{'item':58} {'median ms':>10} {'p90 ms':>9} {'target ms':>10} {'median/target':>14}")
    for name, median, p90, target in rows:
        ratio = f"{median / target:.2f}" if target else "-"
        target_text = f"{target:g}" if target else "-"
        print(f"{name:58} {median:10.2f} {p90:9.2f} {target_text:>10} {ratio:>14}")


if __name__ == "__main__":
    main()
