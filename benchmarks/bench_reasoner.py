"""Accuracy and speed of the offline reasoner on demand instructions.

    python benchmarks/bench_reasoner.py [DATA.jsonl ...] [--show-misses]
    python benchmarks/bench_reasoner.py --suite office --suite ithor   # the reasoner alone
    taskset -c 0 python benchmarks/bench_reasoner.py   # latency on one core

Reports top-1 and top-3 accuracy (an acceptable answer is first / among the first three)
for the naive baseline (the instruction's embedding against the object names alone) and
for the offline reasoner, per data file and world, and the reasoner's time per
instruction. Rows of world "ai2thor" (the default) choose among AI2-THOR's object types
from the procthor wheel (a closed vocabulary); rows of world "office" run as a mission
does: the open knowledge base with the office's regions, scored against its categories.
Default data: the out-of-distribution dev and test halves and the in-distribution
regression set (tests/data/). `--suite NAME` instead scores a benchmark suite's
instructions as its missions do (the open knowledge base with the task world's labelled
regions): a task counts when the chosen object is its goal's category. That is the reasoner
alone, no navigation, for checking that a change to it leaves the suites' choices as they
were (`--show-misses` lists the tasks it gets wrong).
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nava3_bt.models.interfaces import RegionOption
from nava3_bt.models.object_knowledge import lookup
from nava3_bt.models.offline_reasoner import OfflineReasoner, split_name
from nava3_bt.models.sentence_embeddings import shared_embedder

DATA = Path(__file__).parents[1] / "tests" / "data"
DEFAULT_FILES = ("demand_ood_dev.jsonl", "demand_ood_test.jsonl", "demand_dev.jsonl")


def ai2thor_vocabulary() -> list[str]:
    from importlib import resources

    data = json.loads(
        (resources.files("procthor") / "databases" / "placement-annotations.json").read_text()
    )
    skip = {"Doorframe", "Doorway", "Blinds", "Window", "RoomDecor", "TableTopDecor"}
    return sorted(k for k in data["instances"] if k not in skip)


def office_world() -> tuple[list[str], list[RegionOption]]:
    """The office's object categories and its labelled rooms and regions."""
    from nava3_bt.sim_stubs.world_file import load_world
    from nava3_bt.sim_stubs.world_map import labelled_regions

    world = load_world("office")
    regions = [RegionOption(r.label, r.level, r.polygon, r.room) for r in labelled_regions(world)]
    return sorted({s.category for s in world.solids}), regions


def correct(pick: str, answers: list[str]) -> bool:
    """`pick` is an answer, or the knowledge-base object that an answer category counts as."""
    entry = lookup(pick)
    return any(pick == a or (entry is not None and entry.matches_category(a)) for a in answers)


@dataclass
class Tally:
    rows: int = 0
    top1: int = 0
    top3: int = 0

    def add(self, ranked: list[str], answers: list[str]) -> None:
        self.rows += 1
        self.top1 += correct(ranked[0], answers)
        self.top3 += any(correct(p, answers) for p in ranked[:3])

    def __str__(self) -> str:
        n = max(self.rows, 1)
        return f"top-1 {self.top1 / n:.3f}  top-3 {self.top3 / n:.3f}"


def suite_choices(name: str, embedder: object, show_misses: bool) -> None:
    """The reasoner alone on one benchmark suite: how many tasks get their goal's category."""
    from nava3_bt.bench.task_file import load_suite
    from nava3_bt.sim_stubs.world_file import load_world
    from nava3_bt.sim_stubs.world_map import labelled_regions

    reasoner = OfflineReasoner(embedder=embedder)
    worlds: dict[str, tuple[object, list[RegionOption]]] = {}
    tasks = load_suite(name).tasks
    right = 0
    for task in tasks:
        if task.world not in worlds:
            world = load_world(task.world)
            regions = [
                RegionOption(r.label, r.level, r.polygon, r.room) for r in labelled_regions(world)
            ]
            worlds[task.world] = (world, regions)
        world, regions = worlds[task.world]
        category = world.solid(task.goal).category
        chosen = reasoner.infer_goal(task.instruction, regions, None).target_object
        hit = correct(chosen, [category])
        right += hit
        if show_misses and not hit:
            print(f"  miss {task.id} {task.instruction!r} -> {chosen} (goal {category})")
    print(f"suite {name:18} n={len(tasks):3}   reasoner alone: {right} of {len(tasks)} right")


def load_rows(path: Path) -> list[dict]:
    rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    return [r for r in rows if "instruction" in r]


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("data", nargs="*", type=Path)
    parser.add_argument(
        "--show-misses", action="store_true", help="list the misses (not of a *test* file)"
    )
    parser.add_argument(
        "--suite",
        action="append",
        default=[],
        metavar="NAME",
        help="score a benchmark suite's tasks instead (office, ithor); repeatable",
    )
    args = parser.parse_args()
    embedder = shared_embedder()
    if args.suite:
        for name in args.suite:
            suite_choices(name, embedder, args.show_misses)
        return
    files = args.data or [DATA / name for name in DEFAULT_FILES]
    household = ai2thor_vocabulary()
    office_names, office_regions = office_world()
    worlds = {
        "ai2thor": (household, [], OfflineReasoner(embedder=embedder, vocabulary=household)),
        "office": (office_names, office_regions, OfflineReasoner(embedder=embedder)),
    }
    for _, regions, reasoner in worlds.values():
        reasoner.infer_goal("warm up", regions, None)  # embeds the candidates' texts, once
    name_vectors = {
        w: embedder.encode([split_name(v) for v in vs]) for w, (vs, _, _) in worlds.items()
    }
    seconds, count = 0.0, 0
    for path in files:
        # The frozen test half is reported, never read for what to change: no misses shown.
        show_misses = args.show_misses and "test" not in path.stem
        for world, (vocabulary, regions, reasoner) in worlds.items():
            rows = [r for r in load_rows(path) if r.get("world", "ai2thor") == world]
            if not rows:
                continue
            baseline, ours = Tally(), Tally()
            for row in rows:
                similarity = name_vectors[world] @ embedder.encode([row["instruction"]])[0]
                baseline.add([vocabulary[i] for i in np.argsort(-similarity)[:3]], row["answers"])
                start = time.perf_counter()
                goal = reasoner.infer_goal(row["instruction"], regions, None)
                seconds += time.perf_counter() - start
                count += 1
                ranked = [name for name, _ in goal.candidates] or [goal.target_object]
                ours.add(ranked, row["answers"])
                if show_misses and not correct(ranked[0], row["answers"]):
                    print(
                        f"  miss [{row.get('kind', '')}] {row['instruction']!r} -> {ranked[:3]}"
                        f" (want {row['answers']})"
                    )
            print(
                f"{path.name:24} {world:8} n={len(rows):3}   baseline {baseline}"
                f"   |   reasoner {ours}"
            )
    print(f"reasoner: {1000 * seconds / max(count, 1):.1f} ms/instruction after loading")


if __name__ == "__main__":
    main()
