"""Parser throughput: replies per second over a mix of every format (target >= 50k/s).

python benchmarks/bench_parsing.py [--replies 60000]
"""

from __future__ import annotations

import argparse
import contextlib
import time

from nava3_bt.models.point_parsing import PointParseError, parse_points

REPLIES = (
    "[(0.461, 0.527), (0.498, 0.521), (0.470, 0.530)]",
    "[(376, 309), (380, 312), (372, 305), (378, 311), (381, 307)]",
    '```json\n[{"point_2d": [322, 238], "label": "cup"}]\n```',
    '[{"bbox_2d": [100, 100, 200, 300], "label": "tv"}]',
    '<points x1="10.5" y1="20" x2="30" y2="40" alt="cup">the cup</points>',
    "[]",
    "I cannot see a coffee machine here.",
)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--replies", type=int, default=70000)
    args = parser.parse_args()
    conventions = (
        "normalized",
        "absolute",
        "resized",
        "absolute",
        "absolute",
        "absolute",
        "absolute",
    )
    start = time.perf_counter()
    for i in range(args.replies):
        k = i % len(REPLIES)
        with contextlib.suppress(PointParseError):  # the garbage reply is part of the mix
            parse_points(REPLIES[k], 640, 480, conventions[k])
    seconds = time.perf_counter() - start
    rate = args.replies / seconds
    print(
        f"{args.replies} replies in {seconds:.2f} s: {rate:,.0f} replies/s"
        f" (target >= 50,000/s; ratio {rate / 50000:.2f})"
    )


if __name__ == "__main__":
    main()
