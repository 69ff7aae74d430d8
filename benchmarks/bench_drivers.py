"""Command-stream timing of the real drivers while the executive runs a whole mission.

    python benchmarks/bench_drivers.py [--robots realman-can go2] [--instruction TEXT]

Each mission runs through the real driver against its simulated peer (CAN on python-can's
virtual bus, Go2 over DDS on loopback) in real time; timing is taken where the robot sees
it, on the peer's side of the transport. Targets (drivers issue): the CAN 0x111 stream at
50 Hz with p99 period jitter <= 5 ms; the Go2 Move stream >= 10 Hz with p99 gap <= 150 ms.
SIMULATED perception: the pointer reads ground-truth instance masks.
"""

from __future__ import annotations

import argparse
import itertools
import os
import time

import numpy as np

from nava3_bt.frames import Pose2D
from nava3_bt.mission.sim import SimMission, SimMissionConfig
from nava3_bt.sim_stubs.go2_sport_peer import STOP_MOVE


def can_stream(peer, begin: float, end: float) -> str:
    times = np.array([f.time for f in peer.received if begin <= f.time <= end])
    whole = np.abs(np.diff([f.time for f in peer.received]) * 1000.0 - 20.0)
    periods = np.diff(times) * 1000.0
    jitter = np.abs(periods - 20.0)
    rate = (len(times) - 1) / (times[-1] - times[0])
    return (
        f"0x111 frames {len(times)}, {rate:.2f} Hz; period p50 {np.median(periods):.2f} ms,"
        f" jitter p99 {np.quantile(jitter, 0.99):.2f} ms, max {jitter.max():.2f} ms (target p99 <= 5 ms);"
        f" including set-up and shutdown: p99 {np.quantile(whole, 0.99):.2f} ms, max {whole.max():.2f} ms"
    )


def move_stream(peer, begin: float, end: float) -> str:
    stops = [t for t, api in peer.call_times if api == STOP_MOVE]
    times = np.array([m.time for m in peer.moves if begin <= m.time <= end])
    # Gaps while moving: a StopMove between two Moves ends one motion and starts another.
    gaps = [b - a for a, b in itertools.pairwise(times) if not any(a < s < b for s in stops)]
    gaps_ms = np.array(gaps) * 1000.0
    return (
        f"Move calls {len(times)} in {len(stops) + 1} motions; rate while moving"
        f" {1000.0 / np.mean(gaps_ms):.1f} Hz; gap p50 {np.median(gaps_ms):.1f} ms,"
        f" p99 {np.quantile(gaps_ms, 0.99):.1f} ms, max {gaps_ms.max():.1f} ms"
        " (target >= 10 Hz, p99 <= 150 ms)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--robots", nargs="+", default=["realman-can", "go2"])
    parser.add_argument("--instruction", default="I want a cup of coffee")
    args = parser.parse_args()
    print(f"{len(os.sched_getaffinity(0))} CPU(s) usable; SIMULATED perception")
    for robot in args.robots:
        mission = SimMission(
            SimMissionConfig(
                world="office",
                instruction=args.instruction,
                start=Pose2D(8.7, 5.6, 0.0),
                robot=robot,
            )
        )
        peer = mission.peer_robot.peer
        begin = time.monotonic()
        report = mission.run()
        end = time.monotonic()
        verdict = "success" if report.success else f"FAILED ({report.failure_reason})"
        print(
            f"{robot}: mission {verdict}, {report.mission_time_s:.1f} s, tick p99"
            f" {report.tick_p99_ms:.2f} ms"
        )
        stream = can_stream if robot == "realman-can" else move_stream
        print("  " + stream(peer, begin, end))


if __name__ == "__main__":
    main()
