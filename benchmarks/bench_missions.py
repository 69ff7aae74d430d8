"""Mission-level speed of the executive in the lock-step simulator (offline models).

    python benchmarks/bench_missions.py [--seeds 3] [--latency 2]

Targets (docs/tree.md): a typical office mission <= 10 s wall time on one core (run it
under `taskset -c 0`), tree tick p99 <= 2 ms, and with --model-latency 2 the longest tick
<= 20 ms. Reports per-mission figures and the worst over all missions. SIMULATED
perception: the pointer reads ground-truth instance masks.
"""

from __future__ import annotations

import argparse
import os
import time

from nava3_bt.mission.sim import SimMission, SimMissionConfig

MISSIONS = (
    ("I want a cup of coffee", "coffee_machine"),
    ("Help me hang out the clothes", "clothes_hanger"),
    ("I want to eat the fruit on the left side of the tea room", None),
    ("I need to print my slides", "printer"),
    ("I am thirsty", "water_dispenser"),
)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--seeds", type=int, default=3, help="start conditions per instruction")
    parser.add_argument(
        "--latency", type=float, default=2.0, help="model latency for the responsiveness run"
    )
    args = parser.parse_args()
    print(f"{len(os.sched_getaffinity(0))} CPU(s) usable; SIMULATED perception")
    print(
        f"{'instruction':58} {'seed':>4} {'ok':>3} {'NE m':>5} {'wall s':>7} {'build s':>8} {'p99 ms':>7} {'max ms':>7}"
    )
    worst_wall = worst_p99 = 0.0
    for instruction, goal in MISSIONS:
        for seed in range(args.seeds):
            start = time.perf_counter()
            mission = SimMission(
                SimMissionConfig(world="office", instruction=instruction, seed=seed, goal=goal)
            )
            build = time.perf_counter() - start
            report = mission.run()
            worst_wall, worst_p99 = (
                max(worst_wall, report.wall_time_s),
                max(worst_p99, report.tick_p99_ms),
            )
            ne = (
                f"{report.navigation_error_m:.2f}" if report.navigation_error_m is not None else "-"
            )
            print(
                f"{instruction[:58]:58} {seed:4d} {'y' if report.success else 'n':>3} {ne:>5} "
                f"{report.wall_time_s:7.2f} {build:8.2f} {report.tick_p99_ms:7.2f} {report.tick_max_ms:7.2f}"
            )
    slow = SimMission(
        SimMissionConfig(world="office", instruction=MISSIONS[0][0], model_latency=args.latency)
    ).run()
    print(
        f"\nworst mission wall time {worst_wall:.2f} s (target <= 10 s); worst tick p99 {worst_p99:.2f} ms "
        f"(target <= 2 ms)"
    )
    print(
        f"with {args.latency:g} s model latency: longest tick {slow.tick_max_ms:.2f} ms (target <= 20 ms), "
        f"{slow.ticks} ticks, wall {slow.wall_time_s:.2f} s, success {slow.success}"
    )


if __name__ == "__main__":
    main()
