"""What real-world conditions cost, and that they stay deterministic (docs/conditions.md).

    .venv/bin/python benchmarks/bench_conditions.py [--tasks 6]

1. The conditions' own cost, per piece of an episode: building the mission (the stale
   world), a full capture and a decimated one (people drawn), a simulator step (people
   walking): `realistic` against `ideal`, target <= +20 % of an episode's wall time.
2. Wall time per episode of the same office episodes under both (informative: the episodes
   themselves differ in length under conditions).
3. Determinism: the same `realistic` episodes with `--workers 1` and `--workers 2` give the
   same episodes.jsonl (timing fields aside); where they differ, which fields. Do not edit
   the code while it runs: the spawned workers import it afresh.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from nava3_bt.bench.bench_run import BenchRun
from nava3_bt.bench.executors import ProcessExecutor
from nava3_bt.bench.protocol import TIMING_FIELDS, Method
from nava3_bt.bench.task_file import load_suite
from nava3_bt.sim_stubs.conditions import load_conditions


def _rows(out: Path) -> list[dict]:
    rows = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    return [{k: v for k, v in r.items() if k not in TIMING_FIELDS} for r in rows]


def _run(out: Path, suite, condition: str, workers: int) -> float:
    conditions = {condition: load_conditions(condition)}
    run = BenchRun(
        out=out,
        suite=suite,
        methods=[Method(conditions=condition)],
        episodes_per_task=1,
        conditions=conditions,
    )
    began = time.perf_counter()
    run.run(ProcessExecutor(workers=workers), progress=open("/dev/null", "w"))  # noqa: SIM115
    return time.perf_counter() - began


def pieces() -> None:
    from nava3_bt.frames import Pose2D
    from nava3_bt.mission.sim import SimMission, SimMissionConfig

    costs = {}
    for condition in ("ideal", "realistic"):
        build, full, small, step = [], [], [], []
        for seed in range(3):
            began = time.perf_counter()
            mission = SimMission(
                SimMissionConfig(
                    world="office",
                    instruction="I want a cup of coffee",
                    start=Pose2D(8.7, 5.6, 0.0),
                    seed=seed,
                    goal="coffee_machine",
                    conditions=load_conditions(condition),
                )
            )
            build.append(time.perf_counter() - began)
            for _ in range(5):
                began = time.perf_counter()
                mission.sim.camera.capture()
                full.append(time.perf_counter() - began)
                began = time.perf_counter()
                mission.sim.camera.capture_depth(4)
                small.append(time.perf_counter() - began)
            began = time.perf_counter()
            for _ in range(200):
                mission.sim.step(0.05)
            step.append((time.perf_counter() - began) / 200)
        costs[condition] = [sum(v) / len(v) for v in (build, full, small, step)]
    print("per piece (mean):            build s   capture ms   decimated ms   step ms")
    for condition, (build, full, small, step) in costs.items():
        print(
            f"  {condition:<24} {build:8.2f} {1000 * full:11.1f} {1000 * small:13.2f}"
            f" {1000 * step:9.3f}"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", type=int, default=6)
    args = parser.parse_args()
    pieces()
    suite = load_suite("office")
    suite = type(suite)(name=suite.name, tasks=suite.tasks[: args.tasks], source=suite.source)
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp)
        walls = {}
        for condition in ("ideal", "realistic"):
            out = base / condition
            _run(out, suite, condition, 1)
            walls[condition] = sum(
                json.loads(line)["wall_time_s"]
                for line in (out / "episodes.jsonl").read_text().splitlines()
            ) / len(suite.tasks)
        print(f"wall time per episode ({len(suite.tasks)} office episodes, 1 worker):")
        for condition, wall in walls.items():
            print(f"  {condition:<10} {wall:6.2f} s")
        print(
            f"  realistic / ideal: {walls['realistic'] / walls['ideal']:.2f}x (episodes differ in"
            " length under conditions: compare with the per-episode cost below)"
        )
        one, two = base / "one", base / "two"
        _run(one, suite, "realistic", 1)
        _run(two, suite, "realistic", 2)
        rows_one, rows_two = _rows(one), _rows(two)
        same = rows_one == rows_two
        print(f"determinism under realistic, --workers 1 vs 2: {'identical' if same else 'DIFFER'}")
        for a, b in zip(rows_one, rows_two, strict=True):
            fields = [k for k in a if a[k] != b.get(k)]
            if fields:  # say where, so a regression can be chased
                print(f"  {a['key']}: {', '.join(fields)}")


if __name__ == "__main__":
    main()
