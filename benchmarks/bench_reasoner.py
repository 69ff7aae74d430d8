"""Accuracy and speed of the offline reasoner on demand instructions (closed vocabulary).

    python benchmarks/bench_reasoner.py [--data tests/data/demand_dev.jsonl]

Reports top-1 accuracy (the chosen object is one of the acceptable answers) for the plain
embedding baseline (instruction vs object names) and for the offline reasoner, and the
time per instruction. The vocabulary is AI2-THOR's object types from the procthor wheel.
The dev set is hand-written household demands, not the office world's objects.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from nava3_bt.models.offline_reasoner import OfflineReasoner, placement_priors, split_name
from nava3_bt.models.sentence_embeddings import shared_embedder


def ai2thor_vocabulary() -> list[str]:
    import json as _json
    from importlib import resources

    data = _json.loads(
        (resources.files("procthor") / "databases" / "placement-annotations.json").read_text()
    )
    skip = {"Doorframe", "Doorway", "Blinds", "Window", "RoomDecor", "TableTopDecor"}
    return sorted(k for k in data["instances"] if k not in skip)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--data", type=Path, default=Path(__file__).parents[1] / "tests/data/demand_dev.jsonl"
    )
    parser.add_argument("--show-misses", action="store_true")
    args = parser.parse_args()
    rows = [json.loads(line) for line in args.data.read_text().splitlines() if line.strip()]
    vocabulary = ai2thor_vocabulary()
    assert placement_priors()
    embedder = shared_embedder()
    names = embedder.encode([split_name(v) for v in vocabulary])
    start = time.perf_counter()
    baseline = [
        vocabulary[int(np.argmax(names @ embedder.encode([r["instruction"]])[0]))] for r in rows
    ]
    baseline_s = time.perf_counter() - start
    reasoner = OfflineReasoner(embedder=embedder, vocabulary=vocabulary)
    start = time.perf_counter()
    ours = [reasoner.infer_goal(r["instruction"], [], None).target_object for r in rows]
    ours_s = time.perf_counter() - start
    for label, picks, seconds in (
        ("embedding of names (baseline)", baseline, baseline_s),
        ("offline reasoner", ours, ours_s),
    ):
        hits = sum(p in r["answers"] for p, r in zip(picks, rows, strict=True))
        print(
            f"{label:32} top-1 {hits}/{len(rows)} = {hits / len(rows):.1%}"
            f"   {1000 * seconds / len(rows):.1f} ms/instruction"
        )
    if args.show_misses:
        for pick, row in zip(ours, rows, strict=True):
            if pick not in row["answers"]:
                print(f"  miss: {row['instruction']!r} -> {pick} (want {row['answers']})")


if __name__ == "__main__":
    main()
