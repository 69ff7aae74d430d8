"""Scan-to-MAPDIR speed: a 2-million-point synthetic scan of the office (y-up, millimetres,
noise and strays, as a phone scanner would export it) through `nava3 map build`'s steps.

    taskset -c 0 python benchmarks/bench_maps.py [--points 2000000]

Target (maps issue): <= 10 s on one core for 2 M points, reported per step, plus the
occupancy agreement with the world's own grid (strict IoU and with one cell of tolerance).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy import ndimage

from nava3_bt.mapping.grid import OCCUPIED
from nava3_bt.mapping.map_directory import write_map_directory
from nava3_bt.mapping.scan_to_map import ScanSettings, scan_to_bundle
from nava3_bt.sim_stubs.synthetic_scan import sample_world_scan, write_scan
from nava3_bt.sim_stubs.world_file import load_world
from nava3_bt.sim_stubs.world_map import build_map


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--points", type=int, default=2_000_000)
    args = parser.parse_args()
    world = load_world("office")
    xyz, rgb = sample_world_scan(world, points=args.points, seed=1, up="y", units="mm")
    print(
        f"{len(os.sched_getaffinity(0))} CPU(s); synthetic scan of {len(xyz):,} points (y-up, mm)"
    )
    with tempfile.TemporaryDirectory() as tmp:
        scan = Path(tmp) / "office.ply"
        write_scan(scan, xyz, rgb)
        began = time.perf_counter()
        bundle, report = scan_to_bundle(scan, [], ScanSettings())
        converted = time.perf_counter() - began
        write_map_directory(Path(tmp) / "map", bundle)
        total = time.perf_counter() - began
    for step, seconds in report.steps.items():
        print(f"  {step:<55} {seconds:6.2f} s")
    print(f"  {'write MAPDIR':<55} {total - converted:6.2f} s")
    print(f"total {total:.2f} s (target <= 10 s on one core)")
    reference = build_map(world).grid
    xs, ys = reference.frame.cell_centers()
    g = bundle.grid
    cols = np.floor((xs - g.frame.origin_x) / g.frame.resolution).astype(int)
    rows = np.floor((ys - g.frame.origin_y) / g.frame.resolution).astype(int)
    inside = (rows >= 0) & (rows < g.frame.height) & (cols >= 0) & (cols < g.frame.width)
    scanned = np.full(reference.data.shape, -1, np.int8)
    scanned[inside] = g.data[rows[inside], cols[inside]]
    a, b = reference.data == OCCUPIED, scanned == OCCUPIED
    ring = np.ones((3, 3), bool)
    tolerant = (
        (a & ndimage.binary_dilation(b, ring)).sum() + (b & ndimage.binary_dilation(a, ring)).sum()
    ) / (a.sum() + b.sum())
    print(
        f"occupied cells: IoU {(a & b).sum() / (a | b).sum():.3f}; within one cell {tolerant:.3f}"
    )


if __name__ == "__main__":
    main()
