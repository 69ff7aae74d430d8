"""What the live Groot2 view costs per tick: the same office missions with and without the
BT.CPP mirror (nava3_bt.visualisation.groot2_mirror), on one core.

    taskset -c 0 python benchmarks/bench_groot2.py [--repeats 2]

A tick here is the py_trees tick plus the observers after it (the mirror's BT.CPP tick when
it is on), timed from a visitor's start-of-tick to a last observer. Target (issue 19): tick
p99 with the mirror within 1 ms of without. Reports per-tick figures for both and the
mirror's own on_tick. Missions alternate with and without, so drift hits both alike.
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import dataclass, field

import numpy as np
import py_trees

from nava3_bt.frames import Pose2D
from nava3_bt.mission.sim import SimMission, SimMissionConfig
from nava3_bt.visualisation.groot2_mirror import Groot2Mirror

MISSIONS = (
    ("I want a cup of coffee", "full", None),
    ("I need to print my slides", "full", None),
    ("I want a cup of coffee", "no-map", Pose2D(9.5, 5.6, 1.57)),  # searches many waypoints
)
PORT = 17667  # not Groot2's default: a Groot2 left open must not poll the benchmark


@dataclass
class TickTimer(py_trees.visitors.VisitorBase):
    """Marks the start of each tick (the tree calls initialise() before ticking)."""

    started: float = 0.0

    def __post_init__(self) -> None:
        super().__init__(full=False)

    def initialise(self) -> None:
        self.started = time.perf_counter()

    def run(self, behaviour: py_trees.behaviour.Behaviour) -> None:
        pass


@dataclass
class TickEnd:
    """The last observer: the tick, observers included, ends here."""

    timer: TickTimer
    seconds: list[float] = field(default_factory=list)

    def on_tick(self, tick: int) -> None:
        self.seconds.append(time.perf_counter() - self.timer.started)


@dataclass
class Timed:
    """The mirror's own cost per tick."""

    inner: Groot2Mirror
    seconds: list[float] = field(default_factory=list)

    def on_tick(self, tick: int) -> None:
        began = time.perf_counter()
        self.inner.on_tick(tick)
        self.seconds.append(time.perf_counter() - began)


def run(instruction: str, variant: str, start: Pose2D | None, mirrored: bool) -> dict:
    mission = SimMission(
        SimMissionConfig(world="office", instruction=instruction, variant=variant, start=start)
    )
    timer = TickTimer()
    end = TickEnd(timer)
    mirror = Timed(Groot2Mirror(root=mission.root, port=PORT)) if mirrored else None
    try:
        report = mission.run(visitors=[timer], observers=[*([mirror] if mirror else []), end])
    finally:
        if mirror is not None:
            mirror.inner.close()
    return {
        "ticks": np.array(end.seconds) * 1000.0,
        "mirror": np.array(mirror.seconds) * 1000.0 if mirror else None,
        "success": report.success,
    }


def figures(ms: np.ndarray) -> str:
    return (
        f"p50 {np.quantile(ms, 0.5):6.3f}  p99 {np.quantile(ms, 0.99):6.3f}  max {ms.max():7.3f} ms"
    )


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--repeats", type=int, default=2, help="runs of each mission per mode")
    args = parser.parse_args()
    print(f"{len(os.sched_getaffinity(0))} CPU(s) usable; SIMULATED perception")
    without: list[np.ndarray] = []
    with_mirror: list[np.ndarray] = []
    mirror_own: list[np.ndarray] = []
    for instruction, variant, start in MISSIONS:
        for _ in range(args.repeats):
            plain = run(instruction, variant, start, mirrored=False)
            mirrored = run(instruction, variant, start, mirrored=True)
            without.append(plain["ticks"])
            with_mirror.append(mirrored["ticks"])
            mirror_own.append(mirrored["mirror"])
            label = f"{instruction[:32]} ({variant})"
            print(f"{label:44} without: {len(plain['ticks']):5d} ticks  {figures(plain['ticks'])}")
            print(
                f"{'':44} with:    {len(mirrored['ticks']):5d} ticks  {figures(mirrored['ticks'])}"
            )
    all_without, all_with = np.concatenate(without), np.concatenate(with_mirror)
    own = np.concatenate(mirror_own)
    print()
    print(f"all ticks without the mirror ({len(all_without)}): {figures(all_without)}")
    print(f"all ticks with the mirror    ({len(all_with)}): {figures(all_with)}")
    print(f"the mirror's own on_tick     ({len(own)}): {figures(own)}  mean {own.mean():.3f} ms")
    delta = np.quantile(all_with, 0.99) - np.quantile(all_without, 0.99)
    print(f"p99 with - without: {delta:+.3f} ms (target: within 1 ms)")


if __name__ == "__main__":
    main()
