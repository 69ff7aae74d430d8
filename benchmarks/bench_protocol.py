"""Throughput of `nava3 bench`: episodes per minute with 1 and 2 workers, and the speed-up.

    python benchmarks/bench_protocol.py [--tasks 10] [--episodes-per-task 1]

Runs the first N office tasks with --workers 1 and again with --workers 2 (fresh output
directories), checks the two episodes.jsonl agree (timing fields aside) and prints episodes
per minute for each and the ratio. Target (bench issue): the full office suite, 250
episodes, <= 15 min with --workers 2 on the 2-core machine. SIMULATED perception.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
from pathlib import Path

from nava3_bt.bench.bench_run import BenchRun
from nava3_bt.bench.executors import ProcessExecutor
from nava3_bt.bench.protocol import TIMING_FIELDS, Method
from nava3_bt.bench.task_file import load_suite


def _rows(out: Path) -> list[dict]:
    rows = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    return [{k: v for k, v in r.items() if k not in TIMING_FIELDS} for r in rows]


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--tasks", type=int, default=10)
    parser.add_argument("--episodes-per-task", type=int, default=1)
    args = parser.parse_args()
    suite = load_suite("office")
    # Every fifth task: all five scenes, a mix of easy and hard.
    picked = suite.tasks[:: max(1, len(suite.tasks) // args.tasks)][: args.tasks]
    suite = type(suite)(name=suite.name, tasks=picked, source=suite.source)
    cpus = len(os.sched_getaffinity(0))
    print(f"{cpus} CPU(s); {len(picked)} tasks x {args.episodes_per_task}; SIMULATED perception")
    rates, outputs = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for workers in (1, 2):
            out = Path(tmp) / f"w{workers}"
            results = BenchRun(
                out=out, suite=suite, methods=[Method()], episodes_per_task=args.episodes_per_task
            ).run(ProcessExecutor(workers=workers))
            timing = results["timing"]
            rates[workers] = timing["episodes_per_minute"]
            outputs[workers] = _rows(out)
            print(
                f"--workers {workers}: {timing['episodes_run']} episodes in {timing['wall_s']:.1f} s,"
                f" {timing['episodes_per_minute']:.1f} episodes/min,"
                f" SR {100 * results['methods']['full']['overall']['sr']:.0f}%"
            )
    print(f"speed-up 1 -> 2 workers: {rates[2] / rates[1]:.2f}x")
    print(f"episodes identical across worker counts: {outputs[1] == outputs[2]}")


if __name__ == "__main__":
    main()
